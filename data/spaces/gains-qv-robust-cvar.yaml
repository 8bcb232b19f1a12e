name: "QV gains, log-scaled, CVaR 90 % over 16 draws of ±20 % coefficient errors (robust tuning)"
description: >
  The twelve k/λ/Γ/β gains of Appendix B, each free on a log scale over about two decades
  around the paper's sets (26)–(28); the boundary layers φ stay as in the gains file. Every
  evaluation runs each scenario under the same 16 scrambled-Sobol draws of the uncertainty file
  (uniform ±20 % on the added masses, damping coefficients and CG offset of the plant) and
  takes the conditional value at risk at 0.9 of those costs: the mean of the worst 10 %.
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
uncertainty: ../uncertainty/coefficients-20pct.yaml
draws: 16
sampling: sobol
seed: 1
aggregate: cvar:0.9
