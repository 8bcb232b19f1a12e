#pragma once
/// \file study.hpp
/// The one shape of every study: design → evaluate → analyze → write.
///
///  - A *design* is the list of points (a grid, draws, Saltelli or Morris rows, cases): a pure
///    function of the inputs and the seed, so a point is known by its index alone.
///  - The *point evaluator* (point_study) is shared by every study of closed-loop runs: the
///    study says how point p's run is set up (its RunSpec, by binding grid values or applying a
///    draw; an InputError there is a vehicle that cannot exist, status "infeasible"); the
///    feasible points of a batch advance together through run_batch (bit for bit each run()),
///    and every point ends as one RunOutcome.
///  - The *runner* (run_plan) takes one ExecutionOptions (threads, batch, stop, backend, store
///    directory or none, shard, progress) and evaluates the points the store does not hold:
///    with a store directory it resumes from and commits into DIR/store.sqlite (store.hpp),
///    without one it only computes. It is the one place that builds the engine's options.
///  - An *analysis* per study turns the results into a typed result with every number the
///    study's files hold (SweepResult, MonteCarloSummary, MorrisResult, SobolResult, …).
///  - *Writers* turn a typed result into files and pages, separately.
///
/// Every result travels through one codec (encode_outcome / decode_outcome): the store's
/// records and the bytes an MPI worker sends are the same text.
#include <cstddef>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/core/requirement.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

enum class RunStatus { kOk, kDiverged, kInfeasible };
inline constexpr EnumNames<RunStatus, 3> kRunStatusNames{
    {{{RunStatus::kOk, "ok"},
      {RunStatus::kDiverged, "diverged"},
      {RunStatus::kInfeasible, "infeasible"}}}};
inline const char* to_string(RunStatus s) {
  return kRunStatusNames.name(s);
}
/// Parses "ok" | "diverged" | "infeasible"; InputError(file, "status", …) otherwise.
RunStatus parse_run_status(const std::string& s, const std::string& file);

/// What a sweep's --retune adds to a point's outcome: the tuned gains (kGainInfo order) and
/// the tuner's summary.
struct RetuneOutcome {
  std::vector<double> gains;
  double start_cost = 0, final_cost = 0;
  long evaluations = 0;
  std::string termination;
};

/// The outcome of one point's closed-loop run, the one result record of every study.
struct RunOutcome {
  RunStatus status = RunStatus::kOk;
  double diverged_at_s = 0;     ///< when diverged, else 0
  std::string reason;           ///< divergence or infeasibility reason, else ""
  std::vector<double> indices;  ///< Indices::names() order; empty when infeasible
  std::optional<RetuneOutcome> retune;
};

/// The outcome of a finished run (status ok or diverged, every index).
RunOutcome outcome_of(const RunResult& r);
/// The outcome of a point whose vehicle cannot exist: reason "KEY: PROBLEM" of the error.
RunOutcome infeasible_outcome(const InputError& e);

/// A run meets its requirements when it ended ok and every one holds. An empty set is met by
/// every run that ended ok.
bool meets(const RunOutcome& r, const Requirements& req);
/// A run fails its requirements when it diverged or ended ok with one broken. An infeasible
/// point (its vehicle cannot exist, nothing ran) neither meets nor fails them.
bool fails(const RunOutcome& r, const Requirements& req);

/// The inputs of a run that ended ok with its command beyond the actuator's limit for more
/// than half of its `duration_s` (saturated_s_tau_u, _q, _r): its indices are then those of
/// an actuator held at its limit (enforced) or of commands no actuator could follow (not).
std::vector<IndexId> saturated_over_half(const RunOutcome& r, double duration_s);
/// The warning for those inputs, e.g. "τ_q beyond its limit for 290 of 300 s (more than half
/// the run): the indices are those of an actuator held at its limit"; "" when there are none.
std::string saturation_warning(const RunOutcome& r, double duration_s, bool limits_enforced);

/// The one codec of a study record: one line of JSON, versioned ("v"), with an FNV-1a 64-bit
/// checksum of the rest ("checksum"); every number round-trips bit for bit (a finite number
/// as JSON's shortest exact form, NaN as null, ±infinity as "inf" / "-inf").
std::string encode_outcome(const RunOutcome& r);
/// Reads what encode_outcome wrote; InputError("store record", key, problem) on anything else
/// (not JSON, another version, a missing or ill-typed field, a wrong number of indices, a
/// checksum that does not match). Never crashes or hangs on any input.
RunOutcome decode_outcome(const std::string& text);

/// How a study sets up point p's run; an InputError means the point's vehicle cannot exist.
using PointSetup = std::function<RunSpec(std::size_t point)>;

/// The engine study of `size` points of closed-loop runs set up by `setup`, with the shared
/// evaluator and codec. `setup` is called from worker threads (it must be thread-safe and
/// refer only to what outlives the study).
Study<RunOutcome> point_study(std::size_t size, PointSetup setup);

/// How to run a study. None of it changes a result.
struct ExecutionOptions {
  int jobs = 0;           ///< threads; 0: all cores; 1: serial in the calling thread
  std::size_t batch = 0;  ///< points per evaluate_batch call; 0: the study's own
  /// Stop after this many newly computed points (−1: no limit); batches of 1 then, since a
  /// batch is evaluated whole.
  long max_points = -1;
  StopToken stop;  ///< a requested stop ends scheduling; finished points are kept
  /// Where points are evaluated (null: threads of this process); see engine.hpp.
  Backend* backend = nullptr;
  /// The directory whose store.sqlite holds the results (resume, shards), "" for no store:
  /// nothing is read or written. The writer holds that directory's OutputSet (store_files()
  /// kept) while the study runs.
  std::string store_dir;
  ShardSpec shard;                   ///< --shard K/N (needs a store)
  std::vector<std::string> command;  ///< recorded in the store; empty: this process's arguments
  /// One-line notices for the user (store records dropped); not set: none.
  std::function<void(const std::string&)> notice;
  bool show_progress = true;  ///< Progress on stderr (when it is a terminal)
  /// Called after each newly committed point, serialised (e.g. by tests).
  std::function<void(std::size_t point)> on_point;
  /// Called after each newly computed point with its record (the study's encoding, what a
  /// store keeps), serialised: e.g. a tuning keeps its Monte Carlo report's runs in its own
  /// store.
  std::function<void(std::size_t point, const std::string& record)> on_record;
  /// True in the one process that writes outputs and stores.
  bool writer() const { return backend == nullptr || backend->writer(); }
};

/// A study ready to run: its points, and how its results are stored and shown.
template <class R>
struct StudyPlan {
  Study<R> study;
  std::string name;             ///< the store's study name (the command), e.g. "sweep"
  std::string label;            ///< the progress label; empty: `name`
  nlohmann::json fingerprint;   ///< what the results depend on (store.hpp)
  std::vector<Column> columns;  ///< the store's query columns
  std::function<std::vector<Value>(std::size_t point, const R& result)> values;
  std::size_t batch = 1;  ///< points per batch when ExecutionOptions::batch is 0
  /// The line printed on stderr before the evaluation, with the points stored and to run
  /// (only when progress is shown and something is to run); not set: none.
  std::function<std::string(std::size_t stored, std::size_t pending)> banner;
};

/// Runs a plan (see the file comment); `results` ends with every result there is, by point,
/// on every process. Collective under MPI.
template <class R>
StoredOutcome run_plan(const StudyPlan<R>& plan, const ExecutionOptions& opt,
                       std::vector<std::optional<R>>& results);

namespace study_detail {
/// The engine's options of a run (the one place they are built).
EngineOptions engine_options(const ExecutionOptions& opt, std::size_t plan_batch);
}  // namespace study_detail

template <class R>
StoredOutcome run_plan(const StudyPlan<R>& plan, const ExecutionOptions& opt,
                       std::vector<std::optional<R>>& results) {
  const std::string label = plan.label.empty() ? plan.name : plan.label;
  std::optional<Progress> progress;  // stderr, with the time left (on a terminal)
  const auto start = [&](std::size_t have, std::size_t pending) {
    if (!opt.show_progress || pending == 0) return;
    if (plan.banner) std::fprintf(stderr, "%s\n", plan.banner(have, pending).c_str());
    progress.emplace(label, static_cast<long>(pending));
  };
  Study<R> study = plan.study;
  study.on_result = [&](std::size_t p, const R& r) {
    if (progress) progress->advance();
    if (opt.on_point) opt.on_point(p);
    if (opt.on_record) opt.on_record(p, plan.study.encode(r));
    if (plan.study.on_result) plan.study.on_result(p, r);
  };
  const EngineOptions eo = study_detail::engine_options(opt, plan.batch);
  StoredOutcome out;
  if (opt.store_dir.empty()) {
    AUVDX_ASSERT(!opt.shard.active(), "run_plan: a shard needs a store");
    results.resize(study.size);
    std::size_t have = 0;
    for (const auto& r : results) have += r ? 1 : 0;
    start(have, study.size - have);
    static_cast<EngineOutcome&>(out) = run_study(study, results, eo);
  } else {
    StoreSpec<R> spec{.dir = opt.store_dir,
                      .study = plan.name,
                      .command = opt.command,
                      .fingerprint = plan.fingerprint,
                      .shard = opt.shard,
                      .columns = plan.columns,
                      .values = plan.values,
                      .notice = opt.notice,
                      .on_start = start};
    out = run_stored_study(study, spec, results, eo);
  }
  if (progress) progress->finish();
  return out;
}

}  // namespace auvdx::studies
