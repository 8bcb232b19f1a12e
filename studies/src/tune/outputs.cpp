// The output set of `auvdx tune`: gains.yaml, history.csv, summary.json, the time series of
// the first case before and after, and the report (report.cpp).
#include <algorithm>
#include <iomanip>
#include <limits>
#include <sstream>

#include "auvdx/core/loader.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/tune/tune.hpp"

namespace auvdx::studies {

namespace {

nlohmann::json case_json(const RunSpec& s, const tuning::CaseCost& c) {
  nlohmann::json j;
  j["scenario"] = s.scenario().file;
  j["cost"] = finite_or_null(c.cost);
  j["status"] = c.diverged ? "diverged" : "ok";
  j["diverged_at_s"] = c.diverged ? nlohmann::json(c.diverged_at_s) : nlohmann::json(nullptr);
  j["indices"] = indices_json(c.indices);
  return j;
}

nlohmann::json parameters_json(const tuning::SearchSpace& sp, const tuning::TuneResult& r) {
  nlohmann::json params = nlohmann::json::array();
  for (std::size_t i = 0; i < sp.free.size(); ++i) {
    params.push_back({{"name", sp.free[i].name},
                      {"lo", sp.free[i].lo},
                      {"hi", sp.free[i].hi},
                      {"scale", sp.free[i].log ? "log" : "linear"},
                      {"start", r.start_params[i]},
                      {"tuned", r.final_params[i]}});
  }
  return params;
}

}  // namespace

std::string tune_history_csv(const tuning::SearchSpace& sp, const tuning::TuneResult& r) {
  std::ostringstream os;
  os << std::setprecision(10) << "evaluation,cost,best_cost";
  for (const auto& p : sp.free) os << ',' << p.name;
  os << '\n';
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.history_cost.size(); ++i) {
    best = std::min(best, r.history_cost[i]);
    os << i + 1 << ',' << r.history_cost[i] << ',' << best;
    for (double v : r.history_params[i]) os << ',' << v;
    os << '\n';
  }
  return os.str();
}

nlohmann::json tune_summary_json(const TuneCommandOptions& o, const TuneInputs& in,
                                 const TuneOutcome& out) {
  const tuning::SearchSpace& sp = *in.space;
  const tuning::TuneResult& r = out.result;
  nlohmann::json s;
  s["method"] = r.method.spelling();
  s["space"] = sp.file;
  s["aggregate"] = sp.aggregate_spelling();
  if (sp.draws) {
    const tuning::SampledDraws& d = *sp.draws;
    s["draws"] = {{"uncertainty", d.spec.file},
                  {"count", d.count},
                  {"sampling", tuning::kSampleMethodNames.name(d.sampling)},
                  {"seed", d.seed},
                  {"costs",
                   "start_cost and final_cost aggregate the draws x cases costs; "
                   "cases[].before/after are the nominal runs"}};
  }
  if (out.mc) {
    s["montecarlo"] = {{"dir", "montecarlo"},
                       {"samples", in.montecarlo.samples},
                       {"sampling", tuning::kSampleMethodNames.name(in.montecarlo.sampling)},
                       {"seed", in.montecarlo.seed},
                       {"cases", nlohmann::json::array()}};
    for (const MonteCarloCase& c : out.mc_inputs->cases)
      s["montecarlo"]["cases"].push_back(c.label);
  }
  s["start_cost"] = finite_or_null(r.start_cost);
  s["final_cost"] = finite_or_null(r.final_cost);
  s["evaluations"] = r.evaluations;
  if (r.method.kind == tuning::TuneMethodKind::kCeres) {
    s["jacobian_evaluations"] = r.jacobian_evaluations;
    s["ceres_half_sq_norm_start"] = r.ceres_start_cost;
    s["ceres_half_sq_norm_best_start_final"] = r.ceres_final_cost;
  }
  s["wall_s"] = r.wall_s;
  s["termination"] = r.termination;
  s["budget"] = o.budget;
  s["seed"] = in.options.seed;
  s["starts"] = o.starts;
  s["best_start"] = r.best_start;
  s["jobs"] = o.jobs;
  s["weights"] = {{"rms_e_L", sp.weights.rms_e_L},
                  {"rms_e_A", sp.weights.rms_e_A},
                  {"effort", sp.weights.effort},
                  {"saturation", sp.weights.saturation},
                  {"divergence_penalty", sp.weights.divergence_penalty}};
  s["parameters"] = parameters_json(sp, r);
  s["x_g_m"] = r.x_g_m;
  s["z_g_m"] = r.z_g_m;
  nlohmann::json cj = nlohmann::json::array();
  for (std::size_t c = 0; c < in.cases.size(); ++c) {
    cj.push_back({{"scenario", in.cases[c].scenario().file},
                  {"before", case_json(in.cases[c], out.before[c])},
                  {"after", case_json(in.cases[c], out.after[c])}});
  }
  s["cases"] = cj;
  return s;
}

void stage_tune_outputs(OutputSet& set, const TuneCommandOptions& o, const TuneInputs& in,
                        const TuneOutcome& out) {
  const nlohmann::json summary = tune_summary_json(o, in, out);
  const std::string summary_text = json_text(summary, "summary.json");
  save_gains(out.result.gains, set.staged_path("gains.yaml"));
  set.add_existing("gains.yaml");
  set.write("history.csv", tune_history_csv(*in.space, out.result));
  stage_timeseries_csv(set, "timeseries-before.csv", out.series_before);
  stage_timeseries_csv(set, "timeseries-after.csv", out.series_after);
  set.write("summary.json", summary_text);
  stage_tune_report(set, in, out, summary);
  if (out.mc) stage_montecarlo_outputs(set, "montecarlo", *out.mc_inputs, in.montecarlo, *out.mc);
}

}  // namespace auvdx::studies
