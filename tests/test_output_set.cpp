// Output sets: one writer per directory, whole sets or nothing, recovery of an interrupted
// commit from every intermediate state the journal can leave; a directory copied from
// elsewhere (planted journals, manifests, symbolic links) never moves or deletes a file
// outside it; a failed commit (a full disk, a rename that fails) leaves the old set; another
// command's set is not replaced without --replace.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/output_set.hpp"

namespace {

namespace fs = std::filesystem;
using auvdx::InputError;
using auvdx::studies::manifest_files;
using auvdx::studies::OutputSet;

/// A unique temporary directory, removed at the end of the test.
struct TempDir {
  fs::path path;
  TempDir() {
    std::random_device rd;
    path = fs::temp_directory_path() /
           ("auvdx-output-set-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string str() const { return path.string(); }
};

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

/// Names in DIR that are not bookkeeping (lock, hidden journal directories).
std::vector<std::string> visible(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n[0] != '.') out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void commit_set(const std::string& dir, const std::string& tag) {
  OutputSet s(dir, "test");
  s.write("a.csv", "a " + tag);
  s.write("sub/b.txt", "b " + tag);
  s.commit();
}

TEST(OutputSet, CommitMovesTheWholeSetAndWritesTheManifestLast) {
  TempDir d;
  commit_set(d.str(), "1");
  EXPECT_EQ(read(d.path / "a.csv"), "a 1");
  EXPECT_EQ(read(d.path / "sub/b.txt"), "b 1");
  EXPECT_EQ(manifest_files(d.str()), (std::vector<std::string>{"a.csv", "sub/b.txt"}));
  EXPECT_EQ(visible(d.path), (std::vector<std::string>{"a.csv", "manifest.json", "sub"}));
  commit_set(d.str(), "2");  // a second set replaces the first
  EXPECT_EQ(read(d.path / "a.csv"), "a 2");
  EXPECT_EQ(read(d.path / "sub/b.txt"), "b 2");
}

TEST(OutputSet, AnUncommittedSetChangesNothing) {
  TempDir d;
  commit_set(d.str(), "old");
  {
    OutputSet s(d.str(), "test");
    s.write("a.csv", "half of a new set");
  }  // destroyed without commit (an exception part-way)
  EXPECT_EQ(read(d.path / "a.csv"), "a old");
  EXPECT_EQ(read(d.path / "sub/b.txt"), "b old");
  for (const auto& e : fs::directory_iterator(d.path))
    EXPECT_EQ(e.path().filename().string().find(".staging-"), std::string::npos);
}

TEST(OutputSet, ASecondWriterFailsAtOnceNamingTheHolder) {
  TempDir d;
  OutputSet first(d.str(), "test");
  try {
    OutputSet second(d.str(), "test");
    FAIL() << "a second writer was allowed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pid " + std::to_string(::getpid())), std::string::npos)
        << e.what();
  }
}

TEST(OutputSet, AnotherProcessIsLockedOutToo) {
  TempDir d;
  OutputSet held(d.str(), "test");
  const pid_t child = fork();
  if (child == 0) {
    try {
      OutputSet other(d.str(), "test");
      _exit(0);
    } catch (const InputError&) {
      _exit(3);
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);
}

TEST(OutputSet, NeverOverwritesAFileItDidNotWrite) {
  TempDir d;
  write(d.path / "a.csv", "the user's own file");
  write(d.path / "notes.txt", "unrelated");
  OutputSet s(d.str(), "test");
  EXPECT_THROW(s.write("a.csv", "x"), InputError);
  s.write("c.csv", "c");
  s.commit();
  EXPECT_EQ(read(d.path / "a.csv"), "the user's own file");
  EXPECT_EQ(read(d.path / "notes.txt"), "unrelated");
  EXPECT_EQ(read(d.path / "c.csv"), "c");
}

/// The journal states a killed commit can leave (old set {a.csv, sub/b.txt} of "old",
/// new set of "new" with transaction 999999).
enum class Crash { kWhileMovingOldAside, kWhileMovingNewIn, kAfterManifest };

void leave_crashed_commit(const fs::path& dir, Crash at) {
  const fs::path prev = dir / ".previous-999999", staging = dir / ".staging-999999";
  write(staging / "manifest.json",
        R"({"format":"auvdx-output-set-1","command":"test","transaction":"999999",)"
        R"("files":["a.csv","sub/b.txt"]})");
  write(staging / "sub/b.txt", "b new");
  fs::create_directories(prev);
  fs::rename(dir / "a.csv", prev / "a.csv");  // old a aside
  if (at == Crash::kWhileMovingOldAside) return;
  fs::create_directories(prev / "sub");
  fs::rename(dir / "sub/b.txt", prev / "sub/b.txt");
  fs::rename(dir / "manifest.json", prev / "manifest.json");
  write(prev / ".old-set-aside", "\n");
  write(dir / "a.csv", "a new");  // new a moved in, b not yet
  if (at == Crash::kWhileMovingNewIn) return;
  fs::rename(staging / "sub/b.txt", dir / "sub/b.txt");
  fs::rename(staging / "manifest.json", dir / "manifest.json");
}

TEST(OutputSet, RecoveryRestoresTheOldSetOrCompletesTheNewOne) {
  for (Crash at : {Crash::kWhileMovingOldAside, Crash::kWhileMovingNewIn, Crash::kAfterManifest}) {
    TempDir d;
    commit_set(d.str(), "old");
    leave_crashed_commit(d.path, at);
    { OutputSet recover(d.str(), "test"); }
    const std::string tag = at == Crash::kAfterManifest ? "new" : "old";
    EXPECT_EQ(read(d.path / "a.csv"), "a " + tag) << static_cast<int>(at);
    EXPECT_EQ(read(d.path / "sub/b.txt"), "b " + tag) << static_cast<int>(at);
    EXPECT_EQ(manifest_files(d.str()), (std::vector<std::string>{"a.csv", "sub/b.txt"}));
    for (const auto& e : fs::directory_iterator(d.path)) {
      const std::string n = e.path().filename().string();
      EXPECT_TRUE(n == ".auvdx.lock" || n[0] != '.') << n << " left behind";
    }
  }
}

TEST(OutputSet, KilledWriterLeavesTheOldSetAndTheNextRunCleansUp) {
  TempDir d;
  commit_set(d.str(), "old");
  const pid_t child = fork();
  if (child == 0) {
    OutputSet s(d.str(), "test");
    s.write("a.csv", "a new");
    ::kill(::getpid(), SIGKILL);  // dies with a staged, uncommitted set
    _exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(read(d.path / "a.csv"), "a old");
  commit_set(d.str(), "next");  // the lock died with the process; staging is cleared
  EXPECT_EQ(read(d.path / "a.csv"), "a next");
  for (const auto& e : fs::directory_iterator(d.path))
    EXPECT_EQ(e.path().filename().string().find(".staging-"), std::string::npos);
}

TEST(OutputSet, NamedSetsShareADirectoryWithoutTouchingEachOther) {
  TempDir d;
  commit_set(d.str(), "results");
  {
    OutputSet report(d.str(), "report", {}, "report.html");
    EXPECT_THROW(report.write("a.csv", "x"), InputError);  // another set's file
    report.write("report.html", "<p>1</p>");
    report.write("fig.png", "png 1");
    report.commit();
  }
  {
    OutputSet report(d.str(), "report", {}, "report.html");
    report.write("report.html", "<p>2</p>");
    report.write("fig.png", "png 2");
  }  // an abandoned second report
  EXPECT_EQ(read(d.path / "report.html"), "<p>1</p>");
  EXPECT_EQ(manifest_files(d.str()), (std::vector<std::string>{"a.csv", "sub/b.txt"}));
  EXPECT_EQ(manifest_files(d.str(), "report.html"),
            (std::vector<std::string>{"fig.png", "report.html"}));
  commit_set(d.str(), "again");  // the results set is replaced, the report set stays
  EXPECT_EQ(read(d.path / "a.csv"), "a again");
  EXPECT_EQ(read(d.path / "fig.png"), "png 1");
}

// ---- a directory copied from elsewhere: its names are data ---------------------------------

/// A manifest as auvdx writes it, listing `files` (JSON array text).
std::string manifest_json(const std::string& files, const std::string& command = "test",
                          const std::string& txn = "1") {
  return R"({"format":"auvdx-output-set-1","command":")" + command + R"(","transaction":")" + txn +
         R"(","files":)" + files + "}";
}

/// Opens DIR as the next writer would and commits a new set, whether or not it is refused;
/// true when it was refused with an InputError.
bool next_writer_refused(const fs::path& dir) {
  try {
    OutputSet s(dir.string(), "test");
    s.write("a.csv", "next");
    s.commit();
    return false;
  } catch (const InputError&) {
    return true;
  }
}

TEST(OutputSet, APlantedJournalCannotDeleteFilesOutsideTheDirectory) {
  TempDir d;
  const fs::path dir = d.path / "out", rel_victim = d.path / "victim",
                 abs_victim = d.path / "abs-victim";
  commit_set(dir.string(), "old");
  write(rel_victim, "outside, relative");
  write(abs_victim, "outside, absolute");
  write(dir / ".previous-99999/.old-set-aside", "\n");
  write(dir / ".staging-99999/manifest.json",
        manifest_json(R"(["../victim",")" + abs_victim.string() + R"("])", "test", "99999"));
  EXPECT_TRUE(next_writer_refused(dir));
  EXPECT_EQ(read(rel_victim), "outside, relative");
  EXPECT_EQ(read(abs_victim), "outside, absolute");
}

TEST(OutputSet, AManifestEntryThroughASymbolicLinkCannotDeleteAnOutsideFile) {
  TempDir d;
  const fs::path dir = d.path / "out", outside = d.path / "outside";
  write(outside / "file.txt", "outside");
  fs::create_directories(dir);
  fs::create_directory_symlink(outside, dir / "lnk");
  write(dir / "manifest.json", manifest_json(R"(["lnk/file.txt"])"));
  try {
    OutputSet s(dir.string(), "test");
    FAIL() << "a manifest listing a file behind a symbolic link was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("lnk/file.txt"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(next_writer_refused(dir));
  EXPECT_EQ(read(outside / "file.txt"), "outside");
}

TEST(OutputSet, AManifestEntryWithDotDotCannotMoveAnOutsideFileIn) {
  TempDir d;
  const fs::path dir = d.path / "out";
  write(d.path / "v.txt", "outside");
  write(dir / "manifest.json", manifest_json(R"(["../v.txt"])"));
  EXPECT_TRUE(next_writer_refused(dir));
  EXPECT_EQ(read(d.path / "v.txt"), "outside");
  EXPECT_FALSE(fs::exists(dir / "v.txt"));
}

TEST(OutputSet, APlantedJournalIsNeverFollowedThroughASymbolicLink) {
  TempDir d;
  const fs::path dir = d.path / "out", outside = d.path / "outside";
  write(outside / "a.csv", "outside a");
  write(outside / "secret.txt", "outside secret");
  commit_set(dir.string(), "old");
  // A journal directory that is a link out of DIR: its files must not be moved into DIR.
  fs::create_directory_symlink(outside, dir / ".previous-99998");
  EXPECT_TRUE(next_writer_refused(dir));
  EXPECT_EQ(read(outside / "a.csv"), "outside a");
  EXPECT_EQ(read(outside / "secret.txt"), "outside secret");
  fs::remove(dir / ".previous-99998");
  // A journal holding a link: it must not become a file of the set.
  fs::create_directories(dir / ".previous-99997");
  fs::create_symlink(outside / "secret.txt", dir / ".previous-99997/a.csv");
  EXPECT_TRUE(next_writer_refused(dir));
  EXPECT_FALSE(fs::is_symlink(dir / "a.csv"));
  EXPECT_EQ(read(dir / "a.csv"), "a old");
  EXPECT_EQ(read(outside / "secret.txt"), "outside secret");
}

TEST(OutputSet, APlantedLockLinkCannotTruncateAnOutsideFile) {
  TempDir d;
  const fs::path dir = d.path / "out";
  write(d.path / "precious.txt", "keep me");
  fs::create_directories(dir);
  fs::create_symlink(d.path / "precious.txt", dir / ".auvdx.lock");
  EXPECT_TRUE(next_writer_refused(dir));
  EXPECT_EQ(read(d.path / "precious.txt"), "keep me");
}

TEST(OutputSet, ANewFileIsNeverWrittenThroughASymbolicLink) {
  TempDir d;
  const fs::path dir = d.path / "out", outside = d.path / "outside";
  fs::create_directories(outside);
  fs::create_directories(dir);
  fs::create_directory_symlink(outside, dir / "sub");
  try {
    OutputSet s(dir.string(), "test");
    s.write("sub/b.txt", "b");
    s.commit();
  } catch (const InputError&) {
  }
  EXPECT_FALSE(fs::exists(outside / "b.txt"));
}

TEST(OutputSet, APlantedStagingLinkIsNotWrittenThrough) {
  TempDir d;
  const fs::path dir = d.path / "out", outside = d.path / "outside";
  fs::create_directories(outside);
  fs::create_directories(dir);
  // The staging name of this process, planted as a link out of DIR.
  fs::create_directory_symlink(outside, dir / (".staging-" + std::to_string(::getpid())));
  OutputSet s(dir.string(), "test");
  s.write("a.csv", "a");
  EXPECT_TRUE(fs::is_empty(outside));
  s.commit();
  EXPECT_TRUE(fs::is_empty(outside));
  EXPECT_EQ(read(dir / "a.csv"), "a");
}

// ---- another command's set -----------------------------------------------------------------

TEST(OutputSet, AnotherCommandsSetIsNotReplaced) {
  TempDir d;
  {
    OutputSet mc(d.str(), "auvdx montecarlo");
    mc.write("samples.csv", "samples");
    mc.commit();
  }
  try {
    OutputSet sim(d.str(), "auvdx simulate");
    FAIL() << "a simulate set was allowed to replace a montecarlo set";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(d.str()), std::string::npos) << m;
    EXPECT_NE(m.find("auvdx montecarlo"), std::string::npos) << m;
    EXPECT_NE(m.find("--replace"), std::string::npos) << m;
  }
  EXPECT_EQ(read(d.path / "samples.csv"), "samples");
  {
    OutputSet again(d.str(), "auvdx montecarlo");  // the same command replaces its own set
    again.write("samples.csv", "samples 2");
    again.commit();
  }
  EXPECT_EQ(read(d.path / "samples.csv"), "samples 2");
}

// ---- a failed commit -----------------------------------------------------------------------

/// True when DIR holds no journal directory (.previous-*).
bool journal_clean(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(".previous-", 0) == 0) return false;
  return true;
}

TEST(OutputSet, AFailedRenameDuringTheCommitPutsTheOldSetBackBeforeItThrows) {
  TempDir d;
  commit_set(d.str(), "old");
  {
    OutputSet s(d.str(), "test");
    s.write("a.csv", "a new");
    s.write("c.txt", "c new");
    s.write("sub/b.txt", "b new");
    // c.txt becomes a non-empty directory before the commit: its rename fails after a.csv
    // was moved in and the old set aside.
    write(d.path / "c.txt/inside", "x");
    EXPECT_ANY_THROW(s.commit());
  }
  EXPECT_EQ(read(d.path / "a.csv"), "a old");
  EXPECT_EQ(read(d.path / "sub/b.txt"), "b old");
  EXPECT_EQ(manifest_files(d.str()), (std::vector<std::string>{"a.csv", "sub/b.txt"}));
  EXPECT_TRUE(journal_clean(d.path));
}

/// A small tmpfs mounted at `dir` for one test (tests run as root in CI); unmounted at the end.
struct SmallDisk {
  fs::path dir;
  bool mounted = false;
  explicit SmallDisk(const fs::path& d, const char* opts) : dir(d) {
    fs::create_directories(dir);
    mounted = ::mount("tmpfs", dir.c_str(), "tmpfs", 0, opts) == 0;
  }
  ~SmallDisk() {
    if (mounted) ::umount(dir.c_str());
  }
};

/// Creates empty files in `dir` until the disk has no inode left; returns how many.
int fill_inodes(const fs::path& dir) {
  fs::create_directories(dir);
  int n = 0;
  while (true) {
    std::ofstream f(dir / std::to_string(n));
    if (!f) return n;
    ++n;
  }
}

TEST(OutputSet, AFullDiskDuringTheCommitLeavesTheOldSet) {
  TempDir d;
  SmallDisk disk(d.path / "disk", "size=1m,nr_inodes=64");
  if (!disk.mounted) GTEST_SKIP() << "mounting a tmpfs is not permitted here";
  const fs::path dir = disk.dir / "out";
  commit_set(dir.string(), "old");
  {
    OutputSet s(dir.string(), "test");
    s.write("a.csv", "a new");
    s.write("sub/b.txt", "b new");
    const int filled = fill_inodes(disk.dir / "filler");
    ASSERT_GT(filled, 0);
    // Two inodes left: the staged manifest and the journal directory fit, the journal's
    // sub-directory does not (after a.csv was set aside).
    fs::remove(disk.dir / "filler" / std::to_string(filled - 1));
    fs::remove(disk.dir / "filler" / std::to_string(filled - 2));
    EXPECT_ANY_THROW(s.commit());
  }
  EXPECT_EQ(read(dir / "a.csv"), "a old");
  EXPECT_EQ(read(dir / "sub/b.txt"), "b old");
  EXPECT_EQ(manifest_files(dir.string()), (std::vector<std::string>{"a.csv", "sub/b.txt"}));
  EXPECT_TRUE(journal_clean(dir));
}

// ---- the commands --------------------------------------------------------------------------

struct Result {
  int code;
  std::string out;
};

/// Runs a shell command; its exit code and its stdout and stderr together.
Result sh(const std::string& cmd) {
  const fs::path log =
      fs::temp_directory_path() / ("auvdx-output-set-cli-" + std::to_string(::getpid()) + ".txt");
  const int st = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
  Result r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, read(log)};
  fs::remove(log);
  return r;
}

std::string simulate(const fs::path& out, const std::string& extra = "") {
  return std::string(AUVDX_BIN) + " simulate --scenario " + AUVDX_DATA_DIR +
         "/scenarios/qv-linear.yaml --duration 2 --out " + out.string() + extra;
}

TEST(OutputSetCli, SimulateRefusesToReplaceAMonteCarloSetWithoutReplace) {
  TempDir d;
  const fs::path mc = d.path / "mc";
  const Result m = sh("AUVDX_NO_GNUPLOT=1 " + std::string(AUVDX_BIN) + " montecarlo --scenario " +
                      AUVDX_DATA_DIR + "/scenarios/qv-linear.yaml --uncertainty " + AUVDX_DATA_DIR +
                      "/uncertainty/coefficients-20pct.yaml --samples 4 --out " + mc.string());
  ASSERT_EQ(m.code, 0) << m.out;
  ASSERT_TRUE(fs::exists(mc / "samples.csv"));
  const Result r = sh(simulate(mc));
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find(mc.string()), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("auvdx montecarlo"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--replace"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(mc / "samples.csv"));
  EXPECT_FALSE(fs::exists(mc / "timeseries.csv"));
  const Result forced = sh(simulate(mc, " --replace"));
  EXPECT_EQ(forced.code, 0) << forced.out;
  EXPECT_TRUE(fs::exists(mc / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(mc / "samples.csv"));
  const Result own = sh(simulate(mc));  // simulate replaces its own set
  EXPECT_EQ(own.code, 0) << own.out;
}

TEST(OutputSetCli, AReaderRefusesADirectoryWithAnInterruptedCommit) {
  TempDir d;
  const fs::path sw = d.path / "sweep";
  const Result s =
      sh(std::string(AUVDX_BIN) + " sweep --scenario " + AUVDX_DATA_DIR +
         "/scenarios/qv-linear.yaml --xg -0.1:0.1:2 --zg 0:0.2:2 --jobs 1 --out " + sw.string());
  ASSERT_EQ(s.code, 0) << s.out;
  // What a commit killed half-way leaves: a file of the old set aside, its new one not in.
  fs::create_directories(sw / ".previous-4242");
  fs::rename(sw / "envelope-qv.csv", sw / ".previous-4242/envelope-qv.csv");
  const Result r = sh("AUVDX_NO_GNUPLOT=1 " + std::string(AUVDX_BIN) + " report " + sw.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("interrupted commit"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("auvdx sweep"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(sw / "report.html"));
}

TEST(OutputSetCli, AFullDiskFailsSimulateWithExit1AndKeepsTheOldSet) {
  TempDir d;
  SmallDisk disk(d.path / "disk", "size=256k");
  if (!disk.mounted) GTEST_SKIP() << "mounting a tmpfs is not permitted here";
  const fs::path out = disk.dir / "sim";
  const Result first = sh(simulate(out));
  ASSERT_EQ(first.code, 0) << first.out;
  const std::string old_summary = read(out / "summary.json"), old_ts = read(out / "timeseries.csv");
  const Result full = sh(std::string(AUVDX_BIN) + " simulate --scenario " + AUVDX_DATA_DIR +
                         "/scenarios/qv-linear.yaml --duration 60 --out " + out.string());
  EXPECT_EQ(full.code, 1) << full.out;
  EXPECT_EQ(read(out / "summary.json"), old_summary);
  EXPECT_EQ(read(out / "timeseries.csv"), old_ts);
  EXPECT_TRUE(journal_clean(out));
}

TEST(OutputSet, AnAdoptedFileMayBeReplaced) {
  TempDir d;
  write(d.path / "report.html", "a report written before manifests existed");
  OutputSet s(d.str(), "report", {}, "report.html");
  s.adopt("report.html");
  s.write("report.html", "new");
  s.commit();
  EXPECT_EQ(read(d.path / "report.html"), "new");
}

}  // namespace
