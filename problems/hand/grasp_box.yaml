# Tripod grasp of a small box: the thumb pad on one face, the index and middle pads on the opposite
# face, holding a 2.8 x 3 x 3 cm, 60 g box against gravity while minimizing the injury indicator
# sum_i (tau_i / tau_max,i)^2 (Santos paper, hand biomechanics). The box's faces are named in its own frame
# (+x, -x, +y, -y, +z, -z); each contact is assigned its face, which keeps the contact constraints smooth for
# Ipopt (docs/hand.md). The box's x axis is the thumb-to-fingers opposition direction of this hand model
# (distal and ulnar, found by sampling postures in which the three pads face each other).
# The initial guess is a generic half-closed hand, not a tuned posture.
# Solve:  predyn solve problems/hand/grasp_box.yaml
# Report (tau/tau_max per joint, sigma_min, Ferrari-Canny epsilon):  predyn hand grasp problems/hand/grasp_box.yaml
name: grasp_box
description: "thumb against index and middle: a 2.8 x 3 x 3 cm, 60 g box held by the 25-DOF hand"
model: ../../dynamics/models/hand_25dof.yaml
phases:
  - name: hold
    duration: 1.0
    from_model: true
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 2, quadrature: trapezoidal}
    bounds: {joint_limits: true}
    initial_guess:
      # generic half-closed hand (radians, model joint order): thumb CMC abducted 20 deg and flexed 40 deg,
      # every finger joint flexed 40 deg, no abduction
      q: [0.0, 0.0, 0.35, 0.0, 0.0, 0.7, 0.0, 0.0, 0.7, 0.7, 0.7, 0.0, 0.7, 0.7, 0.7, 0.0, 0.0, 0.7, 0.7, 0.7,
          0.0, 0.0, 0.7, 0.7, 0.7]
terms:
  - name: static posture
    type: periodicity
    phase: hold
    parameters: {channel: q}
  - name: grasp
    type: hand_grasp
    phase: hold
    where: start
    parameters:
      hand: ../../dynamics/models/hand_25dof_contacts.yaml
      object: {shape: box, size: [0.028, 0.03, 0.03], mass: 0.06, position: [0.107, 0.025, -0.06],
               x_axis: [0.83, -0.55, -0.1], y_axis: [0, 0, 1]}
      contacts:
        - {contact: thumb_distal_contact, face: -x}
        - {contact: index_distal_contact, face: +x}
        - {contact: middle_distal_contact, face: +x}
      friction: 0.6              # skin on a dry object (order of magnitude)
      max_normal_angle: 30       # deg between the pad's normal and the face's (opposed)
      min_normal_force: 0.3      # N: every listed pad presses
      objective: squares
solver:
  name: ipopt
  tolerance: 1.0e-8
  max_iterations: 500
outputs:
  samples: 2
