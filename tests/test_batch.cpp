// Batched runs (batch.hpp): every lane computes exactly what a single run computes, whatever
// else is in its batch (other parameter values, lanes that diverge, padding), each lane keeps
// its own status, and runs of different structure are grouped or run alone.
#include <gtest/gtest.h>

#include <cstdio>

#include "auvdx/core/batch.hpp"
#include "test_support.hpp"

namespace auvdx {
namespace {

RunSpec with_gain(const RunSpec& r, double k_x_factor, double gamma1) {
  ControllerConfig c = r.controller();
  c.gains.gains.k_x *= k_x_factor;
  c.gains.gains.Gamma[0] = gamma1;
  return r.with_controller(std::move(c));
}

RunSpec with_W(const RunSpec& r, double W) {
  ControllerConfig c = r.controller();
  c.nominal.error_W = W;
  return r.with_controller(std::move(c));
}

RunSpec shortened(const RunSpec& r, double seconds) {
  return test::edit_scenario(r, [&](Scenario& s) { s.duration_s = seconds; });
}

/// A run that diverges early: it starts 150 m from the reference (beyond the 100-m bound).
RunSpec diverging(const RunSpec& r) {
  return test::edit_scenario(r, [](Scenario& s) { s.initial_pose[1] = 150.0; });
}

/// Runs that differ in every kind of data a lane may carry.
std::vector<RunSpec> varied(const RunSpec& base) {
  std::vector<RunSpec> v;
  v.push_back(base);
  v.push_back(with_gain(base, 1.5, 2.0));
  v.push_back(base.with_vehicle(base.vehicle().with_cg(0.05, 0.1, "test")));
  v.push_back(with_W(base, 0.05));
  v.push_back(test::edit_scenario(base, [](Scenario& s) { s.disturbance.scale = 1.7; }));
  v.push_back(test::edit_scenario(base, [](Scenario& s) {
    s.initial_pose[1] = 0.5;
    s.initial_pose[4] = 0.2;
  }));
  v.push_back(with_gain(base, 0.7, 0.0));
  VehicleParams p = base.vehicle().params();
  p.X_u *= 1.3;
  p.M_qq *= 0.8;
  v.push_back(base.with_vehicle(Vehicle(p, "test", base.vehicle().limits_enforced())));
  v.push_back(base.with_vehicle(base.vehicle().with_cg(-0.03, 0.02, "test")));
  return v;
}

/// Same status and the same indices, bit for bit.
void expect_same(const RunResult& a, const RunResult& b, const std::string& what) {
  EXPECT_EQ(a.status.diverged, b.status.diverged) << what;
  EXPECT_EQ(a.status.diverged_at_s, b.status.diverged_at_s) << what;
  EXPECT_EQ(a.status.reason, b.status.reason) << what;
  EXPECT_EQ(a.status.steps, b.status.steps) << what;
  EXPECT_EQ(a.status.end_time_s, b.status.end_time_s) << what;
  EXPECT_EQ(a.indices.samples, b.indices.samples) << what;
  const auto na = a.indices.named(), nb = b.indices.named();
  ASSERT_EQ(na.size(), nb.size());
  for (std::size_t i = 0; i < na.size(); ++i) {
    EXPECT_EQ(na[i].second, nb[i].second) << what << ": " << na[i].first;
  }
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.indices.settling_s[i], b.indices.settling_s[i]) << what;
}

TEST(Batch, LanesAreWholeSimdRegisters) {
  EXPECT_GE(batch_lanes(), 2);
  const std::vector<BatchIsa> isas = batch_isas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), BatchIsa::kSse2);  // every x86-64 has it
  EXPECT_EQ(isas.back(), best_batch_isa());
  for (BatchIsa isa : isas) {
    EXPECT_EQ(batch_lanes() % batch_register_width(isa), 0) << to_string(isa);
  }
  EXPECT_EQ(batch_register_width(BatchIsa::kSse2), 2);
  EXPECT_EQ(batch_register_width(), batch_register_width(best_batch_isa()));
  std::printf("instruction sets here: %s\n",
              [&] {
                std::string v;
                for (BatchIsa isa : isas) v += std::string(v.empty() ? "" : ", ") + to_string(isa);
                return v;
              }()
                  .c_str());
}

TEST(Batch, EveryLaneEqualsItsScalarRun) {
  // QV complex with the limits on (it saturates) and off, CL linear: each lane of a batch
  // gives exactly the single run's status and indices.
  for (const RunSpec& base :
       {shortened(test::setup("qv-complex-1.yaml"), 120.0),
        shortened(test::without_limits(test::setup("qv-complex-1.yaml")), 120.0),
        shortened(test::setup("cl-linear.yaml"), 80.0)}) {
    const std::vector<RunSpec> runs = varied(base);
    std::vector<RunResult> single;
    for (const RunSpec& r : runs) single.push_back(run(r));
    // On every instruction set of this processor (SSE2 always): the same bits.
    for (BatchIsa isa : batch_isas()) {
      const std::vector<RunResult> batched = run_batch(runs, isa);
      ASSERT_EQ(batched.size(), runs.size());
      for (std::size_t i = 0; i < runs.size(); ++i) {
        const std::string what = base.name() + " run " + std::to_string(i) + " " + to_string(isa);
        EXPECT_FALSE(batched[i].status.diverged) << what;
        expect_same(batched[i], single[i], what);
      }
    }
  }
}

TEST(Batch, RunsLongerThanTheSharedInputsEqualTheirScalarRuns) {
  // The batches of one call share their time-only inputs up to about 36 000 steps (32 MiB,
  // core/src/input_tape.hpp); a 2000-s run at Δt = 0.05 s (40 000 steps) goes on past them
  // from the evaluator's state there, in the first batch and in the second, which reads the
  // shared inputs back: still the single run's bits.
  const RunSpec base = test::edit_scenario(test::without_limits(test::setup("qv-complex-1.yaml")),
                                           [](Scenario& s) { s.duration_s = 2000.0; });
  ASSERT_GT(base.scenario().sample_count(), 36'200);
  const std::vector<RunSpec> runs = varied(base);
  ASSERT_GT(runs.size(), static_cast<std::size_t>(batch_lanes()));  // two batches
  const std::vector<RunResult> batched = run_batch(runs);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_GT(batched[i].status.steps, 36'200) << i;
    expect_same(batched[i], run(runs[i]), "2000-s run " + std::to_string(i));
  }
}

TEST(Batch, ALaneDoesNotDependOnItsBatch) {
  const RunSpec base = shortened(test::setup("qv-complex-2.yaml"), 60.0);
  const RunSpec point = with_gain(base, 1.2, 1.5);
  const RunResult alone = run_batch(std::vector<RunSpec>{point}).front();
  // In a full batch at every position, among other parameter values.
  std::vector<RunSpec> others = varied(base);
  others.resize(static_cast<std::size_t>(batch_lanes()) - 1, base);
  for (int pos : {0, batch_lanes() / 2 - 1, batch_lanes() - 1}) {  // first, middle, last lane
    std::vector<RunSpec> runs = others;
    runs.insert(runs.begin() + pos, point);
    expect_same(run_batch(runs)[static_cast<std::size_t>(pos)], alone,
                "position " + std::to_string(pos));
  }
  // With every other lane diverging at the first sample (and after padding).
  std::vector<RunSpec> runs(static_cast<std::size_t>(batch_lanes()) - 1, diverging(base));
  runs.push_back(point);
  const std::vector<RunResult> r = run_batch(runs);
  expect_same(r.back(), alone, "among diverging lanes");
  runs.erase(runs.begin() + 2, runs.end());
  runs.push_back(point);
  expect_same(run_batch(runs).back(), alone, "padded batch");
}

TEST(Batch, EachLaneHasItsOwnStatus) {
  const RunSpec base = shortened(test::setup("qv-complex-1.yaml"), 60.0);
  // Lanes that diverge at different times, for different reasons, beside lanes that finish.
  ControllerConfig wild = base.controller();
  wild.gains.gains.beta = {kBetaMin, kBetaMin, kBetaMin};
  wild.gains.gains.Gamma = {1e6, 1e6, 1e6};
  const std::vector<RunSpec> runs{
      base,
      diverging(base),
      base.with_controller(wild),
      with_gain(base, 2.0, 1.0),
      test::edit_scenario(base, [](Scenario& s) { s.divergence.max_speed_m_s = 0.3; }),
      with_W(base, 0.4)};
  const std::vector<RunResult> batched = run_batch(runs);
  int diverged = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunResult single = run(runs[i]);
    expect_same(batched[i], single, "run " + std::to_string(i));
    diverged += batched[i].status.diverged ? 1 : 0;
  }
  EXPECT_TRUE(batched[1].status.diverged);
  EXPECT_NE(batched[1].status.reason.find("position error"), std::string::npos)
      << batched[1].status.reason;
  EXPECT_FALSE(batched[0].status.diverged);
  EXPECT_EQ(batched[0].status.steps, 1200);
  EXPECT_FALSE(batched[3].status.diverged);
  EXPECT_GE(diverged, 2);
  EXPECT_LT(diverged, static_cast<int>(runs.size()));
}

TEST(Batch, ConsecutiveBatchesOfOneCallAreIndependent) {
  // Three batches of one structure in one call (they share the buffers of the error series):
  // the second batch's lanes end early at different samples, the third is a padded one; each
  // run still gives exactly its single run.
  const RunSpec base = shortened(test::setup("qv-complex-1.yaml"), 40.0);
  std::vector<RunSpec> runs = varied(base);
  runs.resize(static_cast<std::size_t>(batch_lanes()), base);
  for (int j = 0; j < batch_lanes(); ++j) {
    runs.push_back(j % 2 == 0 ? diverging(base) : test::edit_scenario(base, [j](Scenario& s) {
      s.divergence.max_speed_m_s = 0.2 + 0.05 * j;
    }));
  }
  runs.push_back(with_gain(base, 1.1, 0.5));
  runs.push_back(with_W(base, 0.1));
  const std::vector<RunResult> batched = run_batch(runs);
  ASSERT_EQ(batched.size(), runs.size());
  int diverged = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    expect_same(batched[i], run(runs[i]), "run " + std::to_string(i));
    diverged += batched[i].status.diverged ? 1 : 0;
  }
  EXPECT_GE(diverged, batch_lanes() / 2);
}

TEST(Batch, RunsOfDifferentStructureAreGroupedOrRunAlone) {
  const RunSpec qv = shortened(test::setup("qv-linear.yaml"), 40.0);
  const RunSpec cl = shortened(test::setup("cl-complex-1.yaml"), 40.0);
  const RunSpec open = shortened(test::setup("ropos-open-loop.yaml"), 40.0);
  EXPECT_TRUE(batch_compatible(qv, with_gain(qv, 2.0, 1.0)));
  EXPECT_TRUE(batch_compatible(qv, qv.with_vehicle(qv.vehicle().with_cg(0.02, 0.05, "test"))));
  EXPECT_FALSE(batch_compatible(qv, cl));
  EXPECT_FALSE(batch_compatible(open, open));
  EXPECT_FALSE(batch_compatible(qv, shortened(qv, 30.0)));
  EXPECT_FALSE(batch_compatible(qv, test::without_limits(qv)));
  EXPECT_FALSE(batch_compatible(
      qv, test::edit_scenario(qv, [](Scenario& s) { s.trajectory.axis[0].polynomial[1] = 0.9; })));
  EXPECT_TRUE(batch_compatible(
      qv, test::edit_scenario(qv, [](Scenario& s) { s.disturbance.scale = 0.5; })));
  // Interleaved: each result lands at its own index.
  const std::vector<RunSpec> runs{qv,
                                  cl,
                                  open,
                                  with_gain(qv, 1.3, 1.0),
                                  with_gain(cl, 0.8, 1.0),
                                  shortened(qv, 30.0),
                                  with_gain(qv, 0.9, 0.5)};
  const std::vector<RunResult> batched = run_batch(runs);
  ASSERT_EQ(batched.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    expect_same(batched[i], run(runs[i]), "run " + std::to_string(i));
  }
  EXPECT_TRUE(run_batch(std::span<const RunSpec>{}).empty());
}

}  // namespace
}  // namespace auvdx
