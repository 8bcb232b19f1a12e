#pragma once
/// \file auvdx.hpp
/// The umbrella header: the public API of every installed auvdx component.
///  - core (always): the run description (Vehicle, ControllerConfig, Scenario, RunSpec), the
///    simulation and its indices (one run, or many in lockstep: batch.hpp), the parameter binding,
///    the study engine, the file loaders.
///  - tuning (when installed beside core): search spaces and tune(); uncertainty files,
///    sampling designs (random, Sobol, Saltelli, Morris) and their estimators; exact local
///    sensitivities.
/// Link auvdx::core, and auvdx::tuning to use the tuning part.
#include "auvdx/core/batch.hpp"
#include "auvdx/core/binding.hpp"
#include "auvdx/core/constants.hpp"
#include "auvdx/core/controller.hpp"
#include "auvdx/core/disturbance.hpp"
#include "auvdx/core/engine.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/exogenous.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/integrator.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/core/requirement.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/scalar.hpp"
#include "auvdx/core/scenario.hpp"
#include "auvdx/core/simulate.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/core/trajectory.hpp"
#include "auvdx/core/vehicle.hpp"
#include "auvdx/core/yaml_reader.hpp"
#include "auvdx/version.hpp"

#if __has_include("auvdx/tuning/tuner.hpp")
#define AUVDX_HAS_TUNING 1
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/local.hpp"
#include "auvdx/tuning/sampling.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#include "auvdx/tuning/uncertainty.hpp"
#else
#define AUVDX_HAS_TUNING 0
#endif
