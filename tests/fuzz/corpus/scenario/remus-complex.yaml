name: "REMUS 100, complex trajectory at 1.5 m/s"
description: >
  The complex trajectory (24) scaled to REMUS 100: forward speed 1.5 m/s (its cruise speed,
  Prestero 2001), a 10-m lateral weave at ω = 0.03 rad/s (speed 1.2–1.8 m/s, within the
  2.5 m/s maximum) and a slow dive of 0.05 m/s; starts at rest about 2.8 m off the track. The
  disturbance is (25) scaled by 0.01 (a ~0.1 N current-like force, for a 30-kg vehicle whose
  surge limit is 10 N). QV controller with the 20 % nominal-model error of the paper.
vehicle: ../vehicles/remus100.yaml
gains: ../gains/remus-start.yaml
controller: qv
duration_s: 200
time_step_s: 0.05
initial_pose: {x_m: -2, y_m: -8, z_m: 0, theta_rad: 0, psi_rad: 0}
trajectory:
  kind: complex
  forward_speed_m_s: 1.5
  radius_m: 10
  omega_rad_s: 0.03
  heave_rate_m_s: 0.05
disturbance:
  kind: sinusoidal
  scale: 0.01
  u:
    constant_N: 12
    sinusoids:
      - {amplitude_N: 1.0, omega_rad_s: 0.05, phase_rad: 0}
  v:
    constant_N: 1
    sinusoids:
      - {amplitude_N: 0.2, omega_rad_s: 0.02, phase_rad: 0}
  w:
    constant_N: 3
    sinusoids:
      - {amplitude_N: 0.4, omega_rad_s: 0.05, phase_rad: 0}
  q:
    constant_N_m: 0.7
    sinusoids:
      - {amplitude_N_m: 0.4, omega_rad_s: 0.01, phase_rad: 0}
  r:
    constant_N_m: 1.2
    sinusoids:
      - {amplitude_N_m: 0.4, omega_rad_s: 0.03, phase_rad: 0}
nominal_model:
  error_W: 0.2
  rule: scale
  sign: 1
actuator_limits: true
anti_windup: false
