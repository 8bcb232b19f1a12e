#pragma once
/// \file loader.hpp
/// The file layer on top of the run description: strict YAML loaders for vehicle, gains,
/// disturbance and scenario files (formats in README.md). Every error is an InputError
/// naming the file, the key and what is allowed. The values they produce pass through the
/// same validation as values built in code (Vehicle, ControllerConfig::validate,
/// Scenario::validate).
#include <optional>
#include <string>

#include "auvdx/core/gains.hpp"
#include "auvdx/core/requirement.hpp"
#include "auvdx/core/run.hpp"

namespace auvdx {

Vehicle load_vehicle(const std::string& path);
Vehicle parse_vehicle(const std::string& yaml_text, const std::string& name);

GainSet load_gains(const std::string& path);
GainSet parse_gains(const std::string& yaml_text, const std::string& name);

Disturbance load_disturbance(const std::string& path);

/// A scenario file as written: the scenario itself and the defaults it names for the other
/// two parts of a run (vehicle and gains files, controller settings, CG override, whether
/// the actuator limits are enforced).
struct ScenarioFile {
  Scenario scenario;
  std::string vehicle_file;  ///< resolved path, may be empty
  std::string gains_file;    ///< resolved path, may be empty
  ControllerKind controller = ControllerKind::kQV;
  NominalSettings nominal;
  bool actuator_limits = true;
  bool anti_windup = false;
  std::optional<double> x_g_m, z_g_m;  ///< override the vehicle's CG
  /// `requirements:` — what the studies of this scenario require of a run unless the command
  /// line gives its own (requirement.hpp).
  Requirements requirements;
};

ScenarioFile load_scenario(const std::string& path);
/// `base_dir` resolves relative file references (vehicle, gains, disturbance file).
ScenarioFile parse_scenario(const std::string& yaml_text, const std::string& name,
                            const std::string& base_dir);

/// The files and the controller of a run chosen instead of a scenario file's (empty = the
/// scenario's). Every parameter of the run (the CG, whether the limits are enforced, the
/// duration, …) is set afterwards through a Binding (binding.hpp).
struct RunOverrides {
  std::string vehicle_file, gains_file;
  std::optional<ControllerKind> controller;
};

/// Assembles the run a scenario file describes: loads its vehicle and gains files (or the
/// overrides), sets the scenario's CG and whether it enforces the limits on the vehicle.
RunSpec make_run(const ScenarioFile& file, const RunOverrides& ov = {});
/// load_scenario + make_run.
RunSpec load_run(const std::string& scenario_path, const RunOverrides& ov = {});

/// Writes a gains file loadable by load_gains (atomically: temp file, then rename).
void save_gains(const GainSet& g, const std::string& path);

}  // namespace auvdx
