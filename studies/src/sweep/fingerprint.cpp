// The fingerprint of a sweep's resolved inputs (kept in the metadata of DIR/store.sqlite;
// the store names what differs when a resume finds another sweep in DIR).
#include <filesystem>
#include <fstream>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/store.hpp"
#include "internal.hpp"

#if __has_include("auvdx/tuning/space.hpp")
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

json vec_json(const Vec5d& v) {
  return json::array({v[0], v[1], v[2], v[3], v[4]});
}

json signal_json(const Signal& s) {
  json sin = json::array();
  for (const Sinusoid& x : s.sinusoids)
    sin.push_back(
        {{"amplitude", x.amplitude}, {"omega_rad_s", x.omega_rad_s}, {"phase_rad", x.phase_rad}});
  return {{"polynomial", s.polynomial}, {"sinusoids", sin}};
}

json scenario_json(const Scenario& sc) {
  json traj = json::array(), dist = json::array(), table = json::array();
  for (const Signal& s : sc.trajectory.axis) traj.push_back(signal_json(s));
  for (const Signal& s : sc.disturbance.channel) dist.push_back(signal_json(s));
  for (const OpenLoopInput::Row& r : sc.open_loop.table)
    table.push_back({r.t_s, r.tau_u_N, r.tau_q_N_m, r.tau_r_N_m});
  const DivergenceBounds& d = sc.divergence;
  return {{"duration_s", sc.duration_s},
          {"time_step_s", sc.time_step_s},
          {"initial_pose", vec_json(sc.initial_pose)},
          {"initial_velocity", vec_json(sc.initial_velocity)},
          {"trajectory", {{"kind", sc.trajectory.kind}, {"axes", traj}}},
          {"disturbance",
           {{"kind", sc.disturbance.kind}, {"scale", sc.disturbance.scale}, {"channels", dist}}},
          {"divergence",
           {{"max_position_error_m", d.max_position_error_m},
            {"max_speed_m_s", d.max_speed_m_s},
            {"max_rate_rad_s", d.max_rate_rad_s},
            {"max_pitch_rad", d.max_pitch_rad}}},
          {"open_loop", table}};
}

json vehicle_json(const Vehicle& v) {
  json fields = json::object();
  for (const ParamInfo& f : vehicle_param_table()) fields[field_key(f)] = v.params().*f.member;
  return {{"name", v.name()}, {"limits_enforced", v.limits_enforced()}, {"parameters", fields}};
}

json controller_json(const ControllerConfig& c) {
  json gains = json::object();
  Gains<double> g = c.gains.gains;
  for (std::size_t i = 0; i < kGainInfo.size(); ++i)
    gains[kGainInfo[i].name] = gain_ref(g, static_cast<int>(i));
  const NominalSettings& n = c.nominal;
  json nominal = {{"error_W", n.error_W},
                  {"rule", kNominalRuleNames.name(n.rule)},
                  {"sign", n.sign},
                  {"seed", n.seed},
                  {"bound_W", n.bound_W ? json(*n.bound_W) : json(nullptr)},
                  {"cl_model", kClModelNames.name(n.cl_model)}};
  // Per-parameter errors only when one is set, so the fingerprints of runs without them are
  // those of earlier versions.
  json errors = json::object();
  const auto table = vehicle_param_table();
  for (std::size_t i = 0; i < table.size(); ++i)
    if (n.param_error[i]) errors[field_key(table[i])] = *n.param_error[i];
  if (!errors.empty()) nominal["errors"] = errors;
  return {{"gains", gains}, {"nominal_model", nominal}, {"anti_windup", c.anti_windup}};
}

json retune_json(const RetuneSettings& rs, const SweepInputs& in) {
  json j = {{"budget", rs.budget}, {"method", rs.method}, {"seed", rs.seed}};
#if AUVDX_FP_HAS_TUNING
  if (in.space) {
    json free = json::array();
    for (const tuning::ParamSpec& p : in.space->free)
      free.push_back({{"name", p.name}, {"lo", p.lo}, {"hi", p.hi}, {"log", p.log}});
    const tuning::CostWeights& w = in.space->weights;
    j["space"] = {{"free", free},
                  {"weights",
                   {{"rms_e_L", w.rms_e_L},
                    {"rms_e_A", w.rms_e_A},
                    {"effort", w.effort},
                    {"saturation", w.saturation},
                    {"divergence_penalty", w.divergence_penalty}}},
                  {"aggregate", in.space->aggregate_spelling()}};
    if (const auto& d = in.space->draws) {
      json dists = json::array();
      for (std::size_t i = 0; i < d->spec.dimension(); ++i)
        dists.push_back({{"name", d->spec.binding[i].name},
                         {"distribution", d->spec.dists[i].describe()},
                         {"relative", static_cast<bool>(d->spec.relative[i])}});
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
  j["threshold"] = {{"index", cfg.threshold.index}, {"value", cfg.threshold.value}};
  j["retune"] = cfg.retune ? retune_json(*cfg.retune, in) : json(nullptr);
  return j;
}

}  // namespace sweep_detail

std::string sweep_fingerprint_json(const SweepConfig& cfg) {
  return sweep_detail::safe_dump(sweep_detail::fingerprint(cfg, load_inputs(cfg)), 2);
}

}  // namespace auvdx::studies
