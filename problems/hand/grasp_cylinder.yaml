# Power grasp of a 4 cm x 12 cm, 0.5 kg cylinder: find the hand posture and the contact forces
# that hold it, minimizing the injury indicator sum_i (tau_i / tau_max,i)^2 (Santos paper, hand biomechanics:
# "predict hand injury by monitoring the joint torques"). The hand is palm down (gravity -z of the hand
# frame); the cylinder lies obliquely under the fingers, its axis running from the hypothenar side toward
# the thumb-index web (axis (0.5, 1, 0): the way a handle sits in a power grip), so that the fingers wrap
# its distal side (proximal, middle and distal phalanges of the index and middle; middle and distal of the
# ring and little) and the thumb pad closes on its proximal side: an opposition grasp, the thumb pushing
# distally against the fingertips pulling back (predyn hand grasp reports each contact's force).
# The initial guess is a generic half-closed hand (no tuned posture): Ipopt finds the grasp.
# One static posture: a degree-1 B-spline with its two control points tied by `periodicity`, all grasp
# terms at the start node. Solve:  predyn solve problems/hand/grasp_cylinder.yaml
# Report (tau/tau_max per joint, grasp quality):  predyn hand grasp problems/hand/grasp_cylinder.yaml
name: grasp_cylinder
description: "opposition power grasp of a 4 cm diameter, 12 cm long, 0.5 kg cylinder by the 25-DOF hand"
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
      object: {shape: cylinder, radius: 0.02, length: 0.12, mass: 0.5, position: [0.09, 0.005, -0.045], axis: [0.5, 1, 0]}
      contacts: [thumb_distal_contact,
                 index_proximal_contact, index_middle_contact, index_distal_contact,
                 middle_proximal_contact, middle_middle_contact, middle_distal_contact,
                 ring_middle_contact, ring_distal_contact,
                 little_middle_contact, little_distal_contact]
      friction: 0.6              # skin on a dry object (order of magnitude)
      max_normal_angle: 30       # deg between the finger's normal and the object's (opposed)
      objective: squares
      min_normal_force: 0.3      # N: every listed link presses (keeps the contacts off the friction cones' apex)
solver:
  name: ipopt
  tolerance: 1.0e-8
  max_iterations: 500
outputs:
  samples: 2
