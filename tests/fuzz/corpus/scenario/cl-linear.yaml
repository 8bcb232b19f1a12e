name: "CL, linear trajectory, (28)"
description: "Table 2 column 4: CL controller (couplings ignored), linear trajectory (23), gains (28)."
vehicle: ../vehicles/ropos.yaml
gains: ../gains/eq28-cl.yaml
controller: cl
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
