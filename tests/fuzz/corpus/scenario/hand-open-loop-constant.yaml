vehicle: ../vehicles/remus100.yaml
controller: open-loop
duration_s: 5
trajectory: {kind: complex, forward_speed_m_s: 1, radius_m: 10, omega_rad_s: 0.1, heave_rate_m_s: 0}
disturbance: {kind: constant, w: {constant_N: 1}}
open_loop: {tau_u_N: 10, tau_q_N_m: 0, tau_r_N_m: 1}
