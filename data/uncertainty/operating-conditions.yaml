# Uncertain operating conditions, one of each distribution kind: the size of the disturbance,
# the controller's model error, the start pose, the surge thruster's limit and the CG height.
# Absolute values unless marked relative. Use with a scenario of the ROPOS vehicle.
name: "operating conditions"
description: "Disturbance amplitude, nominal-model error W, initial pose, surge limit and CG height."
parameters:
  - {name: disturbance_scale, lognormal: {median: 1.0, sigma: 0.3}}
  - {name: W, truncated_normal: {mean: 0.2, std: 0.1, lo: 0.0, hi: 0.5}}
  - {name: initial_x_m, normal: {mean: 0.0, std: 0.5}}
  - {name: initial_y_m, normal: {mean: 0.0, std: 0.5}}
  - {name: initial_psi_rad, discrete: {values: [-0.2, 0.0, 0.2], weights: [1, 2, 1]}}
  - {name: actuator_limits.tau_u_N, relative: true, truncated_normal: {mean: 1.0, std: 0.1, lo: 0.7, hi: 1.1}}
  - {name: z_g, uniform: {lo: 0.05, hi: 0.15}}
