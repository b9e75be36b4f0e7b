# The normal stage of the walk from A to B (Santos paper, "Simulation of human walking"), solved by
# `predyn walk`; format: docs/walking-format.md. The normal stage is one periodic stride (two steps)
# that the walk repeats; the initial stage starts from standing, the final stage ends standing.
name: walking_normal_55dof
stage: normal
model: ../../../dynamics/models/whole_body_55dof.yaml
upper_body: held           # spine, arms and head at their rest posture (arms hanging)
dynamics: contact            # contact: ground reaction forces as unknowns; seed: the paper's formulation
gait:
  step_length: 0.65          # m (~0.41 x stature for a 1.74 m adult walking at 1.2 m/s)
  speed: 1.2                 # m/s
  double_support: 0.1        # fraction of the stride in each double-support phase (~10% each)
  clearance: 0.02            # m, lowest swing-foot point at mid-swing
  friction: 0.8              # shoe on floor
  push_off: 0.2              # forefoot rocker: heel-off at 40% of the gait cycle (healthy ~31-40%)
  heel_rocker: 0.05          # heel strike to foot flat (healthy ~8% of the cycle, before the other toe-off)
transcription:
  degree: 4
  control_points: 28         # per joint profile
  nodes: 21                  # contact switches (multiples of 0.05 of the stride) fall on nodes
  force_points: 3            # contact mode: force samples inside each node interval
  min_normal_force: 0.03     # contact mode: body weights at least, per loaded point on each sample
  friction_margin: 0.3       # contact mode: the samples' friction within (1 - 0.3) mu
cost:
  normalize_by_torque_limits: true
  smoothing: 1.0e-4          # + w * integral |qdd|^2 dt (contact mode); at 1e-3 it would be 3/4 of the objective
  seed_smoothing: 1.0e-3     # seed mode: with 1e-4 its ZMP leaves the support between nodes
solver:
  name: ipopt
  hessian: exact
  tolerance: 1.0e-6
  max_iterations: 500
