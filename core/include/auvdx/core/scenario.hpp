#pragma once
/// \file scenario.hpp
/// A scenario: what is simulated (trajectory, disturbance, initial state, duration, step), how
/// the controller's model errs, and which vehicle, gains and controller it uses by default.
#include <optional>
#include <string>
#include <vector>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/disturbance.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/trajectory.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

/// Bounds past which a run is declared `diverged` (the state stays finite and is reported).
struct DivergenceBounds {
  double max_position_error_m = 100.0;
  double max_speed_m_s = 20.0;
  double max_rate_rad_s = 10.0;
  double max_pitch_rad = 1.4;  ///< J(η) is singular at |θ| = π/2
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
  std::string file;          ///< where it was loaded from ("" if built in code)
  std::string vehicle_file;  ///< default vehicle (resolved path), may be empty
  std::string gains_file;    ///< default gains (resolved path), may be empty
  ControllerKind controller = ControllerKind::kQV;
  double duration_s = 200.0;
  double time_step_s = 0.05;
  Vec5d initial_pose = Vec5d::Zero();      ///< η(0)
  Vec5d initial_velocity = Vec5d::Zero();  ///< ν(0)
  Trajectory trajectory;
  Disturbance disturbance;
  NominalSettings nominal;
  bool actuator_limits = true;
  bool anti_windup = false;
  DivergenceBounds divergence;
  OpenLoopInput open_loop;
  std::optional<double> x_g_m, z_g_m;  ///< override the vehicle's CG
};

/// Everything one run needs, resolved: vehicle, gains, scenario and effective settings.
struct RunSetup {
  VehicleParams vehicle;
  GainSet gains;
  Scenario scenario;
  ControllerKind controller = ControllerKind::kQV;
  ActuatorSettings actuators;
  double x_g_m = 0, z_g_m = 0;  ///< effective CG (vehicle file, or scenario/CLI override)

  /// Validates the combination (throws InputError naming `what` on an invalid setting).
  void validate() const;
};

/// Builds a RunSetup from a scenario with optional overrides (empty string = the scenario's
/// default file). Loads the files; throws InputError on any bad input.
struct RunOverrides {
  std::string vehicle_file, gains_file;
  std::optional<ControllerKind> controller;
  std::optional<double> x_g_m, z_g_m;
  bool no_limits = false;
};
RunSetup make_run_setup(const Scenario& sc, const RunOverrides& ov = {});

}  // namespace auvdx
