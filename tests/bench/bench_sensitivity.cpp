// Sensitivity costs on the 300-s QV complex case (scenarios/qv-complex-1.yaml, limits on):
//  - BM_SobolN1024: `sensitivity --method sobol` over the six factors of
//    uncertainty/groups-6.yaml with N = 1024 base rows, N(d + 2) = 8192 runs, one controller,
//    2 threads, everything but the output files (design, engine, estimators with 1000
//    bootstrap resamples);
//  - BM_OneRun and BM_LocalGradient: one double run against one Jet run giving the exact
//    gradient of every smooth index in the 15 gains (Jet<double, 17>), the ratio being the cost
//    of a local sensitivity in runs.
#include <benchmark/benchmark.h>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/sensitivity.hpp"
#include "auvdx/tuning/local.hpp"

namespace {

const std::string kData = AUVDX_DATA_DIR;

void BM_SobolN1024(benchmark::State& state) {
  auvdx::studies::SensitivityConfig cfg;
  cfg.method = auvdx::studies::SensMethod::kSobol;
  cfg.scenario_file = kData + "/scenarios/qv-complex-1.yaml";
  cfg.controllers = {auvdx::ControllerKind::kQV};
  cfg.uncertainty_file = kData + "/uncertainty/groups-6.yaml";
  cfg.samples = 1024;
  auvdx::studies::ExecutionOptions opt;  // no store directory: computes only
  opt.jobs = 2;
  opt.show_progress = false;
  for (auto _ : state) {
    const auto r = auvdx::studies::run_sensitivity(cfg, opt);
    benchmark::DoNotOptimize(r.runs);
  }
  state.SetLabel("8192 runs of 300 s, 2 threads");
}
BENCHMARK(BM_SobolN1024)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

auvdx::RunSpec complex_case() {
  return auvdx::load_run(kData + "/scenarios/qv-complex-1.yaml");
}

void BM_OneRun(benchmark::State& state) {
  const auvdx::RunSpec r = complex_case();
  for (auto _ : state) benchmark::DoNotOptimize(auvdx::run(r).indices.rms_e_L);
  state.SetLabel("one 300-s double run");
}
BENCHMARK(BM_OneRun)->Unit(benchmark::kMillisecond);

void BM_LocalGradient(benchmark::State& state) {
  const auvdx::RunSpec r = complex_case();
  std::vector<std::string> gains;
  for (const auto& g : auvdx::kGainInfo) gains.emplace_back(g.name);
  const auvdx::Binding b(gains, "bench");
  for (auto _ : state)
    benchmark::DoNotOptimize(auvdx::tuning::local_sensitivity(r, b).gradient.data());
  state.SetLabel("exact gradient of 21 indices in the 15 gains, one Jet<double,17> run");
}
BENCHMARK(BM_LocalGradient)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
