#pragma once
/// \file run_json.hpp
/// A run's inputs as JSON, for the fingerprints that the store keeps in its metadata (store.hpp):
/// every number a run depends on, so two runs with the same JSON compute the same results. The
/// sweep's fingerprint is made of these parts; its JSON must not change, or existing stores no
/// longer resume.
#include <nlohmann/json.hpp>

#include "auvdx/core/controller.hpp"
#include "auvdx/core/scenario.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx::studies {

/// Duration, time step, initial state, trajectory and disturbance signals, divergence bounds
/// (position, speed, rate, pitch) and the open-loop table.
nlohmann::json scenario_json(const Scenario& sc);
/// The vehicle's name, whether its limits are enforced, and every parameter by key.
nlohmann::json vehicle_json(const Vehicle& v);
/// The 15 gains by name, the nominal-model settings (per-parameter errors only when one is set)
/// and anti-windup.
nlohmann::json controller_json(const ControllerConfig& c);

}  // namespace auvdx::studies
