// The MPI backend and shards through the auvdx command: sweep outputs byte-identical for 1, 2
// and 3 ranks and for merged shards; reproduce and simulate under mpirun write what one
// process writes; resume after the whole job is killed; a worker that dies
// ends the job with a message and a resumable store; merge refusing other studies,
// overlapping shards and missing points. Needs mpirun (openmpi-bin, installed by .ci/setup):
// a missing mpirun fails these tests.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "store_test_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using store_test::cat;
using store_test::committed_rows;
using store_test::Proc;
using store_test::run_shell;
using store_test::TempDir;

using auvdx::test::data;

std::string slurp(const std::string& path) {
  return auvdx::test::read_all(path);
}

// The command line that starts `np` ranks. In the ASan build the ranks unwind the stacks of
// their allocations with the unwind tables (fast_unwind_on_malloc=0, kept with any
// ASAN_OPTIONS already set), not with frame pointers: Open MPI 4.1 dlopen()s its components
// (mca_*.so, e.g. the shared-memory transport used from 2 ranks on), which are built without
// frame pointers, and dlclose()s them in MPI_Finalize, so at exit LeakSanitizer can name
// neither the component frames nor, with frame-pointer stacks that stop there, their callers.
// Unwound through the tables, every stack of what Open MPI keeps until exit reaches its
// libraries (e.g. ompi_mpi_init in libmpi.so under MPI_Init_thread), which
// tests/lsan-mpi.supp names; a leak in auvdx's own code has no Open MPI frame and is still
// reported.
std::vector<std::string> mpirun(int np) {
  std::vector<std::string> cmd;
#if defined(__SANITIZE_ADDRESS__)
  const char* const set = std::getenv("ASAN_OPTIONS");
  std::string options = set != nullptr && *set != '\0' ? std::string(set) + ":" : std::string();
  options += "fast_unwind_on_malloc=0";
  cmd = {"env", "ASAN_OPTIONS=" + options};
#endif
  for (const char* a : {"mpirun", "--allow-run-as-root", "--oversubscribe", "-np"})
    cmd.emplace_back(a);
  cmd.push_back(std::to_string(np));
  return cmd;
}

// A sweep of `rows` = 3 x zn x 2 runs on the linear trajectory (duration_s seconds each).
std::vector<std::string> sweep_args(const std::string& out, int zn = 4,
                                    const std::string& duration = "40") {
  return {AUVDX_BIN,    "sweep",
          "--scenario", data("scenarios/qv-linear.yaml"),
          "--xg",       "-0.1:0.1:3",
          "--zg",       "0:0.3:" + std::to_string(zn),
          "--param",    "duration_s=" + duration,
          "--require",  "RMS_e_L<=1.0",
          "--jobs",     "1",
          "--out",      out};
}

const char* const kOutputs[] = {"sweep.csv", "summary.json", "envelope-qv.csv", "envelope-cl.csv",
                                "envelope-intervals.csv"};

void expect_same_outputs(const std::string& a, const std::string& b) {
  for (const char* f : kOutputs) {
    ASSERT_TRUE(fs::exists(b + "/" + f)) << b << "/" << f;
    EXPECT_EQ(slurp(a + "/" + f), slurp(b + "/" + f)) << f << " differs: " << a << " vs " << b;
  }
}

// Starts `args` in a process group of its own, output into `log`.
pid_t spawn_group(const std::vector<std::string>& args, const std::string& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    std::FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f == nullptr || ::dup2(::fileno(stdout), 2) < 0) ::_exit(126);
    std::vector<char*> argv;
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  ::setpgid(pid, pid);
  return pid;
}

// Waits until the store holds at least `rows` rows (or the process ended); returns the count.
long wait_for_rows(const std::string& store, long rows, pid_t pid) {
  long seen = -1;
  for (int i = 0; i < 6000; ++i) {
    seen = committed_rows(store);
    if (seen >= rows) break;
    int st = 0;
    if (::waitpid(pid, &st, WNOHANG) == pid) return -2;  // ended before
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return seen;
}

// In the ASan build the ranks' leak check ignores what Open MPI's libraries keep until exit
// (the suppressions name only those libraries; mpirun() says why the stacks reach them).
const bool kLsanSuppressions =
    ::setenv("LSAN_OPTIONS", "suppressions=" AUVDX_LSAN_MPI_SUPP, 0) == 0;

TEST(MpiPrerequisites, MpirunIsInstalled) {
  EXPECT_TRUE(kLsanSuppressions);
  const Proc r = run_shell({"mpirun", "--version"});
  ASSERT_EQ(r.exit_code, 0) << "mpirun not found (install openmpi-bin: .ci/setup): " << r.output;
}

TEST(MpiSweep, OneTwoAndThreeRanksWriteTheSameBytesAsOneProcess) {
  TempDir tmp;
  const std::string ref = tmp / "plain";
  const Proc plain = run_shell(sweep_args(ref));
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  for (int np : {1, 2, 3}) {
    const std::string d = tmp / ("np" + std::to_string(np));
    const Proc r = run_shell(cat(mpirun(np), sweep_args(d)));
    ASSERT_EQ(r.exit_code, 0) << r.output;
    expect_same_outputs(ref, d);
    // Rank 0 alone writes: one store, one line of results on stdout.
    EXPECT_EQ(r.output.find("wrote"), r.output.rfind("wrote")) << r.output;
  }
}

// The pid of the rank `rank` of a job whose environment holds `tag`.
pid_t find_rank(const std::string& tag, int rank) {
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const std::string env = slurp(e.path() / "environ");
    if (env.find(tag) == std::string::npos) continue;
    if (env.find("OMPI_COMM_WORLD_RANK=" + std::to_string(rank) + '\0') == std::string::npos)
      continue;
    return static_cast<pid_t>(std::stol(name));
  }
  return -1;
}

// Kills the whole job as a scheduler does (scancel, a node failure): SIGKILL to mpirun and to
// every rank (the ranks are not in mpirun's process group), then waits until they are gone.
void kill_job(pid_t job, const std::string& tag) {
  ::kill(-job, SIGKILL);
  for (int rank = 0; rank < 8; ++rank)
    for (pid_t p; (p = find_rank(tag, rank)) > 0;) {
      ::kill(p, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (find_rank(tag, rank) == p) std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  int st = 0;
  ::waitpid(job, &st, 0);
}

TEST(MpiSweep, KilledJobResumesToTheSameBytes) {
  TempDir tmp;
  const std::string ref = tmp / "plain", d = tmp / "killed";
  ASSERT_EQ(run_shell(sweep_args(ref, 60, "200")).exit_code, 0);
  const std::string tag = "AUVDX_TEST_JOB=k" + std::to_string(::getpid());
  ::setenv("AUVDX_TEST_JOB", ("k" + std::to_string(::getpid())).c_str(), 1);
  const pid_t job = spawn_group(cat(mpirun(2), sweep_args(d, 60, "200")), tmp / "log");
  ::unsetenv("AUVDX_TEST_JOB");
  const long seen = wait_for_rows(d + "/store.sqlite", 30, job);
  ASSERT_GE(seen, 30) << slurp(tmp / "log");
  kill_job(job, tag);
  ASSERT_FALSE(fs::exists(d + "/sweep.csv"));
  const Proc r = run_shell(cat(mpirun(2), sweep_args(d, 60, "200")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_outputs(ref, d);
  const std::size_t at = r.output.find("runs (");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_GE(std::stol(r.output.substr(at + 6)), seen) << r.output;  // "360 runs (N resumed"
}

TEST(MpiSweep, DeadWorkerEndsTheJobWithAMessageAndAResumableStore) {
  TempDir tmp;
  const std::string ref = tmp / "plain", d = tmp / "worker-died";
  ASSERT_EQ(run_shell(sweep_args(ref, 60, "200")).exit_code, 0);
  const std::string tag = "AUVDX_TEST_JOB=" + std::to_string(::getpid());
  ::setenv("AUVDX_TEST_JOB", std::to_string(::getpid()).c_str(), 1);
  const pid_t job = spawn_group(cat(mpirun(3), sweep_args(d, 60, "200")), tmp / "log");
  ::unsetenv("AUVDX_TEST_JOB");
  ASSERT_GE(wait_for_rows(d + "/store.sqlite", 20, job), 20) << slurp(tmp / "log");
  const pid_t worker = find_rank(tag, 1);
  ASSERT_GT(worker, 0);
  ASSERT_EQ(::kill(worker, SIGKILL), 0);
  int st = 0;
  ASSERT_EQ(::waitpid(job, &st, 0), job);
  EXPECT_TRUE(WIFEXITED(st) && WEXITSTATUS(st) != 0);
  const std::string log = slurp(tmp / "log");
  EXPECT_NE(log.find("rank 1"), std::string::npos) << log;  // mpirun names the dead rank
  EXPECT_FALSE(fs::exists(d + "/sweep.csv"));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // The store resumes (here in one process).
  const Proc r = run_shell(sweep_args(d, 60, "200"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_same_outputs(ref, d);
}

TEST(MpiShards, MergedShardsWriteTheUnshardedBytes) {
  TempDir tmp;
  const std::string ref = tmp / "plain";
  ASSERT_EQ(run_shell(sweep_args(ref)).exit_code, 0);
  std::vector<std::string> merge = {AUVDX_BIN, "merge", "--out", tmp / "merged"};
  for (int k = 1; k <= 3; ++k) {
    const std::string d = tmp / ("shard" + std::to_string(k));
    // Shard 2 runs under mpirun: shards and ranks combine.
    std::vector<std::string> args = cat(sweep_args(d), {"--shard", std::to_string(k) + "/3"});
    if (k == 2) args = cat(mpirun(2), args);
    const Proc r = run_shell(args);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("a shard writes no outputs"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(d + "/sweep.csv"));
    merge.push_back(d);
  }
  const Proc m = run_shell(merge);
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_NE(m.output.find("0 computed"), std::string::npos) << m.output;
  expect_same_outputs(ref, tmp / "merged");
}

// merge does not distribute: under mpirun rank 0 merges in its own process (no child of it
// starts MPI again) and the other ranks exit cleanly; the outputs are those of one run.
TEST(MpiShards, MergeUnderMpirunWritesOnRankZeroOnly) {
  TempDir tmp;
  const std::string ref = tmp / "plain";
  ASSERT_EQ(run_shell(sweep_args(ref)).exit_code, 0);
  std::vector<std::string> merge = cat(mpirun(2), {AUVDX_BIN, "merge", "--out", tmp / "merged"});
  for (int k = 1; k <= 2; ++k) {
    const std::string d = tmp / ("shard" + std::to_string(k));
    ASSERT_EQ(run_shell(cat(sweep_args(d), {"--shard", std::to_string(k) + "/2"})).exit_code, 0);
    merge.push_back(d);
  }
  const Proc m = run_shell(merge);
  ASSERT_EQ(m.exit_code, 0) << m.output;
  EXPECT_EQ(m.output.find("MPI_Init"), std::string::npos) << m.output;
  EXPECT_EQ(m.output.find("error"), std::string::npos) << m.output;
  EXPECT_NE(m.output.find("0 computed"), std::string::npos) << m.output;
  expect_same_outputs(ref, tmp / "merged");
}

TEST(MpiShards, MergeRefusesOtherStudiesOverlapsAndMissingPoints) {
  TempDir tmp;
  std::vector<std::string> shards;
  for (int k = 1; k <= 3; ++k) {
    const std::string d = tmp / ("shard" + std::to_string(k));
    ASSERT_EQ(run_shell(cat(sweep_args(d), {"--shard", std::to_string(k) + "/3"})).exit_code, 0);
    shards.push_back(d);
  }
  // Shard 2 of another requirement: a different fingerprint.
  const std::string other = tmp / "other";
  std::vector<std::string> args = cat(sweep_args(other), {"--shard", "2/3"});
  for (std::string& a : args)
    if (a == "RMS_e_L<=1.0") a = "RMS_e_L<=2.0";
  ASSERT_EQ(run_shell(args).exit_code, 0);
  auto merge = [&](const std::string& out, const std::vector<std::string>& dirs) {
    return run_shell(cat({AUVDX_BIN, "merge", "--out", tmp / out}, dirs));
  };
  const Proc differ = merge("m1", {shards[0], other, shards[2]});
  EXPECT_EQ(differ.exit_code, 2);
  EXPECT_NE(differ.output.find(other), std::string::npos) << differ.output;
  EXPECT_NE(
      differ.output.find("fingerprint.requirements[0] (was \"RMS_e_L<=1\", now \"RMS_e_L<=2\")"),
      std::string::npos)
      << differ.output;
  const Proc overlap = merge("m2", {shards[0], shards[1], shards[2], shards[1]});
  EXPECT_EQ(overlap.exit_code, 2);
  EXPECT_NE(overlap.output.find("overlap"), std::string::npos) << overlap.output;
  const Proc missing = merge("m3", {shards[0], shards[1]});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("8 of 24 points are in no shard (first: 2, 5, 8,"),
            std::string::npos)
      << missing.output;
  for (const char* m : {"m1", "m2", "m3"}) EXPECT_FALSE(fs::exists(tmp / m + "/store.sqlite"));
}

// Every file of `dir` (relative paths) but the manifest, whose transaction id names the
// process, and the store, whose rows are committed in the order the runs finish.
std::vector<std::string> output_files(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (e.is_regular_file() && rel != "manifest.json" && rel != ".auvdx.lock" &&
        rel.rfind("store.sqlite", 0) != 0)
      files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  return files;
}

void expect_same_files(const std::string& a, const std::string& b) {
  const std::vector<std::string> files = output_files(a);
  EXPECT_EQ(files, output_files(b));
  for (const std::string& f : files)
    EXPECT_EQ(slurp(a + "/" + f), slurp(b + "/" + f)) << f << " differs: " << a << " vs " << b;
}

TEST(MpiReproduce, TwoRanksWriteTheBytesOfOneProcess) {
  TempDir tmp;
  const std::vector<std::string> args = {AUVDX_BIN, "reproduce", "--no-figures",
                                         "--jobs",  "1",         "--out"};
  const Proc one = run_shell(cat(args, {tmp / "one"}));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const Proc two = run_shell(cat(cat(mpirun(2), args), {tmp / "two"}));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_GE(output_files(tmp / "one").size(), 3u);  // table2.csv, table2.md, report.html
  expect_same_files(tmp / "one", tmp / "two");
  EXPECT_EQ(two.output.find("wrote"), two.output.rfind("wrote")) << two.output;
}

TEST(MpiReproduce, TimeSeriesMoveBetweenRanksBitForBit) {
  // With figures the series of the runs a worker evaluated reach rank 0's plots: same bytes.
  TempDir tmp;
  const std::vector<std::string> args = {AUVDX_BIN, "reproduce", "--cases", "qv-linear,cl-linear",
                                         "--jobs",  "1",         "--out"};
  ASSERT_EQ(run_shell(cat(args, {tmp / "one"})).exit_code, 0);
  const Proc two = run_shell(cat(cat(mpirun(2), args), {tmp / "two"}));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  expect_same_files(tmp / "one", tmp / "two");
}

TEST(MpiSimulate, OnlyRankZeroRunsAndWritesTheBytesOfOneProcess) {
  TempDir tmp;
  const std::vector<std::string> args = {AUVDX_BIN, "simulate", "--scenario",
                                         data("scenarios/qv-complex-1.yaml"), "--out"};
  const Proc one = run_shell(cat(args, {tmp / "one"}));
  ASSERT_EQ(one.exit_code, 0) << one.output;
  const Proc two = run_shell(cat(cat(mpirun(2), args), {tmp / "two"}));
  ASSERT_EQ(two.exit_code, 0) << two.output;
  EXPECT_EQ(output_files(tmp / "one"),
            (std::vector<std::string>{"summary.json", "timeseries.csv"}));
  expect_same_files(tmp / "one", tmp / "two");
  EXPECT_EQ(two.output.find("wrote"), two.output.rfind("wrote")) << two.output;
  // A bad input is one message (rank 0's) and exit code 2 for the job, nothing written.
  const Proc bad = run_shell(
      cat(mpirun(2), {AUVDX_BIN, "simulate", "--scenario", data("scenarios/qv-linear.yaml"), "--xg",
                      "nan", "--out", tmp / "bad"}));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--xg"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(tmp / "bad"));
}

}  // namespace
