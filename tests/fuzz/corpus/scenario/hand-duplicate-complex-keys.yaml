duration_s: 10
duration_s: 20
[a, b]: 1
trajectory: {kind: linear, kind: complex}
