name: "(26)"
source: "Herman 2024, eq. (26): QV controller, linear trajectory. phi: the default boundary layer of core/MODEL.md (R10)."
k_x_per_s: 0.2
k_theta_per_s: 1.0
k_psi_per_s: 0.8
lambda1_per_s: 0.1
lambda2_per_s: 0.1
lambda3_per_s: 0.1
Gamma1_N: 0.1
Gamma2_N_m: 0.1
Gamma3_N_m: 0.1
beta1_m_per_N: 8
beta2_rad_per_N_m: 0.2
beta3_rad_per_N_m: 8
phi_u_m_s: 0.05
phi_q_rad_s: 0.05
phi_r_rad_s: 0.05
