// The study shape (study.hpp): the one result record and its codec, the shared point
// evaluator, the runner without a store, and studies called from code returning the numbers
// their files hold.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/sensitivity.hpp"
#include "auvdx/studies/study.hpp"
#include "auvdx/studies/sweep.hpp"
#include "store_test_support.hpp"
#include "test_support.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::studies;
using namespace auvdx::test;
using store_test::Proc;
using store_test::run_shell;
using store_test::TempDir;
namespace fs = std::filesystem;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

std::string input_error_key(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.key();
  }
  return "";
}

RunOutcome awkward_outcome() {
  RunOutcome r;
  r.status = RunStatus::kDiverged;
  r.diverged_at_s = 12.345678901234567;
  r.reason = "‖e_L‖ > 100 m \"quoted\"\n";
  r.indices.assign(Indices::names().size(), 0.1);
  r.indices[0] = std::numeric_limits<double>::quiet_NaN();
  r.indices[1] = std::numeric_limits<double>::infinity();
  r.indices[2] = -std::numeric_limits<double>::infinity();
  r.indices[3] = -0.0;
  r.indices[4] = std::numeric_limits<double>::denorm_min();
  r.indices[5] = 1.0 / 3.0;
  r.indices[6] = -1e308;
  RetuneOutcome t;
  t.gains = std::vector<double>(kGainInfo.size(), 0.7);
  t.start_cost = std::numeric_limits<double>::quiet_NaN();
  t.final_cost = 2.5e-17;
  t.evaluations = 41;
  t.termination = "evaluation budget reached";
  r.retune = t;
  return r;
}

TEST(StudyRecord, EveryNumberRoundTripsBitForBit) {
  const RunOutcome r = awkward_outcome();
  const RunOutcome back = decode_outcome(encode_outcome(r));
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.reason, r.reason);
  EXPECT_TRUE(same_bits(back.diverged_at_s, r.diverged_at_s));
  ASSERT_EQ(back.indices.size(), r.indices.size());
  for (std::size_t i = 0; i < r.indices.size(); ++i) {
    if (std::isnan(r.indices[i])) {
      EXPECT_TRUE(std::isnan(back.indices[i])) << i;
    } else {
      EXPECT_TRUE(same_bits(back.indices[i], r.indices[i])) << i << ": " << back.indices[i];
    }
  }
  ASSERT_TRUE(back.retune.has_value());
  EXPECT_EQ(back.retune->gains, r.retune->gains);
  EXPECT_TRUE(std::isnan(back.retune->start_cost));
  EXPECT_TRUE(same_bits(back.retune->final_cost, r.retune->final_cost));
  EXPECT_EQ(back.retune->evaluations, 41);
  EXPECT_EQ(back.retune->termination, r.retune->termination);
  // One line: the store's record column and an MPI message hold it as is.
  EXPECT_EQ(encode_outcome(r).find('\n'), std::string::npos);
  // An infeasible point carries no indices.
  RunOutcome inf;
  inf.status = RunStatus::kInfeasible;
  inf.reason = "M: not positive definite";
  const RunOutcome inf_back = decode_outcome(encode_outcome(inf));
  EXPECT_EQ(inf_back.status, RunStatus::kInfeasible);
  EXPECT_TRUE(inf_back.indices.empty());
  EXPECT_FALSE(inf_back.retune.has_value());
}

TEST(StudyRecord, EditedForeignAndMalformedRecordsAreRefused) {
  RunOutcome r;
  r.indices.assign(Indices::names().size(), 0.25);
  const std::string text = encode_outcome(r);
  // A value edited by hand: the checksum no longer holds.
  std::string edited = text;
  edited.replace(edited.find("0.25"), 4, "0.26");
  EXPECT_EQ(input_error_key([&] { decode_outcome(edited); }), "checksum");
  // Another version of the record, with a checksum that holds.
  RecordWriter w;
  w.text("status", "ok").number("diverged_at_s", 0).text("reason", "");
  w.numbers("indices", r.indices);
  nlohmann::json j = nlohmann::json::parse(w.str());
  j.erase("checksum");
  j["v"] = RecordWriter::kVersion + 1;
  char sum[20];
  std::snprintf(sum, sizeof sum, "%016llx",
                static_cast<unsigned long long>(
                    fnv1a64(j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace))));
  j["checksum"] = sum;
  EXPECT_EQ(input_error_key([&] { decode_outcome(j.dump()); }), "v");
  // One index too few for a run that is not infeasible.
  RecordWriter few;
  std::vector<double> short_list(Indices::names().size() - 1, 0.25);
  few.text("status", "ok")
      .number("diverged_at_s", 0)
      .text("reason", "")
      .numbers("indices", short_list);
  EXPECT_EQ(input_error_key([&] { decode_outcome(few.str()); }), "indices");
  for (const std::string& bad :
       {std::string(), std::string("{"), std::string("null"), std::string("[1]"),
        std::string(100000, '['), text.substr(0, text.size() / 2), std::string("\xff\xfe")})
    EXPECT_THROW(decode_outcome(bad), InputError) << bad.substr(0, 30);
}

// Long series go into a record as bit patterns (RecordWriter::doubles): every value comes
// back as it was, and only the one text the writer produces for that count is accepted.
TEST(StudyRecord, DoublesKeepEveryBitPatternAndRefuseAnyOtherText) {
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<double> v = {0.1 + 0.2,
                                 -0.0,
                                 0.0,
                                 inf,
                                 -inf,
                                 std::nan("0x5a5"),
                                 -std::numeric_limits<double>::quiet_NaN(),
                                 std::numeric_limits<double>::denorm_min(),
                                 -1e308,
                                 1.0 / 3.0};
  for (std::size_t n = 0; n <= v.size(); ++n) {  // every length: each padding of base64
    const std::vector<double> part(v.begin(), v.begin() + static_cast<long>(n));
    const RecordReader j(RecordWriter().doubles("x", part).str());
    const std::vector<double> back = j.doubles("x", n);
    ASSERT_EQ(back.size(), n);
    for (std::size_t i = 0; i < n; ++i) EXPECT_TRUE(same_bits(back[i], part[i])) << n << " " << i;
    if (n > 0) {
      EXPECT_EQ(input_error_key([&] { j.doubles("x", n - 1); }), "x");
    }
    EXPECT_EQ(input_error_key([&] { j.doubles("x", n + 1); }), "x");
  }
  // Two numbers: 16 bytes, 24 characters, the last two '='.
  const std::string good =
      nlohmann::json::parse(RecordWriter().doubles("x", {1.0, 2.0}).str())["x"];
  ASSERT_EQ(good.size(), 24u);
  EXPECT_EQ(good.substr(22), "==");
  auto read = [](const std::string& x) {
    return RecordReader(RecordWriter().text("x", x).str()).doubles("x", 2);
  };
  EXPECT_EQ(read(good), (std::vector<double>{1.0, 2.0}));
  for (std::string bad : {good.substr(0, 22) + "A=", good.substr(0, 21) + "*==", good.substr(1),
                          good + "AAAA", good.substr(0, 20) + "====", std::string(24, '=')}) {
    EXPECT_EQ(input_error_key([&] { read(bad); }), "x") << bad;
  }
  // A bit left over in the last character (not what the writer produces) is refused too.
  std::string extra = good;
  extra[21] = extra[21] == 'A' ? 'B' : 'A';
  EXPECT_EQ(input_error_key([&] { read(extra); }), "x") << extra;
}

TEST(PointStudy, BatchesGiveEachPointsOwnRunAndInfeasiblePointsSayWhy) {
  const RunSpec base = setup_for("qv-linear.yaml", 20.0);
  const std::vector<double> xg{-0.1, 0.0, 0.1, 5.0, 0.05};  // 5 m: outside the hull
  const Binding b({"x_g"}, "test");
  const Study<RunOutcome> st = point_study(xg.size(), [&](std::size_t p) {
    return b.apply(base, std::vector<double>{xg[p]}, "test point");
  });
  std::vector<std::size_t> all{0, 1, 2, 3, 4};
  std::vector<RunOutcome> batched(all.size());
  st.evaluate_batch(all, batched);
  for (std::size_t p = 0; p < xg.size(); ++p) {
    const RunOutcome one = st.evaluate(p);
    EXPECT_EQ(one.status, batched[p].status) << p;
    ASSERT_EQ(one.indices.size(), batched[p].indices.size()) << p;
    for (std::size_t i = 0; i < one.indices.size(); ++i)
      EXPECT_TRUE(same_bits(one.indices[i], batched[p].indices[i]) ||
                  (std::isnan(one.indices[i]) && std::isnan(batched[p].indices[i])))
          << p << " " << Indices::names()[i];
    if (p != 3) {
      const RunOutcome direct = outcome_of(run(b.apply(base, std::vector<double>{xg[p]}, "t")));
      EXPECT_EQ(direct.indices, one.indices) << p;
    }
  }
  EXPECT_EQ(batched[3].status, RunStatus::kInfeasible);
  EXPECT_TRUE(batched[3].indices.empty());
  EXPECT_NE(batched[3].reason.find("x_g"), std::string::npos) << batched[3].reason;
  // The CG changes the run: the points are not one run repeated.
  EXPECT_NE(batched[0].indices, batched[2].indices);
}

/// sobol.csv as (controller, index, factor) → the six numbers S1, lo, hi, ST, lo, hi as text.
std::map<std::string, std::vector<std::string>> read_sobol_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "controller,index,factor,S1,S1_lo,S1_hi,ST,ST_lo,ST_hi");
  std::map<std::string, std::vector<std::string>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    EXPECT_EQ(f.size(), 9u) << line;
    out[f[0] + "/" + f[1] + "/" + f[2]] = {f.begin() + 3, f.end()};
  }
  return out;
}

TEST(StudiesFromCode, SobolWithoutADirectoryReturnsTheCommandsEstimates) {
  TempDir tmp;
  const std::string out = tmp / "sobol";
  const Proc p = run_shell({AUVDX_BIN, "sensitivity", "--method", "sobol", "--scenario",
                            data("scenarios/qv-linear.yaml"), "--duration", "20", "--uncertainty",
                            data("uncertainty/groups-6.yaml"), "--samples", "16", "--jobs", "2",
                            "--out", out});
  ASSERT_EQ(p.exit_code, 0) << p.output;
  const auto files = read_sobol_csv(out + "/sobol.csv");

  SensitivityConfig cfg;
  cfg.method = SensMethod::kSobol;
  cfg.scenario_file = data("scenarios/qv-linear.yaml");
  cfg.run_params.add("--duration", "duration_s", 20.0);
  cfg.uncertainty_file = data("uncertainty/groups-6.yaml");
  cfg.samples = 16;
  ExecutionOptions exec;  // no store directory: nothing is read or written
  exec.jobs = 1;
  exec.show_progress = false;
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp / "");
  const SensitivityResult r = run_sensitivity(cfg, exec);
  fs::current_path(cwd);
  ASSERT_TRUE(r.complete);
  EXPECT_TRUE(r.files.empty());
  EXPECT_EQ(std::distance(fs::directory_iterator(tmp / ""), fs::directory_iterator()), 1)
      << "only the command's directory";
  ASSERT_EQ(r.sobol.size(), 2u);  // qv, cl × RMS_e_L
  EXPECT_EQ(r.points.size(), 2u * 16u * (r.factors.size() + 2));
  std::size_t compared = 0;
  for (const SobolResult& s : r.sobol) {
    ASSERT_EQ(s.indices.first.size(), r.factors.size());
    ASSERT_EQ(s.convergence.size(), 4u);  // N/8, N/4, N/2, N
    EXPECT_EQ(s.convergence.back().first, 16u);
    for (std::size_t i = 0; i < r.factors.size(); ++i) {
      const auto it = files.find(s.controller + "/" + s.index + "/" + r.factors[i]);
      ASSERT_NE(it, files.end()) << s.controller << " " << r.factors[i];
      const tuning::Estimate& s1 = s.indices.first[i];
      const tuning::Estimate& st = s.indices.total[i];
      const std::vector<std::string> mine{fmt_exact(s1.value), fmt_exact(s1.lo), fmt_exact(s1.hi),
                                          fmt_exact(st.value), fmt_exact(st.lo), fmt_exact(st.hi)};
      EXPECT_EQ(mine, it->second) << s.controller << " " << r.factors[i];
      ++compared;
    }
  }
  EXPECT_EQ(compared, files.size());
}

TEST(StudiesFromCode, SweepAndMonteCarloWithoutADirectoryReturnTheirNumbers) {
  TempDir tmp;
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp / "");
  SweepConfig cfg;
  cfg.scenario_file = data("scenarios/qv-linear.yaml");
  cfg.axes = {make_cg_axis("x_g", "-0.1:0.1:3"), make_cg_axis("z_g", "0:0.3:2"),
              parse_param_axis("duration_s=20")};
  cfg.requirements = parse_requirements({"RMS_e_L<=1.0"}, "code", "requirements");
  ExecutionOptions exec;
  exec.show_progress = false;
  const SweepResult sw = run_sweep(cfg, exec);
  ASSERT_TRUE(sw.complete());
  EXPECT_EQ(sw.rows.size(), 12u);
  ASSERT_EQ(sw.envelopes.size(), 2u);
  const std::vector<std::string> names = Indices::names();
  const std::size_t pos =
      static_cast<std::size_t>(std::find(names.begin(), names.end(), "RMS_e_L") - names.begin());
  for (std::size_t c = 0; c < 2; ++c) {
    std::size_t inside = 0;
    for (std::size_t p = 0; p < 6; ++p) {
      const RunOutcome& row = sw.rows[p * 2 + c];
      const bool meets = row.status == RunStatus::kOk && row.indices[pos] <= 1.0;
      EXPECT_EQ(sw.envelopes[c].inside[p] != 0, meets) << c << " " << p;
      inside += meets ? 1 : 0;
    }
    EXPECT_EQ(sw.envelopes[c].count, inside);
  }

  std::vector<MonteCarloCase> cases{{"qv", setup_for("qv-linear.yaml", 20.0)}};
  const MonteCarloInputs in = make_montecarlo_inputs(
      cases, tuning::load_uncertainty(data("uncertainty/coefficients-20pct.yaml")));
  MonteCarloSettings s;
  s.samples = 8;
  const MonteCarloResult mc = run_montecarlo(in, s, exec);
  ASSERT_TRUE(mc.outcome.complete);
  const MonteCarloSummary sum = summarize_montecarlo(in, s, mc);
  ASSERT_EQ(sum.cases.size(), 1u);
  EXPECT_EQ(sum.cases[0].ok + sum.cases[0].diverged + sum.cases[0].infeasible, 8u);
  fs::current_path(cwd);
  EXPECT_TRUE(fs::is_empty(tmp / "")) << "a study with no store directory writes nothing";
}

}  // namespace
