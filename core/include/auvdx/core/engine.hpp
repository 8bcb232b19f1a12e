#pragma once
/// \file engine.hpp
/// The one study engine. A study is a list of points (indices 0..n−1, each a pure function
/// of its index: a binding and its values, a case, a start); the engine evaluates the points
/// not yet stored and delivers each result to the study by index. reproduce, sweep (and its
/// --retune), tune's multi-start and every later study run through it.
///
/// Guarantees: results are stored by index, so they are identical for any thread count and
/// any order of completion; `commit` is called for one point at a time (never concurrently),
/// so a study may append to a checkpoint there; a stop token ends scheduling (points in
/// flight finish and are committed; the rest stay unevaluated); progress is reported through a
/// callback. The library holds no global state: the caller owns the stop source (the CLI sets
/// it from its signal handler).
///
/// Extension points. A Backend decides where points are evaluated: ThreadBackend (TBB, one
/// process) is the one built in; a backend over many processes (MPI ranks, scheduler shards)
/// implements the same interface and needs the study's `encode`/`decode` to move results
/// between processes. Batching: points are handed to `evaluate_batch` in groups of
/// `EngineOptions::batch`, so an evaluator that runs several closed loops at once (SIMD
/// lanes) plugs in without changing the study.
#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace auvdx {

/// A read-only view of a stop flag owned by the caller (safe to set from a signal handler).
class StopToken {
 public:
  StopToken() = default;
  explicit StopToken(const std::atomic<bool>* flag) : flag_(flag) {}
  bool stop_requested() const { return flag_ != nullptr && flag_->load(std::memory_order_relaxed); }

 private:
  const std::atomic<bool>* flag_ = nullptr;
};

/// Owns a stop flag; hand out tokens, request a stop from anywhere (also a signal handler).
class StopSource {
 public:
  StopSource() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  StopToken token() const { return StopToken(flag_.get()); }
  void request_stop() { flag_->store(true); }
  bool stop_requested() const { return flag_->load(); }
  std::atomic<bool>& flag() { return *flag_; }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

class Backend;

struct EngineOptions {
  int jobs = 0;           ///< threads; 0 = all cores; 1 = serial in the calling thread
  std::size_t batch = 1;  ///< points per evaluate_batch call
  StopToken stop;
  /// Stop after this many newly evaluated points (−1: no limit); the rest stay unevaluated.
  long max_points = -1;
  /// Called after each committed batch with (points computed so far in this call, points to
  /// compute), serialised.
  std::function<void(std::size_t done, std::size_t total)> progress;
  /// Where the points are evaluated; null: a ThreadBackend of `jobs` threads in this process.
  /// The caller owns it (the CLI makes one per process: threads, or MPI ranks).
  Backend* backend = nullptr;
};

struct EngineOutcome {
  std::size_t total = 0, resumed = 0, computed = 0;
  bool complete = false;  ///< every point is stored
  bool stopped = false;   ///< ended by the stop token
};

/// The type-erased job a backend executes: evaluate the points of `todo` (in batches), and
/// commit each finished point (the engine serialises commits).
struct EngineJob {
  std::vector<std::size_t> todo;
  std::function<void(std::span<const std::size_t> points)> evaluate_batch;
  std::function<void(std::size_t point)> commit;
};

class Backend {
 public:
  virtual ~Backend() = default;
  /// Runs the job; returns when every point of `todo` is committed or the stop token /
  /// max_points ended scheduling. Returns the number of points committed.
  virtual std::size_t execute(const EngineJob& job, const EngineOptions& opt) = 0;
  /// True in the one process that writes outputs and stores (every process but MPI ranks
  /// other than 0).
  virtual bool writer() const { return true; }
};

/// TBB in this process: a task arena of `jobs` threads (jobs = 1: serial, no TBB).
class ThreadBackend final : public Backend {
 public:
  std::size_t execute(const EngineJob& job, const EngineOptions& opt) override;
};

/// A study: `size` points; `evaluate` computes one point (a pure function of its index);
/// `evaluate_batch`, when set, computes several at once; `on_result` receives each newly
/// computed point (serialised; e.g. a checkpoint append). `encode`/`decode` (optional) turn a
/// result into bytes and back, for backends that move results between processes.
template <class R>
struct Study {
  std::size_t size = 0;
  std::function<R(std::size_t point)> evaluate;
  std::function<void(std::span<const std::size_t> points, std::span<R> out)> evaluate_batch;
  std::function<void(std::size_t point, const R& result)> on_result;
  std::function<std::string(const R&)> encode;
  std::function<R(const std::string&)> decode;
};

/// Evaluates every point of `study` not already in `stored` (resume: `stored` holds what a
/// checkpoint had; it is resized to study.size). Returns the outcome; `stored` holds every
/// result by index.
template <class R>
EngineOutcome run_study(const Study<R>& study, std::vector<std::optional<R>>& stored,
                        const EngineOptions& opt, Backend& backend) {
  stored.resize(study.size);
  EngineOutcome out;
  out.total = study.size;
  EngineJob job;
  for (std::size_t i = 0; i < study.size; ++i) {
    if (stored[i]) {
      ++out.resumed;
    } else {
      job.todo.push_back(i);
    }
  }
  // Results land in per-point slots (no two evaluations touch the same slot) and become
  // visible through `stored` at commit time, in the engine's serialised section.
  std::vector<std::optional<R>> fresh(study.size);
  job.evaluate_batch = [&](std::span<const std::size_t> pts) {
    if (study.evaluate_batch && pts.size() > 1) {
      std::vector<R> tmp(pts.size());
      study.evaluate_batch(pts, std::span<R>(tmp));
      for (std::size_t k = 0; k < pts.size(); ++k) fresh[pts[k]] = std::move(tmp[k]);
      return;
    }
    for (std::size_t p : pts) fresh[p] = study.evaluate(p);
  };
  job.commit = [&](std::size_t p) {
    stored[p] = std::move(fresh[p]);
    if (study.on_result) study.on_result(p, *stored[p]);
  };
  out.computed = backend.execute(job, opt);
  out.complete = out.resumed + out.computed == out.total;
  out.stopped = opt.stop.stop_requested() && !out.complete;
  return out;
}

/// run_study on opt.backend, or on a ThreadBackend when it is null.
template <class R>
EngineOutcome run_study(const Study<R>& study, std::vector<std::optional<R>>& stored,
                        const EngineOptions& opt) {
  if (opt.backend != nullptr) return run_study(study, stored, opt, *opt.backend);
  ThreadBackend backend;
  return run_study(study, stored, opt, backend);
}

/// All results of a complete study, in index order (asserts completeness).
template <class R>
std::vector<R> take_results(std::vector<std::optional<R>>&& stored);

}  // namespace auvdx

#include "auvdx/core/errors.hpp"

template <class R>
std::vector<R> auvdx::take_results(std::vector<std::optional<R>>&& stored) {
  std::vector<R> out;
  out.reserve(stored.size());
  for (auto& s : stored) {
    AUVDX_ASSERT(s.has_value(), "take_results on an incomplete study");
    out.push_back(std::move(*s));
  }
  return out;
}
