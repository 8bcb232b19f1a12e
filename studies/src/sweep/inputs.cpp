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

#if AUVDX_SWEEP_HAS_TUNING
/// Tunes the point's gains (one case: this point's setup, started from the base gains), then
/// scores the tuned gains with the same run as an untuned point.
RunOutcome retune_and_score(const RunSpec& s, const tuning::SearchSpace& space,
                            const RetuneSettings& rs) {
  tuning::TuneOptions opt;
  opt.method = tuning::parse_tune_method(rs.method);
  opt.budget = rs.budget;
  opt.seed = rs.seed;
  opt.jobs = 1;
  opt.show_progress = false;
  const tuning::TuneResult tr = tuning::tune({s}, space, opt);
  RunOutcome r = outcome_of(run(*tr.tuned, false));
  RetuneOutcome t;
  for (std::size_t i = 0; i < kGainInfo.size(); ++i)
    t.gains.push_back(gain_ref(tr.gains.gains, static_cast<int>(i)));
  t.start_cost = tr.start_cost;
  t.final_cost = tr.final_cost;
  t.evaluations = tr.evaluations;
  t.termination = tr.termination;
  r.retune = std::move(t);
  return r;
}
#endif

}  // namespace

std::size_t batch_size(const SweepConfig& cfg) {
  return cfg.retune ? 1 : study_batch_size(cfg.controllers.size());
}

RunSpec sweep_row_setup(const SweepConfig& cfg, const SweepInputs& in, std::size_t row) {
  const std::size_t nc = cfg.controllers.size();
  const std::vector<std::size_t> c = point_coords(grid_dims(cfg.axes), row / nc);
  std::vector<double> values(cfg.axes.size());
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) values[k] = cfg.axes[k].values[c[k]];
  return in.binding.apply(in.base[row % nc], values, "grid point");
}

Study<RunOutcome> sweep_study(const SweepConfig& cfg, const SweepInputs& in) {
  const std::size_t rows = grid_size(grid_dims(cfg.axes)) * cfg.controllers.size();
  Study<RunOutcome> st =
      point_study(rows, [&cfg, &in](std::size_t row) { return sweep_row_setup(cfg, in, row); });
  if (!cfg.retune) return st;
#if AUVDX_SWEEP_HAS_TUNING
  st.evaluate_batch = nullptr;
  st.evaluate = [&cfg, &in](std::size_t row) {
    std::optional<RunSpec> s;
    try {
      s = sweep_row_setup(cfg, in, row);
    } catch (const InputError& e) {
      return infeasible_outcome(e);
    }
    return retune_and_score(*s, *in.space, *cfg.retune);
  };
  return st;
#else
  no_tuning_library();
#endif
}

}  // namespace auvdx::studies
