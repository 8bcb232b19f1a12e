// Batched runs (target ≤ 1.0 ms a run), the scalar path measured in the same binary and run:
//  - amortised ms per 300-s QV complex run on one core, scalar run() vs run_batch() on each
//    instruction set this processor has (target ≤ 1.0 ms batched);
//  - the 41 × 41 (x_g, z_g) × {QV, CL} complex sweep through the study engine on 2 threads,
//    runs/s with evaluate (scalar) vs evaluate_batch = run_batch (target ≥ 3000 runs/s), in
//    calls of study_batch_size(2) points as the sweep command makes them.
// Run: ./build/tests/bench/bench_batch --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/engine.hpp"
#include "auvdx/core/loader.hpp"

namespace {

using auvdx::RunResult;
using auvdx::RunSpec;

const std::string kData = AUVDX_DATA_DIR;

RunSpec qv_complex() {
  return auvdx::load_run(kData + "/scenarios/qv-complex-1.yaml");
}

// 64 QV complex runs that differ in k_x and the CG (a small sweep; all track the trajectory).
std::vector<RunSpec> qv_set() {
  const RunSpec base = qv_complex();
  std::vector<RunSpec> v;
  for (int i = 0; i < 64; ++i) {
    auvdx::ControllerConfig c = base.controller();
    c.gains.gains.k_x *= 0.8 + 0.4 * i / 63.0;
    v.push_back(base.with_controller(c).with_vehicle(
        base.vehicle().with_cg(-0.05 + 0.1 * (i % 8) / 7.0, 0.05 + 0.1 * (i / 8) / 7.0, "bench")));
  }
  return v;
}

void per_run_counters(benchmark::State& state, std::size_t runs) {
  state.counters["ms_per_run"] = benchmark::Counter(
      static_cast<double>(runs) * 1e-3,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void BM_QvComplex300s_Scalar(benchmark::State& state) {
  const std::vector<RunSpec> runs = qv_set();
  for (auto _ : state) {
    for (const RunSpec& r : runs) {
      RunResult res = auvdx::run(r);
      benchmark::DoNotOptimize(res.indices.rms_e_L);
    }
  }
  per_run_counters(state, runs.size());
  state.SetLabel("64 runs, run() one by one");
}
BENCHMARK(BM_QvComplex300s_Scalar)->Unit(benchmark::kMillisecond);

// run_batch on instruction set range(0) (BatchIsa: 1 sse2, 2 avx2, 3 avx512): the kernels of
// every set this processor has, in one binary.
void BM_QvComplex300s_Batched(benchmark::State& state) {
  const auto isa = static_cast<auvdx::BatchIsa>(state.range(0));
  const std::vector<auvdx::BatchIsa> have = auvdx::batch_isas();
  if (std::find(have.begin(), have.end(), isa) == have.end()) {
    state.SkipWithError("this processor has no such instruction set");
    return;
  }
  const std::vector<RunSpec> runs = qv_set();
  for (auto _ : state) {
    std::vector<RunResult> res = auvdx::run_batch(runs, isa);
    benchmark::DoNotOptimize(res.data());
  }
  per_run_counters(state, runs.size());
  state.SetLabel("64 runs, run_batch(), " + std::to_string(auvdx::batch_lanes()) + " lanes, " +
                 auvdx::to_string(isa) + " (" + std::to_string(auvdx::batch_register_width(isa)) +
                 "-double registers)");
}
BENCHMARK(BM_QvComplex300s_Batched)
    ->ArgName("isa")
    ->DenseRange(1, 3)
    ->Unit(benchmark::kMillisecond);

// The complex sweep of bench_sweep as a study, its points ordered as `auvdx sweep` orders its
// rows: point p is grid point p / 2 for controller p % 2 (QV, CL), so a call of
// study_batch_size(2) points holds whole batches of both.
struct Sweep {
  RunSpec qv = auvdx::load_run(kData + "/scenarios/qv-complex-1.yaml",
                               {{}, kData + "/gains/eq27-qv-complex.yaml", {}});
  RunSpec cl = auvdx::load_run(kData + "/scenarios/qv-complex-1.yaml",
                               {{}, kData + "/gains/eq28-cl.yaml", auvdx::ControllerKind::kCL});
  static constexpr std::size_t kSide = 41, kPoints = 2 * kSide * kSide;
  RunSpec spec(std::size_t p) const {
    const RunSpec& base = p % 2 == 0 ? qv : cl;
    const std::size_t k = p / 2;
    const double x_g = -0.3 + 0.6 * static_cast<double>(k / kSide) / (kSide - 1);
    const double z_g = 0.4 * static_cast<double>(k % kSide) / (kSide - 1);
    return base.with_vehicle(base.vehicle().with_cg(x_g, z_g, "bench"));
  }
};

// CPU time of the whole process (every thread), s: on a shared machine the wall time of 2
// threads depends on the other jobs; the CPU time per run does not.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// batched: evaluate_batch = run_batch; otherwise run() point by point.
void sweep(benchmark::State& state, bool batched) {
  const Sweep sw;
  auvdx::Study<RunResult> study;
  study.size = Sweep::kPoints;
  study.evaluate = [&](std::size_t p) { return auvdx::run(sw.spec(p)); };
  if (batched) {
    study.evaluate_batch = [&](std::span<const std::size_t> pts, std::span<RunResult> out) {
      std::vector<RunSpec> specs;
      specs.reserve(pts.size());
      for (std::size_t p : pts) specs.push_back(sw.spec(p));
      std::vector<RunResult> r = auvdx::run_batch(specs);
      std::move(r.begin(), r.end(), out.begin());
    };
  }
  auvdx::EngineOptions opt;
  opt.jobs = static_cast<int>(state.range(0));
  opt.batch = batched ? auvdx::study_batch_size(2) : 1;
  long diverged = 0;
  double cpu = 0.0;
  for (auto _ : state) {
    std::vector<std::optional<RunResult>> stored;
    const double cpu0 = process_cpu_s();
    const auvdx::EngineOutcome o = auvdx::run_study(study, stored, opt);
    cpu = process_cpu_s() - cpu0;
    benchmark::DoNotOptimize(o.computed);
    diverged = 0;
    for (const auto& r : stored) diverged += r->status.diverged ? 1 : 0;
  }
  state.counters["runs_per_s"] = benchmark::Counter(static_cast<double>(Sweep::kPoints),
                                                    benchmark::Counter::kIsIterationInvariantRate);
  state.counters["diverged"] = static_cast<double>(diverged);
  state.counters["cpu_ms_per_run"] = 1e3 * cpu / static_cast<double>(Sweep::kPoints);
}

void BM_Sweep41x41x2Complex_Scalar(benchmark::State& state) {
  sweep(state, false);
}
BENCHMARK(BM_Sweep41x41x2Complex_Scalar)
    ->Arg(2)
    ->ArgName("threads")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

void BM_Sweep41x41x2Complex_Batched(benchmark::State& state) {
  sweep(state, true);
}
BENCHMARK(BM_Sweep41x41x2Complex_Batched)
    ->Arg(2)
    ->ArgName("threads")
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
