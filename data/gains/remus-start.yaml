# A naive start for REMUS 100: the kinematic gains of (26), and the robust/adaptive gains of
# (26) divided by the mass ratio of ROPOS to REMUS (2268/30.5 ≈ 74) where they are forces
# (Γ) and multiplied by it where they are compliances (β) — the first guess an engineer
# porting the ROPOS set would make, before tuning.
name: "REMUS start (scaled from (26))"
source: "Herman 2024 eq. (26), Γ/74, β·74 (mass ratio ROPOS/REMUS); phi: the default boundary layer of core/MODEL.md (R10)"
k_x_per_s: 0.2
k_theta_per_s: 1.0
k_psi_per_s: 0.8
lambda1_per_s: 0.1
lambda2_per_s: 0.1
lambda3_per_s: 0.1
Gamma1_N: 0.00135
Gamma2_N_m: 0.00135
Gamma3_N_m: 0.00135
beta1_m_per_N: 592
beta2_rad_per_N_m: 14.8
beta3_rad_per_N_m: 592
phi_u_m_s: 0.05
phi_q_rad_s: 0.05
phi_r_rad_s: 0.05
