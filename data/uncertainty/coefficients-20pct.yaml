# ±20 % uniform, independent errors on the hydrodynamic coefficients and the CG offset of the
# vehicle (each drawn value multiplies the vehicle file's value). The controller's nominal
# model keeps its own error W, so this is the plant moving away from what the controller
# assumes. Use with a scenario of the ROPOS vehicle, e.g. scenarios/qv-complex-1.yaml.
name: "±20 % on added masses, damping and CG"
description: "Uniform relative errors in [0.8, 1.2] on every modelled added mass, linear and quadratic damping coefficient, and on x_g, z_g."
parameters:
  - {name: added_mass.X_udot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: added_mass.Y_vdot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: added_mass.Z_wdot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: added_mass.M_qdot_kg_m2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: added_mass.N_rdot_kg_m2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_linear.X_u_Ns_per_m, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_linear.Y_v_Ns_per_m, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_linear.Z_w_Ns_per_m, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_linear.M_q_Nms, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_linear.N_r_Nms, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_quadratic.X_uu_Ns2_per_m2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_quadratic.Y_vv_Ns2_per_m2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_quadratic.Z_ww_Ns2_per_m2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_quadratic.M_qq_Nms2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_quadratic.N_rr_Nms2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: x_g, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: z_g, relative: true, uniform: {lo: 0.8, hi: 1.2}}
