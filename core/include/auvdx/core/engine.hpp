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
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"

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
  /// When set, only the points it accepts are evaluated (e.g. one shard of a study); the
  /// outcome counts only those. Must give the same answer on every process.
  std::function<bool(std::size_t point)> select;
};

struct EngineOutcome {
  std::size_t total = 0, resumed = 0, computed = 0;  ///< of the selected points
  bool complete = false;                             ///< every selected point is stored
  bool stopped = false;                              ///< ended by the stop token
};

/// The type-erased job a backend executes: evaluate the points of `todo` (in batches), and
/// commit each finished point (the backend serialises commits, and commits only in the
/// writer process). A backend over several processes evaluates a point in one process and
/// commits it in the writer: `encode` turns the evaluated result of a point into bytes there,
/// `decode` puts those bytes back as the point's evaluated result in the writer, before
/// `commit`. In such a backend the writer's `todo` is the one that counts (the other
/// processes have not read the store).
struct EngineJob {
  std::vector<std::size_t> todo;
  std::function<void(std::span<const std::size_t> points)> evaluate_batch;
  std::function<void(std::size_t point)> commit;
  std::function<std::string(std::size_t point)> encode;
  std::function<void(std::size_t point, const std::string& bytes)> decode;
};

class Backend {
 public:
  virtual ~Backend() = default;
  /// Runs the job; returns when every point of `todo` is committed or the stop token /
  /// max_points ended scheduling. Returns the number of points committed (in the writer).
  virtual std::size_t execute(const EngineJob& job, const EngineOptions& opt) = 0;
  /// True in the one process that writes outputs and stores (every process but MPI ranks
  /// other than 0).
  virtual bool writer() const { return true; }
  /// Number of processes the backend spans (1: this one only).
  virtual int processes() const { return 1; }
  /// Copies the writer's `bytes` into `bytes` of every process (called by every process in
  /// the same order; nothing to do in one process).
  virtual void broadcast(std::string& bytes) { (void)bytes; }
};

/// TBB in this process: a task arena of `jobs` threads (jobs = 1: serial, no TBB).
class ThreadBackend final : public Backend {
 public:
  std::size_t execute(const EngineJob& job, const EngineOptions& opt) override;
};

/// A study: `size` points; `evaluate` computes one point (a pure function of its index);
/// `evaluate_batch`, when set, computes several at once; `on_result` receives each newly
/// computed point (serialised, in the writer process only; e.g. a store insert).
/// `encode`/`decode` turn a result into bytes and back (decode(encode(r)) == r bit for bit),
/// needed by backends that move results between processes (MPI) and by the results store.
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
namespace engine_detail {
/// Length-prefixed fields (the bytes a multi-process backend broadcasts after a study).
void put_u64(std::string& out, std::uint64_t v);
std::uint64_t get_u64(const std::string& in, std::size_t& pos);
void put_bytes(std::string& out, const std::string& bytes);
std::string get_bytes(const std::string& in, std::size_t& pos);
}  // namespace engine_detail

/// Evaluates every selected point of `study` not already in `stored` (resume: `stored` holds
/// what a store had; it is resized to study.size). Returns the outcome; `stored` holds every
/// result by index. With a backend over several processes this is collective (every process
/// calls it in the same order): the writer's `stored` decides what is evaluated, and on
/// return `stored` and the outcome are the writer's on every process.
template <class R>
EngineOutcome run_study(const Study<R>& study, std::vector<std::optional<R>>& stored,
                        const EngineOptions& opt, Backend& backend) {
  stored.resize(study.size);
  EngineOutcome out;
  EngineJob job;
  for (std::size_t i = 0; i < study.size; ++i) {
    if (opt.select && !opt.select(i)) continue;
    ++out.total;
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
  const int procs = backend.processes();
  if (procs > 1) {
    AUVDX_ASSERT(study.encode && study.decode,
                 "run_study: a multi-process backend needs encode/decode");
    job.encode = [&](std::size_t p) { return study.encode(*fresh[p]); };
    job.decode = [&](std::size_t p, const std::string& b) { fresh[p] = study.decode(b); };
  }
  out.computed = backend.execute(job, opt);
  out.complete = out.resumed + out.computed == out.total;
  out.stopped = opt.stop.stop_requested() && !out.complete;
  if (procs > 1) {
    // Every process leaves with the writer's results and outcome.
    using namespace engine_detail;
    std::string bytes;
    if (backend.writer()) {
      for (std::size_t v : {out.total, out.resumed, out.computed}) put_u64(bytes, v);
      put_u64(bytes, out.complete ? 1 : 0);
      put_u64(bytes, out.stopped ? 1 : 0);
      std::size_t n = 0;
      for (const auto& r : stored) n += r ? 1 : 0;
      put_u64(bytes, n);
      for (std::size_t p = 0; p < stored.size(); ++p) {
        if (!stored[p]) continue;
        put_u64(bytes, p);
        put_bytes(bytes, study.encode(*stored[p]));
      }
    }
    backend.broadcast(bytes);
    if (!backend.writer()) {
      std::size_t pos = 0;
      out.total = get_u64(bytes, pos);
      out.resumed = get_u64(bytes, pos);
      out.computed = get_u64(bytes, pos);
      out.complete = get_u64(bytes, pos) != 0;
      out.stopped = get_u64(bytes, pos) != 0;
      const std::size_t n = get_u64(bytes, pos);
      stored.assign(study.size, std::nullopt);
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t p = get_u64(bytes, pos);
        AUVDX_ASSERT(p < study.size, "run_study: broadcast point out of range");
        stored[p] = study.decode(get_bytes(bytes, pos));
      }
    }
  }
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
