# A 20-case sweep of a cheap task (each solve ~0.1 s): the pendulum swing-up of
# problems/examples/pendulum_swing_up.yaml with its duration from 2.0 to 3.9 s. The real Slurm test
# (tests/sweeps/slurm_test.sh) runs it on a single-node cluster and locally and compares the tables.
name: pendulum_duration
task: solve
base: ../examples/pendulum_swing_up.yaml
parameters:
  - field: phases.swing.duration      # the phase named swing (phases.0.duration is the same field)
    range: {from: 2.0, to: 3.9, count: 20}
