# A population study of walking: 5th, 50th and 95th percentile women and men, each at three speeds
# (18 walks of `predyn walk`, the default 5 m walk in contact mode). Each body is the 18-DOF model
# scaled by `predyn model scale` (de Leva 1996 segment parameters per sex; torque limits in
# proportion to body weight x height); the step length follows the stature (about 0.373 H, the stage
# files' 0.65 m for the 1.741 m model), moved to the nearest length that composes the 5 m walk
# (`predyn walk` names it).
#
# Percentiles: British adults aged 19-65, Pheasant S., Haslegrave C.M. (2006) Bodyspace:
# Anthropometry, Ergonomics and the Design of Work, 3rd ed., CRC Press (stature and body weight).
# The statures agree with the British 19-65 table of the City University of Hong Kong's online
# anthropometry course (personal.cityu.edu.hk/meachan/online anthropometry, ch. 2, "Stature"),
# which reproduces Bodyspace; the body weights have not been checked against the book.
# Stature and weight are taken at the same percentile (the "boundary manikin" convention of
# ergonomics); a real 5th-percentile-stature woman is rarely also 5th percentile in weight.
#
#   predyn sweep problems/sweeps/walk_population.yaml --out results/walk_population --jobs 2
name: walk_population
task: walk                      # base: the stage files of problems/walking (the default)
model:
  file: ../../dynamics/models/lower_body_18dof.yaml   # de Leva's 73.0 kg, 1.741 m man
parameters:
  - fields: [model.sex, model.height, model.mass, gait.step_length]
    values:
      - [female, 1.505, 44.0, 0.540]   # 5th percentile woman
      - [female, 1.610, 63.0, 0.607]   # 50th
      - [female, 1.710, 81.0, 0.638]   # 95th
      - [male, 1.625, 55.0, 0.607]     # 5th percentile man
      - [male, 1.740, 75.0, 0.649]     # 50th
      - [male, 1.855, 94.0, 0.689]     # 95th
  - field: gait.speed
    values: [1.0, 1.2, 1.4]           # m/s
