# Santos' box lift: the whole body (dynamics/models/whole_body_55dof.yaml) lifts a 10 kg box from
# the floor onto a 0.75 m table in front of it, feet flat where they stand, minimizing the dynamic
# effort ∫ Σ (τ_j/τ_max,j)² dt over the actuated joints.
#
# The box (0.4 m between its handles, 0.3 m deep) stands on the floor with its handles 0.2 m high,
# 0.4 m in front of the ankles; at the end it rests on the table with its handles at 0.8 m, 0.45 m in
# front. The hands hold it rigidly: the box's mass is a load at each hand tip (5 kg each, its weight
# and its inertia, F = m (g − ẍ)), and the two tips keep their displacement (0, 0.4, 0) apart, so the
# box neither stretches nor rolls. Start and end at rest; the postures at both ends are predicted,
# not given (how deep to squat or stoop is the optimizer's choice).
#
# The floor pushes at the heel and the first and fifth metatarsal heads of each foot (forces as
# unknowns at every node, friction pyramid μ = 0.8); the six virtual pelvis joints carry no force but
# the floor's (passive_joints: the whole body's Newton–Euler balance), so the centre of pressure of the
# forces, the ZMP, lies inside the feet by construction. Direct collocation, Hermite–Simpson.
name: box_lift
model: ../../dynamics/models/whole_body_55dof.yaml
phases:
  - name: lift
    duration: 2.0
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 6, dynamics: double_integrator}
    bounds: {joint_limits: true}
    contact:
      points: [right_heel, right_met1, right_met5, left_heel, left_met1, left_met5]
      friction: {model: pyramid, coefficient: 0.8}
    loads:
      - {point: right_hand_tip, mass: 5}
      - {point: left_hand_tip, mass: 5}
terms:
  - {name: at rest at the start, type: boundary, phase: lift, where: start, parameters: {channel: x, components: ["*_dot"], value: 0}}
  - {name: at rest at the end, type: boundary, phase: lift, where: end, parameters: {channel: x, components: ["*_dot"], value: 0}}
  # the feet flat where they stand (their q = 0 positions): heel x, y, z, first metatarsal head y, z,
  # fifth z fix each foot; the toe tip on the floor fixes the toes
  - {name: right heel, type: point_position, phase: lift, parameters: {point: right_heel, value: [-0.04, -0.085, 0]}}
  - {name: right met1, type: point_position, phase: lift, parameters: {point: right_met1, components: [y, z], value: [-0.045, 0]}}
  - {name: right met5, type: point_position, phase: lift, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: right toes, type: point_position, phase: lift, parameters: {point: right_toe, components: [z], value: 0}}
  - {name: left heel, type: point_position, phase: lift, parameters: {point: left_heel, value: [-0.04, 0.085, 0]}}
  - {name: left met1, type: point_position, phase: lift, parameters: {point: left_met1, components: [y, z], value: [0.045, 0]}}
  - {name: left met5, type: point_position, phase: lift, parameters: {point: left_met5, components: [z], value: 0}}
  - {name: left toes, type: point_position, phase: lift, parameters: {point: left_toe, components: [z], value: 0}}
  # the box: its handles on the floor, then on the table, held rigidly in between
  - {name: box on the floor, type: point_position, phase: lift, where: start, parameters: {point: right_hand_tip, value: [0.4, -0.2, 0.2]}}
  - {name: box on the table, type: point_position, phase: lift, where: end, parameters: {point: right_hand_tip, value: [0.45, -0.2, 0.8]}}
  - {name: box rigid, type: point_position, phase: lift, parameters: {point: left_hand_tip, relative_to: right_hand_tip, value: [0, 0.4, 0]}}
  - {name: balance, type: passive_joints, phase: lift}
  - {name: torque limits, type: joint_torque_bounds, phase: lift}
  - {name: effort, type: joint_torque_squares, phase: lift, parameters: {normalize: true}}
  - {name: smooth, type: integral_squares, phase: lift, weight: 1.0e-4, parameters: {channel: u}}
solver:
  name: ipopt
  tolerance: 1.0e-6
  max_iterations: 3000
  # the monotone default stalls in restoration on this problem; Ipopt's gradient-based scaling with
  # a largest gradient of 1 (default 100) scales the balance rows, in newtons: 100 iterations (56 s)
  # against 199 (134 s), measured one after the other (docs/box-lift.md)
  options: {mu_strategy: adaptive, nlp_scaling_max_gradient: 1}
