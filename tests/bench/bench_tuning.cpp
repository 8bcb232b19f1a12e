// Cost of the tuner's evaluations on the 300-s QV complex case: one scalar cost (double run),
// ½‖r‖² alone (the same double run, least_squares_cost without gradient), and ½‖r‖² with its
// exact gradient by forward mode through the whole run. With gains only (3 and 12 free) the
// plant and the nominal model stay in double and the derivatives run in VDual, in the kernel
// of the widest instruction set this processor has (tuning/src/vdual.hpp); with the CG free
// (14: the twelve gains and x_g, z_g) both models are in ceres::Jet<double, 17>.
//
// The gradient benchmarks also report `x_double_run`: their CPU time per evaluation over the
// least-squares cost without gradient (the double run), timed in the same benchmark just
// before (the least of 5 runs), so the ratio is of one sitting.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <ctime>

#include "auvdx/core/batch.hpp"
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

/// CPU time of this thread, s.
double thread_cpu_s() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_CostDouble(benchmark::State& state) {
  const auto c = cases();
  const auto sp = space(12);
  const auto x = auvdx::tuning::start_point(c, sp);
  for (auto _ : state) benchmark::DoNotOptimize(auvdx::tuning::cost(c, sp, x));
  state.SetLabel("one 300-s run, 12 free parameters");
}
BENCHMARK(BM_CostDouble)->Unit(benchmark::kMillisecond);

void BM_LeastSquaresCostDouble(benchmark::State& state) {
  const auto c = cases();
  const auto sp = space(12);
  const auto x = auvdx::tuning::start_point(c, sp);
  for (auto _ : state) {
    benchmark::DoNotOptimize(auvdx::tuning::least_squares_cost(c, sp, x, nullptr));
  }
  state.SetLabel("one 300-s run, 1/2 |r|^2 without gradient");
}
BENCHMARK(BM_LeastSquaresCostDouble)->Unit(benchmark::kMillisecond);

void BM_LeastSquaresGradient(benchmark::State& state) {
  const auto c = cases();
  const auto sp = space(static_cast<int>(state.range(0)));
  const auto x = auvdx::tuning::start_point(c, sp);
  double double_run = 1e30;
  for (int i = 0; i < 5; ++i) {
    const double t0 = thread_cpu_s();
    benchmark::DoNotOptimize(auvdx::tuning::least_squares_cost(c, sp, x, nullptr));
    double_run = std::min(double_run, thread_cpu_s() - t0);
  }
  std::vector<double> g;
  const double t0 = thread_cpu_s();
  for (auto _ : state) {
    benchmark::DoNotOptimize(auvdx::tuning::least_squares_cost(c, sp, x, &g));
  }
  const double per_iteration = (thread_cpu_s() - t0) / static_cast<double>(state.iterations());
  state.counters["x_double_run"] = per_iteration / double_run;
  const std::string isa = auvdx::to_string(auvdx::best_batch_isa());
  state.SetLabel(state.range(0) <= 12 ? "VDual, models in double (processor: " + isa + ")"
                                      : std::string("Jet<double,17>, models in Jet (CG free)"));
}
BENCHMARK(BM_LeastSquaresGradient)->Arg(3)->Arg(12)->Arg(14)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
