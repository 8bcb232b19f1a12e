{vehicle: ../vehicles/ropos.yaml, gains: ../gains/eq26-qv-linear.yaml, duration_s: &d 10,
 time_step_s: 0.05, trajectory: {kind: linear, start_m: &z [0, 0, 0], velocity_m_s: [0.3, 0.1, 0.15]},
 initial_pose: {x_m: *d}}
