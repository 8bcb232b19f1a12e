name: "REMUS 100 gains, log-scaled"
description: >
  The twelve k/λ/Γ/β gains for the 30-kg REMUS 100 (data/vehicles/remus100.yaml): kinematic
  and sliding gains over the same decades as for ROPOS, robust margins Γ and adaptive
  compliances β over ranges scaled by the mass ratio (~74) around data/gains/remus-start.yaml.
free:
  - {name: k_x,     lo: 0.02,   hi: 2.0,  scale: log}
  - {name: k_theta, lo: 0.1,    hi: 10,   scale: log}
  - {name: k_psi,   lo: 0.08,   hi: 8,    scale: log}
  - {name: lambda1, lo: 0.01,   hi: 1.0,  scale: log}
  - {name: lambda2, lo: 0.01,   hi: 1.0,  scale: log}
  - {name: lambda3, lo: 0.01,   hi: 1.0,  scale: log}
  - {name: Gamma1,  lo: 0.0001, hi: 1,    scale: log}
  - {name: Gamma2,  lo: 0.0001, hi: 1,    scale: log}
  - {name: Gamma3,  lo: 0.0001, hi: 1,    scale: log}
  - {name: beta1,   lo: 5,      hi: 5000, scale: log}
  - {name: beta2,   lo: 0.5,    hi: 500,  scale: log}
  - {name: beta3,   lo: 5,      hi: 5000, scale: log}
weights: {rms_e_L: 1, rms_e_A: 1, effort: 0.05, saturation: 0.5, divergence_penalty: 100}
aggregate: mean
