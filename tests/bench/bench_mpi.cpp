// Speed of the MPI backend and of the results store.
//  - SweepRanks/1 and /2: the 41 × 41 × {QV, CL} complex sweep (300 s runs, gains (27)/(28),
//    no limits) as one process of one thread, and as `mpirun -np 2` of one thread per rank.
//    Efficiency = T(1) / (2 T(2)) of the sweep's own time (its 'in X s', without MPI start-up;
//    job_s is the whole command); target >= 1.8. cpu_s counts every rank's CPU (the ranks add
//    no work when it equals the one-process CPU; the wall time also depends on the machine's
//    other load).
//  - ShortRunRanks/1 and /2: the same grid with 1-s runs (a run costs ~1/300 of a 300-s run),
//    so the difference 2 T(2) − T(1) per run is the per-run cost of the MPI path (scheduling,
//    messages, encode/decode, commit) — compared to a 300-s run's cost for the < 2 % target.
//  - StorePut: one committed row of a sweep (40 typed columns and its ~1.5 KB record; WAL,
//    synchronous=NORMAL, a transaction per row), against a 300-s run's ~4 ms.
// Run: ./build/tests/bench/bench_mpi (needs mpirun; each benchmark runs once).
#include <benchmark/benchmark.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/store.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;

double children_cpu_s() {
  rusage ru{};
  getrusage(RUSAGE_CHILDREN, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

std::string sweep_command(int ranks, const std::string& out, const std::string& duration) {
  const std::string d = AUVDX_DATA_DIR;
  std::string cmd =
      ranks > 1 ? "mpirun --allow-run-as-root --oversubscribe -np " + std::to_string(ranks) + " "
                : std::string();
  cmd += std::string(AUVDX_BIN) + " sweep --scenario " + d +
         "/scenarios/qv-complex-1.yaml --no-limits --xg -0.3:0.3:41 --zg 0:0.4:41 --gains qv=" + d +
         "/gains/eq27-qv-complex.yaml --gains cl=" + d + "/gains/eq28-cl.yaml --jobs 1 --out " +
         out;
  if (!duration.empty()) cmd += " --param duration_s=" + duration;
  return cmd + " 2>/dev/null";
}

void run_sweep_ranks(benchmark::State& state, const std::string& duration) {
  const int ranks = static_cast<int>(state.range(0));
  const std::string dir = (fs::temp_directory_path() / "auvdx-bench-mpi").string();
  const double runs = 41.0 * 41.0 * 2.0;
  for (auto _ : state) {
    fs::remove_all(dir);
    const double cpu0 = children_cpu_s();
    const auto t0 = std::chrono::steady_clock::now();
    FILE* p = ::popen(sweep_command(ranks, dir, duration).c_str(), "r");
    std::string out;
    char buf[512];
    std::size_t n;
    while (p != nullptr && (n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int rc = p != nullptr ? ::pclose(p) : -1;
    const double job = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // The sweep's own time ("... computed) in X s"): the job without MPI start-up and shutdown.
    const std::size_t at = out.find(") in ");
    const double wall = at == std::string::npos ? job : std::atof(out.c_str() + at + 5);
    if (rc != 0) {
      state.SkipWithError("the sweep failed (is mpirun installed?)");
      break;
    }
    state.SetIterationTime(wall);
    state.counters["wall_s"] = wall;
    state.counters["job_s"] = job;
    state.counters["cpu_s"] = children_cpu_s() - cpu0;
    state.counters["wall_ms_per_run"] = 1e3 * wall / runs;
  }
  fs::remove_all(dir);
}

void SweepRanks(benchmark::State& state) {
  run_sweep_ranks(state, "");
}
BENCHMARK(SweepRanks)->Arg(1)->Arg(2)->Iterations(1)->UseManualTime()->Unit(benchmark::kSecond);

void ShortRunRanks(benchmark::State& state) {
  run_sweep_ranks(state, "1");
}
BENCHMARK(ShortRunRanks)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

void StorePut(benchmark::State& state) {
  const std::string dir = (fs::temp_directory_path() / "auvdx-bench-store").string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<Column> cols{
      {"grid_point", ColumnType::kInteger}, {"controller", ColumnType::kText},
      {"x_g", ColumnType::kReal},           {"z_g", ColumnType::kReal},
      {"status", ColumnType::kText},        {"diverged_at_s", ColumnType::kReal},
      {"reason", ColumnType::kText}};
  for (const std::string& n : Indices::names()) cols.push_back({n, ColumnType::kReal});
  const StoreMetadata md = make_metadata("bench", {"bench"}, {{"a", 1}}, 1u << 30, {});
  {
    Store store(dir, md, cols);
    std::vector<Value> values{0LL,     std::string("qv"), 0.1, 0.2, std::string("ok"),
                              Value(), std::string()};
    for (std::size_t i = 0; i < Indices::names().size(); ++i) values.emplace_back(0.123456789 * i);
    const std::string record(1500, 'r');
    std::size_t p = 0;
    for (auto _ : state) {
      values[0] = static_cast<long long>(p);
      store.put(p++, values, record);
    }
    state.counters["per_put_us"] =
        benchmark::Counter(static_cast<double>(state.iterations()),
                           benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  }
  fs::remove_all(dir);
}
BENCHMARK(StorePut)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
