// The MPI backend (mpi.hpp): rank 0 hands out batches of points and commits; every rank
// evaluates with TBB threads.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "auvdx/studies/mpi.hpp"

#if AUVDX_HAVE_MPI
#include <mpi.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>
#endif

namespace auvdx::studies {

namespace {
constexpr const char* kSizeVariables[] = {"OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "PMI_SIZE",
                                          "MPI_LOCALNRANKS"};
}  // namespace

int mpirun_world_size() {
  for (const char* var : kSizeVariables) {
    if (const char* v = std::getenv(var)) {
      const int n = std::atoi(v);
      if (n > 0) return n;
    }
  }
  return 0;
}

int mpirun_rank() {
  if (mpirun_world_size() == 0) return 0;
  for (const char* var : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "MPI_LOCALRANKID"}) {
    if (const char* v = std::getenv(var)) return std::atoi(v);
  }
  return 0;
}

void leave_mpirun_job() {
  for (const char* var : kSizeVariables) ::unsetenv(var);
}

#if AUVDX_HAVE_MPI

bool mpi_available() {
  return true;
}

namespace {

constexpr int kTagWork = 1, kTagResult = 2;
constexpr std::size_t kMaxBatch = 256;

/// Waits for a message without spinning a core: probe, then sleep, 20 µs doubling to 1 ms
/// while nothing comes (the ranks share the cores with the evaluating threads; a worker has
/// its next batch queued before it finishes one, so only rank 0's commits wait on this).
MPI_Status wait_message(int source, int tag) {
  auto nap = std::chrono::microseconds(20);
  for (;;) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st);
    if (flag) return st;
    std::this_thread::sleep_for(nap);
    nap = std::min(2 * nap, std::chrono::microseconds(1000));
  }
}

std::string receive(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string b(static_cast<std::size_t>(n), '\0');
  MPI_Recv(b.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return b;
}

/// Completes a request the same way (blocking MPI calls busy-poll a core until done).
void wait_request(MPI_Request& req) {
  auto nap = std::chrono::microseconds(20);
  for (;;) {
    int flag = 0;
    MPI_Test(&req, &flag, MPI_STATUS_IGNORE);
    if (flag) return;
    std::this_thread::sleep_for(nap);
    nap = std::min(2 * nap, std::chrono::microseconds(1000));
  }
}

void send(const std::string& b, int dest, int tag) {
  MPI_Request req;
  MPI_Isend(b.data(), static_cast<int>(b.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &req);
  wait_request(req);
}

/// Evaluates `pts` with TBB threads in this process (no stop, no budget: a batch handed out
/// is always finished), committing each through `commit`.
void evaluate_here(const EngineJob& job, const std::vector<std::size_t>& pts,
                   const EngineOptions& opt, const std::function<void(std::size_t)>& commit) {
  EngineJob sub;
  sub.todo = pts;
  sub.evaluate_batch = job.evaluate_batch;
  sub.commit = commit;
  EngineOptions here = opt;  // the same threads and batches, without the stop and the budget
  here.stop = {};
  here.max_points = -1;
  here.progress = nullptr;
  here.backend = nullptr;
  here.select = nullptr;
  ThreadBackend().execute(sub, here);
}

/// The points still to hand out, batch by batch (guided self-scheduling), under the stop
/// token and the point budget. Shared by the communication thread and rank 0's evaluating
/// thread.
class Dispatcher {
 public:
  Dispatcher(const EngineJob& job, const EngineOptions& opt, int ranks)
      : job_(job), opt_(opt), ranks_(static_cast<std::size_t>(ranks)) {}
  std::vector<std::size_t> next() {
    std::lock_guard<std::mutex> lock(mu_);
    if (opt_.stop.stop_requested()) return {};
    std::size_t left = job_.todo.size() - next_;
    if (opt_.max_points >= 0)
      left = std::min<std::size_t>(left, static_cast<std::size_t>(opt_.max_points) - handed_);
    if (left == 0) return {};
    const std::size_t n =
        std::clamp<std::size_t>(left / (4 * ranks_), 1, std::min(kMaxBatch, left));
    std::vector<std::size_t> pts(job_.todo.begin() + static_cast<long>(next_),
                                 job_.todo.begin() + static_cast<long>(next_ + n));
    next_ += n;
    handed_ += n;
    return pts;
  }

 private:
  const EngineJob& job_;
  const EngineOptions& opt_;
  std::size_t ranks_, next_ = 0, handed_ = 0;
  std::mutex mu_;
};

std::string pack_points(const std::vector<std::size_t>& pts) {
  std::string b;
  for (std::size_t p : pts) engine_detail::put_u64(b, p);
  return b;
}

}  // namespace

MpiBackend::MpiBackend(int& argc, char**& argv) {
  int provided = 0;
  MPI_Init_thread(&argc, &argv, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    std::fprintf(stderr,
                 "auvdx: the MPI library does not support threads (MPI_THREAD_SERIALIZED)\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiBackend::~MpiBackend() {
  MPI_Finalize();
}

void MpiBackend::abort(int code) {
  std::fflush(stdout);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

void MpiBackend::broadcast(std::string& bytes) {
  // Non-blocking collectives completed by polling: a rank that waits here for rank 0 to
  // finish its last batch sleeps instead of spinning a core.
  unsigned long long n = bytes.size();
  MPI_Request req;
  MPI_Ibcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD, &req);
  wait_request(req);
  bytes.resize(static_cast<std::size_t>(n));
  constexpr std::size_t kChunk = std::size_t{1} << 30;
  for (std::size_t at = 0; at < bytes.size(); at += kChunk) {
    const int len = static_cast<int>(std::min(kChunk, bytes.size() - at));
    MPI_Ibcast(bytes.data() + at, len, MPI_BYTE, 0, MPI_COMM_WORLD, &req);
    wait_request(req);
  }
}

std::size_t MpiBackend::execute(const EngineJob& job, const EngineOptions& opt) {
  if (size_ == 1) return ThreadBackend().execute(job, opt);
  if (rank_ != 0) {
    // Worker: evaluate what rank 0 sends until it sends an empty batch.
    for (;;) {
      const std::string msg = receive(wait_message(0, kTagWork));
      std::vector<std::size_t> pts;
      for (std::size_t pos = 0; pos < msg.size();) pts.push_back(engine_detail::get_u64(msg, pos));
      if (pts.empty()) return 0;
      evaluate_here(job, pts, opt, [](std::size_t) {});
      std::string out;
      for (std::size_t p : pts) {
        engine_detail::put_u64(out, p);
        engine_detail::put_bytes(out, job.encode(p));
      }
      send(out, 0, kTagResult);
    }
  }
  AUVDX_ASSERT(job.encode && job.decode, "MpiBackend: the job needs encode/decode");
  Dispatcher dispatcher(job, opt, size_);
  std::mutex commit_mu;
  std::size_t committed = 0;
  auto commit = [&](std::size_t p) {
    std::lock_guard<std::mutex> lock(commit_mu);
    job.commit(p);
    ++committed;
    if (opt.progress) opt.progress(committed, job.todo.size());
  };
  // The communication thread: the only caller of MPI while the study runs. Each worker has
  // up to two batches outstanding (it starts the second while rank 0 commits the first); an
  // empty batch tells it to stop.
  std::thread comm([&] {
    std::vector<char> stopped(static_cast<std::size_t>(size_), 0);
    long outstanding = 0;
    auto feed = [&](int w) {
      const std::vector<std::size_t> pts = dispatcher.next();
      send(pack_points(pts), w, kTagWork);
      if (pts.empty())
        stopped[static_cast<std::size_t>(w)] = 1;
      else
        ++outstanding;
    };
    for (int round = 0; round < 2; ++round)
      for (int w = 1; w < size_; ++w)
        if (!stopped[static_cast<std::size_t>(w)]) feed(w);
    bool told_stop = false;
    while (outstanding > 0) {
      const MPI_Status st = wait_message(MPI_ANY_SOURCE, kTagResult);
      const std::string msg = receive(st);
      --outstanding;
      if (!stopped[static_cast<std::size_t>(st.MPI_SOURCE)]) feed(st.MPI_SOURCE);
      std::vector<std::size_t> pts;
      for (std::size_t pos = 0; pos < msg.size();) {
        const std::size_t p = engine_detail::get_u64(msg, pos);
        job.decode(p, engine_detail::get_bytes(msg, pos));
        pts.push_back(p);
      }
      for (std::size_t p : pts) commit(p);
      if (opt.stop.stop_requested() && !told_stop && outstanding > 0) {
        told_stop = true;
        std::fprintf(stderr,
                     "auvdx: stop requested; committing the %ld batch%s in flight on the other "
                     "ranks (points not committed are computed again on resume)\n",
                     outstanding, outstanding == 1 ? "" : "es");
      }
    }
  });
  // Rank 0 evaluates batches too, in this thread.
  for (;;) {
    const std::vector<std::size_t> pts = dispatcher.next();
    if (pts.empty()) break;
    evaluate_here(job, pts, opt, commit);
  }
  comm.join();
  return committed;
}

#else

bool mpi_available() {
  return false;
}

MpiBackend::MpiBackend(int&, char**&) {
  throw std::runtime_error(
      "this auvdx was built without MPI (AUVDX_WITH_MPI=OFF or no MPI found at configure "
      "time); run it without mpirun, or rebuild with libopenmpi-dev installed");
}

MpiBackend::~MpiBackend() = default;

void MpiBackend::abort(int code) {
  std::_Exit(code);
}

void MpiBackend::broadcast(std::string&) {}

std::size_t MpiBackend::execute(const EngineJob& job, const EngineOptions& opt) {
  return ThreadBackend().execute(job, opt);
}

#endif

}  // namespace auvdx::studies
