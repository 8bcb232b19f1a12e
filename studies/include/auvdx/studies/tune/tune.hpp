#pragma once
/// \file tune.hpp
/// `auvdx tune` as a library: the command's options, the checks made before anything is
/// written, the tuning itself and the output set (gains.yaml, history.csv, summary.json,
/// timeseries-before/after.csv, report.html and its figures; with a robust space — one with
/// sampled draws — also the Monte Carlo report of the tuned gains against the start gains in
/// montecarlo/, studies/montecarlo.hpp).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace auvdx::studies {

/// The options of `auvdx tune`, as given on the command line.
struct TuneCommandOptions {
  std::vector<std::string> scenarios;
  std::string space, vehicle, gains, method = "nlopt:LN_BOBYQA", out;
  long budget = 200;
  std::string seed = "1";  ///< parsed by parse_seed (a sign is refused, never wrapped)
  int jobs = 0, starts = 1;
  double wall_s = 0;
  std::optional<double> duration;
  std::optional<double> max_memory_mb;
  bool no_limits = false;
  std::vector<std::string> sets;  ///< --set NAME=VALUE, applied to every scenario
  /// Monte Carlo samples of the report of a robust space (montecarlo/); 0: no report. Unset:
  /// kTuneMonteCarloSamples.
  std::optional<long> mc_samples;
  /// What a run of that report must meet besides not diverging (--require, as in `auvdx
  /// montecarlo`; else the first scenario's `requirements:`).
  RequireFlags require;
  bool replace = false;  ///< --replace: another command's set in `out` may be replaced
};

/// Default samples of the Monte Carlo report of a robust tuning (a power of two, so Sobol
/// draws keep their balance).
inline constexpr long kTuneMonteCarloSamples = 256;

/// The loaded and checked inputs of a tuning.
struct TuneInputs {
  std::vector<RunSpec> cases;
  std::optional<tuning::SearchSpace> space;
  tuning::TuneOptions options;
  /// The Monte Carlo report of a robust space: its settings (samples 0: none). The samples
  /// are drawn with the space's sampling and seed + 1, so the report sees draws the tuning
  /// did not see.
  MonteCarloSettings montecarlo;
};

/// Checks every flag (finite numbers, the seed, the method, UTF-8 paths, --mc-samples) and
/// loads the space and the scenarios; InputError naming the flag or file and the key. Nothing
/// is written.
TuneInputs prepare_tune(const TuneCommandOptions& o);

/// What one tuning produced: the result, the cost of every case before and after, and the
/// time series of the first case before and after (for the figures).
struct TuneOutcome {
  tuning::TuneResult result;
  std::vector<tuning::CaseCost> before, after;
  std::vector<Sample<double>> series_before, series_after;
  /// The Monte Carlo of a robust space (cases "tuned" then "start" per scenario), when run
  /// and complete (not interrupted).
  std::optional<MonteCarloInputs> mc_inputs;
  std::optional<MonteCarloResult> mc;
};

/// The Monte Carlo cases of a tuning: for each scenario the tuned gains, then the start
/// gains (labels "tuned", "start"; with several scenarios "tuned-<i>", "start-<i>").
std::vector<MonteCarloCase> tune_montecarlo_cases(const TuneInputs& in,
                                                  const tuning::TuneResult& r);

TuneOutcome run_tune(const TuneInputs& in);

/// history.csv: evaluation, cost, best_cost, then one column per free parameter.
std::string tune_history_csv(const tuning::SearchSpace& sp, const tuning::TuneResult& r);
/// summary.json (see the command's help).
nlohmann::json tune_summary_json(const TuneCommandOptions& o, const TuneInputs& in,
                                 const TuneOutcome& out);

/// Stages every output file of the tuning into `set` (the caller commits).
void stage_tune_outputs(OutputSet& set, const TuneCommandOptions& o, const TuneInputs& in,
                        const TuneOutcome& out);
/// Stages report.html and its figures (rendered by gnuplot into the staging area; without
/// gnuplot the page says so). Needs history.csv and the time series staged first.
void stage_tune_report(OutputSet& set, const TuneInputs& in, const TuneOutcome& out,
                       const nlohmann::json& summary);

/// The whole command: prepare, lock the output directory, tune, stage, commit. Returns the
/// exit code (1 when interrupted: the best point so far is written). `backend` is the
/// study backend of the process (CliContext::backend); a process that is not the writer
/// computes and writes nothing (no lock, no files, no printout).
int tune_command(const TuneCommandOptions& o, const StopToken& stop, Backend* backend = nullptr);

}  // namespace auvdx::studies
