// The Monte Carlo study: inputs (cases and uncertainty, checked), settings, unit points, the
// (sample, case) engine study and its run.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/controllers.hpp"
#include "auvdx/studies/common/run_json.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

MonteCarloInputs make_montecarlo_inputs(std::vector<MonteCarloCase> cases,
                                        tuning::UncertaintySpec uncertainty,
                                        const std::string& source) {
  if (cases.empty()) throw InputError(source, "cases", "no case to study; allowed: one or more");
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string& l = cases[i].label;
    const bool plain = !l.empty() && std::all_of(l.begin(), l.end(), [](char ch) {
      return std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.';
    });
    if (!plain)
      throw InputError(source, "cases[" + std::to_string(i) + "]",
                       "label '" + l + "'; allowed: letters, digits, '_', '-', '.' (not empty)");
    for (std::size_t j = 0; j < i; ++j)
      if (cases[j].label == cases[i].label)
        throw InputError(source, cases[i].label, "case given twice; allowed: each once");
  }
  if (uncertainty.dimension() == 0)
    throw InputError(uncertainty.file, "parameters",
                     "no uncertain parameter; allowed: one or more entries");
  for (const MonteCarloCase& c : cases) uncertainty.check_nominal(c.nominal);
  return {std::move(cases), std::move(uncertainty)};
}

void check_montecarlo_settings(const MonteCarloSettings& s, const tuning::UncertaintySpec& u) {
  if (s.samples < 2)
    throw InputError("--samples", "samples",
                     std::to_string(s.samples) + " draws cannot give an interval; allowed: N >= 2");
  if (s.sampling == tuning::SampleMethod::kSobol) {
    if ((s.samples & (s.samples - 1)) != 0) {
      std::size_t lo = 1;
      while (lo * 2 <= s.samples) lo *= 2;
      throw InputError("--samples", "samples",
                       std::to_string(s.samples) +
                           " is not a power of two: scrambled Sobol points are balanced only "
                           "for 2^k points; allowed: a power of two (e.g. " +
                           std::to_string(lo) + " or " + std::to_string(2 * lo) +
                           "), or --sampling random");
    }
    if (u.dimension() > tuning::sobol_max_dimension())
      throw InputError(u.file, "parameters",
                       std::to_string(u.dimension()) +
                           " uncertain parameters; allowed with "
                           "--sampling sobol: at most " +
                           std::to_string(tuning::sobol_max_dimension()));
  }
  if (!(s.level > 0.0 && s.level < 1.0))
    throw InputError(
        "code", "level",
        "confidence level " + fmt_value(s.level) + " is out of range; allowed: (0, 1)");
  if (s.resamples < 1) throw InputError("code", "resamples", "0; allowed: at least 1");
}

StudySize montecarlo_size(std::size_t samples, std::size_t cases, std::size_t dimension) {
  const std::size_t n_indices = Indices::names().size();
  StudySize z;
  z.flag = "--samples";
  z.key = "samples";
  z.value = static_cast<double>(samples);
  z.min = 2;
  z.unit = "draws";
  z.records_per_unit = static_cast<double>(cases);
  // The result (with its indices), the draw's unit point and the CSV row of ~24 bytes a cell.
  z.bytes_per_record = sizeof(std::optional<RunOutcome>) + 8 * (n_indices + dimension) +
                       24 * (n_indices + dimension + 6);
  z.record = "a run's result, unit point and samples.csv row, for each case";
  return z;
}

tuning::PointSet montecarlo_unit_points(const MonteCarloSettings& s,
                                        const tuning::UncertaintySpec& u) {
  return tuning::unit_samples(s.sampling, s.samples, u.dimension(), s.seed);
}

namespace {

using nlohmann::json;

/// What a case's runs depend on: its label and controller, then the run as every study
/// describes it (scenario, vehicle, controller settings; common/run_json.hpp).
json case_fingerprint(const MonteCarloCase& c) {
  const RunSpec& r = c.nominal;
  return {{"label", c.label},
          {"controller", to_string(r.controller().kind)},
          {"scenario", scenario_json(r.scenario())},
          {"vehicle", vehicle_json(r.vehicle())},
          {"controller_settings", controller_json(r.controller())}};
}

/// The query columns of the store: those of samples.csv but `failed` (requirements do not
/// change stored results: a resume may ask for other ones).
std::vector<Column> store_columns(const MonteCarloInputs& in) {
  std::vector<Column> cols{{"sample", ColumnType::kInteger}, {"case", ColumnType::kText}};
  for (const std::string& p : in.uncertainty.binding.names())
    cols.push_back({p, ColumnType::kReal});
  cols.push_back({"status", ColumnType::kText});
  cols.push_back({"diverged_at_s", ColumnType::kReal});
  for (const std::string& n : Indices::names()) cols.push_back({n, ColumnType::kReal});
  cols.push_back({"reason", ColumnType::kText});
  return cols;
}

std::vector<Value> store_values(const MonteCarloInputs& in, const tuning::PointSet& unit,
                                std::size_t point, const RunOutcome& r) {
  const std::size_t nc = in.cases.size();
  std::vector<Value> v{static_cast<long long>(point / nc), in.cases[point % nc].label};
  for (double x : in.uncertainty.values(in.cases[point % nc].nominal, unit.row(point / nc)))
    v.emplace_back(x);
  v.emplace_back(std::string(to_string(r.status)));
  v.emplace_back(r.status == RunStatus::kDiverged ? Value(r.diverged_at_s) : Value());
  for (std::size_t i = 0; i < Indices::names().size(); ++i)
    v.emplace_back(i < r.indices.size() ? Value(r.indices[i]) : Value());
  v.emplace_back(r.reason);
  return v;
}

}  // namespace

json montecarlo_fingerprint(const MonteCarloInputs& in, const MonteCarloSettings& s) {
  json cases = json::array();
  for (const MonteCarloCase& c : in.cases) cases.push_back(case_fingerprint(c));
  json unc = json::array();
  const tuning::UncertaintySpec& u = in.uncertainty;
  for (std::size_t i = 0; i < u.dimension(); ++i)
    unc.push_back({{"name", u.binding[i].name},
                   {"relative", u.params[i].relative},
                   {"distribution", tuning::kDistNames.name(u.params[i].dist.kind())},
                   {"parameters", u.params[i].dist.parameters()},
                   {"probabilities", u.params[i].dist.probabilities()}});
  return {{"format", "auvdx-montecarlo-1"},
          {"cases", cases},
          {"uncertainty", unc},
          {"samples", s.samples},
          {"sampling", tuning::kSampleMethodNames.name(s.sampling)},
          {"seed", s.seed}};
}

Study<RunOutcome> montecarlo_study(const MonteCarloInputs& in, const tuning::PointSet& unit) {
  AUVDX_ASSERT(unit.cols() == in.uncertainty.dimension(), "one unit coordinate per parameter");
  const std::size_t nc = in.cases.size();
  return point_study(unit.rows() * nc, [&in, &unit, nc](std::size_t point) {
    return in.uncertainty.draw(in.cases[point % nc].nominal, unit.row(point / nc));
  });
}

std::size_t montecarlo_batch(const MonteCarloInputs& in) {
  return study_batch_size(in.cases.size());
}

MonteCarloResult run_montecarlo(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                const ExecutionOptions& exec,
                                std::vector<std::optional<RunOutcome>> resumed) {
  const auto t0 = std::chrono::steady_clock::now();
  check_montecarlo_settings(s, in.uncertainty);
  MonteCarloResult out;
  out.unit = montecarlo_unit_points(s, in.uncertainty);
  StudyPlan<RunOutcome> plan;
  plan.study = montecarlo_study(in, out.unit);
  plan.name = "montecarlo";
  plan.fingerprint = montecarlo_fingerprint(in, s);
  plan.columns = store_columns(in);
  plan.values = [&](std::size_t p, const RunOutcome& r) {
    return store_values(in, out.unit, p, r);
  };
  plan.batch = montecarlo_batch(in);
  const std::size_t nc = in.cases.size(), total = plan.study.size;
  plan.banner = [&s, nc, total](std::size_t stored, std::size_t pending) {
    return "montecarlo: " + std::to_string(s.samples) + " draws x " + std::to_string(nc) +
           " cases = " + std::to_string(total) + " runs; " + std::to_string(stored) + " stored, " +
           std::to_string(pending) + " to run";
  };
  out.rows = std::move(resumed);
  const StoredOutcome so = run_plan(plan, exec, out.rows);
  out.outcome = so;
  out.dropped = so.dropped;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

MonteCarloInputs load_montecarlo_inputs(const MonteCarloConfig& cfg) {
  require_utf8("--uncertainty", "uncertainty", cfg.uncertainty_file);
  const ScenarioFile sf = load_scenario(cfg.scenario_file);
  RunOverrides ov;
  ov.vehicle_file = cfg.vehicle_file;
  const std::vector<RunSpec> base =
      base_runs(sf, cfg.controllers, cfg.gains_files, ov, cfg.run_params);
  std::vector<MonteCarloCase> cases;
  for (std::size_t c = 0; c < base.size(); ++c)
    cases.push_back({to_string(cfg.controllers[c]), base[c]});
  tuning::UncertaintySpec u = tuning::load_uncertainty(cfg.uncertainty_file);
  require_utf8(cfg.uncertainty_file, "name", u.name);  // both reach summary.json and the page
  require_utf8(cfg.uncertainty_file, "description", u.description);
  MonteCarloInputs in = make_montecarlo_inputs(std::move(cases), std::move(u), "--controllers");
  check_montecarlo_settings(cfg.settings, in.uncertainty);
  return in;
}

}  // namespace auvdx::studies
