// The Monte Carlo study: inputs (cases and uncertainty, checked), settings, unit points, the
// (sample, case) engine study and its run.
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/sweep/checkpoint.hpp"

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

Threshold parse_failure_threshold(const std::string& arg) {
  const std::size_t le = arg.find("<=");
  if (le == std::string::npos) return parse_threshold(arg);
  std::string eq = arg;
  eq.erase(le, 1);  // INDEX<=VALUE → INDEX=VALUE, the sweep's parser and messages
  return parse_threshold(eq);
}

tuning::PointSet montecarlo_unit_points(const MonteCarloSettings& s,
                                        const tuning::UncertaintySpec& u) {
  return tuning::unit_samples(s.sampling, s.samples, u.dimension(), s.seed);
}

namespace {

RowResult run_point(const MonteCarloInputs& in, const tuning::PointSet& unit, std::size_t point) {
  const std::size_t nc = in.cases.size();
  const std::size_t sample = point / nc, c = point % nc;
  RowResult r;
  std::optional<RunSpec> s;
  try {
    s = in.uncertainty.draw(in.cases[c].nominal, unit.row(sample));
  } catch (const InputError& e) {
    r.status = RowStatus::kInfeasible;
    r.reason = e.key() + ": " + e.problem();
    return r;
  }
  const RunResult rr = run(*s, false);
  r.status = rr.status.diverged ? RowStatus::kDiverged : RowStatus::kOk;
  r.diverged_at_s = rr.status.diverged ? rr.status.diverged_at_s : 0.0;
  r.reason = rr.status.diverged ? rr.status.reason : "";
  for (const auto& kv : rr.indices.named()) r.indices.push_back(kv.second);
  return r;
}

}  // namespace

Study<RowResult> montecarlo_study(const MonteCarloInputs& in, const tuning::PointSet& unit) {
  AUVDX_ASSERT(unit.cols() == in.uncertainty.dimension(), "one unit coordinate per parameter");
  Study<RowResult> study;
  study.size = unit.rows() * in.cases.size();
  study.evaluate = [&in, &unit](std::size_t point) { return run_point(in, unit, point); };
  const std::size_t n_indices = Indices::names().size();
  study.encode = [](const RowResult& r) { return format_checkpoint_record(0, r); };
  study.decode = [n_indices](const std::string& t) {
    return parse_checkpoint_record(t, n_indices).result;
  };
  return study;
}

MonteCarloResult run_montecarlo(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                const MonteCarloRunOptions& opt,
                                std::vector<std::optional<RowResult>> resumed) {
  const auto t0 = std::chrono::steady_clock::now();
  check_montecarlo_settings(s, in.uncertainty);
  MonteCarloResult out;
  out.unit = montecarlo_unit_points(s, in.uncertainty);
  Study<RowResult> study = montecarlo_study(in, out.unit);
  out.rows = std::move(resumed);
  out.rows.resize(study.size);
  const std::size_t pending = static_cast<std::size_t>(
      std::count_if(out.rows.begin(), out.rows.end(), [](const auto& r) { return !r; }));
  std::optional<Progress> progress;
  if (opt.show_progress && pending > 0) {
    progress.emplace("montecarlo", static_cast<long>(pending));
    std::fprintf(stderr, "montecarlo: %zu draws x %zu cases = %zu runs; %zu to run\n", s.samples,
                 in.cases.size(), study.size, pending);
  }
  if (progress) study.on_result = [&](std::size_t, const RowResult&) { progress->advance(); };
  EngineOptions eo;
  eo.jobs = opt.jobs;
  eo.stop = opt.stop;
  eo.max_points = opt.max_points;
  eo.backend = opt.backend;
  out.outcome = run_study(study, out.rows, eo);
  if (progress) progress->finish();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

MonteCarloInputs load_montecarlo_inputs(const MonteCarloConfig& cfg) {
  const std::size_t nc = cfg.controllers.size();
  if (nc == 0)
    throw InputError("--controllers", "controllers", "no controller given; allowed: qv, cl");
  if (cfg.gains_files.size() > 1 && cfg.gains_files.size() != nc)
    throw InputError("--gains", "gains",
                     std::to_string(cfg.gains_files.size()) + " gains files for " +
                         std::to_string(nc) +
                         " controllers; allowed: one file for all controllers or one per "
                         "controller");
  require_utf8("--uncertainty", "uncertainty", cfg.uncertainty_file);
  const ScenarioFile sf = load_scenario(cfg.scenario_file);
  std::vector<MonteCarloCase> cases;
  for (std::size_t c = 0; c < nc; ++c) {
    RunOverrides ov;
    ov.controller = cfg.controllers[c];
    ov.no_limits = cfg.no_limits;
    ov.vehicle_file = cfg.vehicle_file;
    if (!cfg.gains_files.empty())
      ov.gains_file = cfg.gains_files[cfg.gains_files.size() == 1 ? 0 : c];
    cases.push_back({to_string(cfg.controllers[c]), make_checked_run(sf, ov)});
  }
  tuning::UncertaintySpec u = tuning::load_uncertainty(cfg.uncertainty_file);
  require_utf8(cfg.uncertainty_file, "name", u.name);  // both reach summary.json and the page
  require_utf8(cfg.uncertainty_file, "description", u.description);
  MonteCarloInputs in = make_montecarlo_inputs(std::move(cases), std::move(u), "--controllers");
  check_montecarlo_settings(cfg.settings, in.uncertainty);
  return in;
}

}  // namespace auvdx::studies
