# Six group-representative factors for a variance decomposition of the ROPOS runs: the CG
# offset (x_g, z_g, ±20 % relative), one surge and one yaw added mass (±20 %), the yaw linear
# damping (±20 %), and the controller's relative nominal-model error W (uniform 0.1..0.3
# around the scenarios' 0.2). N(d + 2) = 8N runs per controller for Sobol indices. Use with a
# scenario of the ROPOS vehicle, e.g. scenarios/qv-complex-1.yaml.
name: "CG, added masses, damping and W (six factors)"
description: "x_g, z_g, X_udot, N_rdot, N_r each uniform ×[0.8, 1.2] of the vehicle file's value; W uniform in [0.1, 0.3]."
parameters:
  - {name: x_g, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: z_g, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: added_mass.X_udot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: added_mass.N_rdot_kg_m2, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: damping_linear.N_r_Nms, relative: true, uniform: {lo: 0.8, hi: 1.2}}
  - {name: W, uniform: {lo: 0.1, hi: 0.3}}
