// The run result codec (encode_run_result/decode_run_result, reproduce.hpp): the record in
// which reproduce's runs are stored and move between MPI processes decodes to the same run,
// bit for bit, and a record edited, cut or longer than its bound is refused.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/reproduce.hpp"
#include "auvdx/studies/store.hpp"

namespace {

using namespace auvdx::studies;

// The runs are stored and move between processes (MPI) as encode_run_result records: every
// field comes back bit for bit, the time series included, also for values a decimal format
// would not keep.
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
  r.timeseries[11].eta(2) = -0.0;
  r.timeseries[12].kinetic_energy = std::numeric_limits<double>::infinity();
  const auvdx::RunSpec spec = auvdx::make_run(sf);
  const std::string bytes = encode_run_result(r);
  EXPECT_EQ(bytes.find('\n'), std::string::npos);  // one line, as the store and MPI hold it
  EXPECT_LE(bytes.size(), run_record_bytes(spec));
  const auvdx::RunResult d = decode_run_result(bytes, run_record_bytes(spec));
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

TEST(Reproduce, RunRecordsEditedCutOrBeyondTheirBoundAreRefused) {
  auvdx::ScenarioFile sf =
      auvdx::load_scenario(std::string(AUVDX_DATA_DIR) + "/scenarios/qv-linear.yaml");
  sf.scenario.duration_s = 5;
  const auvdx::RunResult r = auvdx::run(auvdx::make_run(sf), true);
  const std::string text = encode_run_result(r);
  const std::size_t bound = run_record_bytes(auvdx::make_run(sf));
  auto key_of = [&](const std::string& t, std::size_t max_bytes) -> std::string {
    try {
      decode_run_result(t, max_bytes);
    } catch (const auvdx::InputError& e) {
      EXPECT_EQ(e.file(), "store record");
      return e.key();
    }
    return "";
  };
  EXPECT_EQ(key_of(text, bound), "");
  EXPECT_EQ(key_of(text, text.size() - 1), "record");  // longer than the study allows
  EXPECT_EQ(key_of(text.substr(0, text.size() / 2), bound), "record");
  std::string edited = text;
  const std::size_t at = edited.find("\"eta\":\"") + 8;
  edited[at] = edited[at] == 'A' ? 'B' : 'A';  // one bit of one sample
  EXPECT_EQ(key_of(edited, bound), "checksum");
  // Records whose checksum holds but whose fields do not agree (resealed after an edit) are
  // refused by their counts and flags, never read past their end.
  auto resealed = [&](const char* key, const nlohmann::json& v) {
    nlohmann::json j = nlohmann::json::parse(text);
    j.erase("checksum");
    j[key] = v;
    char sum[20];
    std::snprintf(sum, sizeof sum, "%016llx",
                  static_cast<unsigned long long>(
                      fnv1a64(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace))));
    j["checksum"] = sum;
    return j.dump();
  };
  EXPECT_EQ(key_of(resealed("series", r.timeseries.size() + 1), bound), "t");
  EXPECT_EQ(key_of(resealed("series", 1LL << 40), bound), "series");
  EXPECT_EQ(key_of(resealed("series", -1), bound), "series");
  EXPECT_EQ(key_of(resealed("diverged", "2"), bound), "diverged");
  EXPECT_EQ(key_of(resealed("saturated", "1"), bound), "saturated");
  EXPECT_EQ(key_of(resealed("eta", "!"), bound), "eta");
  auvdx::RunResult no_series = r;
  no_series.timeseries.clear();
  EXPECT_TRUE(decode_run_result(encode_run_result(no_series), bound).timeseries.empty());
}

}  // namespace
