name: "QV gains, log-scaled, worst case over the scenarios (robust tuning)"
description: >
  The twelve k/λ/Γ/β gains of Appendix B, each free on a log scale over about two decades
  around the paper's sets (26)–(28); the boundary layers φ stay as in the gains file.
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
weights: {rms_e_L: 1, rms_e_A: 1, effort: 0.05, saturation: 0.5, divergence_penalty: 100}
aggregate: worst
