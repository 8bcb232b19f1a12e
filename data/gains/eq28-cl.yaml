name: "(28)"
source: "Herman 2024, eq. (28): CL controller, linear and complex trajectories. phi: the default boundary layer of core/MODEL.md (R10)."
k_x_per_s: 0.2
k_theta_per_s: 4.0
k_psi_per_s: 6.0
lambda1_per_s: 0.3
lambda2_per_s: 0.5
lambda3_per_s: 0.5
Gamma1_N: 1.0
Gamma2_N_m: 0.5
Gamma3_N_m: 0.5
beta1_m_per_N: 5.0
beta2_rad_per_N_m: 10
beta3_rad_per_N_m: 10
phi_u_m_s: 0.05
phi_q_rad_s: 0.05
phi_r_rad_s: 0.05
