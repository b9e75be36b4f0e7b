# The normal stage of running (Santos paper, "Simulation of human running", Fig. 8), solved by
# `predyn run`; format: docs/walking-format.md (a walking stage file whose gait has a flight) and
# docs/running.md. One periodic stride: the right foot's support (strike to toe-off), a flight, the
# left foot's support, a flight; never two feet on the floor.
name: running_normal
stage: normal
model: ../../dynamics/models/lower_body_18dof.yaml
dynamics: contact            # ground reaction forces as unknowns (a flight has no ZMP: seed mode does not run)
gait:
  speed: 3.0                 # m/s, slow running (the paper: the heel strikes first)
  step_frequency: 2.75       # steps/s: the step length is speed / step_frequency (1.09 m at 3 m/s);
                             #   recreational runners at 3.04 m/s: 2.75 +- 0.13 steps/s (EJSS 2020,
                             #   problems/data/healthy_running_spatiotemporal.csv)
  flight: 0.15               # fraction of the stride in each flight: stance 0.35 of the cycle per foot
                             #   (9 runners at 2.7 m/s: 0.355 +- 0.023, Karamanidis & Arampatzis 2005)
  strike: heel               # heel: heel rocker, foot flat, forefoot rocker; forefoot: the forefoot only
  heel_rocker: 0.025         # heel strike to foot flat, fraction of the stride (one node interval, 18 ms)
  push_off: 0.1              # heel-off to toe-off (forefoot rocker), fraction of the stride
  clearance: 0.02            # m, lowest swing-foot point at mid-swing
  friction: 0.8              # shoe on floor
transcription:
  degree: 4
  control_points: 48         # per joint profile
  nodes: 41                  # contact switches (multiples of 0.025 of the stride) fall on nodes; 21 nodes
                             #   converge 8x faster, but their strike fails the replay (docs/running.md)
  force_points: 1            # force samples inside each node interval (2 or 3 do not converge: docs/running.md)
  min_normal_force: 0.03     # body weights at least, per loaded point on each sample
  friction_margin: 0.3       # the samples' friction within (1 - 0.3) mu
cost:
  normalize_by_torque_limits: true
  smoothing: 1.0e-4          # + w * integral |qdd|^2 dt on the control points
solver:
  name: ipopt
  hessian: exact
  tolerance: 1.0e-6
  max_iterations: 1500
  # Ipopt's constraint multipliers start at zero instead of its least-squares estimate, so the
  # first iterations' Hessian is the cost's and not the dynamics' curvature weighted by large
  # multipliers. Measured on the four strides of bench_walking (heel / forefoot, min-max / effort):
  # 390 / 311 / 229 / 298 iterations in 27.6 / 21.2 / 16.5 / 19.4 s, against 457 / 456 / 284 / 323
  # in 45.7 / 55.3 / 39.8 / 46.4 s (docs/running.md).
  options: {constr_mult_init_max: 0}
