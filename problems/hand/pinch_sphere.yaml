# Precision pinch of a 2 cm (diameter) sphere between the thumb and index pads: posture and the two
# contact forces holding a 20 g sphere, minimizing the largest joint-torque fraction max_i |tau_i| / tau_max,i
# (min-max by the epigraph). Solve:  predyn solve problems/hand/pinch_sphere.yaml
name: pinch_sphere
description: "thumb-index pinch of a 2 cm, 20 g sphere by the 25-DOF hand"
model: ../../dynamics/models/hand_25dof.yaml
phases:
  - name: hold
    duration: 1.0
    from_model: true
    parametrization: {type: bspline, degree: 1, control_points: 2, nodes: 2, quadrature: trapezoidal}
    bounds: {joint_limits: true}
    initial_guess:
      q: [0.0000, 0.0000, 0.6981, 0.5236, 0.0000, 0.3491, 0.3491, 0.0000, 0.7854, 0.7854, 0.3491, 0.0000, 0.0000,
          0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000, 0.0000]
terms:
  - name: static posture
    type: periodicity
    phase: hold
    parameters: {channel: q}
  - name: pinch
    type: hand_grasp
    phase: hold
    where: start
    parameters:
      hand: ../../dynamics/models/hand_25dof_contacts.yaml
      object: {shape: sphere, radius: 0.01, mass: 0.02, position: [0.093, 0.012, -0.064]}
      contacts: [thumb_distal_contact, index_distal_contact]
      friction: 0.6
      max_normal_angle: 30
      min_normal_force: 0.5      # N: a firm pinch, not a touch
      objective: minmax
solver:
  name: ipopt
  tolerance: 1.0e-8
  max_iterations: 500
outputs:
  samples: 2
