// A tuning resumes like every other study: its finished cost evaluations (and the runs of a
// robust space's Monte Carlo report) are in DIR/store.sqlite, and running the same command
// again replays the search, simulates only what is missing and writes the bytes of an
// uninterrupted run. A store of other inputs is refused naming what differs; a record edited
// in the store is dropped and computed again; ceres, which cannot resume, writes no store.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/tune/tune.hpp"
#include "store_test_support.hpp"
#include "test_support.hpp"
#include "tune_test_support.hpp"

namespace {

using namespace auvdx;
using namespace auvdx::studies;
using auvdx::test::kData;
using store_test::exec_sql;
using store_test::TempDir;

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  EXPECT_TRUE(f.good()) << path;
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

/// summary.json without its wall-clock field.
nlohmann::json summary_without_wall(const std::string& dir) {
  nlohmann::json j = nlohmann::json::parse(slurp(dir + "/summary.json"));
  j.erase("wall_s");
  return j;
}

/// Rows of DIR's store whose kind is `kind`.
long rows_of_kind(const std::string& dir, const std::string& kind) {
  sqlite3* db = nullptr;
  long n = -1;
  if (sqlite3_open_v2(store_path(dir).c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* st = nullptr;
    const std::string sql = "SELECT count(*) FROM runs WHERE kind = '" + kind + "'";
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr) == SQLITE_OK &&
        sqlite3_step(st) == SQLITE_ROW)
      n = sqlite3_column_int64(st, 0);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return n;
}

/// A tuning's command line and the same options as the library takes them.
struct Tuning {
  std::vector<std::string> args;
  TuneCommandOptions options;
};

Tuning plain_tuning(const std::string& out, const std::string& method = "heuristic") {
  Tuning t;
  t.args = {"--scenario", kData + "/scenarios/qv-linear.yaml",
            "--space",    kData + "/spaces/gains-qv.yaml",
            "--method",   method,
            "--budget",   "60",
            "--seed",     "7",
            "--jobs",     "2",
            "--out",      out};
  t.options.scenarios = {kData + "/scenarios/qv-linear.yaml"};
  t.options.space = kData + "/spaces/gains-qv.yaml";
  t.options.method = method;
  t.options.budget = 60;
  t.options.seed = "7";
  t.options.jobs = 2;
  t.options.out = out;
  return t;
}

Tuning robust_tuning(const std::string& out) {
  Tuning t;
  t.args = {"--scenario",   kData + "/scenarios/qv-linear.yaml",
            "--space",      kData + "/spaces/gains-qv-robust-cvar.yaml",
            "--method",     "nlopt:LN_BOBYQA",
            "--budget",     "12",
            "--seed",       "3",
            "--mc-samples", "8",
            "--jobs",       "2",
            "--out",        out};
  t.options.scenarios = {kData + "/scenarios/qv-linear.yaml"};
  t.options.space = kData + "/spaces/gains-qv-robust-cvar.yaml";
  t.options.method = "nlopt:LN_BOBYQA";
  t.options.budget = 12;
  t.options.seed = "3";
  t.options.mc_samples = 8;
  t.options.jobs = 2;
  t.options.out = out;
  return t;
}

void expect_same_outputs(const std::string& a, const std::string& b,
                         const std::vector<std::string>& files) {
  for (const std::string& f : files) EXPECT_EQ(slurp(a + "/" + f), slurp(b + "/" + f)) << f;
  EXPECT_EQ(summary_without_wall(a), summary_without_wall(b));
}

std::vector<std::string> resumed(std::vector<std::string> args) {
  args.push_back("--resume");
  return args;
}

const std::vector<std::string> kTuneFiles = {"gains.yaml", "history.csv", "timeseries-before.csv",
                                             "timeseries-after.csv"};

TEST(TuneResume, AnInterruptedTuningResumesToTheBytesOfAnUninterruptedOne) {
  TempDir tmp;
  const std::string whole = tmp / "whole", cut = tmp / "cut";
  tune_test::run_cli(plain_tuning(whole).args);

  // Interrupted by the stop token after 20 evaluations: 20 costs are stored.
  std::filesystem::create_directories(cut);
  std::size_t stored = 0;
  {
    TuneInputs in = prepare_tune(plain_tuning(cut).options);
    TuneStore store(cut, in, {}, {"tune"});
    in.store = &store;
    StopSource stop;
    long seen = 0;
    in.options.stop = stop.token();
    in.options.show_progress = true;
    in.options.on_evaluation = [&](long, double) {
      if (++seen == 20) stop.request_stop();
    };
    const TuneOutcome o = run_tune(in);
    // The evaluations of the batch in flight are finished, not thrown away.
    EXPECT_GE(o.result.evaluations, 20);
    EXPECT_LT(o.result.evaluations, 60);
    EXPECT_EQ(o.result.termination.rfind("interrupted", 0), 0u) << o.result.termination;
    stored = store.costs();
    EXPECT_EQ(static_cast<long>(stored), o.result.computed);
  }
  ASSERT_GT(stored, 0u);
  EXPECT_EQ(rows_of_kind(cut, "cost"), static_cast<long>(stored));

  // The resumed run takes those from the store and simulates only the others.
  std::size_t all = 0;
  {
    TuneInputs in = prepare_tune(plain_tuning(whole).options);
    all = TuneStore(whole, in, {}, {"tune"}).costs();
  }
  {
    TuneInputs in = prepare_tune(plain_tuning(cut).options);
    TuneStore store(cut, in, {}, {"tune"});
    EXPECT_EQ(store.resumed_costs(), stored);
    in.store = &store;
    in.options.show_progress = false;
    const TuneOutcome o = run_tune(in);
    EXPECT_EQ(o.result.evaluations, 60);
    EXPECT_EQ(o.result.computed, static_cast<long>(all - stored));
    EXPECT_EQ(store.costs(), all);
    EXPECT_EQ(tune_history_csv(*in.space, o.result), slurp(whole + "/history.csv"));
  }
  // The same command on the interrupted directory writes the uninterrupted run's files.
  tune_test::run_cli(resumed(plain_tuning(cut).args));
  expect_same_outputs(whole, cut, kTuneFiles);
}

TEST(TuneResume, EveryMethodReplaysItsSearchFromAPartialStore) {
  // Records missing anywhere in the store (not only at its end): the search still takes the
  // same path, for deterministic and stochastic algorithms, one start or several in parallel.
  for (const std::string method :
       {"nlopt:LN_BOBYQA", "nlopt:GN_ISRES", "nlopt:GN_CRS2_LM", "nlopt:GN_MLSL_LDS+LN_BOBYQA"}) {
    for (const int starts : {1, 3}) {
      SCOPED_TRACE(method + " with " + std::to_string(starts) + " starts");
      TempDir tmp;
      const std::string whole = tmp / "whole", part = tmp / "part";
      Tuning w = plain_tuning(whole, method), p = plain_tuning(part, method);
      for (Tuning* t : {&w, &p}) {
        t->args.insert(t->args.end(), {"--starts", std::to_string(starts)});
        t->options.starts = starts;
      }
      tune_test::run_cli(w.args);
      std::filesystem::copy(whole, part, std::filesystem::copy_options::recursive);
      const long before = rows_of_kind(part, "cost");
      exec_sql(store_path(part), "DELETE FROM runs WHERE point % 3 = 1");
      const long kept = rows_of_kind(part, "cost");
      ASSERT_LT(kept, before);
      TuneInputs in = prepare_tune(p.options);
      TuneStore store(part, in, {}, {"tune"});
      in.store = &store;
      in.options.show_progress = false;
      const TuneOutcome o = run_tune(in);
      // Only the missing costs are simulated: one start asks for a point it has evaluated at
      // most once; several starts may ask for the same missing point at once (each simulates
      // it).
      if (starts == 1) {
        EXPECT_EQ(o.result.computed, before - kept);
      }
      EXPECT_GE(o.result.computed, before - kept);
      EXPECT_LE(o.result.computed, o.result.evaluations - kept);
      EXPECT_EQ(static_cast<long>(store.costs()), before);
      EXPECT_EQ(tune_history_csv(*in.space, o.result), slurp(whole + "/history.csv"));
      EXPECT_EQ(summary_without_wall(whole)["termination"], o.result.termination);
    }
  }
}

TEST(TuneResume, ARobustTuningResumesItsMonteCarloReportAndAFinishedOneSimulatesNothing) {
  TempDir tmp;
  const std::string whole = tmp / "whole", part = tmp / "part";
  tune_test::run_cli(robust_tuning(whole).args);
  EXPECT_EQ(rows_of_kind(whole, "montecarlo"), 16);  // 8 draws × (tuned, start)
  EXPECT_EQ(rows_of_kind(whole, "cases"), 2);        // the start and the tuned point
  std::filesystem::copy(whole, part, std::filesystem::copy_options::recursive);
  const long costs = rows_of_kind(part, "cost");
  exec_sql(store_path(part), "DELETE FROM runs WHERE point % 2 = 0");
  const long costs_kept = rows_of_kind(part, "cost"), mc_kept = rows_of_kind(part, "montecarlo");
  ASSERT_LT(mc_kept, 16);
  {
    TuneInputs in = prepare_tune(robust_tuning(part).options);
    TuneStore store(part, in, {}, {"tune"});
    in.store = &store;
    in.options.show_progress = false;
    const TuneOutcome o = run_tune(in);
    EXPECT_EQ(o.result.computed, costs - costs_kept);
    EXPECT_EQ(o.mc_resumed, static_cast<std::size_t>(mc_kept));
    EXPECT_EQ(rows_of_kind(part, "montecarlo"), 16);
  }
  tune_test::run_cli(resumed(robust_tuning(part).args));
  expect_same_outputs(whole, part, kTuneFiles);
  for (const char* f : {"montecarlo/samples.csv", "montecarlo/summary.json"})
    EXPECT_EQ(slurp(whole + "/" + f), slurp(part + "/" + f)) << f;

  // A finished tuning: every cost and every Monte Carlo run comes from the store.
  TuneInputs in = prepare_tune(robust_tuning(whole).options);
  TuneStore store(whole, in, {}, {"tune"});
  in.store = &store;
  in.options.show_progress = false;
  const TuneOutcome o = run_tune(in);
  EXPECT_EQ(o.result.computed, 0);
  EXPECT_EQ(o.mc_resumed, 16u);
  ASSERT_TRUE(o.mc.has_value());
  EXPECT_EQ(o.mc->outcome.computed, 0u);
  EXPECT_EQ(rows_of_kind(whole, "cases"), 2);  // before and after came from the store
  EXPECT_EQ(o.after[0].indices.rms_e_L,
            summary_without_wall(whole)["cases"][0]["after"]["indices"]["RMS_e_L"].get<double>());
}

TEST(TuneResume, AStoreOfOtherInputsIsRefusedNamingWhatDiffersAndNothingIsWritten) {
  TempDir tmp;
  const std::string out = tmp / "out";
  tune_test::run_cli(plain_tuning(out).args);
  const std::string gains = slurp(out + "/gains.yaml");
  const long rows = rows_of_kind(out, "cost");
  const std::vector<std::pair<std::vector<std::string>, std::string>> changes = {
      {{"--seed", "8"}, "fingerprint.seed (was 7, now 8)"},
      {{"--budget", "61"}, "fingerprint.budget (was 60, now 61)"},
      {{"--method", "nlopt:LN_SBPLX"}, "fingerprint.method (was \"heuristic\", now"},
      {{"--set", "duration_s=30"}, "fingerprint.cases[0].scenario.duration_s"},
      {{"--space", kData + "/spaces/gains-and-cg.yaml"}, "fingerprint.space.free"},
      {{"--gains", kData + "/gains/eq27-qv-complex.yaml"},
       "fingerprint.cases[0].controller_settings"}};
  for (const auto& [flags, named] : changes) {
    std::vector<std::string> args = plain_tuning(out).args;
    for (std::size_t i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == flags[0]) args.erase(args.begin() + i, args.begin() + i + 2);
    }
    args.insert(args.end(), flags.begin(), flags.end());
    args.push_back("--resume");
    try {
      tune_test::run_cli(args);
      ADD_FAILURE() << flags[0] << " was not refused";
    } catch (const StoreMismatch& e) {
      EXPECT_NE(std::string(e.what()).find(named), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(store_path(out)), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(slurp(out + "/gains.yaml"), gains);
  EXPECT_EQ(rows_of_kind(out, "cost"), rows);
  // --jobs does not change the results: the same tuning with other threads resumes.
  std::vector<std::string> serial = resumed(plain_tuning(out).args);
  serial[11] = "1";
  ASSERT_EQ(serial[10], "--jobs");
  tune_test::run_cli(serial);
  EXPECT_EQ(slurp(out + "/gains.yaml"), gains);
  EXPECT_EQ(rows_of_kind(out, "cost"), rows);
  // Without --resume a tuning starts over: the store holds the new tuning's evaluations only.
  std::vector<std::string> other = plain_tuning(out).args;
  other[7] = "10";
  ASSERT_EQ(other[6], "--budget");
  tune_test::run_cli(other);
  EXPECT_EQ(rows_of_kind(out, "cost") + rows_of_kind(out, "cases"),
            store_test::committed_rows(store_path(out)));
  EXPECT_LE(rows_of_kind(out, "cost"), 10);
  EXPECT_EQ(nlohmann::json::parse(slurp(out + "/summary.json"))["evaluations"], 10);
}

TEST(TuneResume, AFileThatIsNotATuneStoreIsRefusedAndLeftAsItIs) {
  TempDir tmp;
  const std::string out = tmp / "out";
  std::filesystem::create_directories(out);
  std::ofstream(store_path(out)) << "not a database";
  for (const bool resume : {false, true}) {
    std::vector<std::string> args = plain_tuning(out).args;
    if (resume) args = resumed(args);
    EXPECT_THROW(tune_test::run_cli(args), InputError) << resume;
    EXPECT_EQ(slurp(store_path(out)), "not a database");
    EXPECT_FALSE(std::filesystem::exists(out + "/gains.yaml"));
  }
  // ceres cannot resume: refused before anything is written.
  std::vector<std::string> ceres = resumed(plain_tuning(tmp / "ceres", "ceres").args);
  try {
    tune_test::run_cli(ceres);
    ADD_FAILURE() << "ceres --resume was not refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "--resume");
    EXPECT_NE(e.problem().find("ceres does not resume"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(tmp / "ceres"));
}

TEST(TuneResume, AnEditedRecordIsDroppedAndComputedAgain) {
  TempDir tmp;
  const std::string whole = tmp / "whole", part = tmp / "part";
  tune_test::run_cli(plain_tuning(whole).args);
  std::filesystem::copy(whole, part, std::filesystem::copy_options::recursive);
  // A cost changed by hand (the record's text no longer matches its checksum).
  exec_sql(store_path(part),
           "UPDATE runs SET record = replace(record, '\"cost\":', '\"cost\":1') WHERE point = 4");
  TuneInputs in = prepare_tune(plain_tuning(part).options);
  std::string notice;
  TuneStore store(part, in, [&](const std::string& m) { notice = m; }, {"tune"});
  EXPECT_EQ(store.dropped(), 1u);
  EXPECT_NE(notice.find("dropped 1 record"), std::string::npos) << notice;
  in.store = &store;
  in.options.show_progress = false;
  const TuneOutcome o = run_tune(in);
  EXPECT_EQ(o.result.computed, 1);
  EXPECT_EQ(tune_history_csv(*in.space, o.result), slurp(whole + "/history.csv"));
}

TEST(TuneResume, CeresWritesNoStore) {
  TempDir tmp;
  const std::string out = tmp / "out";
  Tuning t = plain_tuning(out, "ceres");
  t.args[7] = "2";  // --budget
  ASSERT_EQ(t.args[6], "--budget");
  tune_test::run_cli(t.args);
  EXPECT_TRUE(std::filesystem::exists(out + "/gains.yaml"));
  EXPECT_FALSE(std::filesystem::exists(store_path(out)));
}

}  // namespace
