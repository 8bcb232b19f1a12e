# Herman (2024), Table 2 "Performance for ROPOS", transcribed. Keys are the summary.json index
# names of `auvdx simulate`; each case names the scenario that reproduces its column.
source: "Herman 2024, Appl. Sci. 14, 5376, Table 2"
cases:
  - id: qv-linear
    label: "QV, linear t."
    scenario: ../scenarios/qv-linear.yaml
    values: {MIAE_x_e: 0.3740, MIAE_y_e: 0.1443, MIAE_z_e: 0.1023, MIAE_theta_e: 0.0436, MIAE_psi_e: 0.0351,
             mean_x_e: -0.3411, mean_y_e: 0.1379, mean_z_e: -0.0407, mean_theta_e: 0.0097, mean_psi_e: -0.0297,
             std_x_e: 0.9636, std_y_e: 0.3763, std_z_e: 0.1846, std_theta_e: 0.0854, std_psi_e: 0.0828,
             MIAC_tau_u: 403.58, MIAC_tau_q: 149.48, MIAC_tau_r: 7.2623,
             RMS_e_L: 1.1130, RMS_e_A: 0.1229, mean_K: 460.55}
