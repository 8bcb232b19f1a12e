# Herman 2024, eq. (25). cos(a) is written as sin(a + π/2), −cos(a) as sin(a − π/2).
kind: sinusoidal
scale: 1.0
u:
  constant_N: 12
  sinusoids:
    - {amplitude_N: 1.0, omega_rad_s: 0.05, phase_rad: 0}
    - {amplitude_N: 0.5, omega_rad_s: 0.02, phase_rad: 0}
v:
  constant_N: 1
  sinusoids:
    - {amplitude_N: 0.2, omega_rad_s: 0.02, phase_rad: 0}
    - {amplitude_N: 0.3, omega_rad_s: 0.03, phase_rad: -1.5707963267948966}
w:
  constant_N: 3
  sinusoids:
    - {amplitude_N: 0.4, omega_rad_s: 0.05, phase_rad: 0}
    - {amplitude_N: 0.3, omega_rad_s: 0.01, phase_rad: -1.5707963267948966}
q:
  constant_N_m: 0.7
  sinusoids:
    - {amplitude_N_m: 0.4, omega_rad_s: 0.01, phase_rad: 0}
    - {amplitude_N_m: 0.7, omega_rad_s: 0.05, phase_rad: -1.5707963267948966}
r:
  constant_N_m: 1.2
  sinusoids:
    - {amplitude_N_m: 0.4, omega_rad_s: 0.03, phase_rad: 0}
    - {amplitude_N_m: 0.2, omega_rad_s: 0.02, phase_rad: -1.5707963267948966}
