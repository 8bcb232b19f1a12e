// run_sweep: a sweep as one stored study on the engine — lock DIR, resume from (and commit
// into) DIR/store.sqlite, evaluate the missing rows, and commit the outputs as one set.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/store.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace {

using namespace sweep_detail;
namespace fs = std::filesystem;

/// Refuses a config that cannot run before anything is written.
void check_config(const SweepConfig& cfg) {
  if (cfg.controllers.empty())
    throw InputError("--controllers", "controllers", "no controller given; allowed: qv, cl");
  AUVDX_ASSERT(cfg.axes.size() >= 2, "run_sweep: axes start with x_g, z_g");
  const std::size_t np = grid_size(grid_dims(cfg.axes)), nc = cfg.controllers.size();
  const bool overflow = np > SIZE_MAX / nc;
  const std::size_t runs = overflow ? SIZE_MAX : np * nc;
  if (runs > cfg.max_runs) {
    const std::string count = overflow ? "more than 2^64"
                                       : std::to_string(runs) + " (" + std::to_string(np) +
                                             " points x " + std::to_string(nc) + " controllers)";
    throw InputError("--max-runs", "max_runs",
                     "the grid has " + count + " runs, more than " + std::to_string(cfg.max_runs) +
                         "; allowed: a smaller grid, or --max-runs N with N at least the number "
                         "of runs");
  }
}

/// A DIR written by an earlier auvdx (JSONL checkpoint) is not resumed into a store.
void refuse_legacy_checkpoint(const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir + "/command.json", ec) && !fs::exists(store_path(dir), ec))
    throw InputError(dir, "command.json",
                     "holds the checkpoint of an earlier auvdx (command.json, checkpoint.jsonl); "
                     "this version keeps runs in store.sqlite; allowed: another --out DIR, or "
                     "delete DIR to start over");
}

/// The query columns of the runs table: the row's grid point, controller and axis values,
/// status, divergence, every index and, with --retune, the tuner's summary and gains.
std::vector<Column> sweep_columns(const SweepConfig& cfg) {
  std::vector<Column> cols{{"grid_point", ColumnType::kInteger}, {"controller", ColumnType::kText}};
  for (const Axis& a : cfg.axes) cols.push_back({a.param.name, ColumnType::kReal});
  cols.push_back({"status", ColumnType::kText});
  cols.push_back({"diverged_at_s", ColumnType::kReal});
  cols.push_back({"reason", ColumnType::kText});
  for (const std::string& n : Indices::names()) cols.push_back({n, ColumnType::kReal});
  if (cfg.retune) {
    cols.push_back({"tune_start_cost", ColumnType::kReal});
    cols.push_back({"tune_final_cost", ColumnType::kReal});
    cols.push_back({"tune_evaluations", ColumnType::kInteger});
    cols.push_back({"tune_termination", ColumnType::kText});
    for (const auto& g : kGainInfo)
      cols.push_back({std::string("tuned_").append(g.name), ColumnType::kReal});
  }
  return cols;
}

std::vector<Value> sweep_values(const SweepConfig& cfg, const std::vector<std::size_t>& dims,
                                std::size_t row, const RunOutcome& r) {
  const std::size_t nc = cfg.controllers.size(), point = row / nc;
  std::vector<Value> v{static_cast<long long>(point),
                       std::string(to_string(cfg.controllers[row % nc]))};
  const std::vector<std::size_t> c = point_coords(dims, point);
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) v.emplace_back(cfg.axes[k].values[c[k]]);
  v.emplace_back(std::string(to_string(r.status)));
  v.emplace_back(r.status == RunStatus::kDiverged ? Value(r.diverged_at_s) : Value());
  v.emplace_back(r.reason);
  for (std::size_t i = 0; i < Indices::names().size(); ++i)
    v.emplace_back(i < r.indices.size() ? Value(r.indices[i]) : Value());
  if (cfg.retune) {
    const RetuneOutcome* t = r.retune ? &*r.retune : nullptr;
    v.emplace_back(t ? Value(t->start_cost) : Value());
    v.emplace_back(t ? Value(t->final_cost) : Value());
    v.emplace_back(t ? Value(static_cast<long long>(t->evaluations)) : Value());
    v.emplace_back(t ? Value(t->termination) : Value());
    for (std::size_t g = 0; g < kGainInfo.size(); ++g)
      v.emplace_back(t && g < t->gains.size() ? Value(t->gains[g]) : Value());
  }
  return v;
}

/// The sweep as a plan for the runner: its rows, store columns and banner.
StudyPlan<RunOutcome> sweep_plan(const SweepConfig& cfg, const SweepInputs& in,
                                 const ExecutionOptions& exec) {
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  StudyPlan<RunOutcome> plan;
  plan.study = sweep_study(cfg, in);
  plan.name = "sweep";
  plan.fingerprint = fingerprint(cfg, in);
  plan.columns = sweep_columns(cfg);
  plan.values = [&cfg, dims](std::size_t row, const RunOutcome& r) {
    return sweep_values(cfg, dims, row, r);
  };
  plan.batch = batch_size(cfg);
  const std::size_t nrows = plan.study.size, nc = cfg.controllers.size();
  const std::string shard = exec.shard.active() ? ", shard " + exec.shard.text() : "";
  plan.banner = [nrows, nc, shard](std::size_t resumed, std::size_t pending) {
    return "sweep: " + std::to_string(nrows / nc) + " points x " + std::to_string(nc) +
           " controllers = " + std::to_string(nrows) + " runs" + shard + "; " +
           std::to_string(resumed) + " resumed, " + std::to_string(pending) + " to run";
  };
  return plan;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Runs the plan; when every row is there (not a shard), the rows and their envelopes.
SweepResult evaluate(const SweepConfig& cfg, const SweepInputs& in, const ExecutionOptions& exec) {
  SweepResult out;
  out.sharded = exec.shard.active();
  std::vector<std::optional<RunOutcome>> stored;
  out.outcome = run_plan(sweep_plan(cfg, in, exec), exec, stored);
  if (!out.complete() || out.sharded) return out;  // a shard holds only its share
  out.rows = take_results(std::move(stored));
  out.envelopes = sweep_envelopes(cfg, out.rows);
  out.intervals = envelope_intervals(cfg, in, out.envelopes, exec);
  out.margins = nominal_margins(cfg, in, out.intervals);
  out.warnings = sweep_warnings(cfg, in, out.rows);
  return out;
}

}  // namespace

SweepResult evaluate_sweep(const SweepConfig& cfg, const ExecutionOptions& exec) {
  const auto t0 = std::chrono::steady_clock::now();
  check_config(cfg);
  SweepResult out = evaluate(cfg, load_inputs(cfg), exec);
  out.wall_s = seconds_since(t0);
  return out;
}

SweepResult run_sweep(const SweepConfig& cfg, const ExecutionOptions& exec, bool replace) {
  if (exec.store_dir.empty()) return evaluate_sweep(cfg, exec);
  const auto t0 = std::chrono::steady_clock::now();
  check_config(cfg);
  const SweepInputs inputs = load_inputs(cfg);
  // One writer per DIR for the whole sweep (MPI ranks other than 0 open nothing); the final
  // files are one set, the store lives beside it.
  std::optional<OutputSet> set;
  if (exec.writer()) {
    std::vector<std::string> kept = store_files();
    kept.insert(kept.end(), {"command.json", "checkpoint.jsonl"});
    set.emplace(exec.store_dir, "auvdx sweep", kept, "", replace);
    refuse_legacy_checkpoint(exec.store_dir);
  }
  SweepResult out = evaluate(cfg, inputs, exec);
  if (out.complete() && !out.sharded && set) {
    stage_sweep_outputs(*set, cfg, inputs, out);
    set->commit();
  }
  out.wall_s = seconds_since(t0);
  return out;
}

}  // namespace auvdx::studies
