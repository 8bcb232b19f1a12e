// What a study directory holds is data: the results store and auvdx merge through the auvdx
// command. A store copied from elsewhere may hold any metadata, any command and any record:
// merge runs only the recorded study's own inputs in this process and writes only under
// --out; a file that is not an auvdx store is refused and left unchanged; edited records are
// refused and computed again; shards of other options, read-only shards, empty --shard.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/store.hpp"
#include "store_test_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using auvdx::test::data;
using auvdx::test::files_of;
using auvdx::test::read_all;
using nlohmann::json;
using store_test::cat;
using store_test::exec_sql;
using store_test::Proc;
using store_test::quote;
using store_test::TempDir;

Proc run(const std::vector<std::string>& args, const std::string& cwd = "") {
  return store_test::run_shell(args, cwd);
}

bool has(const Proc& p, const std::string& s) {
  return p.output.find(s) != std::string::npos;
}

// Every entry under `dir` with its size and modification time (what a merge must not change).
std::map<std::string, std::string> listing(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    std::error_code ec;
    const auto t = fs::last_write_time(e.path(), ec).time_since_epoch().count();
    out[fs::relative(e.path(), dir).string()] =
        (e.is_regular_file() ? std::to_string(e.file_size()) : std::string("dir")) + "@" +
        std::to_string(t);
  }
  return out;
}

// A small Monte Carlo study: 8 draws of W, qv only, 5 s runs.
struct MonteCarlo {
  std::string uncertainty;
  std::vector<std::string> args(const std::string& out) const {
    return {AUVDX_BIN,       "montecarlo", "--scenario", data("scenarios/qv-linear.yaml"),
            "--uncertainty", uncertainty,  "--samples",  "8",
            "--controllers", "qv",         "--out",      out};
  }
};

MonteCarlo monte_carlo(const TempDir& tmp) {
  MonteCarlo mc{tmp / "w.yaml"};
  std::ofstream(mc.uncertainty) << "parameters:\n"
                                   "  - {name: duration_s, fixed: 5}\n"
                                   "  - {name: W, uniform: {lo: 0.0, hi: 0.4}}\n";
  return mc;
}

// Shards 1/2 and 2/2 of `mc` into tmp/NAME1 and tmp/NAME2 (with `extra` arguments each).
std::vector<std::string> shards(const TempDir& tmp, const MonteCarlo& mc, const std::string& name,
                                const std::vector<std::vector<std::string>>& extra = {{}, {}}) {
  std::vector<std::string> dirs;
  for (int k = 1; k <= 2; ++k) {
    const std::string d = tmp / (name + std::to_string(k));
    const Proc p = run(cat(mc.args(d), cat({"--shard", std::to_string(k) + "/2"},
                                           extra[static_cast<std::size_t>(k - 1)])));
    EXPECT_EQ(p.exit_code, 0) << p.output;
    dirs.push_back(d);
  }
  return dirs;
}

std::vector<std::string> merge(const std::string& out, const std::vector<std::string>& dirs) {
  return cat({AUVDX_BIN, "merge", "--out", out}, dirs);
}

// Sets metadata `key` of the store in `dir` to `value`.
void set_metadata(const std::string& dir, const std::string& key, const std::string& value) {
  std::string v;
  for (char c : value) v += c == '\'' ? std::string("''") : std::string(1, c);
  exec_sql(auvdx::studies::store_path(dir),
           "UPDATE metadata SET value = '" + v + "' WHERE key = '" + key + "'");
}

void expect_same_outputs(const std::string& a, const std::string& b,
                         const std::vector<std::string>& names) {
  const auto fa = files_of(a), fb = files_of(b);
  for (const std::string& f : names) {
    ASSERT_TRUE(fa.count(f) && fb.count(f)) << f;
    EXPECT_EQ(fa.at(f), fb.at(f)) << f;
  }
}

TEST(MergeTrust, ARecordedCommandIsNeverRun) {
  TempDir tmp;
  const MonteCarlo mc = monte_carlo(tmp);
  const std::vector<std::string> good = shards(tmp, mc, "s");
  const std::string victim = tmp / "victim";
  fs::create_directories(victim);
  struct Case {
    std::string study;
    std::vector<std::string> command;
    std::string expect;
  };
  const Case cases[] = {
      {"montecarlo", {"reproduce", "--readme-assets", victim}, "not the store's study"},
      {"reproduce", {"reproduce", "--readme-assets", victim}, "cannot be merged"},
      {"simulate", {"simulate", "--out", victim}, "cannot be merged"},
      {"montecarlo",
       {"montecarlo", "--scenario", data("scenarios/qv-linear.yaml"), "--uncertainty",
        mc.uncertainty, "--readme-assets", victim},
       "not those of a montecarlo run"},
      {"montecarlo", {"montecarlo", "--help"}, "not those of a montecarlo run"},
  };
  int i = 0;
  for (const Case& c : cases) {
    std::vector<std::string> dirs;
    for (const std::string& g : good) {
      const std::string d = g + "-case" + std::to_string(i);
      fs::copy(g, d, fs::copy_options::recursive);
      set_metadata(d, "study", c.study);
      set_metadata(d, "command", json(c.command).dump());
      dirs.push_back(d);
    }
    const std::string out = tmp / ("m" + std::to_string(i++));
    const Proc p = run(merge(out, dirs));
    EXPECT_EQ(p.exit_code, 2) << c.expect << "\n" << p.output;
    EXPECT_TRUE(has(p, c.expect)) << p.output;
    EXPECT_TRUE(has(p, dirs[0] + "/store.sqlite")) << p.output;
    EXPECT_TRUE(fs::is_empty(victim)) << c.expect;
    EXPECT_FALSE(fs::exists(out)) << c.expect;
  }
  // The real merge, from another directory: the outputs of one run, and nothing written but
  // --out (not the shards, not the recorded --out, not the working directory).
  const std::string elsewhere = tmp / "elsewhere";
  fs::create_directories(elsewhere);
  const auto before = listing(good[0]), before2 = listing(good[1]);
  const Proc p = run(merge(tmp / "merged", good), elsewhere);
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_TRUE(has(p, "0 computed")) << p.output;
  EXPECT_EQ(listing(good[0]), before);
  EXPECT_EQ(listing(good[1]), before2);
  EXPECT_TRUE(fs::is_empty(elsewhere));
  ASSERT_EQ(run(mc.args(tmp / "whole")).exit_code, 0);
  expect_same_outputs(tmp / "merged", tmp / "whole",
                      {"samples.csv", "summary.json", "report.html"});
}

TEST(MergeTrust, ShardsOfOtherRequirementsAreRefusedInEitherOrder) {
  TempDir tmp;
  const MonteCarlo mc = monte_carlo(tmp);
  const std::vector<std::string> dirs =
      shards(tmp, mc, "s", {{"--require", "RMS_e_L<=0.5"}, {"--require", "RMS_e_L<=5"}});
  for (const auto& order : {dirs, std::vector<std::string>{dirs[1], dirs[0]}}) {
    const std::string out = tmp / "m";
    const Proc p = run(merge(out, order));
    EXPECT_EQ(p.exit_code, 2) << p.output;
    EXPECT_TRUE(has(p, "--require 'RMS_e_L<=5'")) << p.output;
    EXPECT_TRUE(has(p, "--require 'RMS_e_L<=0.5'")) << p.output;
    EXPECT_TRUE(has(p, order[1])) << p.output;
    EXPECT_FALSE(fs::exists(out));
  }
  // The same options with other execution settings merge.
  const std::vector<std::string> same =
      shards(tmp, mc, "t", {{"--jobs", "1"}, {"--jobs", "2", "--max-points", "100"}});
  const Proc ok = run(merge(tmp / "ok", same));
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST(MergeTrust, InputsThatNoLongerGiveTheFingerprintAreRefusedNamingTheDifference) {
  TempDir tmp;
  const MonteCarlo mc = monte_carlo(tmp);
  const std::vector<std::string> dirs = shards(tmp, mc, "s");
  std::ofstream(mc.uncertainty) << "parameters:\n"
                                   "  - {name: duration_s, fixed: 5}\n"
                                   "  - {name: W, uniform: {lo: 0.0, hi: 0.3}}\n";
  const std::string out = tmp / "m";
  const Proc p = run(merge(out, dirs));
  EXPECT_EQ(p.exit_code, 2) << p.output;
  EXPECT_TRUE(has(p, "fingerprint.uncertainty")) << p.output;
  EXPECT_TRUE(has(p, "(was 0.4, now 0.3)")) << p.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(MergeTrust, ReadOnlyShardsMergeAndGainNoFile) {
  TempDir tmp;
  const MonteCarlo mc = monte_carlo(tmp);
  const std::vector<std::string> dirs = shards(tmp, mc, "s");
  const auto before = listing(dirs[0]);
  // Root ignores permission bits: the immutable attribute stops every write, root's too.
  auto chattr = [&](const char* flag) {
    bool ok = true;
    for (const std::string& d : dirs)
      for (const std::string& f : {d + "/store.sqlite", d})
        ok = std::system(
                 ("chattr " + std::string(flag) + " " + quote(f) + " 2>/dev/null").c_str()) == 0 &&
             ok;
    return ok;
  };
  if (!chattr("+i")) {
    chattr("-i");
    GTEST_SKIP() << "chattr +i is not available here";
  }
  const Proc p = run(merge(tmp / "m", dirs));
  chattr("-i");
  EXPECT_EQ(p.exit_code, 0) << p.output;
  EXPECT_FALSE(has(p, "readonly")) << p.output;
  EXPECT_EQ(listing(dirs[0]), before);
  EXPECT_TRUE(fs::exists(tmp / "m/samples.csv"));
}

TEST(StoreTrust, AFileThatIsNotAnAuvdxStoreIsRefusedAndLeftUnchanged) {
  TempDir tmp;
  const MonteCarlo mc = monte_carlo(tmp);
  const std::string real = tmp / "real";
  ASSERT_EQ(run(mc.args(real)).exit_code, 0);
  const std::string real_store = auvdx::studies::store_path(real);
  struct Case {
    std::string name, sql, expect;
  };
  const Case cases[] = {
      {"customers", "CREATE TABLE customers (name TEXT); INSERT INTO customers VALUES ('a')",
       "is not an auvdx store"},
      {"foreign-runs",
       "CREATE TABLE metadata (key TEXT PRIMARY KEY, value TEXT); CREATE TABLE runs (point "
       "INTEGER PRIMARY KEY, foo TEXT)",
       "is not an auvdx store"},
      // The header of an auvdx store over another runs table.
      {"header-only",
       "PRAGMA application_id = 1635087992; PRAGMA user_version = 2; CREATE TABLE metadata (key "
       "TEXT PRIMARY KEY, value TEXT); CREATE TABLE runs (point INTEGER PRIMARY KEY, foo TEXT)",
       "is not an auvdx store"},
      // A store of the first schema (no header).
      {"schema-1",
       "CREATE TABLE metadata (key TEXT PRIMARY KEY, value TEXT); INSERT INTO metadata VALUES "
       "('schema_version', '1'), ('tool_version', '0.9'); CREATE TABLE runs (point INTEGER "
       "PRIMARY KEY, record TEXT NOT NULL)",
       "older auvdx (store schema 1, auvdx 0.9)"},
  };
  for (const Case& c : cases) {
    const std::string d = tmp / c.name;
    fs::create_directories(d);
    exec_sql(auvdx::studies::store_path(d), c.sql);
    const std::string bytes = read_all(auvdx::studies::store_path(d));
    const Proc p = run(mc.args(d));
    EXPECT_EQ(p.exit_code, 2) << c.name << "\n" << p.output;
    EXPECT_TRUE(has(p, c.expect)) << c.name << "\n" << p.output;
    EXPECT_TRUE(has(p, auvdx::studies::store_path(d))) << p.output;
    EXPECT_EQ(read_all(auvdx::studies::store_path(d)), bytes) << c.name;
    EXPECT_FALSE(fs::exists(auvdx::studies::store_path(d) + "-wal")) << c.name;
    EXPECT_FALSE(fs::exists(d + "/samples.csv")) << c.name;
    // Nor is it merged.
    const Proc m = run(merge(tmp / "m", {d}));
    EXPECT_EQ(m.exit_code, 2) << c.name << "\n" << m.output;
    EXPECT_FALSE(fs::exists(tmp / "m"));
  }
  // A store path that is a symbolic link (to /dev/null) or a directory.
  for (const std::string& target : {std::string("/dev/null"), real_store}) {
    const std::string d = tmp / ("link" + std::to_string(target.size()));
    fs::create_directories(d);
    fs::create_symlink(target, auvdx::studies::store_path(d));
    const Proc p = run(mc.args(d));
    EXPECT_EQ(p.exit_code, 2) << p.output;
    EXPECT_TRUE(has(p, "is a symbolic link")) << p.output;
    EXPECT_FALSE(has(p, "disk full")) << p.output;
  }
  const std::string dir_store = tmp / "dir-store";
  fs::create_directories(auvdx::studies::store_path(dir_store));
  const Proc p = run(mc.args(dir_store));
  EXPECT_EQ(p.exit_code, 2) << p.output;
  EXPECT_TRUE(has(p, "is a directory")) << p.output;
}

TEST(StoreTrust, EmptyShardIsRefusedNamingTheForm) {
  TempDir tmp;
  const MonteCarlo mc = monte_carlo(tmp);
  for (const std::vector<std::string>& args :
       {cat(mc.args(tmp / "a"), {"--shard", ""}), cat(mc.args(tmp / "b"), {"--shard="}),
        std::vector<std::string>{AUVDX_BIN, "sweep", "--scenario", data("scenarios/qv-linear.yaml"),
                                 "--zg", "0:0.1:2", "--shard", "", "--out", tmp / "c"}}) {
    const Proc p = run(args);
    EXPECT_EQ(p.exit_code, 2) << p.output;
    EXPECT_TRUE(has(p, "--shard")) << p.output;
    EXPECT_TRUE(has(p, "K/N")) << p.output;
  }
  for (const char* d : {"a", "b", "c"}) EXPECT_FALSE(fs::exists(tmp / d)) << d;
}

// Sensitivity records: edited values, and an emptied `v` even with a valid checksum, are
// refused and computed again; the outputs stay those of the first run.
TEST(StoreTrust, EditedSensitivityRecordsAreRecomputedNeverUsed) {
  TempDir tmp;
  const std::string unc = tmp / "factors.yaml";
  std::ofstream(unc) << "parameters:\n"
                        "  - {name: W, uniform: {lo: 0.0, hi: 0.4}}\n"
                        "  - {name: disturbance_scale, uniform: {lo: 0.5, hi: 1.5}}\n";
  const std::string out = tmp / "morris";
  const std::vector<std::string> args = {AUVDX_BIN,        "sensitivity",
                                         "--method",       "morris",
                                         "--scenario",     data("scenarios/qv-linear.yaml"),
                                         "--controllers",  "qv",
                                         "--duration",     "5",
                                         "--uncertainty",  unc,
                                         "--trajectories", "2",
                                         "--bootstrap",    "10",
                                         "--out",          out};
  ASSERT_EQ(run(args).exit_code, 0);
  const auto first = files_of(out);
  const std::string path = auvdx::studies::store_path(out);
  const auvdx::studies::StoreMetadata md = auvdx::studies::read_store_metadata(path);
  auto column_of = [&](int point, const char* column) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    sqlite3_stmt* st = nullptr;
    sqlite3_prepare_v2(
        db,
        ("SELECT " + std::string(column) + " FROM runs WHERE point = " + std::to_string(point))
            .c_str(),
        -1, &st, nullptr);
    std::string r = sqlite3_step(st) == SQLITE_ROW
                        ? reinterpret_cast<const char*>(sqlite3_column_text(st, 0))
                        : "";
    sqlite3_finalize(st);
    sqlite3_close(db);
    return r;
  };
  auto record_of = [&](int point) { return column_of(point, "record"); };
  auto put = [&](int point, const std::string& record, const std::string& checksum) {
    std::string q;
    for (char c : record) q += c == '\'' ? std::string("''") : std::string(1, c);
    exec_sql(path, "UPDATE runs SET record = '" + q + "', checksum = '" + checksum +
                       "' WHERE point = " + std::to_string(point));
  };
  json edited = json::parse(record_of(1));
  edited["indices"][0] = 123.0;
  put(1, edited.dump(), column_of(1, "checksum"));  // a value edited by hand
  json emptied = json::parse(record_of(2));
  emptied["indices"] = json::array();
  put(2, emptied.dump(), auvdx::studies::record_checksum(md, 2, emptied.dump()));  // checksum too
  put(0, record_of(3), column_of(3, "checksum"));  // point 3's record and checksum on point 0
  const Proc p = run(args);
  ASSERT_EQ(p.exit_code, 0) << p.output;
  EXPECT_TRUE(has(p, "dropped 3 records")) << p.output;
  const auto again = files_of(out);
  for (const auto& [name, text] : first)
    if (name != "manifest.json" && name.find("store.sqlite") == std::string::npos) {
      ASSERT_TRUE(again.count(name)) << name;
      EXPECT_EQ(again.at(name), text) << name;
    }
}

}  // namespace
