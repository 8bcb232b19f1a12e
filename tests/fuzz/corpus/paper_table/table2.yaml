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
  - id: qv-complex-1
    label: "QV, complex t. (1)"
    scenario: ../scenarios/qv-complex-1.yaml
    values: {MIAE_x_e: 0.2981, MIAE_y_e: 0.2393, MIAE_z_e: 0.0356, MIAE_theta_e: 0.0190, MIAE_psi_e: 0.0478,
             mean_x_e: -0.2666, mean_y_e: 0.2134, mean_z_e: 0.0266, mean_theta_e: 0.0084, mean_psi_e: -0.0221,
             std_x_e: 0.9303, std_y_e: 0.7915, std_z_e: 0.0564, std_theta_e: 0.0339, std_psi_e: 0.0967,
             MIAC_tau_u: 699.42, MIAC_tau_q: 1568.8, MIAC_tau_r: 47.137,
             RMS_e_L: 1.2686, RMS_e_A: 0.1051, mean_K: 1019.6}
  - id: qv-complex-2
    label: "QV, complex t. (2)"
    scenario: ../scenarios/qv-complex-2.yaml
    values: {MIAE_x_e: 0.2973, MIAE_y_e: 0.2517, MIAE_z_e: 0.0388, MIAE_theta_e: 0.0145, MIAE_psi_e: 0.0518,
             mean_x_e: -0.2658, mean_y_e: 0.1941, mean_z_e: 0.0276, mean_theta_e: 0.0081, mean_psi_e: -0.0221,
             std_x_e: 0.9285, std_y_e: 0.7991, std_z_e: 0.0535, std_theta_e: 0.0224, std_psi_e: 0.1002,
             MIAC_tau_u: 699.19, MIAC_tau_q: 1249.7, MIAC_tau_r: 50.617,
             RMS_e_L: 1.2685, RMS_e_A: 0.1054, mean_K: 1019.1}
  - id: cl-linear
    label: "CL, linear t."
    scenario: ../scenarios/cl-linear.yaml
    values: {MIAE_x_e: 0.2026, MIAE_y_e: 0.6107, MIAE_z_e: 0.4713, MIAE_theta_e: 0.0179, MIAE_psi_e: 0.0351,
             mean_x_e: -0.1616, mean_y_e: 0.6108, mean_z_e: 0.4713, mean_theta_e: 0.0052, mean_psi_e: -0.0351,
             std_x_e: 0.7007, std_y_e: 0.5722, std_z_e: 0.1706, std_theta_e: 0.0403, std_psi_e: 0.0428,
             MIAC_tau_u: 401.48, MIAC_tau_q: 87.612, MIAC_tau_r: 11.758,
             RMS_e_L: 1.2109, RMS_e_A: 0.0684, mean_K: 459.50}
  - id: cl-complex-1
    label: "CL, complex t. (1)"
    scenario: ../scenarios/cl-complex-1.yaml
    values: {MIAE_x_e: 0.3253, MIAE_y_e: 0.4834, MIAE_z_e: 0.4290, MIAE_theta_e: 0.0134, MIAE_psi_e: 0.0423,
             mean_x_e: -0.1147, mean_y_e: 0.2509, mean_z_e: 0.4286, mean_theta_e: 0.0076, mean_psi_e: -0.0206,
             std_x_e: 0.9168, std_y_e: 0.9093, std_z_e: 0.1491, std_theta_e: 0.0205, std_psi_e: 0.0808,
             MIAC_tau_u: 700.47, MIAC_tau_q: 1567.5, MIAC_tau_r: 48.028,
             RMS_e_L: 1.3950, RMS_e_A: 0.0861, mean_K: 1022.9}
