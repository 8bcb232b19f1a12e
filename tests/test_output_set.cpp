// Output sets: one writer per directory, whole sets or nothing, recovery of an interrupted
// commit from every intermediate state the journal can leave.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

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
