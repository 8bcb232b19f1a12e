# A factor-of-2 box around any gain set: each of the 15 gains multiplied by a uniform factor in
# [0.5, 2] (relative to the gains file in use). Bounded on both sides, so it suits Morris
# screening: which gains the indices actually depend on near a heuristic set, e.g.
#   auvdx sensitivity --method morris --scenario scenarios/qv-linear.yaml --controllers qv \
#       --uncertainty uncertainty/gains-x2.yaml --trajectories 40 --out out/morris-eq26
name: "the 15 gains, each x[0.5, 2]"
description: "Uniform relative factor in [0.5, 2] on every gain of the gains file in use."
parameters:
  - {name: k_x, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: k_theta, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: k_psi, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: lambda1, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: lambda2, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: lambda3, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: Gamma1, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: Gamma2, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: Gamma3, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: beta1, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: beta2, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: beta3, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: phi_u, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: phi_q, relative: true, uniform: {lo: 0.5, hi: 2}}
  - {name: phi_r, relative: true, uniform: {lo: 0.5, hi: 2}}
