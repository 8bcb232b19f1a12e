// `auvdx reproduce` as a command (no gnuplot, relative output directories and README assets,
// bad case ids, an interrupted run resumed, a resume with other inputs refused, kill -9
// while rendering figures) and the input checks shared by the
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

// --- Resume -------------------------------------------------------------------------------

/// Runs `args` after `auvdx reproduce --data DATA --jobs 2`; returns the exit code, stderr in
/// `err`.
int reproduce(const std::string& args, std::string* err = nullptr) {
  const fs::path e = fresh_dir("stderr");
  const std::string cmd = "AUVDX_NO_GNUPLOT=1 " + std::string(AUVDX_BIN) + " reproduce --data " +
                          AUVDX_DATA_DIR + " --jobs 2 " + args + " > /dev/null 2> " + e.string();
  const int st = std::system(cmd.c_str());
  if (err) *err = read_all(e);
  fs::remove(e);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// An interrupted reproduce keeps its finished runs in DIR/store.sqlite; the same command again
// computes only the missing ones and writes the files of an uninterrupted run, byte for byte.
TEST(ReproduceCli, InterruptedAndResumedGivesTheFilesOfOneRun) {
  const fs::path work = fresh_dir("resume");
  const std::string cases = "--cases qv-linear,cl-linear,qv-complex-1 ";
  ASSERT_EQ(reproduce(cases + "--out " + (work / "whole").string()), 0);
  const fs::path out = work / "resumed";
  std::string err;
  EXPECT_EQ(reproduce(cases + "--max-points 2 --out " + out.string(), &err), 1);
  EXPECT_NE(err.find("stopped after --max-points with 2 of 6 runs stored in " + out.string() +
                     "/store.sqlite; run the same command again to resume"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(out / "table2.csv"));
  EXPECT_EQ(reproduce(cases + "--max-points 1 --out " + out.string()), 1);  // 3 of 6 now
  const fs::path count = work / "count";
  ASSERT_EQ(std::system(("sqlite3 " + (out / "store.sqlite").string() +
                         " 'SELECT count(*), min(\"case\") FROM runs' > " + count.string())
                            .c_str()),
            0);
  EXPECT_EQ(read_all(count), "3|cl-linear\n");
  ASSERT_EQ(reproduce(cases + "--out " + out.string()), 0);
  for (const char* f : {"table2.csv", "table2.md", "report.html"})
    EXPECT_EQ(read_all(out / f), read_all(work / "whole" / f)) << f;
  // A run over a complete store computes nothing and writes the same files again.
  ASSERT_EQ(reproduce(cases + "--max-points 0 --out " + out.string()), 0);
  EXPECT_EQ(read_all(out / "table2.csv"), read_all(work / "whole" / "table2.csv"));
  fs::remove_all(work);
}

// The store holds the runs of one set of inputs: a rerun with other inputs on that DIR (a
// reading switch, --set, other cases, --no-figures) is refused before any run, naming what
// differs, and leaves the store and the files as they were.
TEST(ReproduceCli, ResumeWithOtherInputsIsRefusedNamingWhatDiffers) {
  const fs::path out = fresh_dir("mismatch");
  const std::string dir = "--out " + out.string();
  ASSERT_EQ(reproduce("--cases qv-linear " + dir), 0);
  const auto before = files_of(out);
  const std::vector<std::pair<std::string, std::string>> changes = {
      {"--cases qv-linear --nominal-error 0", "nominal_model.error_W (was 0.2, now 0.0)"},
      {"--cases qv-linear --set duration_s=100", "scenario.duration_s (was 200.0, now 100.0)"},
      {"--cases qv-linear --limits 1400,1768,1e6", "vehicle"},
      {"--cases qv-linear --no-figures", "time_series (was true, now false)"},
      {"--cases cl-linear", "cases[0] (was \"qv-linear\", now \"cl-linear\")"},
      {"--cases qv-linear,cl-linear", "points"}};
  for (const auto& [args, what] : changes) {
    std::string err;
    EXPECT_EQ(reproduce(args + " " + dir, &err), 2) << args;
    EXPECT_NE(err.find((out / "store.sqlite").string()), std::string::npos) << err;
    EXPECT_NE(err.find(what), std::string::npos) << args << ": " << err;
    EXPECT_EQ(files_of(out), before) << args;
  }
  fs::remove_all(out);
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
  ASSERT_TRUE(gnuplot_available()) << "gnuplot is required (CI installs gnuplot-nox)";
  const fs::path work = fresh_dir("killed");
  const fs::path out = work / "out";
  const std::string bin = std::string(AUVDX_BIN) + " reproduce --data " + AUVDX_DATA_DIR;
  // The files of the set (the store beside it is not part of it: it keeps the runs).
  auto set_files = [&] {
    std::map<std::string, std::string> f = files_of(out);
    std::erase_if(f, [](const auto& kv) { return kv.first.rfind("store.sqlite", 0) == 0; });
    return f;
  };
  // The old set: one case, no figures (no gnuplot); its runs are stored.
  ASSERT_EQ(std::system(("AUVDX_NO_GNUPLOT=1 " + bin + " --cases cl-linear --out " + out.string() +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);
  const auto old_files = set_files();
  ASSERT_TRUE(old_files.count("table2.csv") && old_files.count("report.html"));
  ASSERT_FALSE(fs::exists(out / "figures"));
  // The same command with figures; the process is killed while gnuplot runs.
  const fs::path fake = killing_gnuplot(work / "bin");
  const std::string cmd = "PATH=" + fake.string() + ":$PATH " + bin + " --cases cl-linear --out " +
                          out.string() + " > /dev/null 2>&1";
  const int st = std::system(cmd.c_str());
  ASSERT_TRUE(WIFSIGNALED(st) || (WIFEXITED(st) && WEXITSTATUS(st) != 0)) << st;
  // Every file of the old set is there, unchanged, and nothing of the new one.
  EXPECT_EQ(set_files(), old_files);
  // The next run clears the staging left behind and writes its complete set, figures included.
  ASSERT_EQ(
      std::system((bin + " --cases cl-linear --out " + out.string() + " > /dev/null 2>&1").c_str()),
      0);
  for (const auto& e : fs::directory_iterator(out)) {
    EXPECT_NE(e.path().filename().string().rfind(".staging-", 0), 0u) << e.path();
  }
  EXPECT_TRUE(fs::exists(out / "figures" / "cl-linear"));
  EXPECT_EQ(read_all(out / "table2.csv"), old_files.at("table2.csv"));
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
