name: "QV, linear trajectory, (26)"
description: "Table 2 column 1: QV controller, linear trajectory (23), gains (26), x_g = 0.05 m, z_g = 0.1 m."
vehicle: ../vehicles/ropos.yaml
gains: ../gains/eq26-qv-linear.yaml
controller: qv
duration_s: 200
time_step_s: 0.05
initial_pose: {x_m: -4, y_m: 2, z_m: 0, theta_rad: 0, psi_rad: 0}
trajectory:
  kind: linear        # (23): p_d = [0.3 t, 0.1 t, 0.15 t]
  start_m: [0, 0, 0]
  velocity_m_s: [0.3, 0.1, 0.15]
disturbance:
  file: ../disturbances/eq25.yaml
nominal_model:
  error_W: 0.2
  rule: scale
  sign: 1
actuator_limits: true
anti_windup: false
