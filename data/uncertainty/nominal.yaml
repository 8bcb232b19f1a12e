# Zero variance: every parameter fixed at its nominal value (relative factor 1, offsets 0).
# A Monte Carlo study over this file repeats the nominal run; it checks the sampling chain.
name: "nominal (zero variance)"
parameters:
  - {name: added_mass.X_udot_kg, relative: true, fixed: 1}
  - {name: damping_linear.N_r_Nms, relative: true, fixed: 1}
  - {name: x_g, relative: true, fixed: 1}
  - {name: z_g, relative: true, fixed: 1}
  - {name: W, relative: true, fixed: 1}
  - {name: disturbance_scale, relative: true, fixed: 1}
  - {name: k_x, relative: true, fixed: 1}
  - {name: actuator_limits.tau_u_N, relative: true, fixed: 1}
  - {name: initial_x_m, fixed: 0}
  - {name: initial_psi_rad, fixed: 0}
  - {name: duration_s, relative: true, fixed: 1}
