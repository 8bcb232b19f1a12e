// Running a reproduction: the reading switches, the selected cases, and their runs (limits
// on and off) as the points of one study on the engine.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/common/run_json.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/reproduce.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

bool ReadingOverrides::any() const {
  return nominal_error_W || nominal_sign || bound_W || nominal_random_seed || anti_windup ||
         limits || !params.empty();
}

std::string ReadingOverrides::describe() const {
  std::vector<std::string> parts;
  if (nominal_error_W) parts.push_back("nominal error W = " + fmt_num(*nominal_error_W));
  if (nominal_sign)
    parts.push_back(std::string("nominal p̂ = (1 ") + (*nominal_sign > 0 ? "+" : "−") + " W)p");
  if (nominal_random_seed)
    parts.push_back("nominal p̂ = (1 + W s_i)p, random s_i, seed " +
                    std::to_string(*nominal_random_seed));
  if (bound_W) parts.push_back("robust-term bounds p̃ = " + fmt_num(*bound_W) + "·|p̂|");
  if (anti_windup) parts.push_back("anti-windup on");
  if (limits) {
    parts.push_back("actuator limits " + fmt_num((*limits)[0]) + " N, " + fmt_num((*limits)[1]) +
                    " N·m, " + fmt_num((*limits)[2]) + " N·m");
  }
  for (const ParamSetting& s : params.items())
    parts.push_back(s.param.name + " = " + fmt_num(s.value) +
                    (s.param.unit.empty() ? "" : " " + s.param.unit));
  return join(parts, "; ");
}

void ReadingOverrides::validate() const {
  if (nominal_error_W && !(*nominal_error_W >= 0 && *nominal_error_W <= 0.95))
    throw InputError("--nominal-error", "nominal-error",
                     "W = " + fmt_value(*nominal_error_W) + "; allowed: 0 ≤ W ≤ 0.95");
  if (bound_W && !(*bound_W >= 0 && *bound_W <= 10))
    throw InputError("--bound-W", "bound-W",
                     "W_b = " + fmt_value(*bound_W) + "; allowed: 0 ≤ W_b ≤ 10");
  if (nominal_sign && *nominal_sign != 1.0 && *nominal_sign != -1.0)
    throw InputError("--nominal-sign", "nominal-sign",
                     "sign = " + fmt_value(*nominal_sign) + "; allowed: 1 or -1");
  if (nominal_sign && nominal_random_seed)
    throw InputError("--nominal-sign", "nominal-sign",
                     "the sign applies to the scale rule; allowed: "
                     "--nominal-sign or --nominal-seed, not both");
  if (limits) {
    for (double x : *limits) {
      if (!(x > 0) || !std::isfinite(x) || x > 1e8)
        throw InputError(
            "--limits", "limits",
            "limit " + fmt_value(x) + "; allowed: three finite values in (0, 1e8] (N, N·m, N·m)");
    }
  }
  params.refuse_varied({resolve_parameter("limits_enforced", "code")},
                       "what reproduce varies (each case runs with the limits on and off)",
                       "--set of another parameter");
  if (nominal_error_W)
    params.refuse_varied({resolve_parameter("W", "code")}, "set by --nominal-error",
                         "--nominal-error or --set W, not both");
  (void)run_params();  // --limits and --set of the same limit are refused before any run
}

ParamSettings ReadingOverrides::run_params() const {
  ParamSettings all = params;
  if (limits) {
    all.add("--limits", "tau_u_N", (*limits)[0]);
    all.add("--limits", "tau_q_N_m", (*limits)[1]);
    all.add("--limits", "tau_r_N_m", (*limits)[2]);
  }
  return all;
}

namespace {

std::vector<const PaperCase*> select_cases(const PaperTable& paper,
                                           const std::vector<std::string>& ids) {
  std::vector<const PaperCase*> selected;
  if (ids.empty()) {
    for (const PaperCase& c : paper.cases) selected.push_back(&c);
    return selected;
  }
  std::vector<std::string> allowed;
  for (const PaperCase& c : paper.cases) allowed.push_back(c.id);
  for (const std::string& id : ids) {
    const PaperCase* c = paper.find(id);
    if (!c) {
      throw InputError("--cases", "cases",
                       "unknown case '" + id + "'; allowed (" + paper.file + "): " + join(allowed));
    }
    if (std::find(selected.begin(), selected.end(), c) == selected.end()) selected.push_back(c);
  }
  return selected;
}

void apply_reading(const ReadingOverrides& ro, ScenarioFile& sf) {
  NominalSettings& nm = sf.nominal;
  if (ro.nominal_error_W) nm.error_W = *ro.nominal_error_W;
  if (ro.nominal_sign) {
    nm.rule = NominalSettings::Rule::kScale;
    nm.sign = *ro.nominal_sign;
  }
  if (ro.nominal_random_seed) {
    nm.rule = NominalSettings::Rule::kRandom;
    nm.seed = *ro.nominal_random_seed;
  }
  if (ro.anti_windup) sf.anti_windup = true;
  if (ro.bound_W) nm.bound_W = *ro.bound_W;
}

/// Two runs per case, limits on then off (built serially: file loading, validation).
std::vector<RunSpec> build_runs(const std::vector<const PaperCase*>& selected,
                                const ReadingOverrides& ro) {
  const ParamSettings set = ro.run_params();
  const Binding off({"limits_enforced"}, "reproduce");
  std::vector<RunSpec> runs;
  for (const PaperCase* c : selected) {
    ScenarioFile sf = load_scenario(c->scenario_file);
    apply_reading(ro, sf);
    const RunSpec on = set.apply(make_run(sf));
    runs.push_back(on);
    runs.push_back(off.apply(on, std::vector<double>{0.0}, "reproduce"));
  }
  return runs;
}

/// The store's query columns: the run's case and limits, its status and every index.
std::vector<Column> store_columns() {
  std::vector<Column> cols = {{"case", ColumnType::kText},
                              {"limits", ColumnType::kText},
                              {"status", ColumnType::kText},
                              {"diverged_at_s", ColumnType::kReal},
                              {"reason", ColumnType::kText}};
  for (const std::string& n : Indices::names()) cols.push_back({n, ColumnType::kReal});
  return cols;
}

/// Every run as one point of a study on the engine (results by index), resumed from and
/// committed to the store when o.exec has one. The records carry the time series for the
/// figures, through the one record codec (encode_run_result).
StoredOutcome run_all(const ReproductionPlan& plan, const ReproduceOptions& o,
                      std::vector<std::optional<RunResult>>& stored) {
  const std::vector<RunSpec>& runs = plan.runs;
  std::size_t max_bytes = 0;
  for (const RunSpec& r : runs) max_bytes = std::max(max_bytes, run_record_bytes(r));
  StudyPlan<RunResult> sp;
  sp.study.size = runs.size();
  sp.study.evaluate = [&](std::size_t i) { return run(runs[i], o.keep_series); };
  sp.study.encode = encode_run_result;
  sp.study.decode = [max_bytes](const std::string& t) { return decode_run_result(t, max_bytes); };
  sp.name = "reproduce";
  sp.label = "reproduce: runs";
  sp.fingerprint = reproduce_fingerprint(plan.cases, runs, o.keep_series);
  sp.columns = store_columns();
  sp.values = [&plan](std::size_t p, const RunResult& r) {
    const RunOutcome out = outcome_of(r);
    std::vector<Value> v = {plan.cases[p / 2]->id, std::string(p % 2 == 0 ? "on" : "off"),
                            std::string(to_string(out.status)), out.diverged_at_s, out.reason};
    v.insert(v.end(), out.indices.begin(), out.indices.end());
    return v;
  };
  return run_plan(sp, o.exec, stored);
}

}  // namespace

nlohmann::json reproduce_fingerprint(const std::vector<const PaperCase*>& cases,
                                     const std::vector<RunSpec>& runs, bool keep_series) {
  AUVDX_ASSERT(runs.size() == 2 * cases.size(), "two runs per case");
  nlohmann::json ids = nlohmann::json::array(), by_run = nlohmann::json::object();
  for (std::size_t p = 0; p < runs.size(); ++p) {
    const RunSpec& r = runs[p];
    if (p % 2 == 0) ids.push_back(cases[p / 2]->id);
    by_run[cases[p / 2]->id + (p % 2 == 0 ? " limits on" : " limits off")] = {
        {"controller_kind", to_string(r.controller().kind)},
        {"scenario", scenario_json(r.scenario())},
        {"vehicle", vehicle_json(r.vehicle())},
        {"controller", controller_json(r.controller())}};
  }
  return {{"format", "auvdx-reproduce-1"},
          {"cases", ids},
          {"runs", by_run},
          {"time_series", keep_series}};
}

void plan_reproduction(const ReproduceOptions& o, ReproductionPlan& plan) {
  o.reading.validate();
  plan.reading = o.reading.describe();
  plan.paper = load_paper_table((fs::path(o.data_dir) / "paper" / "table2.yaml").string());
  plan.cases = select_cases(plan.paper, o.case_ids);
  plan.runs = build_runs(plan.cases, o.reading);
}

Reproduction run_reproduction(const ReproductionPlan& plan, const ReproduceOptions& o) {
  Reproduction r;
  r.paper = plan.paper;
  r.reading = plan.reading;
  std::vector<std::optional<RunResult>> stored;
  r.outcome = run_all(plan, o, stored);
  if (!r.outcome.complete) return r;
  std::vector<RunResult> results = take_results(std::move(stored));
  for (std::size_t k = 0; k < plan.cases.size(); ++k) {
    CaseResult c;
    c.id = plan.cases[k]->id;
    c.label = plan.cases[k]->label;
    c.limits = plan.runs[2 * k].vehicle().actuator_limits();
    c.limits_on = summarize_run(results[2 * k]);
    c.limits_off = summarize_run(results[2 * k + 1]);
    c.series_on = std::move(results[2 * k].timeseries);
    c.series_off = std::move(results[2 * k + 1].timeseries);
    r.cases.push_back(std::move(c));
  }
  evaluate(r);
  return r;
}

Reproduction run_reproduction(const ReproduceOptions& o) {
  ReproductionPlan plan;
  plan_reproduction(o, plan);
  return run_reproduction(plan, o);
}

}  // namespace auvdx::studies
