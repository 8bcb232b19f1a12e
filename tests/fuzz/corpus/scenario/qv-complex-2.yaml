name: "QV, complex trajectory (2), (27), stronger couplings"
description: "Table 2 column 3: QV controller, complex trajectory (24), gains (27), stronger couplings x_g = -0.1 m, z_g = 0.2 m (§4.3)."
vehicle: ../vehicles/ropos.yaml
gains: ../gains/eq27-qv-complex.yaml
controller: qv
duration_s: 300
time_step_s: 0.05
initial_pose: {x_m: -2, y_m: 1, z_m: -0.2, theta_rad: 0, psi_rad: 0}
centre_of_gravity: {x_g_m: -0.1, z_g_m: 0.2}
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
