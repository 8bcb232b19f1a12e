// Commands that do not distribute (report, merge, simulate, a refused command line) under
// mpirun: rank 0 runs them as one process and writes what one process writes; the other ranks
// end at once with exit code 0 and print nothing. Skipped when mpirun is not installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "cli_run_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using auvdx::test::data;
using auvdx::test::files_of;

using Result = auvdx::test::CliResult;
using auvdx::test::run_auvdx;

Result run(const std::vector<std::string>& args, int np = 0) {
  return run_auvdx(args, np);
}

bool have_mpirun() {
  return auvdx::test::run_shell("command -v mpirun").code == 0;
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

class MpiCommands : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!have_mpirun()) GTEST_SKIP() << "mpirun not found (install openmpi-bin)";
    dir_ =
        (fs::temp_directory_path() / ("auvdx-test-mpi-cmd-" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }

  // A 2 x 2 sweep of 5 s runs (one process), optionally one shard of it.
  std::vector<std::string> sweep(const std::string& out, const std::string& shard = "") const {
    std::vector<std::string> a{"sweep",   "--scenario", data("scenarios/qv-linear.yaml"),
                               "--xg",    "0:0.1:2",    "--zg",
                               "0:0.2:2", "--param",    "duration_s=5",
                               "--jobs",  "1",          "--out",
                               out};
    if (!shard.empty()) a.insert(a.end(), {"--shard", shard});
    return a;
  }

 private:
  std::string dir_;
};

TEST_F(MpiCommands, ReportRunsOnRankZeroAloneAndWritesTheBytesOfOneProcess) {
  ASSERT_EQ(run(sweep(path("sw"))).code, 0);
  // The report files of one process (a manifest holds its writer's pid: left out).
  auto report_files = [&] {
    std::map<std::string, std::string> f = files_of(path("sw"));
    for (auto it = f.begin(); it != f.end();)
      it = it->first.rfind("manifest", 0) == 0 ? f.erase(it) : std::next(it);
    return f;
  };
  const Result one = run({"report", path("sw")});
  ASSERT_EQ(one.code, 0) << one.out;
  const std::map<std::string, std::string> by_one = report_files();
  ASSERT_TRUE(by_one.count("report.html"));
  fs::remove(path("sw") + "/report.html");
  const Result two = run({"report", path("sw")}, 2);
  ASSERT_EQ(two.code, 0) << two.out;
  EXPECT_EQ(count(two.out, "wrote "), 1u) << two.out;  // rank 1 printed nothing
  const std::map<std::string, std::string> by_two = report_files();
  ASSERT_EQ(by_one.size(), by_two.size());
  for (const auto& [name, bytes] : by_one)
    EXPECT_TRUE(by_two.count(name) && by_two.at(name) == bytes) << name << " differs";
}

TEST_F(MpiCommands, MergeRunsOnRankZeroAloneAndItsStudyWithoutMpi) {
  ASSERT_EQ(run(sweep(path("whole"))).code, 0);
  for (const char* k : {"1/2", "2/2"})
    ASSERT_EQ(run(sweep(path(std::string("s") + k[0]), k)).code, 0);
  const Result m = run({"merge", "--out", path("merged"), path("s1"), path("s2")}, 2);
  ASSERT_EQ(m.code, 0) << m.out;
  EXPECT_EQ(m.out.find("MPI_Init"), std::string::npos) << m.out;
  EXPECT_EQ(count(m.out, "merge: 2 shards"), 1u) << m.out;
  EXPECT_EQ(auvdx::test::read_all(path("merged") + "/sweep.csv"),
            auvdx::test::read_all(path("whole") + "/sweep.csv"));
}

TEST_F(MpiCommands, RefusedCommandLinesAndHelpPrintOnce) {
  const Result bad = run({"simulat"}, 2);
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_EQ(count(bad.out, "unknown subcommand 'simulat'"), 1u) << bad.out;
  const Result help = run({"report", "--help"}, 2);
  EXPECT_EQ(help.code, 0) << help.out;
  EXPECT_EQ(count(help.out, "Examples:"), 1u) << help.out;
  EXPECT_NE(help.out.find("MPI: a report has nothing to distribute"), std::string::npos);
}

}  // namespace
