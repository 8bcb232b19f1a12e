# REMUS 100 torpedo AUV (Woods Hole Oceanographic Institution / Hydroid), mapped onto the
# 5-DOF shifted-CG model of Herman (2024) for the auto-tuning example. Sources:
#  [P] T. Prestero, "Verification of a six-degree of freedom simulation model for the REMUS
#      autonomous underwater vehicle", MS thesis, MIT/WHOI, 2001 — Table of vehicle
#      parameters and of the non-linear hydrodynamic coefficients (origin at the centre of
#      buoyancy; the same values are transcribed e.g. in github.com/ArizaWilmerUTAS/
#      Path-Following, REMUS.m).
#  [F] T. I. Fossen, PythonVehicleSimulator, vehicles/remus100.py (github.com/cybergalactic/
#      PythonVehicleSimulator): maximum speed 2.5 m/s at 1525 rpm; fin limit 15 deg.
# Mapping to this model (what is approximated, and how):
#  - Added masses, inertias, CG and quadratic (cross-flow) drag are [P]'s values, with the
#    sign of this file format (added masses ≤ 0, damping d ≥ 0 so that the force is −d·ν).
#  - [P] has no pure linear damping; the body/fin lift terms Y_uv = Z_uw = −28.6 kg/m and
#    M_uq = N_ur = −2.0 kg·m/rad are linearised at the cruise speed U0 = 1.5 m/s [P]:
#    Y_v = Z_w = 28.6·1.5 = 42.9 N·s/m, M_q = N_r = 2.0·1.5 = 3.0 N·m·s. X_u = 0 ([P]: axial
#    drag is purely quadratic).
#  - Not represented by this model and set to 0: the added-mass couplings Y_rdot = N_vdot =
#    1.93, Z_qdot = M_wdot = −1.93, the Munk/lift cross terms M_uw = 24.0, N_uv = −24.0,
#    Y_ur = 5.22, Z_uq = −5.22 and the cross-flow cross terms Y_rr, Z_qq, M_ww, N_vv [P].
#  - [P] lists Z_w|w| = −131 kg/m next to Y_v|v| = −1310 kg/m for an axisymmetric hull; both
#    are kept as tabulated.
#  - The model is neutrally buoyant (W = B = m g); [P] has B = 306 N vs W = 299 N.
#  - Actuator limits (the model's τ are direct forces/moments): τ_u,max = X_u|u|·U_max² =
#    1.62·2.5² = 10.1 N → 10 N ([P] drag, [F] U_max); τ_q,max = τ_r,max = |M_uuδs|·U0²·δ_max
#    = 6.15·1.5²·(15·π/180) = 3.62 N·m → 3.6 N·m ([P] fin moment coefficients
#    M_uuδs = N_uuδr = −6.15 kg/rad, [F] δ_max = 15 deg), at the cruise speed.
name: REMUS 100
source: "Prestero 2001 (MIT/WHOI MS thesis) coefficients; limits from Prestero drag/fin terms and Fossen's remus100.py"
geometry:
  length_m: 1.33     # [P] L = 1.33 m
  width_m: 0.191     # [P] hull diameter d = 0.191 m
  height_m: 0.191
mass_kg: 30.48       # [P] W = 299 N, m = 30.48 kg
inertia:
  J_x_kg_m2: 0.177   # [P] I_xx
  J_y_kg_m2: 3.45    # [P] I_yy
  J_z_kg_m2: 3.45    # [P] I_zz
added_mass:
  X_udot_kg: -0.930      # [P]
  Y_vdot_kg: -35.5       # [P]
  Z_wdot_kg: -35.5       # [P]
  K_pdot_kg_m2: -0.0704  # [P]
  M_qdot_kg_m2: -4.88    # [P]
  N_rdot_kg_m2: -4.88    # [P]
centre_of_gravity:
  x_g_m: 0.0         # [P] x_g = 0 (origin at the centre of buoyancy)
  z_g_m: 0.0196      # [P] z_g = 1.96 cm below the centre of buoyancy
damping_linear:
  X_u_Ns_per_m: 0
  Y_v_Ns_per_m: 42.9   # −Y_uv·U0, [P] Y_uv = −28.6 kg/m, U0 = 1.5 m/s
  Z_w_Ns_per_m: 42.9   # −Z_uw·U0, [P] Z_uw = −28.6 kg/m
  K_p_Nms: 0
  M_q_Nms: 3.0         # −M_uq·U0, [P] M_uq = −2.0 kg m/rad
  N_r_Nms: 3.0         # −N_ur·U0, [P] N_ur = −2.0 kg m/rad
  X_q_Ns: 0
  Y_r_Ns: 0
  Z_q_Ns: 0
  M_u_Ns: 0
  M_w_Ns: 0
  N_v_Ns: 0
damping_quadratic:
  X_uu_Ns2_per_m2: 1.62   # [P] X_u|u| = −1.62 kg/m
  Y_vv_Ns2_per_m2: 1310   # [P] Y_v|v| = −1.31e3 kg/m
  Z_ww_Ns2_per_m2: 131    # [P] Z_w|w| = −1.31e2 kg/m (as tabulated)
  K_pp_Nms2: 0.13         # [P] K_p|p| = −1.30e-1 kg m²/rad²
  M_qq_Nms2: 188          # [P] M_q|q| = −1.88e2 kg m²/rad²
  N_rr_Nms2: 94.0         # [P] N_r|r| = −9.40e1 kg m²/rad²
  X_qq_Ns2: 0
  Y_rr_Ns2: 0
  Z_qq_Ns2: 0
  M_uu_Ns2_per_m: 0
  M_ww_Ns2_per_m: 0
  N_vv_Ns2_per_m: 0
gravity_m_s2: 9.81
actuator_limits:
  tau_u_N: 10       # 1.62 · 2.5² ([P] drag, [F] U_max = 2.5 m/s)
  tau_q_N_m: 3.6    # 6.15 · 1.5² · 15° ([P] fin lift moment, [F] fin limit)
  tau_r_N_m: 3.6
