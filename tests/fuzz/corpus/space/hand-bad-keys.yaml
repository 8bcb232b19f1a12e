free:
  - {name: k_x, lo: 0.1, hi: 1, name: z_g}
  - {name: "ké", lo: 1, hi: 2}
