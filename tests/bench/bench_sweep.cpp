// Speed of a full coupling sweep: a 41 × 41 (x_g, z_g) grid × {QV, CL} on the
// complex trajectory (24), 300 s per run, gains (27) for QV and (28) for CL, at 1 and 2 threads
// (the benchmark argument). Target: under 30 s on the 2-core machine, speed-up ≥ 1.8.
// Run: ./build/tests/bench/bench_sweep --benchmark_filter=NoLimits
#include <benchmark/benchmark.h>

#include <ctime>
#include <filesystem>

#include "auvdx/studies/sweep.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::studies;

SweepConfig complex_grid(bool no_limits) {
  SweepConfig cfg;
  const std::string d = AUVDX_DATA_DIR;
  cfg.scenario_file = d + "/scenarios/qv-complex-1.yaml";
  cfg.gains_files = {d + "/gains/eq27-qv-complex.yaml", d + "/gains/eq28-cl.yaml"};
  cfg.axes.push_back(make_cg_axis("x_g", "-0.3:0.3:41"));
  cfg.axes.push_back(make_cg_axis("z_g", "0:0.4:41"));
  if (no_limits) cfg.run_params.add("--no-limits", "limits_enforced", 0.0);
  return cfg;
}

// CPU time of the whole process (every thread), s: with other jobs on the machine, the wall
// time of 2 threads says little, but equal process CPU at 1 and 2 threads shows that the
// parallel sweep adds no work (the speed-up is then bounded by the free cores only).
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void run(benchmark::State& state, bool no_limits) {
  const SweepConfig cfg = complex_grid(no_limits);
  const std::string dir = (fs::temp_directory_path() / "auvdx-bench-sweep").string();
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(dir);  // a fresh DIR: nothing to resume
    state.ResumeTiming();
    ExecutionOptions o;
    o.store_dir = dir;
    o.jobs = static_cast<int>(state.range(0));
    o.show_progress = false;
    const double cpu0 = process_cpu_s();
    const SweepResult r = run_sweep(cfg, o);
    const double cpu = process_cpu_s() - cpu0;
    benchmark::DoNotOptimize(r.outcome.computed);
    state.counters["runs"] = static_cast<double>(r.outcome.computed);
    state.counters["process_cpu_s"] = cpu;
    state.counters["cpu_ms_per_run"] = 1e3 * cpu / static_cast<double>(r.outcome.computed);
  }
  fs::remove_all(dir);
}

// Actuator limits off: every run tracks and lasts the full 300 s (6000 steps).
void BM_Sweep41x41Complex_NoLimits(benchmark::State& state) {
  run(state, true);
}
BENCHMARK(BM_Sweep41x41Complex_NoLimits)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

// The paper's setting, limits on: some runs lose the trajectory and stop early (diverged).
void BM_Sweep41x41Complex_Limits(benchmark::State& state) {
  run(state, false);
}
BENCHMARK(BM_Sweep41x41Complex_Limits)
    ->Arg(1)
    ->Arg(2)
    ->ArgName("threads")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
