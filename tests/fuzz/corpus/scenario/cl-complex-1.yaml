name: "CL, complex trajectory (1), (28)"
description: "Table 2 column 5: CL controller (couplings ignored), complex trajectory (24), gains (28)."
vehicle: ../vehicles/ropos.yaml
gains: ../gains/eq28-cl.yaml
controller: cl
duration_s: 300
time_step_s: 0.05
initial_pose: {x_m: -2, y_m: 1, z_m: -0.2, theta_rad: 0, psi_rad: 0}
trajectory:
  kind: complex       # (24): [0.5 t + 5 sin(0.025 t), −5 cos(0.025 t), −0.1 t]
  forward_speed_m_s: 0.5
  radius_m: 5
  omega_rad_s: 0.025
  heave_rate_m_s: -0.1
disturbance:
  file: ../disturbances/eq25.yaml
nominal_model:
  error_W: 0.2
  rule: scale
  sign: 1
actuator_limits: true
anti_windup: false
