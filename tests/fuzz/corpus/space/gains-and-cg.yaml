name: "QV gains and CG offset (co-design)"
description: >
  The twelve gains of gains-qv.yaml plus the vehicle's CG offset x_g, z_g (linear, within the
  ROPOS hull: |x_g| ≤ L/2 = 0.875 m, |z_g| ≤ h/2 = 0.725 m; here a practical ballast range).
free:
  - {name: k_x,     lo: 0.02,  hi: 2.0,  scale: log}
  - {name: k_theta, lo: 0.1,   hi: 10,   scale: log}
  - {name: k_psi,   lo: 0.08,  hi: 8,    scale: log}
  - {name: lambda1, lo: 0.01,  hi: 1.0,  scale: log}
  - {name: lambda2, lo: 0.01,  hi: 1.0,  scale: log}
  - {name: lambda3, lo: 0.01,  hi: 1.0,  scale: log}
  - {name: Gamma1,  lo: 0.01,  hi: 100,  scale: log}
  - {name: Gamma2,  lo: 0.01,  hi: 100,  scale: log}
  - {name: Gamma3,  lo: 0.01,  hi: 100,  scale: log}
  - {name: beta1,   lo: 0.1,   hi: 100,  scale: log}
  - {name: beta2,   lo: 0.01,  hi: 10,   scale: log}
  - {name: beta3,   lo: 0.1,   hi: 100,  scale: log}
  - {name: x_g,     lo: -0.2,  hi: 0.2}
  - {name: z_g,     lo: 0.0,   hi: 0.3}
weights: {rms_e_L: 1, rms_e_A: 1, effort: 0.05, saturation: 0.5, divergence_penalty: 100}
aggregate: mean
