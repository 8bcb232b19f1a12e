# A neutral start for the heuristic: every gain at the geometric centre of its log range in
# data/spaces/gains-qv.yaml (√(lo·hi)); no knowledge of the paper's sets beyond those ranges.
name: "neutral (centre of gains-qv.yaml)"
source: "geometric centre of each log range of data/spaces/gains-qv.yaml; phi: the default boundary layer of core/MODEL.md (R10)"
k_x_per_s: 0.2
k_theta_per_s: 1.0
k_psi_per_s: 0.8
lambda1_per_s: 0.1
lambda2_per_s: 0.1
lambda3_per_s: 0.1
Gamma1_N: 1.0
Gamma2_N_m: 1.0
Gamma3_N_m: 1.0
beta1_m_per_N: 3.1623
beta2_rad_per_N_m: 0.31623
beta3_rad_per_N_m: 3.1623
phi_u_m_s: 0.05
phi_q_rad_s: 0.05
phi_r_rad_s: 0.05
