name: "Straße"
duration_s: 10
trajectory: {kind: linear, start_m: [0, 0, 0], velocity_m_s: [1, 0, 0]}
