// The final outputs of a complete sweep: sweep.csv, summary.json and envelope-<controller>.csv.
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies {

using nlohmann::json;

namespace {

std::string csv_quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"') out += '"';
    out += ch == '\n' || ch == '\r' ? ' ' : ch;
  }
  return out + "\"";
}

std::string csv_header(const SweepConfig& cfg) {
  std::string out = "point";
  for (const Axis& a : cfg.axes) (out += ',') += a.param.name;
  out += ",controller,status,diverged_at_s";
  for (const std::string& n : Indices::names()) (out += ',') += n;
  if (cfg.retune) {
    out += ",tune_start_cost,tune_final_cost,tune_evaluations,tune_termination";
    for (const auto& g : kGainInfo) out += std::string(",gain_") + g.name;
  }
  return out + ",reason\n";
}

/// ",start,final,evaluations,termination,gain…" of a retuned row.
void append_tuning(std::string& out, const RunOutcome& r) {
  out += ",";
  const RetuneOutcome* t = r.retune ? &*r.retune : nullptr;
  if (t) {
    out += fmt_exact(t->start_cost);
    (out += ',') += fmt_exact(t->final_cost);
    (out += ',') += std::to_string(t->evaluations);
    (out += ',') += csv_quote(t->termination);
  } else {
    out += ",,";
  }
  for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
    out += ",";
    if (t && i < t->gains.size()) out += fmt_exact(t->gains[i]);
  }
}

/// "p,v_0,…,v_{K−1}" of grid point p.
std::string point_prefix(const SweepConfig& cfg, const std::vector<std::size_t>& dims,
                         std::size_t p) {
  const std::vector<std::size_t> c = point_coords(dims, p);
  std::string out = std::to_string(p);
  for (std::size_t k = 0; k < cfg.axes.size(); ++k)
    (out += ',') += fmt_exact(cfg.axes[k].values[c[k]]);
  return out;
}

json status_counts(const SweepConfig& cfg, const std::vector<RunOutcome>& rows, std::size_t c) {
  const std::size_t nc = cfg.controllers.size();
  long n[3] = {0, 0, 0};
  for (std::size_t row = c; row < rows.size(); row += nc) ++n[static_cast<int>(rows[row].status)];
  return {{"ok", n[0]}, {"diverged", n[1]}, {"infeasible", n[2]}};
}

/// The actuator limits the runs used: the vehicle's values, whether they were enforced, and
/// the axes that sweep one of them.
json limits_json(const SweepConfig& cfg, const SweepInputs& in) {
  const Vehicle& v = in.base.front().vehicle();
  const std::array<double, 3> lim = v.actuator_limits();
  json swept = json::array();
  for (const Axis& a : cfg.axes) {
    if (a.param.kind == ParamKind::kVehicleField && a.param.field != nullptr &&
        a.param.field->role == ParamRole::kLimit)
      swept.push_back(a.param.name);
  }
  return {{"vehicle", v.name()}, {"enforced", v.limits_enforced()},
          {"tau_u_N", lim[0]},   {"tau_q_N_m", lim[1]},
          {"tau_r_N_m", lim[2]}, {"swept", swept}};
}

}  // namespace

std::string sweep_csv(const SweepConfig& cfg, const std::vector<RunOutcome>& rows) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  const std::size_t nc = cfg.controllers.size();
  const std::size_t n_indices = kIndexCount;
  std::string out = csv_header(cfg);
  for (std::size_t row = 0; row < rows.size(); ++row) {
    const RunOutcome& r = rows[row];
    out += point_prefix(cfg, dims, row / nc);
    (((out += ',') += to_string(cfg.controllers[row % nc])) += ',') += to_string(r.status);
    out += ',';
    if (r.status == RunStatus::kDiverged) out += fmt_exact(r.diverged_at_s);
    for (std::size_t i = 0; i < n_indices; ++i) {
      out += ",";
      if (i < r.indices.size()) out += fmt_exact(r.indices[i]);
    }
    if (cfg.retune) append_tuning(out, r);
    ((out += ',') += csv_quote(r.reason)) += '\n';
  }
  return out;
}

namespace sweep_detail {

json sweep_summary(const SweepConfig& cfg, const SweepInputs& in, const SweepResult& r) {
  const std::vector<RunOutcome>& rows = r.rows;
  const std::vector<Envelope>& env = r.envelopes;
  const std::size_t np = grid_size(grid_dims(cfg.axes));
  json j;
  j["format"] = "auvdx-sweep-1";
  j["scenario"] = cfg.scenario_file;
  j["no_limits"] = cfg.run_params.value("limits_enforced") == 0.0;
  j["actuator_limits"] = limits_json(cfg, in);
  j["retune"] = cfg.retune ? json{{"space", cfg.retune->space_file},
                                  {"budget", cfg.retune->budget},
                                  {"method", cfg.retune->method},
                                  {"seed", cfg.retune->seed}}
                           : json(nullptr);
  json axes = json::array();
  for (const Axis& a : cfg.axes)
    axes.push_back(
        {{"name", a.param.name}, {"range", a.spec}, {"unit", a.param.unit}, {"values", a.values}});
  j["axes"] = axes;
  j["points"] = np;
  j["requirements"] = json::array();
  for (const Requirement& q : cfg.requirements.all) j["requirements"].push_back(q.text());
  j["envelope_definition"] =
      "points with status ok and " + envelope_criterion(cfg.requirements) +
      "; boundary: envelope points with a grid neighbour (one step along any axis) outside it";
  json per = json::object();
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
    json boundary = json::array();
    for (std::size_t p = 0; p < np; ++p)
      if (env[c].boundary[p]) boundary.push_back(p);
    json s = status_counts(cfg, rows, c);
    s["envelope_points"] = env[c].count;
    s["envelope_fraction"] = env[c].fraction;
    s["boundary_points"] = boundary;
    per[to_string(cfg.controllers[c])] = s;
  }
  j["controllers"] = per;
  json margins = json::object();
  for (const NominalMargin& m : r.margins) {
    json e{
        {"x_g_m", m.x_g_m}, {"z_g_m", m.z_g_m}, {"line_z_g_m", m.line_z_g_m}, {"found", m.found}};
    if (m.found) {
      e["inside"] = m.inside;
      e["margin_m"] = m.margin_m;
      e["nearer_end_is_grid_edge"] = m.at_grid_edge;
      e["interval_m"] = {m.interval.lo.x_m, m.interval.hi.x_m};
    }
    margins[to_string(cfg.controllers[m.controller])] = e;
  }
  j["envelope_intervals"] = {{"file", "envelope-intervals.csv"},
                             {"along", cfg.axes[0].param.name},
                             {"tolerance_m", boundary_tolerance(cfg)},
                             {"count", r.intervals.size()},
                             {"nominal", margins}};
  j["answer"] = interval_sentences(cfg, r);
  j["warnings"] = r.warnings;
  return j;
}

std::string intervals_csv(const SweepConfig& cfg, const std::vector<EnvelopeInterval>& iv) {
  std::string out = "controller";
  for (std::size_t k = 1; k < cfg.axes.size(); ++k) (out += ',') += cfg.axes[k].param.name;
  const std::string x = cfg.axes[0].param.name;
  for (const char* end : {"_lo", "_hi"})
    for (const char* col : {"", "_end", "_uncertainty"}) ((out += ',') += x + end) += col;
  out += '\n';
  const auto end_text = [](const IntervalEnd& e) {
    return fmt_exact(e.x_m) + (e.kind == IntervalEnd::kGridEdge ? ",grid-edge," : ",bisected,") +
           fmt_exact(e.uncertainty_m);
  };
  for (const EnvelopeInterval& v : iv) {
    out += to_string(cfg.controllers[v.controller]);
    for (double o : v.others) (out += ',') += fmt_exact(o);
    (((out += ',') += end_text(v.lo)) += ',') += end_text(v.hi);
    out += '\n';
  }
  return out;
}

std::string envelope_csv(const SweepConfig& cfg, const Envelope& e) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  std::string out = "point";
  for (const Axis& a : cfg.axes) (out += ',') += a.param.name;
  out += ",in_envelope,boundary\n";
  for (std::size_t p = 0; p < e.inside.size(); ++p) {
    out += point_prefix(cfg, dims, p);
    out += e.inside[p] ? ",1" : ",0";
    out += e.boundary[p] ? ",1\n" : ",0\n";
  }
  return out;
}

void stage_sweep_outputs(OutputSet& set, const SweepConfig& cfg, const SweepInputs& in,
                         const SweepResult& r) {
  set.write("sweep.csv", sweep_csv(cfg, r.rows));
  for (std::size_t c = 0; c < cfg.controllers.size(); ++c)
    set.write(std::string("envelope-") + to_string(cfg.controllers[c]) + ".csv",
              envelope_csv(cfg, r.envelopes[c]));
  set.write("envelope-intervals.csv", intervals_csv(cfg, r.intervals));
  set.write("summary.json", safe_dump(sweep_summary(cfg, in, r), 2) + "\n");
}

}  // namespace sweep_detail

}  // namespace auvdx::studies
