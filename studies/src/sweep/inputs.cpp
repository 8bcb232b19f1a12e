// Sweep inputs: the base run of each controller, the axes' binding, the --retune space, and
// one row (point × controller) run from them.
#include <memory>
#include <optional>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/common/controllers.hpp"
#include "auvdx/studies/sweep.hpp"

#if __has_include("auvdx/tuning/tuner.hpp")
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"
#define AUVDX_SWEEP_HAS_TUNING 1
#else
#define AUVDX_SWEEP_HAS_TUNING 0
#endif

namespace auvdx::studies {

bool retune_available() {
  return AUVDX_SWEEP_HAS_TUNING != 0;
}

namespace {

[[maybe_unused]] [[noreturn]] void no_tuning_library() {
  throw InputError("--retune", "retune",
                   "this build has no tuning library; allowed: a sweep "
                   "without --retune");
}

std::shared_ptr<const tuning::SearchSpace> load_retune_space(const RetuneSettings& rs) {
#if AUVDX_SWEEP_HAS_TUNING
  auto space = std::make_shared<tuning::SearchSpace>(tuning::load_space(rs.space_file));
  for (const tuning::ParamSpec& p : space->free) {
    if (p.name == "x_g" || p.name == "z_g") {
      throw InputError(rs.space_file, p.name,
                       "the space frees the CG offset, but a sweep sets x_g and z_g at each "
                       "grid point; remove x_g/z_g from the space's free parameters");
    }
  }
  if (space->free.empty()) throw InputError(rs.space_file, "free", "no free parameter to retune");
  return space;
#else
  (void)rs;
  no_tuning_library();
#endif
}

}  // namespace

SweepInputs load_inputs(const SweepConfig& cfg) {
  SweepInputs in;
  in.scenario = load_scenario(cfg.scenario_file);
  in.base = base_runs(in.scenario, cfg.controllers, cfg.gains_files, {}, cfg.run_params);
  std::vector<Parameter> params;
  for (const Axis& a : cfg.axes) params.push_back(a.param);
  in.binding = Binding(std::move(params));
  if (cfg.retune) in.space = load_retune_space(*cfg.retune);
  return in;
}

namespace {

RowResult row_of(const RunResult& rr) {
  RowResult r;
  r.status = rr.status.diverged ? RowStatus::kDiverged : RowStatus::kOk;
  r.diverged_at_s = rr.status.diverged ? rr.status.diverged_at_s : 0.0;
  r.reason = rr.status.diverged ? rr.status.reason : "";
  for (const auto& kv : rr.indices.named()) r.indices.push_back(kv.second);
  return r;
}

RowResult score(const RunSpec& s) {
  return row_of(run(s, false));
}

#if AUVDX_SWEEP_HAS_TUNING
/// Tunes the point's gains (one case: this point's setup, started from the base gains), then
/// scores the tuned gains with the same run as an untuned point.
RowResult retune_and_score(const RunSpec& s, const tuning::SearchSpace& space,
                           const RetuneSettings& rs) {
  tuning::TuneOptions opt;
  opt.method = rs.method;
  opt.budget = rs.budget;
  opt.seed = rs.seed;
  opt.jobs = 1;
  opt.show_progress = false;
  const tuning::TuneResult tr = tuning::tune({s}, space, opt);
  RowResult r = score(*tr.tuned);
  r.tuned = true;
  for (std::size_t i = 0; i < kGainInfo.size(); ++i)
    r.tuned_gains.push_back(gain_ref(tr.gains.gains, static_cast<int>(i)));
  r.tune_start_cost = tr.start_cost;
  r.tune_final_cost = tr.final_cost;
  r.tune_evaluations = tr.evaluations;
  r.tune_termination = tr.termination;
  return r;
}
#endif

/// The axis values of grid point `point`.
std::vector<double> point_values(const SweepConfig& cfg, std::size_t point) {
  const std::vector<std::size_t> c = point_coords(grid_dims(cfg.axes), point);
  std::vector<double> values(cfg.axes.size());
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) values[k] = cfg.axes[k].values[c[k]];
  return values;
}

}  // namespace

std::size_t batch_size(const SweepConfig& cfg) {
  return cfg.retune ? 1 : study_batch_size(cfg.controllers.size());
}

void run_rows(const SweepConfig& cfg, const SweepInputs& in, std::span<const std::size_t> rows,
              std::span<RowResult> out) {
  AUVDX_ASSERT(rows.size() == out.size(), "run_rows: one result per row");
  const std::size_t nc = cfg.controllers.size();
  std::vector<RunSpec> specs;
  std::vector<std::size_t> slot;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (cfg.retune) {
      out[k] = run_row(cfg, in, rows[k]);
      continue;
    }
    try {
      specs.push_back(
          in.binding.apply(in.base[rows[k] % nc], point_values(cfg, rows[k] / nc), "grid point"));
      slot.push_back(k);
    } catch (const InputError&) {
      out[k] = run_row(cfg, in, rows[k]);  // infeasible: run_row records why
    }
  }
  const std::vector<RunResult> rr = run_batch(specs, BatchMath::kExact);
  for (std::size_t j = 0; j < slot.size(); ++j) out[slot[j]] = row_of(rr[j]);
}

RowResult run_row(const SweepConfig& cfg, const SweepInputs& in, std::size_t row) {
  const std::size_t nc = cfg.controllers.size();
  const std::vector<double> values = point_values(cfg, row / nc);
  std::optional<RunSpec> s;
  try {
    s = in.binding.apply(in.base[row % nc], values, "grid point");
  } catch (const InputError& e) {
    RowResult r;
    r.status = RowStatus::kInfeasible;
    r.reason = e.key() + ": " + e.problem();
    return r;
  }
  if (cfg.retune) {
#if AUVDX_SWEEP_HAS_TUNING
    return retune_and_score(*s, *in.space, *cfg.retune);
#else
    no_tuning_library();
#endif
  }
  return score(*s);
}

}  // namespace auvdx::studies
