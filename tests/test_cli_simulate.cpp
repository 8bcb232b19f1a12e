// `auvdx simulate` end to end: output files and their keys, errors with exit code 2 and no
// output left behind, a diverged run reported as a result, --help with examples.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;
};

Result sh(const std::string& cmd) {
  std::array<char, 4096> buf{};
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  while (p && fgets(buf.data(), buf.size(), p)) out += buf.data();
  const int st = p ? pclose(p) : -1;
  return {WIFEXITED(st) ? WEXITSTATUS(st) : -1, out};
}

std::string bin() {
  return AUVDX_BIN;
}
std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("auvdx-test-" + name + "-" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

TEST(CliSimulate, WritesTimeseriesAndSummaryWithTheDocumentedKeys) {
  const fs::path out = fresh_dir("ok");
  const Result r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") +
                      " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("MIAE"), std::string::npos);
  std::ifstream in(out / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_TRUE(j["diverged_at_s"].is_null());
  for (const char* k :
       {"MIAE_x_e", "MIAE_y_e",    "MIAE_z_e",     "MIAE_theta_e", "MIAE_psi_e", "mean_x_e",
        "mean_y_e", "mean_z_e",    "mean_theta_e", "mean_psi_e",   "std_x_e",    "std_y_e",
        "std_z_e",  "std_theta_e", "std_psi_e",    "MIAC_tau_u",   "MIAC_tau_q", "MIAC_tau_r",
        "RMS_e_L",  "RMS_e_A",     "mean_K"}) {
    ASSERT_TRUE(j["indices"].contains(k)) << k;
    EXPECT_TRUE(j["indices"][k].is_number()) << k;
  }
  // 200 s at 0.05 s: 4001 samples plus the header.
  std::ifstream ts(out / "timeseries.csv");
  std::string line;
  int rows = 0;
  std::getline(ts, line);
  EXPECT_NE(line.find("tau_q_N_m"), std::string::npos);
  while (std::getline(ts, line)) ++rows;
  EXPECT_EQ(rows, 4001);
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  }
  fs::remove_all(out);
}

TEST(CliSimulate, DivergedRunIsAResult) {
  const fs::path out = fresh_dir("div");
  const Result r = sh(bin() + " simulate --scenario " + data("scenarios/cl-linear.yaml") +
                      " --dt 1.5 --no-limits --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("diverged at t ="), std::string::npos) << r.out;
  std::ifstream in(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["status"], "diverged");
  EXPECT_GT(j["diverged_at_s"].get<double>(), 0.0);
  fs::remove_all(out);
}

TEST(CliSimulate, BadInputFailsClearlyAndWritesNothing) {
  const fs::path out = fresh_dir("bad");
  const fs::path bad =
      fs::temp_directory_path() / ("auvdx-bad-" + std::to_string(getpid()) + ".yaml");
  {
    std::ifstream in(data("scenarios/qv-linear.yaml"));
    std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    s.replace(s.find("duration_s: 200"), 15, "duration: 200");
    // Make the relative vehicle/gains paths absolute so the copy still finds them.
    for (const char* rel : {"../vehicles/", "../gains/", "../disturbances/"}) {
      const auto pos = s.find(rel);
      s.replace(pos, 3, data("scenarios") + "/../");
    }
    std::ofstream(bad) << s;
  }
  Result r = sh(bin() + " simulate --scenario " + bad.string() + " --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(bad.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("'duration'"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration_s"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  // A bad override on the command line.
  r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") + " --zg 5 --out " +
         out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("z_g"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  r = sh(bin() + " simulate --scenario " + data("scenarios/qv-linear.yaml") +
         " --controller pid --out " + out.string());
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("pid"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(bad);
}

TEST(CliSimulate, HelpHasExamples) {
  Result r = sh(bin() + " simulate --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("Examples:"), std::string::npos);
  r = sh(bin() + " --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("simulate"), std::string::npos);
}

}  // namespace
