# The initial stage of running, solved by `predyn run` (docs/running.md): from standing with the feet
# side by side, half a stride of standing and two strides of four steps half a stride apart that grow
# from the first step to the stride's and whose stances shorten from a walking step's to the stride's
# (the run starts walking and takes off gradually), to the normal stride's start state at the right
# foot's strike.
name: running_initial_55dof
stage: initial
model: ../../../dynamics/models/whole_body_55dof.yaml
upper_body: free           # spine, arms and head move: the arm swing is predicted, not imposed
dynamics: contact
duration_strides: 2.5        # 1.82 s: the left foot leaves the floor 0.44 s after the start (with two
                             #   strides it leaves after 0.15 s, too soon to shift the body onto the right)
gait:                        # the normal file's gait applies to every stage, but for the strike
  speed: 3.0
  step_frequency: 2.75
  flight: 0.15
  strike: forefoot           # this stage's own: its supports before the stride's land on the forefoot (an
                             #   accelerating runner's); its last strike, the stride's start, is the stride's
  heel_rocker: 0.05          # this stage's own: one node interval of its grid, the double support of its
                             #   first strikes (a walking step's stance: 0.5 + heel_rocker)
transcription:
  degree: 4
  control_points: 64         # per joint profile; with more the spline swings between the nodes and samples
  nodes: 51                  # contact switches (multiples of 0.05 of a stride) fall on nodes; on the stride's
                             #   grid (101 nodes) the stage does not converge (docs/running.md)
  force_points: 2            # force samples inside each node interval: with one, the replay deviates 3 times more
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
