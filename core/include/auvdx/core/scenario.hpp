#pragma once
/// \file scenario.hpp
/// A scenario: what is simulated — the reference trajectory, the disturbance, the initial
/// state, the duration and step, the divergence bounds and, for open-loop runs, the input
/// table. It says nothing about the vehicle or the controller (see run.hpp).
#include <array>
#include <string>
#include <vector>

#include "auvdx/core/disturbance.hpp"
#include "auvdx/core/trajectory.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

/// Bounds past which a run is declared `diverged` (the state stays finite and is reported).
/// Reading R26 (core/MODEL.md).
struct DivergenceBounds {
  double max_position_error_m = 100.0;
  double max_speed_m_s = 20.0;
  double max_rate_rad_s = 10.0;
  double max_pitch_rad = 1.4;  ///< J(η) is singular at |θ| = π/2
  /// A closed-loop run also diverges when the law's command |τ_cmd,i| or its disturbance
  /// estimate |f̂_i| exceeds this multiple of channel i's actuator limit (enforced or only
  /// monitored): the controller state is then meaningless even if the plant, behind a
  /// saturated actuator, is not (Reading R26, core/MODEL.md).
  double max_command_ratio = 1e5;
};

/// Open-loop input τ(t) = (τ_u, τ_q, τ_r): a table interpolated linearly in time and held
/// beyond its ends (one row = a constant input).
struct OpenLoopInput {
  struct Row {
    double t_s, tau_u_N, tau_q_N_m, tau_r_N_m;
  };
  std::vector<Row> table{{0.0, 0.0, 0.0, 0.0}};
  std::array<double, 3> eval(double t) const;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string file;  ///< where it was loaded from ("" if built in code)
  double duration_s = 200.0;
  double time_step_s = 0.05;
  Vec5d initial_pose = Vec5d::Zero();      ///< η(0)
  Vec5d initial_velocity = Vec5d::Zero();  ///< ν(0)
  Trajectory trajectory = Trajectory::linear({0, 0, 0}, {1, 0, 0});
  Disturbance disturbance;
  DivergenceBounds divergence;
  OpenLoopInput open_loop;

  /// Number of samples t_k = kΔt, k = 0..N, of a complete run (N + 1).
  long sample_count() const;

  /// Checks every value with the messages of the scenario loader (keys as in a scenario
  /// file): duration, step, initial state, divergence bounds, polynomial sizes, the
  /// open-loop table, and that (14) is defined — a non-zero horizontal reference speed at
  /// every instant of [0, duration_s]. InputError naming `source` (the file, or "code").
  void validate(const std::string& source) const;
};

/// Largest allowed values of a scenario (shared by the loader and Scenario::validate).
struct ScenarioLimits {
  static constexpr double kMaxDuration_s = 1e6;
  static constexpr double kMaxTimeStep_s = 10.0;
  static constexpr double kMaxPosition_m = 1e6;
  static constexpr double kMaxPitch_rad = 1.4;
  static constexpr double kMaxSpeed_m_s = 20.0;
  static constexpr double kMaxRate_rad_s = 10.0;
  static constexpr double kMinCommandRatio = 1.0;
  static constexpr double kMaxCommandRatio = 1e12;
};

}  // namespace auvdx
