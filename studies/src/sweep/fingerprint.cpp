// The fingerprint of a sweep's resolved inputs (kept in the metadata of DIR/store.sqlite;
// the store names what differs when a resume finds another sweep in DIR).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/common/run_json.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/store.hpp"
#include "internal.hpp"

#if __has_include("auvdx/tuning/space.hpp")
#include "../common/space_json.hpp"
#include "auvdx/tuning/space.hpp"
#define AUVDX_FP_HAS_TUNING 1
#else
#define AUVDX_FP_HAS_TUNING 0
#endif

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "auvdx-sweep-2";

json retune_json(const RetuneSettings& rs, const SweepInputs& in) {
  json j = {{"budget", rs.budget}, {"method", rs.method}, {"seed", rs.seed}};
#if AUVDX_FP_HAS_TUNING
  if (in.space) {
    j["space"] = space_fields_json(*in.space);
    if (const auto& d = in.space->draws) {
      json dists = json::array();
      for (std::size_t i = 0; i < d->spec.dimension(); ++i)
        dists.push_back({{"name", d->spec.binding[i].name},
                         {"distribution", d->spec.params[i].dist.describe()},
                         {"relative", d->spec.params[i].relative}});
      j["space"]["draws"] = {{"uncertainty", d->spec.file},
                             {"count", d->count},
                             {"sampling", tuning::kSampleMethodNames.name(d->sampling)},
                             {"seed", d->seed},
                             {"distributions", dists}};
    }
  }
#else
  (void)in;
#endif
  return j;
}

}  // namespace

namespace sweep_detail {

json fingerprint(const SweepConfig& cfg, const SweepInputs& in) {
  AUVDX_ASSERT(in.base.size() == cfg.controllers.size(), "one base run per controller");
  json j;
  j["format"] = kFormat;
  j["scenario"] = scenario_json(in.base.front().scenario());
  j["vehicle"] = vehicle_json(in.base.front().vehicle());
  json ctrls = json::object(), order = json::array();
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
    ctrls[to_string(cfg.controllers[c])] = controller_json(in.base[c].controller());
    order.push_back(to_string(cfg.controllers[c]));
  }
  j["controllers"] = ctrls;
  j["controller_order"] = order;
  json axes = json::array();
  for (const Axis& a : cfg.axes) axes.push_back({{"name", a.param.name}, {"values", a.values}});
  j["axes"] = axes;
  j["requirements"] = json::array();
  for (const Requirement& q : cfg.requirements.all) j["requirements"].push_back(q.text());
  j["retune"] = cfg.retune ? retune_json(*cfg.retune, in) : json(nullptr);
  return j;
}

}  // namespace sweep_detail

namespace sweep_detail {

std::string safe_dump(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

}  // namespace sweep_detail

std::string sweep_fingerprint_json(const SweepConfig& cfg) {
  return sweep_detail::safe_dump(sweep_detail::fingerprint(cfg, load_inputs(cfg)), 2);
}

}  // namespace auvdx::studies
