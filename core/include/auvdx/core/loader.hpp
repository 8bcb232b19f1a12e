#pragma once
/// \file loader.hpp
/// Strict YAML loaders for vehicle, gains and scenario files (formats in README.md). Every
/// error is an InputError naming the file, the key and what is allowed.
#include <string>

#include "auvdx/core/gains.hpp"
#include "auvdx/core/scenario.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

VehicleParams load_vehicle(const std::string& path);
VehicleParams parse_vehicle(const std::string& yaml_text, const std::string& name);

GainSet load_gains(const std::string& path);
GainSet parse_gains(const std::string& yaml_text, const std::string& name);

Scenario load_scenario(const std::string& path);
/// `base_dir` resolves relative file references (vehicle, gains, disturbance file).
Scenario parse_scenario(const std::string& yaml_text, const std::string& name,
                        const std::string& base_dir);

Disturbance load_disturbance(const std::string& path);

/// Writes a gains file loadable by load_gains (atomically: temp file, then rename).
void save_gains(const GainSet& g, const std::string& path);

}  // namespace auvdx
