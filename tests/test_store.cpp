// The results store (store.hpp): round trip, typed query columns, refusal of another study's
// store, resume after a stop and after kill -9 of the writing process, shards and merge.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/store.hpp"
#include "store_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;
using nlohmann::json;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "auvdx-test-store-XXXXXX").string();
    AUVDX_ASSERT(::mkdtemp(tmpl.data()) != nullptr, "mkdtemp");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string sub(const std::string& name) const {
    fs::create_directories(path_ / name);
    return (path_ / name).string();
  }

 private:
  fs::path path_;
};

// A toy study: point p → (p, sqrt(p) + 1/3), a status and a label; encoded as %.17g text.
struct Toy {
  long point = 0;
  double value = 0;
};

std::string encode_toy(const Toy& t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%ld %.17g", t.point, t.value);
  return buf;
}

Toy decode_toy(const std::string& s) {
  Toy t;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%ld %lg%c", &t.point, &t.value, &tail) != 2)
    throw InputError("store", "record", "not a toy record");
  return t;
}

Study<Toy> toy_study(std::size_t n, std::atomic<int>* evaluations = nullptr, int sleep_ms = 0) {
  Study<Toy> s;
  s.size = n;
  s.evaluate = [evaluations, sleep_ms](std::size_t p) {
    if (evaluations) ++*evaluations;
    if (sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    return Toy{static_cast<long>(p), std::sqrt(static_cast<double>(p)) + 1.0 / 3.0};
  };
  s.encode = encode_toy;
  s.decode = decode_toy;
  return s;
}

StoreSpec<Toy> toy_spec(const std::string& dir, const json& fp = {{"toy", {{"a", 1}}}},
                        const std::string& shard = "") {
  StoreSpec<Toy> sp;
  sp.dir = dir;
  sp.study = "toy";
  sp.command = {"toy", "--out", dir};
  sp.fingerprint = fp;
  sp.shard = parse_shard(shard);
  sp.columns = {{"value", ColumnType::kReal},
                {"parity", ColumnType::kText},
                {"point_again", ColumnType::kInteger}};
  sp.values = [](std::size_t p, const Toy& t) {
    return std::vector<Value>{t.value, std::string(p % 2 ? "odd" : "even"),
                              static_cast<long long>(t.point)};
  };
  return sp;
}

void expect_toy_complete(const std::vector<std::optional<Toy>>& stored) {
  for (std::size_t p = 0; p < stored.size(); ++p) {
    ASSERT_TRUE(stored[p].has_value()) << p;
    EXPECT_EQ(stored[p]->point, static_cast<long>(p));
    EXPECT_EQ(stored[p]->value, std::sqrt(static_cast<double>(p)) + 1.0 / 3.0);
  }
}

template <class F>
std::string input_error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

// A value of the store read back with the sqlite3 library (what a user's query sees).
std::string query_one(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sql;
  std::string out;
  if (sqlite3_step(st) == SQLITE_ROW) {
    const unsigned char* t = sqlite3_column_text(st, 0);
    out = t ? reinterpret_cast<const char*>(t) : "NULL";
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(Store, ShardSpecParsesAndRefusesClearly) {
  const ShardSpec s = parse_shard("2/3");
  EXPECT_EQ(s.index, 2u);
  EXPECT_EQ(s.count, 3u);
  EXPECT_TRUE(s.owns(1) && s.owns(4) && !s.owns(0) && !s.owns(2));
  EXPECT_EQ(s.text(), "2/3");
  EXPECT_FALSE(parse_shard("").active());
  for (const char* bad : {"0/3", "4/3", "1/0", "a/2", "2", "1/-2", "1/2/3", " 1/2"}) {
    const std::string msg = input_error_of([&] { parse_shard(bad); });
    EXPECT_NE(msg.find("--shard"), std::string::npos) << bad;
    EXPECT_NE(msg.find("1 <= K <= N"), std::string::npos) << msg;
  }
}

TEST(Store, RunsStoreTypedColumnsAndResumeComputesOnlyTheRest) {
  TempDir tmp;
  const std::string dir = tmp.sub("a");
  std::atomic<int> evals{0};
  const Study<Toy> study = toy_study(40, &evals);
  EngineOptions eo;
  eo.jobs = 2;
  eo.max_points = 15;
  std::vector<std::optional<Toy>> stored;
  StoredOutcome o1 = run_stored_study(study, toy_spec(dir), stored, eo);
  EXPECT_FALSE(o1.complete);
  EXPECT_GE(o1.computed, 15u);
  const int first = evals.load();
  // The query columns are typed.
  const std::string path = store_path(dir);
  EXPECT_EQ(query_one(path, "SELECT typeof(value) FROM runs LIMIT 1"), "real");
  EXPECT_EQ(query_one(path, "SELECT typeof(point_again) FROM runs LIMIT 1"), "integer");
  EXPECT_EQ(query_one(path, "SELECT count(*) FROM runs"), std::to_string(o1.computed));
  EXPECT_EQ(query_one(path, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(query_one(path, "SELECT value FROM metadata WHERE key='study'"), "toy");
  EXPECT_EQ(query_one(path, "SELECT value FROM metadata WHERE key='command'"),
            json({"toy", "--out", dir}).dump());

  eo.max_points = -1;
  StoredOutcome o2 = run_stored_study(study, toy_spec(dir), stored, eo);
  EXPECT_TRUE(o2.complete);
  EXPECT_EQ(o2.resumed, o1.computed);
  EXPECT_EQ(o2.resumed + o2.computed, 40u);
  EXPECT_EQ(evals.load(), 40);  // no point evaluated twice
  (void)first;
  expect_toy_complete(stored);
}

TEST(Store, AnotherStudysStoreIsRefusedNamingEachDifference) {
  TempDir tmp;
  const std::string dir = tmp.sub("a");
  std::vector<std::optional<Toy>> stored;
  EngineOptions eo;
  eo.jobs = 1;
  run_stored_study(toy_study(5), toy_spec(dir, {{"gains", {{"k_x", 0.2}, {"k_y", 1}}}}), stored,
                   eo);
  const std::string msg = input_error_of([&] {
    run_stored_study(toy_study(5), toy_spec(dir, {{"gains", {{"k_x", 0.3}, {"k_y", 1}}}}), stored,
                     eo);
  });
  EXPECT_NE(msg.find(store_path(dir)), std::string::npos) << msg;
  EXPECT_NE(msg.find("fingerprint.gains.k_x (was 0.2, now 0.3)"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("k_y"), std::string::npos) << msg;
  // A different number of points and a shard are differences too.
  const std::string msg2 = input_error_of([&] {
    run_stored_study(toy_study(6), toy_spec(dir, {{"gains", {{"k_x", 0.2}, {"k_y", 1}}}}, "1/2"),
                     stored, eo);
  });
  EXPECT_NE(msg2.find("points (was 5, now 6)"), std::string::npos) << msg2;
  EXPECT_NE(msg2.find("shard (was \"\", now \"1/2\")"), std::string::npos) << msg2;
  // A file that is not SQLite.
  const std::string other = tmp.sub("b");
  {
    std::FILE* f = std::fopen(store_path(other).c_str(), "wb");
    std::fputs("not a database, just text that is long enough to have a header........", f);
    std::fclose(f);
  }
  const std::string msg3 =
      input_error_of([&] { run_stored_study(toy_study(5), toy_spec(other), stored, eo); });
  EXPECT_NE(msg3.find("is not an auvdx store"), std::string::npos) << msg3;
}

TEST(Store, RecordEditedByHandIsDroppedAndRecomputed) {
  TempDir tmp;
  const std::string dir = tmp.sub("a");
  std::vector<std::optional<Toy>> stored;
  EngineOptions eo;
  eo.jobs = 1;
  run_stored_study(toy_study(8), toy_spec(dir), stored, eo);
  store_test::exec_sql(store_path(dir), "UPDATE runs SET record = 'garbage' WHERE point = 3");
  std::vector<std::string> notices;
  StoreSpec<Toy> sp = toy_spec(dir);
  sp.notice = [&](const std::string& s) { notices.push_back(s); };
  const StoredOutcome o = run_stored_study(toy_study(8), sp, stored, eo);
  EXPECT_EQ(o.dropped, 1u);
  EXPECT_EQ(o.computed, 1u);
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_NE(notices[0].find("dropped 1 record of " + store_path(dir)), std::string::npos)
      << notices[0];
  expect_toy_complete(stored);
}

// A record with its checksum copied onto another point, swapped with another point's, or
// taken from a store of another study is refused and its point computed again: the checksum
// binds a record to its study and point.
TEST(Store, RecordsCopiedSwappedOrFromAnotherStudyAreRecomputed) {
  TempDir tmp;
  const std::string dir = tmp.sub("a"), other = tmp.sub("b");
  std::vector<std::optional<Toy>> stored;
  EngineOptions eo;
  eo.jobs = 1;
  run_stored_study(toy_study(8), toy_spec(dir), stored, eo);
  run_stored_study(toy_study(8), toy_spec(other, {{"toy", {{"a", 2}}}}), stored, eo);
  const std::string path = store_path(dir);
  EXPECT_EQ(query_one(path, "PRAGMA application_id"), std::to_string(Store::kApplicationId));
  EXPECT_EQ(query_one(path, "PRAGMA user_version"), std::to_string(Store::kSchemaVersion));
  // Point 1 onto point 0; points 4 and 5 swapped; point 6 from the other study.
  store_test::exec_sql(path,
                       "UPDATE runs SET (record, checksum) = (SELECT record, checksum FROM runs "
                       "WHERE point = 1) WHERE point = 0");
  store_test::exec_sql(path,
                       "CREATE TEMP TABLE t AS SELECT point, record, checksum FROM runs WHERE "
                       "point IN (4, 5); UPDATE runs SET (record, checksum) = (SELECT record, "
                       "checksum FROM t WHERE t.point = 9 - runs.point) WHERE point IN (4, 5)");
  store_test::exec_sql(path, "ATTACH DATABASE '" + store_path(other) +
                                 "' AS o; UPDATE runs SET (record, checksum) = (SELECT record, "
                                 "checksum FROM o.runs WHERE point = 6) WHERE point = 6");
  std::atomic<int> evals{0};
  std::vector<std::string> notices;
  StoreSpec<Toy> sp = toy_spec(dir);
  sp.notice = [&](const std::string& s) { notices.push_back(s); };
  const StoredOutcome o = run_stored_study(toy_study(8, &evals), sp, stored, eo);
  EXPECT_EQ(o.dropped, 4u);
  EXPECT_EQ(evals.load(), 4);
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_NE(notices[0].find("dropped 4 records"), std::string::npos) << notices[0];
  expect_toy_complete(stored);
  // The checksum is the one record_checksum gives (what the file comment documents).
  const StoreMetadata md = read_store_metadata(path);
  EXPECT_EQ(query_one(path, "SELECT checksum FROM runs WHERE point = 3"),
            record_checksum(md, 3, query_one(path, "SELECT record FROM runs WHERE point = 3")));
}

// A store of the first schema (no header, no checksums) is refused naming both versions; a
// SQLite file of another application is refused and left byte for byte as it was.
TEST(Store, OlderSchemasAndForeignDatabasesAreRefusedUnchanged) {
  TempDir tmp;
  std::vector<std::optional<Toy>> stored;
  EngineOptions eo;
  eo.jobs = 1;
  const std::string old = tmp.sub("old");
  store_test::exec_sql(store_path(old),
                       "CREATE TABLE metadata (key TEXT PRIMARY KEY, value TEXT); INSERT INTO "
                       "metadata VALUES ('schema_version', '1'); CREATE TABLE runs (point "
                       "INTEGER PRIMARY KEY, value REAL, parity TEXT, point_again INTEGER, "
                       "record TEXT NOT NULL)");
  const std::string msg =
      input_error_of([&] { run_stored_study(toy_study(5), toy_spec(old), stored, eo); });
  EXPECT_NE(msg.find("older auvdx (store schema 1)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("reads schema 2"), std::string::npos) << msg;
  const std::string foreign = tmp.sub("foreign");
  store_test::exec_sql(store_path(foreign),
                       "PRAGMA journal_mode=WAL; CREATE TABLE customers (name TEXT); INSERT INTO "
                       "customers VALUES ('x')");
  const std::string before = query_one(store_path(foreign), "SELECT count(*) FROM sqlite_master");
  const std::string msg2 =
      input_error_of([&] { run_stored_study(toy_study(5), toy_spec(foreign), stored, eo); });
  EXPECT_NE(msg2.find(store_path(foreign) + ": is not an auvdx store"), std::string::npos) << msg2;
  EXPECT_EQ(query_one(store_path(foreign), "SELECT count(*) FROM sqlite_master"), before);
  EXPECT_EQ(query_one(store_path(foreign), "PRAGMA application_id"), "0");
  // An empty file holds nothing: it becomes the store.
  const std::string empty = tmp.sub("empty");
  std::FILE* f = std::fopen(store_path(empty).c_str(), "wb");
  std::fclose(f);
  EXPECT_TRUE(run_stored_study(toy_study(5), toy_spec(empty), stored, eo).complete);
}

// The writer is killed with SIGKILL while it commits; every point it committed reads back.
TEST(Store, StoreOfAKilledProcessKeepsEveryCommittedPoint) {
  TempDir tmp;
  const std::string dir = tmp.sub("a");
  const std::size_t n = 400;
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::vector<std::optional<Toy>> stored;
    EngineOptions eo;
    eo.jobs = 1;  // no threads after fork
    run_stored_study(toy_study(n, nullptr, 2), toy_spec(dir), stored, eo);
    ::_exit(0);
  }
  // Wait until the child has committed a good number of points, then kill it mid-study.
  const std::string path = store_path(dir);
  long seen = 0;
  for (int i = 0; i < 1000 && seen < 40; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    seen = store_test::committed_rows(path);
  }
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GE(seen, 40);
  std::atomic<int> evals{0};
  std::vector<std::optional<Toy>> stored;
  EngineOptions eo;
  eo.jobs = 2;
  const StoredOutcome o = run_stored_study(toy_study(n, &evals), toy_spec(dir), stored, eo);
  EXPECT_GE(o.resumed, static_cast<std::size_t>(seen));
  EXPECT_LT(o.resumed, n);
  EXPECT_EQ(o.dropped, 0u);
  EXPECT_EQ(static_cast<std::size_t>(evals.load()), n - o.resumed);
  EXPECT_TRUE(o.complete);
  expect_toy_complete(stored);
}

TEST(Store, ShardsMergeIntoTheUnshardedStore) {
  TempDir tmp;
  const std::size_t n = 23;
  EngineOptions eo;
  eo.jobs = 2;
  std::vector<std::string> shards;
  for (int k = 1; k <= 3; ++k) {
    const std::string d = tmp.sub("shard" + std::to_string(k));
    std::vector<std::optional<Toy>> stored;
    StoreSpec<Toy> sp = toy_spec(d, {{"toy", {{"a", 1}}}}, std::to_string(k) + "/3");
    sp.command = {"toy", "--out", d, "--shard", std::to_string(k) + "/3", "--jobs", "2"};
    const StoredOutcome o = run_stored_study(toy_study(n), sp, stored, eo);
    EXPECT_TRUE(o.complete);
    EXPECT_EQ(o.total, (n + 3 - static_cast<std::size_t>(k)) / 3);
    for (std::size_t p = 0; p < n; ++p)
      EXPECT_EQ(stored[p].has_value(), p % 3 == std::size_t(k - 1));
    shards.push_back(d);
  }
  const std::string out = tmp.sub("merged");
  const StoreMetadata md = merge_stores(out, shards);
  EXPECT_FALSE(md.shard.active());
  EXPECT_EQ(md.command,
            (std::vector<std::string>{"toy", "--out", fs::absolute(out).string(), "--jobs", "2"}));
  // The merged store is the unsharded study's: a run on it computes nothing.
  std::atomic<int> evals{0};
  std::vector<std::optional<Toy>> stored;
  const StoredOutcome o = run_stored_study(toy_study(n, &evals), toy_spec(out), stored, eo);
  EXPECT_TRUE(o.complete);
  EXPECT_EQ(evals.load(), 0);
  expect_toy_complete(stored);
  EXPECT_EQ(query_one(store_path(out), "SELECT count(*) FROM runs WHERE parity = 'odd'"), "11");

  // Refusals: a store already there; overlapping, missing, other studies.
  EXPECT_NE(input_error_of([&] { merge_stores(out, shards); }).find("already exists"),
            std::string::npos);
  const std::string overlap = input_error_of([&] {
    merge_stores(tmp.sub("m2"), {shards[0], shards[1], shards[2], shards[0]});
  });
  EXPECT_NE(overlap.find("overlap"), std::string::npos) << overlap;
  EXPECT_NE(overlap.find(shards[0]), std::string::npos) << overlap;
  const std::string missing = input_error_of([&] {
    merge_stores(tmp.sub("m3"), {shards[0], shards[2]});
  });
  EXPECT_NE(missing.find("8 of 23 points are in no shard (first: 1, 4, 7, 10, 13, 16, 19, 22)"),
            std::string::npos)
      << missing;
  const std::string other = tmp.sub("other");
  {
    std::vector<std::optional<Toy>> st;
    run_stored_study(toy_study(n), toy_spec(other, {{"toy", {{"a", 2}}}}, "2/3"), st, eo);
  }
  const std::string differ = input_error_of([&] {
    merge_stores(tmp.sub("m4"), {shards[0], other, shards[2]});
  });
  EXPECT_NE(differ.find(other), std::string::npos) << differ;
  EXPECT_NE(differ.find("fingerprint.toy.a (was 1, now 2)"), std::string::npos) << differ;
  EXPECT_FALSE(fs::exists(store_path(tmp.sub("m2"))));
  EXPECT_FALSE(fs::exists(store_path(tmp.sub("m4"))));
}

}  // namespace
