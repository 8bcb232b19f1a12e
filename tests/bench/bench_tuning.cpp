// Cost of the tuner's evaluations on the 300-s QV complex case: one scalar cost (double run),
// and ½‖r‖² with its exact gradient through the Jet simulation — Jet<double, 4> for ≤ 4 free
// parameters, Jet<double, 12> for the 12 gains of gains-qv.yaml, Jet<double, 17> beyond
// (gains and CG). With gains only the plant and the nominal model stay in double; with the CG
// free (/14) both are Jets.
#include <benchmark/benchmark.h>

#include "auvdx/core/loader.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace {

std::vector<auvdx::RunSpec> cases() {
  return {auvdx::load_run(std::string(AUVDX_DATA_DIR) + "/scenarios/qv-complex-1.yaml")};
}

auvdx::tuning::SearchSpace space(int n) {
  const auvdx::tuning::SearchSpace gains =
      auvdx::tuning::load_space(std::string(AUVDX_DATA_DIR) + "/spaces/gains-qv.yaml");
  std::vector<auvdx::tuning::ParamSpec> free = gains.free;
  if (n > 12) {
    free.push_back({"x_g", -0.2, 0.2, false});
    free.push_back({"z_g", 0.0, 0.3, false});
  }
  free.resize(static_cast<std::size_t>(n));
  return auvdx::tuning::make_space(std::move(free), "bench");
}

void BM_CostDouble(benchmark::State& state) {
  const auto c = cases();
  const auto sp = space(12);
  const auto x = auvdx::tuning::start_point(c, sp);
  for (auto _ : state) benchmark::DoNotOptimize(auvdx::tuning::cost(c, sp, x));
  state.SetLabel("one 300-s run, 12 free parameters");
}
BENCHMARK(BM_CostDouble)->Unit(benchmark::kMillisecond);

void BM_LeastSquaresGradient(benchmark::State& state) {
  const auto c = cases();
  const auto sp = space(static_cast<int>(state.range(0)));
  const auto x = auvdx::tuning::start_point(c, sp);
  std::vector<double> g;
  for (auto _ : state) {
    benchmark::DoNotOptimize(auvdx::tuning::least_squares_cost(c, sp, x, &g));
  }
  state.SetLabel(state.range(0) <= 4    ? "Jet<double,4>, models in double"
                 : state.range(0) <= 12 ? "Jet<double,12>, models in double"
                                        : "Jet<double,17>, models in Jet (CG free)");
}
BENCHMARK(BM_LeastSquaresGradient)->Arg(3)->Arg(12)->Arg(14)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
