// The run result codec (encode_run_result/decode_run_result, reproduce.hpp): the bytes in
// which reproduce's runs move between MPI processes decode to the same run, bit for bit.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/reproduce.hpp"

namespace {

using namespace auvdx::studies;

// The runs move between processes (MPI) as encode_run_result bytes: every field comes back
// bit for bit, the time series included, also for values a decimal format would not keep.
TEST(Reproduce, RunResultBytesRoundTripBitForBit) {
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  auvdx::ScenarioFile sf =
      auvdx::load_scenario(std::string(AUVDX_DATA_DIR) + "/scenarios/qv-complex-1.yaml");
  sf.scenario.duration_s = 20;
  auvdx::RunResult r = auvdx::run(auvdx::make_run(sf), true);
  ASSERT_GT(r.timeseries.size(), 100u);
  r.status.diverged = true;
  r.status.diverged_at_s = 0.1 + 0.2;
  r.status.reason = std::string("non-finite state \0 ψ", 21);
  r.indices.settling_s[1].reset();
  r.indices.settling_s[2] = -0.0;
  r.indices.miae[3] = std::numeric_limits<double>::denorm_min();
  r.indices.peak[4] = -std::numeric_limits<double>::infinity();
  r.timeseries[7].tau[1] = std::nan("0x5a5");  // a NaN payload
  r.timeseries[9].saturated = {true, false, true};
  const std::string bytes = encode_run_result(r);
  const auvdx::RunResult d = decode_run_result(bytes);
  EXPECT_EQ(encode_run_result(d), bytes);
  EXPECT_EQ(d.status.diverged, true);
  EXPECT_EQ(bits(d.status.diverged_at_s), bits(0.1 + 0.2));
  EXPECT_EQ(d.status.reason, r.status.reason);
  EXPECT_EQ(d.status.steps, r.status.steps);
  EXPECT_FALSE(d.indices.settling_s[1].has_value());
  ASSERT_TRUE(d.indices.settling_s[2].has_value());
  EXPECT_TRUE(std::signbit(*d.indices.settling_s[2]));
  EXPECT_EQ(bits(d.indices.miae[3]), bits(r.indices.miae[3]));
  EXPECT_EQ(d.indices.peak[4], r.indices.peak[4]);
  EXPECT_EQ(d.indices.samples, r.indices.samples);
  for (const auto& [name, v] : r.indices.named())
    EXPECT_EQ(bits(d.indices.get(name)), bits(v)) << name;
  ASSERT_EQ(d.timeseries.size(), r.timeseries.size());
  for (std::size_t k = 0; k < r.timeseries.size(); ++k) {
    const auto &a = r.timeseries[k], &b = d.timeseries[k];
    ASSERT_EQ(bits(a.t), bits(b.t)) << k;
    for (int i = 0; i < 5; ++i) {
      ASSERT_EQ(bits(a.eta(i)), bits(b.eta(i))) << k;
      ASSERT_EQ(bits(a.nu(i)), bits(b.nu(i))) << k;
      ASSERT_EQ(bits(a.zeta(i)), bits(b.zeta(i))) << k;
      ASSERT_EQ(bits(a.error[i]), bits(b.error[i])) << k;
    }
    for (int i = 0; i < 3; ++i) {
      ASSERT_EQ(bits(a.mu[i]), bits(b.mu[i])) << k;
      ASSERT_EQ(bits(a.tau_cmd[i]), bits(b.tau_cmd[i])) << k;
      ASSERT_EQ(bits(a.tau[i]), bits(b.tau[i])) << k;
      ASSERT_EQ(bits(a.S[i]), bits(b.S[i])) << k;
      ASSERT_EQ(bits(a.f_hat[i]), bits(b.f_hat[i])) << k;
      ASSERT_EQ(bits(a.int_e[i]), bits(b.int_e[i])) << k;
      ASSERT_EQ(a.saturated[i], b.saturated[i]) << k;
      ASSERT_EQ(bits(a.p_d(i)), bits(b.p_d(i))) << k;
    }
    ASSERT_EQ(bits(a.kinetic_energy), bits(b.kinetic_energy)) << k;
    ASSERT_EQ(bits(a.theta_d), bits(b.theta_d)) << k;
    ASSERT_EQ(bits(a.psi_d), bits(b.psi_d)) << k;
  }
}

}  // namespace
