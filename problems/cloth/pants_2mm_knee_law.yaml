# Passive-torque law of cotton pants 2 mm, fitted by scripts/fit_garment_law.py (least squares on 98 steps)
#   from results/cloth/pants_2mm/steps.csv (resisting torque about right_knee_flexion, less fabric pinched between two bodies) and problems/data/obstacle_walk_18dof.csv.
#   tau_p = sum_i a_i theta^i + b theta_dot on [0.1, 129.8] deg, linear beyond;
#   fit RMS 0.488 N m, R^2 0.661; data range -0.65 .. 6.17 N m.
name: cotton pants 2 mm
laws:
  - joint: right_knee_flexion
    reference_angle: 0.0
    angle_coefficients: [-0.125274841, 2.06727718, -8.40410227, 8.0710221, -1.99331351]
    damping: -0.0557936991
    angle_range: [0.00244346095, 2.26502408]
  - joint: left_knee_flexion
    reference_angle: 0.0
    angle_coefficients: [-0.125274841, 2.06727718, -8.40410227, 8.0710221, -1.99331351]
    damping: -0.0557936991
    angle_range: [0.00244346095, 2.26502408]
