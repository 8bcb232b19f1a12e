// The study engine and the parameter binding: results by index for any thread count, resume,
// stop tokens, point budgets, batches, serialised commits, failures; names resolved once.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/engine.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

/// A point's value: deterministic, different per point, and slow enough to interleave.
double work(std::size_t i) {
  double x = static_cast<double>(i) + 0.5;
  for (int k = 0; k < 2000; ++k) x = std::sin(x) + 1.0 + static_cast<double>(i);
  return x;
}

Study<double> study_of(std::size_t n) {
  Study<double> s;
  s.size = n;
  s.evaluate = [](std::size_t i) { return work(i); };
  return s;
}

TEST(Engine, ResultsByIndexAreTheSameForAnyThreadCount) {
  std::vector<std::vector<double>> all;
  for (int jobs : {1, 2, 4}) {
    std::vector<std::optional<double>> stored;
    EngineOptions o;
    o.jobs = jobs;
    const EngineOutcome out = run_study(study_of(500), stored, o);
    EXPECT_TRUE(out.complete);
    EXPECT_EQ(out.computed, 500u);
    all.push_back(take_results(std::move(stored)));
  }
  EXPECT_EQ(all[0], all[1]);
  EXPECT_EQ(all[0], all[2]);
  for (std::size_t i = 0; i < 500; ++i) EXPECT_EQ(all[0][i], work(i));
}

TEST(Engine, ResumeEvaluatesOnlyWhatIsNotStored) {
  std::atomic<int> calls{0};
  Study<double> s = study_of(40);
  s.evaluate = [&](std::size_t i) {
    ++calls;
    return work(i);
  };
  std::vector<std::optional<double>> stored(40);
  for (std::size_t i = 0; i < 40; i += 3) stored[i] = -1.0;  // "from a checkpoint"
  EngineOptions o;
  o.jobs = 2;
  const EngineOutcome out = run_study(s, stored, o);
  EXPECT_EQ(out.resumed, 14u);
  EXPECT_EQ(out.computed, 26u);
  EXPECT_EQ(calls.load(), 26);
  EXPECT_EQ(*stored[3], -1.0);  // kept, not recomputed
  EXPECT_EQ(*stored[4], work(4));
}

TEST(Engine, CommitsAreSerialisedAndSeeEveryNewPointOnce) {
  Study<double> s = study_of(300);
  std::atomic<int> inside{0};
  int max_inside = 0;
  std::multiset<std::size_t> seen;
  s.on_result = [&](std::size_t i, const double& v) {
    const int now = ++inside;
    max_inside = std::max(max_inside, now);
    seen.insert(i);
    EXPECT_EQ(v, work(i));
    std::this_thread::yield();
    --inside;
  };
  std::vector<std::optional<double>> stored;
  EngineOptions o;
  o.jobs = 4;
  run_study(s, stored, o);
  EXPECT_EQ(max_inside, 1);
  EXPECT_EQ(seen.size(), 300u);
  for (std::size_t i = 0; i < 300; ++i) EXPECT_EQ(seen.count(i), 1u);
}

TEST(Engine, AStopTokenEndsSchedulingAndKeepsWhatFinished) {
  std::atomic<bool> stop{false};
  Study<double> s = study_of(1000);
  std::atomic<int> committed{0};
  s.on_result = [&](std::size_t, const double&) {
    if (++committed == 10) stop.store(true);
  };
  std::vector<std::optional<double>> stored;
  EngineOptions o;
  o.jobs = 2;
  o.stop = StopToken(&stop);
  const EngineOutcome out = run_study(s, stored, o);
  EXPECT_TRUE(out.stopped);
  EXPECT_FALSE(out.complete);
  EXPECT_GE(out.computed, 10u);
  EXPECT_LT(out.computed, 1000u);
  std::size_t have = 0;
  for (std::size_t i = 0; i < stored.size(); ++i) {
    if (stored[i]) {
      ++have;
      EXPECT_EQ(*stored[i], work(i));
    }
  }
  EXPECT_EQ(have, out.computed);
  // Resuming with the same store finishes the rest.
  stop.store(false);
  const EngineOutcome rest = run_study(s, stored, o);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.resumed + rest.computed, 1000u);
}

TEST(Engine, MaxPointsBoundsNewEvaluations) {
  std::vector<std::optional<double>> stored;
  EngineOptions o;
  o.jobs = 2;
  o.max_points = 7;
  const EngineOutcome out = run_study(study_of(100), stored, o);
  EXPECT_EQ(out.computed, 7u);
  EXPECT_FALSE(out.complete);
  EXPECT_FALSE(out.stopped);
}

TEST(Engine, BatchesGiveTheSameResultsAsSinglePoints) {
  Study<double> s = study_of(103);  // not a multiple of the batch: the last one is short
  std::atomic<int> batches{0};
  s.evaluate_batch = [&](std::span<const std::size_t> pts, std::span<double> out) {
    ++batches;
    EXPECT_LE(pts.size(), 8u);
    for (std::size_t k = 0; k < pts.size(); ++k) out[k] = work(pts[k]);
  };
  std::vector<std::optional<double>> stored;
  EngineOptions o;
  o.jobs = 2;
  o.batch = 8;
  run_study(s, stored, o);
  EXPECT_EQ(batches.load(), 13);  // 12 full batches of 8, one of 7
  const std::vector<double> r = take_results(std::move(stored));
  for (std::size_t i = 0; i < r.size(); ++i) EXPECT_EQ(r[i], work(i));
}

TEST(Engine, AFailingPointPropagatesItsException) {
  Study<double> s = study_of(50);
  s.evaluate = [](std::size_t i) -> double {
    if (i == 17) throw std::runtime_error("point 17 failed");
    return work(i);
  };
  std::vector<std::optional<double>> stored;
  EngineOptions o;
  o.jobs = 2;
  EXPECT_THROW(run_study(s, stored, o), std::runtime_error);
}

TEST(Binding, UnknownNameFailsAtBindingTimeListingTheAllowedNames) {
  try {
    Binding b({"k_x", "k_y"}, "space.yaml");
    FAIL() << "k_y was bound";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "space.yaml");
    EXPECT_EQ(e.key(), "k_y");
    for (const char* n : {"k_x", "Gamma2", "x_g", "W", "duration_s", "damping_linear.N_r_Nms"})
      EXPECT_NE(e.problem().find(n), std::string::npos) << n << ": " << e.problem();
  }
  EXPECT_THROW(Binding({"k_x", "k_x"}, "space.yaml"), InputError);
  EXPECT_THROW(Binding({"inertia.J_x_kg_m2"}, "--param"), InputError);  // roll: not modelled
}

TEST(Binding, ApplySetsEachKindOnTheRightPartAndLeavesTheBaseAlone) {
  const RunSpec base = test::setup("qv-linear.yaml");
  const Binding b(
      {"k_psi", "Gamma3", "z_g", "mass_kg", "disturbance_scale", "initial_z_m", "duration_s", "W"},
      "code");
  const std::vector<double> v{0.7, 3.0, 0.2, 2500.0, 0.5, 1.0, 50.0, 0.1};
  const RunSpec r = b.apply(base, v);
  EXPECT_EQ(r.controller().gains.gains.k_psi, 0.7);
  EXPECT_EQ(r.controller().gains.gains.Gamma[2], 3.0);
  EXPECT_EQ(r.vehicle().z_g_m(), 0.2);
  EXPECT_EQ(r.vehicle().params().mass_kg, 2500.0);
  EXPECT_EQ(r.scenario().disturbance.scale, 0.5);
  EXPECT_EQ(r.scenario().initial_pose[2], base.scenario().initial_pose[2] + 1.0);
  EXPECT_EQ(r.scenario().duration_s, 50.0);
  EXPECT_EQ(r.controller().nominal.error_W, 0.1);
  EXPECT_EQ(b.values(r)[0], 0.7);
  EXPECT_NE(base.controller().gains.gains.k_psi, 0.7);
  EXPECT_NE(base.vehicle().params().mass_kg, 2500.0);
  // The runs differ: the binding reaches the simulator.
  EXPECT_NE(run(base).indices.rms_e_L, run(r).indices.rms_e_L);
}

TEST(Binding, ValuesAreCheckedAgainstTheParameterRange) {
  const Binding b({"k_x", "Gamma1", "x_g"}, "--param");
  EXPECT_THROW(b.check_value(0, 0.0, "--param"), InputError);  // gains other than Γ: > 0
  EXPECT_NO_THROW(b.check_value(1, 0.0, "--param"));           // Γ ≥ 0
  EXPECT_THROW(b.check_value(0, std::nan(""), "--param"), InputError);
  EXPECT_THROW(b.check_value(2, 51.0, "--param"), InputError);
  // An infeasible point (CG outside the hull) fails when applied, naming the source.
  const RunSpec base = test::setup("qv-linear.yaml");
  const std::vector<double> v{0.2, 0.0, 1.0};  // |x_g| > L/2 = 0.875 m
  try {
    b.apply(base, v, "grid point");
    FAIL() << "CG outside the hull accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "grid point");
    EXPECT_EQ(e.key(), "centre_of_gravity.x_g_m");
  }
}

}  // namespace
}  // namespace auvdx
