// run_sweep: a sweep as one study on the engine — lock DIR, check the fingerprint, resume
// from the checkpoint, evaluate the missing rows, and commit the outputs as one set.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/progress.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace {

using namespace sweep_detail;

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

/// The study's rows that a checkpoint already holds, by row.
std::vector<std::optional<RowResult>> resume(const std::string& ck_path, std::size_t nrows,
                                             const SweepRunOptions& opt, SweepOutcome& out) {
  CheckpointContents ck = load_checkpoint(ck_path, nrows);
  std::vector<std::optional<RowResult>> stored(nrows);
  for (CheckpointRecord& r : ck.records) stored[r.row] = std::move(r.result);
  out.rows_resumed = ck.records.size();
  out.rows_dropped = ck.dropped;
  if (ck.dropped > 0 && opt.notice) {
    opt.notice("sweep: dropped " + std::to_string(ck.dropped) + " checkpoint record" +
               (ck.dropped == 1 ? "" : "s") + " of " + ck_path +
               " (torn, corrupted or edited); their runs are computed again");
  }
  return stored;
}

/// Evaluates the rows not in `stored`, appending each to the checkpoint as it finishes.
void evaluate_missing(const SweepConfig& cfg, const SweepInputs& in, const SweepRunOptions& opt,
                      const std::string& ck_path, std::vector<std::optional<RowResult>>& stored,
                      SweepOutcome& out) {
  const std::size_t nrows = stored.size(), pending = nrows - out.rows_resumed;
  if (pending == 0) return;
  std::ofstream ck(ck_path, std::ios::binary | std::ios::app);
  if (!ck) throw InputError(ck_path, "", "cannot be opened for appending");
  std::optional<Progress> progress;  // stderr, with the time left (on a terminal)
  if (opt.show_progress) {
    progress.emplace("sweep", static_cast<long>(pending));
    std::fprintf(
        stderr, "sweep: %zu points x %zu controllers = %zu runs; %zu resumed, %zu to run\n",
        nrows / cfg.controllers.size(), cfg.controllers.size(), nrows, out.rows_resumed, pending);
  }
  const std::size_t n_indices = Indices::names().size();
  Study<RowResult> study;
  study.size = nrows;
  study.evaluate = [&](std::size_t row) { return run_row(cfg, in, row); };
  study.on_result = [&](std::size_t row, const RowResult& r) {
    ck << format_checkpoint_record(row, r) << "\n";
    ck.flush();
    if (progress) progress->advance();
    if (opt.on_row_done) opt.on_row_done(row);
  };
  study.encode = [](const RowResult& r) { return format_checkpoint_record(0, r); };
  study.decode = [n_indices](const std::string& t) {
    return parse_checkpoint_record(t, n_indices).result;
  };
  EngineOptions eo;
  eo.jobs = opt.jobs;
  eo.stop = opt.stop;
  eo.max_points = opt.max_points;
  const EngineOutcome eout = run_study(study, stored, eo);
  if (progress) progress->finish();
  out.rows_computed = eout.computed;
  out.interrupted_by_signal = eout.stopped;
}

}  // namespace

SweepOutcome run_sweep(const SweepConfig& cfg, const SweepRunOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  check_config(cfg, opt);
  const SweepInputs inputs = load_inputs(cfg);
  const std::size_t nrows = grid_size(grid_dims(cfg.axes)) * cfg.controllers.size();
  SweepOutcome out;
  out.rows_total = nrows;

  // One writer per DIR for the whole sweep; the final files are one set (kept: the
  // fingerprint and the checkpoint, which live beside it).
  OutputSet set(opt.out_dir, "auvdx sweep", {"command.json", "checkpoint.jsonl"});
  check_or_write_fingerprint(opt.out_dir, fingerprint(cfg, inputs));
  const std::string ck_path = opt.out_dir + "/checkpoint.jsonl";
  std::vector<std::optional<RowResult>> stored = resume(ck_path, nrows, opt, out);
  evaluate_missing(cfg, inputs, opt, ck_path, stored, out);

  out.complete = std::all_of(stored.begin(), stored.end(),
                             [](const std::optional<RowResult>& r) { return r.has_value(); });
  if (out.complete) {
    stage_sweep_outputs(set, cfg, inputs, take_results(std::move(stored)));
    set.commit();
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace auvdx::studies
