name: "(27)"
source: "Herman 2024, eq. (27): QV controller, complex trajectory. phi: the default boundary layer of core/MODEL.md (R10)."
k_x_per_s: 0.2
k_theta_per_s: 1.0
k_psi_per_s: 1.0
lambda1_per_s: 0.1
lambda2_per_s: 0.1
lambda3_per_s: 0.1
Gamma1_N: 1.0
Gamma2_N_m: 1.0
Gamma3_N_m: 1.0
beta1_m_per_N: 0.6
beta2_rad_per_N_m: 0.6
beta3_rad_per_N_m: 0.6
phi_u_m_s: 0.05
phi_q_rad_s: 0.05
phi_r_rad_s: 0.05
