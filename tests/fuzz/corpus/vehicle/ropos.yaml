# ROPOS ROV as used by Herman (2024), Appl. Sci. 14, 5376, Table 1 (after Soylu et al. 2008
# and Wang et al. 2015). Units are part of every key. Sign conventions: added-mass
# coefficients are negative (m11 = m − X_udot); damping coefficients are the positive d_ij of
# (A3). Table 1's "Z_v" is Z_w. Roll (J_x, K_pdot, K_p, K_pp) is listed but not modelled.
name: ROPOS
source: "Herman 2024, Table 1; CG x_g = 0.05 m, z_g = 0.1 m and actuator limits from §4.1"
geometry:
  length_m: 1.75
  width_m: 2.6
  height_m: 1.45
mass_kg: 2268
inertia:
  J_x_kg_m2: 1937
  J_y_kg_m2: 2883
  J_z_kg_m2: 2457
added_mass:
  X_udot_kg: -4380
  Y_vdot_kg: -9518
  Z_wdot_kg: -4268
  K_pdot_kg_m2: -5000
  M_qdot_kg_m2: -5000
  N_rdot_kg_m2: -5000
centre_of_gravity:
  x_g_m: 0.05   # m25 = m x_g = 113.4 kg m
  z_g_m: 0.1    # m14 = m z_g = 226.8 kg m
damping_linear:
  X_u_Ns_per_m: 725
  Y_v_Ns_per_m: 1240
  Z_w_Ns_per_m: 825
  K_p_Nms: 3000
  M_q_Nms: 3000
  N_r_Nms: 1804
  # Cross damping is not given by Table 1; kept here at 0 so it can be set or swept.
  X_q_Ns: 0
  Y_r_Ns: 0
  Z_q_Ns: 0
  M_u_Ns: 0
  M_w_Ns: 0
  N_v_Ns: 0
damping_quadratic:
  X_uu_Ns2_per_m2: 1000
  Y_vv_Ns2_per_m2: 525
  Z_ww_Ns2_per_m2: 400
  K_pp_Nms2: 100
  M_qq_Nms2: 100
  N_rr_Nms2: 72
  X_qq_Ns2: 0
  Y_rr_Ns2: 0
  Z_qq_Ns2: 0
  M_uu_Ns2_per_m: 0
  M_ww_Ns2_per_m: 0
  N_vv_Ns2_per_m: 0
gravity_m_s2: 9.81
actuator_limits:
  tau_u_N: 1400
  tau_q_N_m: 1768
  tau_r_N_m: 350
