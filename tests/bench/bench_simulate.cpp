// Speed of one closed-loop run (target: a 300-s QV complex run under 5 ms on one core).
#include <benchmark/benchmark.h>

#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"

namespace {

auvdx::RunSpec setup_for(const char* scenario) {
  return auvdx::load_run(std::string(AUVDX_DATA_DIR) + "/scenarios/" + scenario);
}

// Indices only (what a sweep or a derivative-free tuner evaluates).
void BM_QvComplex300s(benchmark::State& state) {
  const auvdx::RunSpec s = setup_for("qv-complex-1.yaml");
  for (auto _ : state) {
    auvdx::RunResult r = auvdx::run(s, false);
    benchmark::DoNotOptimize(r.indices.rms_e_L);
  }
  state.SetLabel("6000 steps, 18000 controller evaluations");
}
BENCHMARK(BM_QvComplex300s)->Unit(benchmark::kMillisecond);

// The same run with the full time series kept (what `simulate` and the figures use).
void BM_QvComplex300sWithTimeseries(benchmark::State& state) {
  const auvdx::RunSpec s = setup_for("qv-complex-1.yaml");
  for (auto _ : state) {
    auvdx::RunResult r = auvdx::run(s, true);
    benchmark::DoNotOptimize(r.timeseries.data());
  }
}
BENCHMARK(BM_QvComplex300sWithTimeseries)->Unit(benchmark::kMillisecond);

void BM_ClLinear200s(benchmark::State& state) {
  const auvdx::RunSpec s = setup_for("cl-linear.yaml");
  for (auto _ : state) {
    auvdx::RunResult r = auvdx::run(s, false);
    benchmark::DoNotOptimize(r.indices.rms_e_L);
  }
}
BENCHMARK(BM_ClLinear200s)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
