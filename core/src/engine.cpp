// The thread backend of the study engine: TBB in one process.
#include "auvdx/core/engine.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <mutex>

namespace auvdx {

namespace engine_detail {

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

std::uint64_t get_u64(const std::string& in, std::size_t& pos) {
  AUVDX_ASSERT(pos + 8 <= in.size(), "engine: truncated broadcast");
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i)
    v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[pos + i])) << (8 * i);
  pos += 8;
  return v;
}

void put_bytes(std::string& out, const std::string& bytes) {
  put_u64(out, bytes.size());
  out += bytes;
}

std::string get_bytes(const std::string& in, std::size_t& pos) {
  const std::size_t n = get_u64(in, pos);
  AUVDX_ASSERT(n <= in.size() - pos, "engine: truncated broadcast");
  std::string s = in.substr(pos, n);
  pos += n;
  return s;
}

}  // namespace engine_detail

std::size_t ThreadBackend::execute(const EngineJob& job, const EngineOptions& opt) {
  const std::size_t batch = std::max<std::size_t>(opt.batch, 1);
  const std::size_t n_batches = (job.todo.size() + batch - 1) / batch;
  std::mutex mu;
  std::atomic<long> started{0};
  std::size_t committed = 0, total_done = 0;
  // A batch is scheduled only while no stop is requested and the point budget allows it.
  auto run_batch = [&](std::size_t b) {
    if (opt.stop.stop_requested()) return;
    const std::size_t first = b * batch;
    const std::size_t count = std::min(batch, job.todo.size() - first);
    if (opt.max_points >= 0) {
      const long before = started.fetch_add(static_cast<long>(count));
      if (before >= opt.max_points) return;
    }
    const std::span<const std::size_t> pts(job.todo.data() + first, count);
    job.evaluate_batch(pts);
    std::lock_guard<std::mutex> lock(mu);
    for (std::size_t p : pts) job.commit(p);
    committed += count;
    total_done += count;
    if (opt.progress) opt.progress(total_done, job.todo.size());
  };
  if (opt.jobs == 1 || n_batches < 2) {
    for (std::size_t b = 0; b < n_batches; ++b) run_batch(b);
    return committed;
  }
  tbb::task_arena arena(opt.jobs > 0 ? opt.jobs : tbb::task_arena::automatic);
  arena.execute([&] {
    // isolate: a thread waiting inside a nested parallel loop never picks up another point.
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_batches, 1),
                        [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t b = r.begin(); b != r.end(); ++b) run_batch(b);
                        });
    });
  });
  return committed;
}

}  // namespace auvdx
