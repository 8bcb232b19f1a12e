// Speed of a Monte Carlo study: 1000 draws of ±20 % coefficient errors
// (data/uncertainty/coefficients-20pct.yaml) × {QV with gains (27), CL with gains (28)} on the
// complex trajectory (24) of qv-complex-1, 300 s per run, actuator limits on, at 1 and 2
// threads (the benchmark argument). Target: under 10 s on the 2-core machine. Also: the same
// runs one per engine call (no lane batches), and the statistics of the result (summary).
// Run: ./build/tests/bench/bench_montecarlo
#include <benchmark/benchmark.h>

#include <ctime>

#include "auvdx/studies/montecarlo.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::studies;

MonteCarloInputs complex_inputs() {
  MonteCarloConfig cfg;
  const std::string d = AUVDX_DATA_DIR;
  cfg.scenario_file = d + "/scenarios/qv-complex-1.yaml";
  cfg.uncertainty_file = d + "/uncertainty/coefficients-20pct.yaml";
  cfg.gains_files = {d + "/gains/eq27-qv-complex.yaml", d + "/gains/eq28-cl.yaml"};
  cfg.settings.samples = 1000;
  return load_montecarlo_inputs(cfg);
}

// CPU time of the whole process (every thread), s.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void run(benchmark::State& state, std::size_t batch) {
  const MonteCarloInputs in = complex_inputs();
  MonteCarloSettings s;
  s.samples = 1000;
  ExecutionOptions o;
  o.jobs = static_cast<int>(state.range(0));
  o.show_progress = false;
  o.batch = batch;
  for (auto _ : state) {
    const double cpu0 = process_cpu_s();
    const MonteCarloResult r = run_montecarlo(in, s, o);
    const double cpu = process_cpu_s() - cpu0;
    benchmark::DoNotOptimize(r.outcome.computed);
    state.counters["runs"] = static_cast<double>(r.outcome.computed);
    state.counters["process_cpu_s"] = cpu;
    state.counters["cpu_ms_per_run"] = 1e3 * cpu / static_cast<double>(r.outcome.computed);
  }
}

void BM_MonteCarlo1000x2Complex(benchmark::State& state) {
  run(state, 0);  // lane batches (montecarlo_batch)
}
BENCHMARK(BM_MonteCarlo1000x2Complex)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime();

void BM_MonteCarlo1000x2Complex_Unbatched(benchmark::State& state) {
  run(state, 1);
}
BENCHMARK(BM_MonteCarlo1000x2Complex_Unbatched)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime();

// The statistics of the 2000 runs: quantiles and std with bootstrap intervals (1000
// resamples) for every index and case, means, Wilson intervals, rank correlations, paired
// differences and the settling table.
void BM_MonteCarloSummary(benchmark::State& state) {
  const MonteCarloInputs in = complex_inputs();
  MonteCarloSettings s;
  s.samples = 1000;
  ExecutionOptions o;
  o.show_progress = false;
  const MonteCarloResult r = run_montecarlo(in, s, o);
  for (auto _ : state) {
    const MonteCarloSummary sum = summarize_montecarlo(in, s, r);
    benchmark::DoNotOptimize(sum.cases.size());
  }
}
BENCHMARK(BM_MonteCarloSummary)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
BENCHMARK_MAIN();
