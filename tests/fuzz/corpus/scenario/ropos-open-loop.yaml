name: "ROPOS open-loop manoeuvre"
description: "Manoeuvring check of a vehicle file without a controller: surge thrust, then a yaw torque step, then a reversal; the pitch torque holds the CG moment W x_g at θ = 0. Errors are reported against the (unused) reference."
vehicle: ../vehicles/ropos.yaml
controller: open-loop
duration_s: 240
time_step_s: 0.05
initial_pose: {x_m: 0, y_m: 0, z_m: 0, theta_rad: 0, psi_rad: 0}
trajectory:
  kind: linear
  start_m: [0, 0, 0]
  velocity_m_s: [0.4, 0, 0]
disturbance:
  kind: zero
actuator_limits: true
open_loop:
  table:
    - {t_s: 0,   tau_u_N: 500, tau_q_N_m: 1112.5, tau_r_N_m: 0}
    - {t_s: 60,  tau_u_N: 500, tau_q_N_m: 1112.5, tau_r_N_m: 0}
    - {t_s: 61,  tau_u_N: 500, tau_q_N_m: 1112.5, tau_r_N_m: 150}
    - {t_s: 150, tau_u_N: 500, tau_q_N_m: 1112.5, tau_r_N_m: 150}
    - {t_s: 152, tau_u_N: 500, tau_q_N_m: 1112.5, tau_r_N_m: -150}
