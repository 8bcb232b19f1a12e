// Requirements through the auvdx command: `--require` is read by one parser in every command
// that takes it (the same error for the same bad text), several must all hold (the sweep's
// envelope is the intersection of each one's, recomputed from sweep.csv), a scenario's
// `requirements:` apply when the command line gives none, and the deprecated `--threshold`
// prints what to write instead and gives the outputs of that `--require`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::test;
using nlohmann::json;

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// A 3 × 2 sweep of 8 s runs on the linear trajectory, writing into `out`.
std::vector<std::string> sweep(const std::string& scenario, const std::string& out) {
  return {"sweep", "--scenario",   scenario, "--xg", "-0.2:0.2:3", "--zg", "0:0.3:2",
          "--set", "duration_s=8", "--jobs", "2",    "--out",      out};
}

std::size_t column(const std::vector<std::string>& header, const std::string& name) {
  for (std::size_t k = 0; k < header.size(); ++k)
    if (header[k] == name) return k;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(CliRequire, OneParserAndOneMessageInEveryCommand) {
  const std::string sc = data("scenarios/qv-linear.yaml");
  const std::string out = fresh_path("require-bad");
  const std::vector<std::vector<std::string>> commands{
      sweep(sc, out),
      {"montecarlo", "--scenario", sc, "--uncertainty", data("uncertainty/coefficients-20pct.yaml"),
       "--samples", "4", "--set", "duration_s=5", "--out", out},
      {"tune", "--scenario", sc, "--space", data("spaces/gains-qv-robust-cvar.yaml"), "--budget",
       "2", "--duration", "5", "--mc-samples", "4", "--out", out},
  };
  std::string unknown_msg;  // the words for RMS_e_X<=1
  for (const char* bad : {"RMS_e_X<=1", "RMS_e_L=1", "RMS_e_L<=abc"}) {
    std::string first;
    for (const std::vector<std::string>& c : commands) {
      const CliResult r = run_auvdx(cat(c, {"--require", bad}));
      EXPECT_EQ(r.code, 2) << c[0] << " " << bad << ": " << r.out;
      EXPECT_NE(r.out.find("--require"), std::string::npos) << c[0] << ": " << r.out;
      const std::size_t at = r.out.find("--require");
      const std::string msg = at == std::string::npos ? r.out : r.out.substr(at);
      if (first.empty()) first = msg;
      EXPECT_EQ(msg, first) << c[0] << " words '" << bad << "' differently";
      EXPECT_FALSE(fs::exists(out)) << c[0] << " wrote " << out;
    }
    if (unknown_msg.empty()) unknown_msg = first;
  }
  const CliResult unknown = run_auvdx(cat(commands[0], {"--require", "RMS_e_X<=1"}));
  for (const char* name : {"RMS_e_X", "MIAE_x_e", "RMS_e_L", "peak_psi_e"})
    EXPECT_NE(unknown.out.find(name), std::string::npos) << "lists " << name << ": " << unknown.out;
  // The report reads the same grammar (its directory must exist first).
  const std::string sw = fresh_path("require-report");
  ASSERT_EQ(run_auvdx(sweep(sc, sw)).code, 0);
  const CliResult rep = run_auvdx({"report", sw, "--require", "RMS_e_X<=1"});
  EXPECT_EQ(rep.code, 2) << rep.out;
  EXPECT_NE(rep.out.find(unknown_msg), std::string::npos) << rep.out;
  fs::remove_all(sw);
}

TEST(CliRequire, SeveralRequirementsAllHoldAndTheEnvelopeIsTheirIntersection) {
  const std::string sc = data("scenarios/qv-linear.yaml");
  const std::string d = fresh_path("require-two");
  // Limits chosen between the grid's values, so that each requirement alone keeps some points
  // and drops others.
  const std::string a = "RMS_e_L<=4.2", b = "MIAC_tau_q>=300";
  const CliResult r = run_auvdx(cat(sweep(sc, d), {"--require", a, "--require", b}));
  ASSERT_EQ(r.code, 0) << r.out;
  const json sum = json::parse(read_all(d + "/summary.json"));
  EXPECT_EQ(sum["requirements"], json::array({a, b}));
  EXPECT_EQ(sum["envelope_definition"].get<std::string>().rfind(
                "points with status ok and RMS_e_L <= 4.2 and MIAC_tau_q >= 300;", 0),
            0u)
      << sum["envelope_definition"];
  const auto rows = csv_rows(d + "/sweep.csv");
  const std::size_t st = column(rows[0], "status"), ct = column(rows[0], "controller");
  const std::size_t el = column(rows[0], "RMS_e_L"), tq = column(rows[0], "MIAC_tau_q");
  std::size_t qv_a = 0, qv_b = 0, qv_both = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    if (rows[k][ct] != "qv" || rows[k][st] != "ok") continue;
    const bool ia = std::stod(rows[k][el]) <= 4.2, ib = std::stod(rows[k][tq]) >= 300;
    qv_a += ia;
    qv_b += ib;
    qv_both += ia && ib;
  }
  EXPECT_EQ(sum["controllers"]["qv"]["envelope_points"].get<std::size_t>(), qv_both);
  EXPECT_GT(qv_a, qv_both) << "the second requirement removes points the first keeps";
  EXPECT_GT(qv_b, qv_both) << "the first requirement removes points the second keeps";
  fs::remove_all(d);
}

TEST(CliRequire, TheScenariosRequirementsApplyWhenTheCommandLineGivesNone) {
  const std::string dir = fresh_path("require-scenario");
  fs::create_directories(dir);
  std::string text = read_all(data("scenarios/qv-linear.yaml"));
  const std::string root = std::string(AUVDX_DATA_DIR) + "/";
  for (std::size_t at; (at = text.find("../")) != std::string::npos;) text.replace(at, 3, root);
  const std::string sc = dir + "/scenario.yaml";
  std::ofstream(sc) << text << "requirements: ['RMS_e_L<=4.2', 'MIAC_tau_q>=300']\n";
  ASSERT_EQ(run_auvdx(sweep(sc, dir + "/file")).code, 0);
  ASSERT_EQ(run_auvdx(cat(sweep(sc, dir + "/cli"),
                          {"--require", "RMS_e_L<=4.2", "--require", "MIAC_tau_q>=300"}))
                .code,
            0);
  for (const char* f : {"summary.json", "envelope-qv.csv", "envelope-cl.csv", "sweep.csv"})
    EXPECT_EQ(read_all(dir + "/file/" + f), read_all(dir + "/cli/" + f)) << f;
  // A --require replaces the file's list (it is the whole requirement, as written).
  ASSERT_EQ(run_auvdx(cat(sweep(sc, dir + "/over"), {"--require", "RMS_e_A<=1"})).code, 0);
  EXPECT_EQ(json::parse(read_all(dir + "/over/summary.json"))["requirements"],
            json::array({"RMS_e_A<=1"}));
  // Without either, the sweep's default.
  ASSERT_EQ(run_auvdx(sweep(data("scenarios/qv-linear.yaml"), dir + "/none")).code, 0);
  EXPECT_EQ(json::parse(read_all(dir + "/none/summary.json"))["requirements"],
            json::array({"RMS_e_L<=1.5"}));
  // Monte Carlo takes the scenario's too: its failures are the draws that break them.
  const std::vector<std::string> mc{"montecarlo",
                                    "--scenario",
                                    sc,
                                    "--uncertainty",
                                    data("uncertainty/coefficients-20pct.yaml"),
                                    "--samples",
                                    "6",
                                    "--set",
                                    "duration_s=8",
                                    "--controllers",
                                    "qv",
                                    "--out",
                                    dir + "/mc"};
  ASSERT_EQ(run_auvdx(mc).code, 0);
  const json m = json::parse(read_all(dir + "/mc/summary.json"));
  EXPECT_EQ(m["settings"]["requirements"], json::array({"RMS_e_L<=4.2", "MIAC_tau_q>=300"}));
  EXPECT_EQ(m["settings"]["failure"], "diverges or has RMS_e_L > 4.2 or has MIAC_tau_q < 300");
  const auto rows = csv_rows(dir + "/mc/samples.csv");
  const std::size_t st = column(rows[0], "status"), fl = column(rows[0], "failed");
  const std::size_t el = column(rows[0], "RMS_e_L"), tq = column(rows[0], "MIAC_tau_q");
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const bool failed =
        rows[k][st] == "diverged" ||
        (rows[k][st] == "ok" && !(std::stod(rows[k][el]) <= 4.2 && std::stod(rows[k][tq]) >= 300));
    EXPECT_EQ(rows[k][fl], failed ? "1" : "0") << "sample row " << k;
  }
  fs::remove_all(dir);
}

TEST(CliRequire, DeprecatedThresholdSaysWhatToWriteAndMeansThatRequirement) {
  const std::string sc = data("scenarios/qv-linear.yaml");
  const std::string dir = fresh_path("require-old");
  const CliResult old = run_auvdx(cat(sweep(sc, dir + "/old"), {"--threshold", "RMS_e_L=4.2"}));
  ASSERT_EQ(old.code, 0) << old.out;
  EXPECT_NE(old.out.find("--threshold is deprecated and goes in the next release; write "
                         "--require 'RMS_e_L<=4.2'"),
            std::string::npos)
      << old.out;
  ASSERT_EQ(run_auvdx(cat(sweep(sc, dir + "/new"), {"--require", "RMS_e_L<=4.2"})).code, 0);
  for (const char* f : {"summary.json", "envelope-qv.csv", "envelope-cl.csv"})
    EXPECT_EQ(read_all(dir + "/old/" + f), read_all(dir + "/new/" + f)) << f;
  // The report's old --threshold VALUE was for its --index.
  const CliResult rep = run_auvdx({"report", dir + "/new", "--index", "RMS_e_A", "--threshold",
                                   "0.2", "--out", dir + "/r.html"});
  ASSERT_EQ(rep.code, 0) << rep.out;
  EXPECT_NE(rep.out.find("write --require 'RMS_e_A<=0.2'"), std::string::npos) << rep.out;
  EXPECT_NE(rep.out.find("meets RMS ‖e_A‖ ≤ 0.2 rad on"), std::string::npos) << rep.out;
  // Monte Carlo's old spelling INDEX<=VALUE.
  const CliResult mc = run_auvdx({"montecarlo", "--scenario", sc, "--uncertainty",
                                  data("uncertainty/coefficients-20pct.yaml"), "--samples", "4",
                                  "--set", "duration_s=5", "--controllers", "qv", "--threshold",
                                  "RMS_e_L<=5", "--out", dir + "/mc"});
  ASSERT_EQ(mc.code, 0) << mc.out;
  EXPECT_NE(mc.out.find("write --require 'RMS_e_L<=5'"), std::string::npos) << mc.out;
  fs::remove_all(dir);
}

}  // namespace
