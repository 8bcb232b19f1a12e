// A run's inputs as JSON for store fingerprints (the parts of a sweep's fingerprint).
#include "auvdx/studies/common/run_json.hpp"

#include "auvdx/core/gains.hpp"

namespace auvdx::studies {

using nlohmann::json;

namespace {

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

}  // namespace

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
            {"max_pitch_rad", d.max_pitch_rad},
            {"max_command_ratio", d.max_command_ratio}}},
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

}  // namespace auvdx::studies
