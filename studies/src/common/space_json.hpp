#pragma once
// The part of a search space every fingerprint of it holds (the sweep's --retune, the tune's
// store): the free parameters with their bounds and scale, the cost weights and the aggregate.
// Each adds its own account of the space's draws.
#include <nlohmann/json.hpp>

#include "auvdx/tuning/space.hpp"

namespace auvdx::studies {

inline nlohmann::json space_fields_json(const tuning::SearchSpace& sp) {
  nlohmann::json free = nlohmann::json::array();
  for (const tuning::ParamSpec& p : sp.free)
    free.push_back({{"name", p.name}, {"lo", p.lo}, {"hi", p.hi}, {"log", p.log}});
  const tuning::CostWeights& w = sp.weights;
  return {{"free", free},
          {"weights",
           {{"rms_e_L", w.rms_e_L},
            {"rms_e_A", w.rms_e_A},
            {"effort", w.effort},
            {"saturation", w.saturation},
            {"divergence_penalty", w.divergence_penalty}}},
          {"aggregate", sp.aggregate_spelling()}};
}

}  // namespace auvdx::studies
