# The final stage of running, solved by `predyn run` (docs/running.md): from the normal stride's end
# (the right foot's strike), its right support and flight, the left foot lands a step ahead, the
# right one beside it, and both stand still to the end of one and a half strides.
name: running_final_55dof
stage: final
model: ../../../dynamics/models/whole_body_55dof.yaml
upper_body: free           # spine, arms and head move: the arm swing is predicted, not imposed
dynamics: contact
duration_strides: 1.5        # the stage lasts one and a half strides (3 steps' time)
gait:                        # the normal file's gait applies to every stage
  speed: 3.0
  step_frequency: 2.75
  flight: 0.15
transcription:
  degree: 4
  control_points: 64         # per joint profile
  nodes: 61                  # the stride's grid (0.025 of a stride, 18 ms): its heel rocker is one interval;
                             #   on a grid twice as coarse the first heel strike fails the replay (docs/running.md)
  force_points: 1            # force samples inside each node interval
  min_normal_force: 0.03     # body weights at least, per loaded point on each sample
  friction_margin: 0.3       # the samples' friction within (1 - 0.3) mu
cost:
  normalize_by_torque_limits: true
  torques: effort            # Eq. 8's integral of (tau / limit)^2: every joint's effort counts, the arms' too
                             #   (a min-max leaves the arms free below the largest torque)
  smoothing: 1.0e-4          # + w * integral |qdd|^2 dt on the control points
solver:
  name: ipopt
  hessian: exact
  tolerance: 1.0e-6
  max_iterations: 1500
