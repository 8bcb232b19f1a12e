// The simulator allocates nothing per step: a run of 300 s makes exactly as many heap
// allocations as a run of 30 s (buffers are reserved once per run).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "test_support.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// The replacements pair malloc with free; GCC 12 cannot see that through gtest's inlined
// `new TestClass` and warns about a mismatch that is not there.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace auvdx {
namespace {

long allocations_of_run(RunSpec s, double duration_s, bool keep_timeseries) {
  s = test::edit_scenario(s, [&](Scenario& sc) { sc.duration_s = duration_s; });
  const long before = g_allocations.load();
  const RunResult r = run(s, keep_timeseries);
  const long after = g_allocations.load();
  EXPECT_FALSE(r.status.diverged);
  return after - before;
}

TEST(Allocation, NoHeapAllocationPerStep) {
  for (const char* scenario : {"qv-complex-1.yaml", "cl-linear.yaml"}) {
    const RunSpec s = test::without_limits(test::setup(scenario));
    for (bool ts : {false, true}) {
      const long short_run = allocations_of_run(s, 30.0, ts);
      const long long_run = allocations_of_run(s, 300.0, ts);
      EXPECT_EQ(short_run, long_run) << scenario << (ts ? " with" : " without") << " time series";
      EXPECT_LT(long_run, 100) << scenario;
    }
  }
}

}  // namespace
}  // namespace auvdx
