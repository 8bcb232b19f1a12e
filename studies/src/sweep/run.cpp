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
void check_config(const SweepConfig& cfg, const SweepRunOptions& opt) {
  if (cfg.controllers.empty())
    throw InputError("--controllers", "controllers", "no controller given; allowed: qv, cl");
  AUVDX_ASSERT(cfg.axes.size() >= 2, "run_sweep: axes start with x_g, z_g");
  threshold_index_pos(cfg.threshold);
  const std::size_t np = grid_size(grid_dims(cfg.axes)), nc = cfg.controllers.size();
  const bool overflow = np > SIZE_MAX / nc;
  const std::size_t runs = overflow ? SIZE_MAX : np * nc;
  if (runs > opt.max_runs) {
    const std::string count = overflow ? "more than 2^64"
                                       : std::to_string(runs) + " (" + std::to_string(np) +
                                             " points x " + std::to_string(nc) + " controllers)";
    throw InputError("--max-runs", "max_runs",
                     "the grid has " + count + " runs, more than " + std::to_string(opt.max_runs) +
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
                                std::size_t row, const RowResult& r) {
  const std::size_t nc = cfg.controllers.size(), point = row / nc;
  std::vector<Value> v{static_cast<long long>(point),
                       std::string(to_string(cfg.controllers[row % nc]))};
  const std::vector<std::size_t> c = point_coords(dims, point);
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) v.emplace_back(cfg.axes[k].values[c[k]]);
  v.emplace_back(std::string(to_string(r.status)));
  v.emplace_back(r.status == RowStatus::kDiverged ? Value(r.diverged_at_s) : Value());
  v.emplace_back(r.reason);
  for (std::size_t i = 0; i < Indices::names().size(); ++i)
    v.emplace_back(i < r.indices.size() ? Value(r.indices[i]) : Value());
  if (cfg.retune) {
    v.emplace_back(r.tuned ? Value(r.tune_start_cost) : Value());
    v.emplace_back(r.tuned ? Value(r.tune_final_cost) : Value());
    v.emplace_back(r.tuned ? Value(static_cast<long long>(r.tune_evaluations)) : Value());
    v.emplace_back(r.tuned ? Value(r.tune_termination) : Value());
    for (std::size_t g = 0; g < kGainInfo.size(); ++g)
      v.emplace_back(r.tuned && g < r.tuned_gains.size() ? Value(r.tuned_gains[g]) : Value());
  }
  return v;
}

/// Evaluates the rows the store does not hold, committing each into DIR/store.sqlite as it
/// finishes; `stored` ends with every stored row.
void evaluate_missing(const SweepConfig& cfg, const SweepInputs& in, const SweepRunOptions& opt,
                      std::vector<std::optional<RowResult>>& stored, SweepOutcome& out) {
  const std::size_t nrows = grid_size(grid_dims(cfg.axes)) * cfg.controllers.size();
  const std::vector<std::size_t> dims = grid_dims(cfg.axes);
  std::optional<Progress> progress;  // stderr, with the time left (on a terminal)
  const std::size_t n_indices = kIndexCount;
  Study<RowResult> study;
  study.size = nrows;
  study.evaluate = [&](std::size_t row) { return run_row(cfg, in, row); };
  study.evaluate_batch = [&](std::span<const std::size_t> rows, std::span<RowResult> res) {
    run_rows(cfg, in, rows, res);
  };
  study.on_result = [&](std::size_t row, const RowResult&) {
    if (progress) progress->advance();
    if (opt.on_row_done) opt.on_row_done(row);
  };
  study.encode = [](const RowResult& r) { return format_checkpoint_record(0, r); };
  study.decode = [n_indices](const std::string& t) {
    return parse_checkpoint_record(t, n_indices).result;
  };
  StoreSpec<RowResult> spec = store_spec<RowResult>(
      opt, opt.out_dir, "sweep", fingerprint(cfg, in), sweep_columns(cfg),
      [&](std::size_t row, const RowResult& r) { return sweep_values(cfg, dims, row, r); });
  spec.on_start = [&](std::size_t resumed, std::size_t pending) {
    if (!opt.show_progress || pending == 0) return;
    progress.emplace("sweep", static_cast<long>(pending));
    std::fprintf(
        stderr, "sweep: %zu points x %zu controllers = %zu runs%s; %zu resumed, %zu to run\n",
        nrows / cfg.controllers.size(), cfg.controllers.size(), nrows,
        opt.shard.active() ? (", shard " + opt.shard.text()).c_str() : "", resumed, pending);
  };
  EngineOptions eo;
  eo.jobs = opt.jobs;
  eo.stop = opt.stop;
  eo.max_points = opt.max_points;
  // --max-points counts single runs: no batches then (a batch is evaluated whole).
  eo.batch = opt.max_points >= 0 ? 1 : opt.batch > 0 ? opt.batch : batch_size(cfg);
  eo.backend = opt.backend;
  const StoredOutcome so = run_stored_study(study, spec, stored, eo);
  if (progress) progress->finish();
  out.rows_total = so.total;
  out.rows_resumed = so.resumed;
  out.rows_computed = so.computed;
  out.rows_dropped = so.dropped;
  out.interrupted_by_signal = so.stopped;
  out.complete = so.complete;
}

}  // namespace

SweepOutcome run_sweep(const SweepConfig& cfg, const SweepRunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  check_config(cfg, opt);
  const SweepInputs inputs = load_inputs(cfg);
  SweepOutcome out;
  out.sharded = opt.shard.active();

  // One writer per DIR for the whole sweep (MPI ranks other than 0 open nothing); the final
  // files are one set, the store lives beside it.
  const bool writer = opt.backend == nullptr || opt.backend->writer();
  std::optional<OutputSet> set;
  if (writer) {
    std::vector<std::string> kept = store_files();
    kept.insert(kept.end(), {"command.json", "checkpoint.jsonl"});
    set.emplace(opt.out_dir, "auvdx sweep", kept, "", opt.replace);
    refuse_legacy_checkpoint(opt.out_dir);
  }
  std::vector<std::optional<RowResult>> stored;
  evaluate_missing(cfg, inputs, opt, stored, out);
  if (out.complete && !out.sharded && writer) {
    stage_sweep_outputs(*set, cfg, inputs, take_results(std::move(stored)));
    set->commit();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace auvdx::studies
