// `auvdx reproduce` as a command (no gnuplot, relative output directories and README assets,
// bad case ids, kill -9 while rendering figures) and the input checks shared by the
// subcommands (UTF-8, JSON text, seeds, the memory estimate).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/reproduce.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "reproduce_test_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::studies;
using auvdx::test::files_of;
using auvdx::test::read_all;
using reproduce_test::fresh_dir;
using reproduce_test::html_refs;

TEST(ReproduceCli, WithoutGnuplotWritesTablesAndHtmlAndSaysSoOnStderr) {
  const fs::path out = fresh_dir("nognuplot");
  const fs::path err = out.string() + ".stderr";
  const std::string cmd = "AUVDX_NO_GNUPLOT=1 " + std::string(AUVDX_BIN) +
                          " reproduce --cases qv-linear,cl-linear --jobs 2 --out " + out.string() +
                          " > /dev/null 2> " + err.string();
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 0);
  const std::string e = read_all(err);
  EXPECT_NE(e.find("gnuplot"), std::string::npos) << e;
  for (const char* f : {"table2.csv", "table2.md", "report.html"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  EXPECT_FALSE(fs::exists(out / "figures"));
  EXPECT_TRUE(html_refs(read_all(out / "report.html")).empty());
  fs::remove_all(out);
  fs::remove(err);
}

TEST(ReproduceCli, RelativeOutputDirectoryGetsFiguresAndReadmeAssets) {
  ASSERT_TRUE(gnuplot_available()) << "gnuplot is required (CI installs gnuplot-nox)";
  const fs::path work = fresh_dir("relative");
  fs::create_directories(work);
  const fs::path err = work / "stderr.txt";
  // The default --out is relative (out/reproduce); run from a scratch directory.
  const std::string cmd = "cd " + work.string() + " && " + std::string(AUVDX_BIN) +
                          " reproduce --data " + AUVDX_DATA_DIR +
                          " --cases qv-complex-1 --readme-assets assets > /dev/null 2> " +
                          err.string();
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  ASSERT_EQ(WEXITSTATUS(st), 0) << read_all(err);
  EXPECT_EQ(read_all(err).find("gnuplot"), std::string::npos) << read_all(err);
  const fs::path figs = work / "out/reproduce/figures/qv-complex-1";
  for (const std::string& k : run_figure_keys()) {
    EXPECT_TRUE(fs::exists(figs / ("qv-complex-1_" + k + ".svg"))) << k;
    EXPECT_TRUE(fs::exists(figs / ("qv-complex-1_" + k + ".png"))) << k;
  }
  EXPECT_TRUE(fs::exists(work / "assets/table2.md"));
  EXPECT_TRUE(fs::exists(work / "assets/reproduce-qv-complex-1_plan.png"));
  EXPECT_TRUE(fs::exists(work / "assets/reproduce-qv-complex-1_plan.svg"));
  // No scratch or temporary files are left next to the figures.
  for (const auto& e : fs::directory_iterator(figs)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
    EXPECT_NE(name.rfind(".plot.", 0), 0u) << name;
  }
  fs::remove_all(work);
}

TEST(ReproduceCli, ReadmeAssetsNeverOverwriteAFileAuvdxDidNotWrite) {
  const fs::path work = fresh_dir("assets-foreign");
  const fs::path assets = work / "assets", out = work / "out", err = work / "stderr.txt";
  fs::create_directories(assets);
  std::ofstream(assets / "table2.md") << "notes of my own";
  const std::string cmd = std::string(AUVDX_BIN) + " reproduce --data " + AUVDX_DATA_DIR +
                          " --cases qv-linear --no-figures --out " + out.string() +
                          " --readme-assets " + assets.string();
  auto run = [&](const std::string& extra) {
    const int st = std::system((cmd + extra + " > /dev/null 2> " + err.string()).c_str());
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  };
  EXPECT_EQ(run(""), 2) << read_all(err);
  EXPECT_NE(read_all(err).find("table2.md"), std::string::npos) << read_all(err);
  EXPECT_NE(read_all(err).find("--replace"), std::string::npos) << read_all(err);
  EXPECT_EQ(read_all(assets / "table2.md"), "notes of my own");
  EXPECT_FALSE(fs::exists(out / "table2.csv"));  // refused before anything ran
  // Forced, the file becomes auvdx's; from then on the same command replaces it.
  EXPECT_EQ(run(" --replace"), 0) << read_all(err);
  EXPECT_EQ(read_all(assets / "table2.md").rfind("Table 2 of Herman", 0), 0u);
  EXPECT_EQ(manifest_files(assets.string(), "readme-assets"),
            std::vector<std::string>{"table2.md"});
  EXPECT_EQ(run(""), 0) << read_all(err);
  fs::remove_all(work);
}

TEST(ReproduceCli, TheCheckedInReadmeAssetsAreListedAsWrittenByReproduce) {
  // `auvdx reproduce --readme-assets studies/results` (the README's command) replaces only
  // files its manifest lists.
  const fs::path results = fs::path(AUVDX_DATA_DIR).parent_path() / "studies" / "results";
  const std::vector<std::string> listed = manifest_files(results.string(), "readme-assets");
  EXPECT_EQ(listed, (std::vector<std::string>{"reproduce-qv-complex-1_plan.png",
                                              "reproduce-qv-complex-1_plan.svg", "table2.md"}));
  for (const std::string& f : listed) EXPECT_TRUE(fs::is_regular_file(results / f)) << f;
  const nlohmann::json m = nlohmann::json::parse(read_all(results / "manifest-readme-assets.json"));
  EXPECT_EQ(m["command"], "auvdx reproduce");
}

TEST(ReproduceCli, BadCaseIdExitsWithCode2AndWritesNothing) {
  const fs::path out = fresh_dir("badcase");
  const std::string cmd = std::string(AUVDX_BIN) + " reproduce --cases nope --out " + out.string() +
                          " > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(st));
  EXPECT_EQ(WEXITSTATUS(st), 2);
  EXPECT_FALSE(fs::exists(out));
}

// --- Output sets -------------------------------------------------------------------------

/// A gnuplot stand-in that kills the auvdx process rendering with it (kill -9 of that one
/// process, found among its own ancestors by pid), as an interruption during the figures.
fs::path killing_gnuplot(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path script = dir / "gnuplot";
  std::ofstream(script)
      << "#!/bin/sh\n"
         "p=$PPID\n"
         "while [ \"$p\" -gt 1 ]; do\n"
         "  if [ \"$(cat /proc/$p/comm)\" = auvdx ]; then kill -9 \"$p\"; exit 1; fi\n"
         "  p=$(awk '{print $4}' /proc/$p/stat)\n"
         "done\n"
         "exit 1\n";
  fs::permissions(script, fs::perms::owner_all);
  return dir;
}

TEST(ReproduceCli, KilledWhileRenderingFiguresLeavesTheCompleteOldSet) {
  const fs::path work = fresh_dir("killed");
  const fs::path out = work / "out";
  const std::string bin = std::string(AUVDX_BIN) + " reproduce --data " + AUVDX_DATA_DIR;
  // The old set: one case, no figures.
  ASSERT_EQ(std::system((bin + " --cases qv-linear --no-figures --out " + out.string() +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);
  const auto old_files = files_of(out);
  ASSERT_TRUE(old_files.count("table2.csv") && old_files.count("report.html"));
  // Another case with figures; the process is killed while gnuplot runs.
  const fs::path fake = killing_gnuplot(work / "bin");
  const std::string cmd = "PATH=" + fake.string() + ":$PATH " + bin + " --cases cl-linear --out " +
                          out.string() + " > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st) != 0)) << st;
  // Every file of the old set is there, unchanged, and nothing of the new one.
  const std::map<std::string, std::string> now = files_of(out);
  EXPECT_EQ(now, old_files);
  // The next run clears the staging left behind and writes its complete set.
  ASSERT_EQ(std::system((bin + " --cases cl-linear --no-figures --out " + out.string() +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string().rfind(".staging-", 0), 0u) << e.path();
  }
  EXPECT_NE(read_all(out / "table2.csv").find("cl-linear"), std::string::npos);
  EXPECT_EQ(read_all(out / "table2.csv").find("qv-linear"), std::string::npos);
  fs::remove_all(work);
}

// --- The paper table on hostile input --------------------------------------------------------

TEST(StudiesChecks, Utf8ValidationRefusesMalformedSequencesWithSourceAndKey) {
  EXPECT_TRUE(auvdx::valid_utf8("plain ASCII"));
  EXPECT_TRUE(auvdx::valid_utf8("θ_e, ‖e_L‖, 𝜏"));
  for (const std::string bad : {"\xff", "caf\xe9", "\xc0\xaf", "\xe0\x80\xaf", "\xed\xa0\x80",
                                "\xf4\x90\x80\x80", "\xe2\x82", "\x80"}) {
    EXPECT_FALSE(auvdx::valid_utf8(bad)) << bad;
  }
  try {
    require_utf8("s.yaml", "name", std::string("QV \xe9t\xe9"));
    FAIL() << "accepted Latin-1";
  } catch (const auvdx::InputError& e) {
    EXPECT_EQ(e.file(), "s.yaml");
    EXPECT_EQ(e.key(), "name");
    EXPECT_NE(e.problem().find("0xE9"), std::string::npos) << e.problem();
    EXPECT_NE(e.problem().find("offset 3"), std::string::npos) << e.problem();
  }
}

TEST(StudiesChecks, JsonWithNonUtf8TextIsAnInputErrorNamingTheKeyNeverAJsonException) {
  nlohmann::json j;
  j["ok"] = "fine";
  j["cases"] = nlohmann::json::array({nlohmann::json{{"scenario", std::string("a\xffz")}}});
  try {
    json_text(j, "summary.json");
    FAIL() << "no error";
  } catch (const auvdx::InputError& e) {
    EXPECT_EQ(e.file(), "summary.json");
    EXPECT_EQ(e.key(), "cases[0].scenario");
  }
  j["cases"][0]["scenario"] = "a.yaml";
  EXPECT_EQ(json_text(j, "summary.json"), j.dump(2) + "\n");
}

TEST(StudiesChecks, SeedsAreNonNegativeIntegersNeverWrapped) {
  EXPECT_EQ(parse_seed("--seed", "seed", "0"), 0u);
  EXPECT_EQ(parse_seed("--seed", "seed", "18446744073709551615"), UINT64_MAX);
  for (const std::string bad : {"-5", "+5", "1.5", "", "1e3", "18446744073709551616", "0x10"}) {
    try {
      parse_seed("--seed", "seed", bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const auvdx::InputError& e) {
      EXPECT_EQ(e.file(), "--seed");
      EXPECT_EQ(e.key(), "seed");
      EXPECT_NE(e.problem().find("allowed"), std::string::npos);
    }
  }
}

TEST(StudiesChecks, MemoryEstimateCountsEverySampleAndTheDefaultIsAQuarterOfRam) {
  auvdx::ScenarioFile sf =
      auvdx::load_scenario(std::string(AUVDX_DATA_DIR) + "/scenarios/qv-linear.yaml");
  sf.scenario.duration_s = 1e6;
  const auvdx::RunSpec run = auvdx::make_run(sf);
  const MemoryEstimate e = estimate_run_memory(run, true);
  EXPECT_EQ(e.samples, 20000001);  // 1e6 s / 0.05 s + 1
  EXPECT_EQ(e.timeseries_bytes, 20000001u * sizeof(auvdx::Sample<double>));
  EXPECT_GE(e.timeseries_bytes, 20000001u * 42u * 8u);  // at least the 42 CSV columns
  EXPECT_EQ(e.metrics_bytes, 20000001u * 48u);
  EXPECT_EQ(estimate_run_memory(run, false).timeseries_bytes, 0u);
  ASSERT_GT(physical_memory_bytes(), 0u);
  EXPECT_EQ(default_memory_limit_bytes(), physical_memory_bytes() / 4);
  EXPECT_EQ(memory_limit_bytes(64.0, "--max-memory-mb"), 64u << 20);
  try {
    check_memory(e.total(), e.samples, 64u << 20, "--max-memory-mb");
    FAIL() << "accepted 8 GB under a 64 MiB limit";
  } catch (const auvdx::InputError& err) {
    EXPECT_EQ(err.file(), "--max-memory-mb");
    EXPECT_NE(err.problem().find("20000001 samples"), std::string::npos) << err.problem();
    EXPECT_NE(err.problem().find("--duration"), std::string::npos) << err.problem();
  }
  EXPECT_THROW(memory_limit_bytes(std::nan(""), "--max-memory-mb"), auvdx::InputError);
}

}  // namespace
