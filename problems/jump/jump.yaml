# A standing vertical jump of the lower body (dynamics/models/lower_body_18dof.yaml): from standing
# at rest, a countermovement and push-off on both feet, a flight to the apex and down again, a
# landing on the same spot and back to standing at rest, maximizing the apex height of the centre
# of mass under the model's torque limits.
#
# Four phases, each a Hermite–Simpson collocation of x = (q, q̇), u = q̈ with a free duration:
#   push    the feet flat where they stand, the floor's forces at heel and toe unknowns (friction
#           pyramid, μ = 0.8), the whole body's Newton–Euler balance on the virtual joints;
#   rise    flight from take-off to the apex (ċ_z = 0): no force on the virtual joints, so the
#           centre of mass flies on a parabola and the angular momentum about it is conserved;
#   fall    flight from the apex down to touch-down, the feet arriving where they took off, flat
#           and at rest (a rigid foot landing with speed would need an impact impulse);
#   land    the feet flat again, down to standing at rest.
# The phases are joined by the continuity of (q, q̇).
#
# The initial guess is the solution of jump_coarse.yaml, the same task on a coarser grid solved from
# standing still (its node rows: jump_coarse_solution.csv; `predyn solve problems/jump/jump_coarse.yaml`
# writes them again). Started from standing still on this grid, Ipopt ends in a local optimum that
# barely leaves the floor (a flight of 0.1 s, the centre of mass never above standing); the coarse
# grid's jump, refined here, is 0.10 m lower than its own: the coarse grid let the torques exceed
# their limits and the floor balance fail between its nodes (docs/jump.md). The cost is −c_z at the apex plus a small
# effort ∫ Σ (τ/τ_max)² dt over all phases, which picks a smooth motion among the jumps of nearly
# equal height and keeps the landing from ringing.
name: jump
model: ../../dynamics/models/lower_body_18dof.yaml
phases:
  - name: down
    duration: 1.0
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 6, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {solution: jump_coarse_solution.csv}
    contact:
      points: [right_heel, right_toe, left_heel, left_toe]
      friction: {model: pyramid, coefficient: 0.8}
  - name: push
    duration: {free: true, guess: 0.3, lower: 0.05, upper: 1.0}
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 4, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {solution: jump_coarse_solution.csv}
    contact:
      points: [right_heel, right_toe, left_heel, left_toe]
      friction: {model: pyramid, coefficient: 0.8}
  - name: rise
    duration: {free: true, guess: 0.25, lower: 0.05, upper: 0.8}
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 4, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {solution: jump_coarse_solution.csv}
  - name: fall
    duration: {free: true, guess: 0.25, lower: 0.05, upper: 0.8}
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 4, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {solution: jump_coarse_solution.csv}
  - name: absorb
    duration: {free: true, guess: 0.3, lower: 0.05, upper: 1.0}
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 4, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {solution: jump_coarse_solution.csv}
    contact:
      points: [right_heel, right_toe, left_heel, left_toe]
      friction: {model: pyramid, coefficient: 0.8}
  - name: stand
    duration: 1.0
    from_model: true
    parametrization: {type: collocation, scheme: hermite_simpson, intervals: 6, dynamics: double_integrator}
    bounds: {joint_limits: true}
    initial_guess: {solution: jump_coarse_solution.csv}
    contact:
      points: [right_heel, right_toe, left_heel, left_toe]
      friction: {model: pyramid, coefficient: 0.8}
terms:
  - {name: standing at rest, type: boundary, phase: down, where: start, parameters: {channel: x, value: 0}}
  - {name: back at rest, type: boundary, phase: stand, where: end, parameters: {channel: x, value: 0}}
  - {name: lowest, type: continuity, phase: down, parameters: {channel: x, to: push}}
  - {name: take-off, type: continuity, phase: push, parameters: {channel: x, to: rise}}
  - {name: apex, type: continuity, phase: rise, parameters: {channel: x, to: fall}}
  - {name: touch-down, type: continuity, phase: fall, parameters: {channel: x, to: absorb}}
  - {name: deepest, type: continuity, phase: absorb, parameters: {channel: x, to: stand}}

  # stance: the feet flat where they stand (their q = 0 positions: heel x, y, z, toe y, z, sole z;
  # six equations a foot, its six degrees of freedom), at every node that no boundary or phase
  # junction holds already; the whole body's balance on the virtual joints; the torque limits
  - {name: down right heel, type: point_position, phase: down, where: {window: [0.01, 1]}, parameters: {point: right_heel, value: [-0.04, -0.085, 0]}}
  - {name: down right toe, type: point_position, phase: down, where: {window: [0.01, 1]}, parameters: {point: right_toe, components: [y, z], value: [-0.085, 0]}}
  - {name: down right sole, type: point_position, phase: down, where: {window: [0.01, 1]}, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: down left heel, type: point_position, phase: down, where: {window: [0.01, 1]}, parameters: {point: left_heel, value: [-0.04, 0.085, 0]}}
  - {name: down left toe, type: point_position, phase: down, where: {window: [0.01, 1]}, parameters: {point: left_toe, components: [y, z], value: [0.085, 0]}}
  - {name: down left sole, type: point_position, phase: down, where: {window: [0.01, 1]}, parameters: {point: left_met5, components: [z], value: 0}}
  - {name: down balance, type: passive_joints, phase: down}
  - {name: down torque limits, type: joint_torque_bounds, phase: down}
  - {name: push right heel, type: point_position, phase: push, where: {window: [0.01, 1]}, parameters: {point: right_heel, value: [-0.04, -0.085, 0]}}
  - {name: push right toe, type: point_position, phase: push, where: {window: [0.01, 1]}, parameters: {point: right_toe, components: [y, z], value: [-0.085, 0]}}
  - {name: push right sole, type: point_position, phase: push, where: {window: [0.01, 1]}, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: push left heel, type: point_position, phase: push, where: {window: [0.01, 1]}, parameters: {point: left_heel, value: [-0.04, 0.085, 0]}}
  - {name: push left toe, type: point_position, phase: push, where: {window: [0.01, 1]}, parameters: {point: left_toe, components: [y, z], value: [0.085, 0]}}
  - {name: push left sole, type: point_position, phase: push, where: {window: [0.01, 1]}, parameters: {point: left_met5, components: [z], value: 0}}
  - {name: push balance, type: passive_joints, phase: push}
  - {name: push torque limits, type: joint_torque_bounds, phase: push}

  # flight: nothing acts on the virtual joints; the feet stay above the floor
  - {name: rise ballistic, type: passive_joints, phase: rise}
  - {name: rise torque limits, type: joint_torque_bounds, phase: rise}
  - {name: apex reached, type: center_of_mass, phase: rise, where: end, parameters: {quantity: velocity, components: [z], value: 0}}
  - {name: rise right heel clear, type: plane_distance, phase: rise, where: {window: [0.01, 1]}, parameters: {point: right_heel}}
  - {name: rise right toe clear, type: plane_distance, phase: rise, where: {window: [0.01, 1]}, parameters: {point: right_toe}}
  - {name: rise left heel clear, type: plane_distance, phase: rise, where: {window: [0.01, 1]}, parameters: {point: left_heel}}
  - {name: rise left toe clear, type: plane_distance, phase: rise, where: {window: [0.01, 1]}, parameters: {point: left_toe}}
  - {name: fall ballistic, type: passive_joints, phase: fall}
  - {name: fall torque limits, type: joint_torque_bounds, phase: fall}
  - {name: fall right heel clear, type: plane_distance, phase: fall, where: {window: [0.01, 0.99]}, parameters: {point: right_heel}}
  - {name: fall right toe clear, type: plane_distance, phase: fall, where: {window: [0.01, 0.99]}, parameters: {point: right_toe}}
  - {name: fall left heel clear, type: plane_distance, phase: fall, where: {window: [0.01, 0.99]}, parameters: {point: left_heel}}
  - {name: fall left toe clear, type: plane_distance, phase: fall, where: {window: [0.01, 0.99]}, parameters: {point: left_toe}}

  # touch-down: the feet back where they stood, flat and at rest
  - {name: fall right heel, type: point_position, phase: fall, where: end, parameters: {point: right_heel, value: [-0.04, -0.085, 0]}}
  - {name: fall right toe, type: point_position, phase: fall, where: end, parameters: {point: right_toe, components: [y, z], value: [-0.085, 0]}}
  - {name: fall right sole, type: point_position, phase: fall, where: end, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: fall left heel, type: point_position, phase: fall, where: end, parameters: {point: left_heel, value: [-0.04, 0.085, 0]}}
  - {name: fall left toe, type: point_position, phase: fall, where: end, parameters: {point: left_toe, components: [y, z], value: [0.085, 0]}}
  - {name: fall left sole, type: point_position, phase: fall, where: end, parameters: {point: left_met5, components: [z], value: 0}}
  - {name: fall right heel at rest, type: point_velocity, phase: fall, where: end, parameters: {point: right_heel, value: 0}}
  - {name: fall right toe at rest, type: point_velocity, phase: fall, where: end, parameters: {point: right_toe, components: [y, z], value: 0}}
  - {name: fall right sole at rest, type: point_velocity, phase: fall, where: end, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: fall left heel at rest, type: point_velocity, phase: fall, where: end, parameters: {point: left_heel, value: 0}}
  - {name: fall left toe at rest, type: point_velocity, phase: fall, where: end, parameters: {point: left_toe, components: [y, z], value: 0}}
  - {name: fall left sole at rest, type: point_velocity, phase: fall, where: end, parameters: {point: left_met5, components: [z], value: 0}}

  # landing
  - {name: absorb right heel, type: point_position, phase: absorb, where: {window: [0.01, 1]}, parameters: {point: right_heel, value: [-0.04, -0.085, 0]}}
  - {name: absorb right toe, type: point_position, phase: absorb, where: {window: [0.01, 1]}, parameters: {point: right_toe, components: [y, z], value: [-0.085, 0]}}
  - {name: absorb right sole, type: point_position, phase: absorb, where: {window: [0.01, 1]}, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: absorb left heel, type: point_position, phase: absorb, where: {window: [0.01, 1]}, parameters: {point: left_heel, value: [-0.04, 0.085, 0]}}
  - {name: absorb left toe, type: point_position, phase: absorb, where: {window: [0.01, 1]}, parameters: {point: left_toe, components: [y, z], value: [0.085, 0]}}
  - {name: absorb left sole, type: point_position, phase: absorb, where: {window: [0.01, 1]}, parameters: {point: left_met5, components: [z], value: 0}}
  - {name: absorb balance, type: passive_joints, phase: absorb}
  - {name: absorb torque limits, type: joint_torque_bounds, phase: absorb}
  - {name: stand right heel, type: point_position, phase: stand, where: {window: [0.01, 0.99]}, parameters: {point: right_heel, value: [-0.04, -0.085, 0]}}
  - {name: stand right toe, type: point_position, phase: stand, where: {window: [0.01, 0.99]}, parameters: {point: right_toe, components: [y, z], value: [-0.085, 0]}}
  - {name: stand right sole, type: point_position, phase: stand, where: {window: [0.01, 0.99]}, parameters: {point: right_met5, components: [z], value: 0}}
  - {name: stand left heel, type: point_position, phase: stand, where: {window: [0.01, 0.99]}, parameters: {point: left_heel, value: [-0.04, 0.085, 0]}}
  - {name: stand left toe, type: point_position, phase: stand, where: {window: [0.01, 0.99]}, parameters: {point: left_toe, components: [y, z], value: [0.085, 0]}}
  - {name: stand left sole, type: point_position, phase: stand, where: {window: [0.01, 0.99]}, parameters: {point: left_met5, components: [z], value: 0}}
  - {name: stand balance, type: passive_joints, phase: stand}
  - {name: stand torque limits, type: joint_torque_bounds, phase: stand}

  - {name: apex height, type: center_of_mass_cost, phase: rise, where: end, parameters: {components: [z], maximize: true}}
  - {name: down effort, type: joint_torque_squares, phase: down, weight: 0.001, parameters: {normalize: true}}
  - {name: push effort, type: joint_torque_squares, phase: push, weight: 0.001, parameters: {normalize: true}}
  - {name: rise effort, type: joint_torque_squares, phase: rise, weight: 0.001, parameters: {normalize: true}}
  - {name: fall effort, type: joint_torque_squares, phase: fall, weight: 0.001, parameters: {normalize: true}}
  - {name: absorb effort, type: joint_torque_squares, phase: absorb, weight: 0.001, parameters: {normalize: true}}
  - {name: stand effort, type: joint_torque_squares, phase: stand, weight: 0.001, parameters: {normalize: true}}
  - {name: down smooth, type: integral_squares, phase: down, weight: 1.0e-5, parameters: {channel: u}}
  - {name: push smooth, type: integral_squares, phase: push, weight: 1.0e-5, parameters: {channel: u}}
  - {name: rise smooth, type: integral_squares, phase: rise, weight: 1.0e-5, parameters: {channel: u}}
  - {name: fall smooth, type: integral_squares, phase: fall, weight: 1.0e-5, parameters: {channel: u}}
  - {name: absorb smooth, type: integral_squares, phase: absorb, weight: 1.0e-5, parameters: {channel: u}}
  - {name: stand smooth, type: integral_squares, phase: stand, weight: 1.0e-5, parameters: {channel: u}}
solver:
  name: ipopt
  tolerance: 1.0e-6
  max_iterations: 3000
  # Ipopt's constraint multipliers start at zero instead of its least-squares estimate: 206
  # iterations (47 s) to the same jump (apex 3 mm higher), against 597 (188 s), measured one after
  # the other (docs/jump.md); from standing still it still finds the hop that barely leaves the floor.
  options: {constr_mult_init_max: 0}
