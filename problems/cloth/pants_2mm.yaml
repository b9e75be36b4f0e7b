# Pants on walking legs (Santos paper, "Clothing modeling and simulation", pants study and its Fig. 16):
# cotton pants on the pelvis, thigh, shank and foot ellipsoids of dynamics/models/lower_body_18dof.yaml,
# walking four strides whose third steps over a 0.5 m obstacle (problems/data/obstacle_walk_18dof.csv,
# written by scripts/make_obstacle_walk.py); the resistance torque of the pants about the right knee.
# Run: predyn cloth problems/cloth/pants_2mm.yaml --out DIR   (pants_1mm.yaml: the same at t = 1 mm)
# This file is pants_1mm.yaml with the thickness doubled (membrane stiffness x2, bending x8).
#
# Frame: the model's world (x forward, y left, z up, soles on z = 0 standing), translating with the
# pelvis (wearer.follow_joint): the steps are quasi-static, so the body's uniform translation would only
# feed the solver's proximal term (a drag when that term is centred at the step's start).
#
# Donning (docs/cloth.md, "Pants on walking legs"): the pants are generated around the standing body with
# ease (every node is checked to be outside every ellipsoid), their pattern is their generated shape
# (unstressed), the waist ring is the belt (moves rigidly with the pelvis), and settling steps under
# gravity let the fabric hang onto the body before the walk.
#
# Fabric: the paper calls both pairs "compliant, crimped cotton" and gives no numbers for them; we use the
# fabric constants the paper gives for its sleeve study (E = 1.2 MPa warp and weft, G = 0.1 MPa,
# rho = 436 kg/m^3; a cotton shirting of ~150 g/m^2 at ~0.35 mm has the same density), Poisson 0.3 (a common
# woven-fabric value; not in the paper), thickness 2 mm (paper).
# Friction: skin against cotton mu = 0.4, in the range 0.3-0.5 measured on dry skin by Gerhardt L.-C.,
# Strassle V., Lenz A., Spencer N.D., Derler S. (2008) "Influence of epidermal hydration on the friction of
# human skin against textiles", J. R. Soc. Interface 5:1317-1328.
#
# Segment sizes: lengths from the model (de Leva 1996 via lower_body_18dof: hip-knee 0.4222 m, knee-ankle
# 0.434 m, heel-toe 0.2481 m between its contact points); girths rounded to the order of the ANSUR II male
# means (Gordon C.C. et al. 2014, "2012 Anthropometric survey of U.S. Army personnel", NATICK/TR-15/007):
# hip breadth ~35 cm, buttock depth ~25 cm, mid-thigh circumference ~52 cm, calf ~38 cm, foot breadth ~10 cm.
# The thigh's medio-lateral semi-axis is capped at 0.075 m by the model's 0.17 m hip-centre spacing (the
# ellipsoids of the two thighs must not overlap). Thigh and shank overlap by 12 cm at the knee so that the
# flexed knee has no gap.
name: pants_2mm
material:
  young_warp: 1.2e6     # Pa (the paper's fabric)
  young_weft: 1.2e6     # Pa
  shear: 1.0e5          # Pa
  poisson: 0.3
  thickness: 2.0e-3     # m (paper: 2 mm pants)
  density: 436          # kg/m^3
  # tension-field membrane (docs/cloth.md), as the sleeves: the fabric wrinkles instead of carrying
  # compression. 10 % of the compressive stiffness kept: with 1 % (the sleeves') or 5 % the 2 mm
  # pants stalled in the knee crease at the obstacle step (docs/cloth.md, "Tension field")
  compression_stiffness: 0.1
wearer:
  model: ../../dynamics/models/lower_body_18dof.yaml
  motion: ../data/obstacle_walk_18dof.csv
  follow_joint: pelvis_ry
  segments:
    # explicit form: world at q = 0 (first semi-axis along `axis`, second along `up`)
    - {name: pelvis, joint: pelvis_ry, center: [-0.01, 0, 0.98], axis: [0, 1, 0], up: [1, 0, 0], semi_axes: [0.165, 0.115, 0.14]}
    # landmark form: the first semi-axis spans from -> to (joint centres / model points), radii [along up, side]
    - {name: right_thigh, joint: right_hip_rotation, from: right_hip_flexion, to: right_knee_flexion, extend: [0.04, 0.06], radii: [0.085, 0.065]}
    - {name: left_thigh, joint: left_hip_rotation, from: left_hip_flexion, to: left_knee_flexion, extend: [0.04, 0.06], radii: [0.085, 0.065]}
    - {name: right_shank, joint: right_knee_flexion, from: right_knee_flexion, to: right_ankle_dorsiflexion, extend: [0.06, 0.0], radii: [0.055, 0.05]}
    - {name: left_shank, joint: left_knee_flexion, from: left_knee_flexion, to: left_ankle_dorsiflexion, extend: [0.06, 0.0], radii: [0.055, 0.05]}
    - {name: right_foot, joint: right_ankle_inversion, from: right_heel, to: right_toe, extend: [0.01, 0.0], radii: [0.04, 0.045], up: [0, 0, 1], shift: [0, 0, 0.035]}
    - {name: left_foot, joint: left_ankle_inversion, from: left_heel, to: left_toe, extend: [0.01, 0.0], radii: [0.04, 0.045], up: [0, 0, 1], shift: [0, 0, 0.035]}
garment:
  # coarse (for the demo's time budget): a waist tube of 12 nodes around down to the crotch, a flat crotch
  # gusset of two 2-node rows, two leg tubes of 9 nodes around with 8 rings each (196 nodes)
  pants: {waist_height: 1.03, crotch_height: 0.82, knee_height: 0.50, hem_height: 0.12,
          waist_radii: [0.125, 0.165], seat_radii: [0.125, 0.18], seat_x: -0.01, leg_y: 0.085,
          thigh_radii: [0.10, 0.075], knee_radii: [0.075, 0.07], hem_radii: [0.075, 0.075], transition: 0.10,
          around: 12, seam_nodes: 2, gusset_width: 0.02, waist_rings: 4, leg_rings: 8, min_clearance: 0.002}
boundary:
  attached:   # the belt: the waist ring moves with the pelvis
    - {body: pelvis, plane: {point: [0, 0, 1.03], normal: [0, 0, 1], tolerance: 1.0e-6}}
gravity: [0, 0, -9.81]
contact:
  stiffness: 5.0e6        # N/m^3: 2 mm penetration at 10 kPa (soft: the coarse mesh's node areas are large)
  friction: 0.4
  slip_smoothing: 5.0e-4  # m (settle steps)
  slip_speed: 0.01        # m/s: in the walk's steps the smoothing is 0.01 m/s × the step (5e-4 m at 0.05 s),
                          # so the creep of held fabric does not grow with the number of steps
simulation:
  duration: 4.9           # the whole motion file: 0.5 s start + 4 strides of 1.1 s
  steps: 98               # 0.05 s per step
  settle_steps: 3
  integration: quasi_static
  # proximal term on the Newton iterate (the default: no drag; centred at each step's start, its
  # drag m v/h would be as large as the normal strides' knee torque: docs/cloth.md, "Pants on walking legs")
  force_tolerance: 2.0e-3   # N per node (a node's weight is ~1.5e-2 N)
  membrane_hessian: projected
  project_predictor: true
  carry_distance: 0.05      # m: loose trouser legs move with the nearest limb in the predictor
  max_newton_iterations: 300
  max_step_length: 0.01
  lag_iterations: 2
  step_halvings: 8          # a failed step is retried in halves this deep: the 2 mm run's step 97 needs 1/32
output:
  torque: {body: right_shank, joint: right_knee_flexion}   # about the right knee axis, moving with the shank
  frames_every: 2
