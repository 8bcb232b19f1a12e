free:
  - {name: k_x, lo: 1e-300, hi: 1e300, scale: log}
  - {name: x_g, lo: -0.1, hi: 0.1}
weights: {rms_e_L: 1, rms_e_A: 1, effort: 0.05, saturation: 0.5, divergence_penalty: 100}
aggregate: worst
