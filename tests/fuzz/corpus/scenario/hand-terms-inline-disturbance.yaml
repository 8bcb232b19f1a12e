name: "terms trajectory, inline sinusoidal disturbance, CG override"
vehicle: ../vehicles/ropos.yaml
gains: ../gains/eq28-cl.yaml
controller: cl
duration_s: 20
time_step_s: 0.1
initial_pose: {x_m: 1, y_m: -1, z_m: 0.5, theta_rad: 0.1, psi_rad: -0.2}
initial_velocity: {u_m_s: 0.1, v_m_s: 0, w_m_s: 0, q_rad_s: 0.01, r_rad_s: 0}
centre_of_gravity: {x_g_m: -0.1, z_g_m: 0.2}
trajectory:
  kind: terms
  x: {polynomial: [0, 0.5], sinusoids: [{amplitude_m: 5, omega_rad_s: 0.025, phase_rad: 0}]}
  y: {sinusoids: [{amplitude_m: 5, omega_rad_s: 0.025, phase_rad: -1.5707963267948966}]}
  z: {polynomial: [0, -0.1, 0.001]}
disturbance:
  kind: sinusoidal
  scale: 0.5
  u: {constant_N: 2, sinusoids: [{amplitude_N: 1, omega_rad_s: 0.1}]}
  r: {constant_N_m: 0.1}
nominal_model: {error_W: 0.3, rule: scale, sign: -1, seed: 7, bound_W: 0.5}
actuator_limits: false
anti_windup: true
divergence: {max_position_error_m: 50, max_speed_m_s: 5, max_rate_rad_s: 2, max_pitch_rad: 1.0}
