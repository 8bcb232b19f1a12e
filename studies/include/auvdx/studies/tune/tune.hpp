#pragma once
/// \file tune.hpp
/// `auvdx tune` as a library: the command's options, the checks made before anything is
/// written, the tuning itself and the output set (gains.yaml, history.csv, summary.json,
/// timeseries-before/after.csv, report.html and its figures; with a robust space — one with
/// sampled draws — also the Monte Carlo report of the tuned gains against the start gains in
/// montecarlo/, studies/montecarlo.hpp).
///
/// Resume: every cost evaluation is committed, as it finishes, to the results store
/// DIR/store.sqlite (store.hpp), and so are the runs of the Monte Carlo report. The searches
/// are deterministic for a seed (the multi-start's starts by index, a batch's points recorded
/// in order, NLopt's generator seeded per start), so running the same command with --resume
/// replays
/// the search and takes every cost whose point (by the exact bits of its values) is stored
/// instead of simulating it: the rerun simulates only what the first run did not finish and
/// writes the bytes of an uninterrupted run (summary.json's wall_s aside); a rerun of a
/// finished tuning runs only the two time series of the report. Not for ceres (its
/// evaluations need the residuals and their Jacobian, not the cost alone), which neither
/// reads nor writes a store; a --wall limit makes any search depend on the time taken.
#include <cstdint>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/study.hpp"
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
  /// --resume: continue the tuning stored in `out` (refused when its inputs differ); without
  /// it a tuning starts over, replacing a tune store in `out`.
  bool resume = false;
};

/// Default samples of the Monte Carlo report of a robust tuning (a power of two, so Sobol
/// draws keep their balance).
inline constexpr long kTuneMonteCarloSamples = 256;

class TuneStore;

/// The loaded and checked inputs of a tuning.
struct TuneInputs {
  std::vector<RunSpec> cases;
  std::optional<tuning::SearchSpace> space;
  tuning::TuneOptions options;
  /// The Monte Carlo report of a robust space: its settings (samples 0: none). The samples
  /// are drawn with the space's sampling and seed + 1, so the report sees draws the tuning
  /// did not see.
  MonteCarloSettings montecarlo;
  /// The results store to resume from and commit to (null: none; run_tune sets
  /// options.memo from it).
  TuneStore* store = nullptr;
};

/// What the results of a tuning depend on, for its store (store.hpp): per scenario case the
/// run as every study describes it (scenario, vehicle, controller; common/run_json.hpp), the
/// space (free parameters, weights, aggregate, draws with their distributions), the method,
/// seed, budget, starts and wall-time limit, and the Monte Carlo report's samples, sampling
/// and seed. Not --jobs (the results are the same for any), nor --require (it changes the
/// report, not the runs).
nlohmann::json tune_fingerprint(const TuneInputs& in);

/// The results store of a tuning in DIR/store.sqlite (the store of store.hpp, study "tune";
/// its metadata's `points` is 0: a tuning's evaluations are not known before it runs, so its
/// records are numbered as they are committed). One record per evaluation, written by
/// RecordWriter: kind "cost" with the point x and its cost; kind "cases" with x and the cost,
/// status and indices of each scenario's nominal run there (the start and the tuned point:
/// summary.json's before and after); or kind "montecarlo" with the tuned then the start point,
/// the Monte Carlo point and its outcome (encode_outcome). The
/// query columns: kind, cost, sample (the Monte Carlo point), then one per free parameter (x,
/// or the tuned point). A record that fails its checksum or does not decode is dropped and
/// computed again. Thread-safe.
class TuneStore : public tuning::EvaluationMemo {
 public:
  /// Opens or creates DIR/store.sqlite for the tuning `in` (StoreMismatch naming what differs
  /// when DIR holds the store of other inputs); `notice` receives the sentence about dropped
  /// records; `command` as StoreSpec::command.
  TuneStore(const std::string& dir, const TuneInputs& in,
            const std::function<void(const std::string&)>& notice = {},
            std::vector<std::string> command = {});
  ~TuneStore() override;

  std::optional<double> find(const std::vector<double>& x) const override;
  void add(const std::vector<double>& x, double cost) override;

  /// The per-scenario costs (nominal runs, summary.json's before/after) stored for x.
  std::optional<std::vector<tuning::CaseCost>> find_cases(const std::vector<double>& x) const;
  /// Commits the per-scenario costs at x (unless stored already).
  void add_cases(const std::vector<double>& x, const std::vector<tuning::CaseCost>& costs);

  /// The stored runs of the Monte Carlo report of `tuned` against `start`, by point (size
  /// `points`), as run_montecarlo resumes from them.
  std::vector<std::optional<RunOutcome>> montecarlo_rows(const std::vector<double>& tuned,
                                                         const std::vector<double>& start,
                                                         std::size_t points) const;
  /// Commits the run of Monte Carlo point `point` (unless stored already).
  void add_montecarlo_row(const std::vector<double>& tuned, const std::vector<double>& start,
                          std::size_t point, const RunOutcome& row);

  /// Cost evaluations held (stored when opened, plus those added since).
  std::size_t costs() const;
  /// Cost evaluations that were stored when it was opened.
  std::size_t resumed_costs() const { return resumed_costs_; }
  /// Records dropped when it was opened.
  std::size_t dropped() const { return dropped_; }
  const std::string& path() const;

 private:
  std::size_t commit(const std::vector<Value>& values, const std::string& record);
  std::size_t n_free_, n_cases_;
  mutable std::mutex mutex_;
  std::unique_ptr<Store> store_;
  std::unordered_map<std::string, double> costs_;                         ///< by the bits of x
  std::unordered_map<std::string, std::vector<tuning::CaseCost>> cases_;  ///< by the bits of x
  std::unordered_map<std::string, RunOutcome> montecarlo_;  ///< by the bits of both points, point
  std::size_t next_point_ = 0, resumed_costs_ = 0, dropped_ = 0;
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
  /// Runs of the Monte Carlo report taken from the store (TuneInputs::store).
  std::size_t mc_resumed = 0;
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
