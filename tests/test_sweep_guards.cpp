// Sweep guards: the fingerprint of resolved inputs, checksummed store records, one writer
// per directory and whole output sets, run limits, refused flags, report targets, the report's
// reading of a finished sweep's store (typed, read-only, refusing edited or unfinished stores)
// and its limits sentence.
#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "sweep_test_support.hpp"

using namespace sweep_test;

namespace {

// A scenario in `dir` that names its own copy of the gains (26) and, if given, a vehicle
// file; everything else as data/scenarios/qv-linear.yaml.
std::string scenario_copy(const std::string& dir, const std::string& vehicle = "") {
  fs::create_directories(dir);
  fs::copy_file(data("gains/eq26-qv-linear.yaml"), dir + "/gains.yaml",
                fs::copy_options::overwrite_existing);
  std::string text = slurp(data("scenarios/qv-linear.yaml"));
  const std::string data_dir = std::string(AUVDX_DATA_DIR) + "/";
  for (std::size_t at; (at = text.find("../")) != std::string::npos;) text.replace(at, 3, data_dir);
  text.replace(text.find(data_dir + "gains/eq26-qv-linear.yaml"),
               (data_dir + "gains/eq26-qv-linear.yaml").size(), dir + "/gains.yaml");
  if (!vehicle.empty()) {
    const std::string ropos = data_dir + "vehicles/ropos.yaml";
    text.replace(text.find(ropos), ropos.size(), vehicle);
  }
  write_text(dir + "/scenario.yaml", text);
  return dir + "/scenario.yaml";
}

// Replaces the first `from` in file `path` by `to`.
void edit_file(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = slurp(path);
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  write_text(path, text);
}

// Runs `auvdx ARGS…` in process (the CLI11 app with the sweep and report commands); returns
// the InputError message ("" when the command ran without one).
std::string cli_error(std::vector<std::string> args) {
  CLI::App app("auvdx");
  CliContext ctx;
  register_sweep(app, ctx);
  register_report(app, ctx);
  std::reverse(args.begin(), args.end());
  try {
    app.parse(args);
  } catch (const InputError& e) {
    return e.what();
  } catch (const CLI::ParseError& e) {
    return std::string("CLI parse error: ") + e.what();
  }
  return "";
}

}  // namespace

// Finding: with only QV's gains given, CL's gains (from the scenario) were not fingerprinted;
// editing them between an interrupted run and its resume mixed two gain sets.
TEST(SweepFingerprint, EditingScenarioGainsBetweenRunAndResumeIsRefused) {
  const std::string in = fresh_dir("fp-inputs"), d = fresh_dir("fp-out");
  SweepConfig cfg = small_config();
  cfg.scenario_file = scenario_copy(in);
  cfg.gains_files = {data("gains/eq26-qv-linear.yaml"), ""};  // qv=FILE; cl: the scenario's
  ExecutionOptions o = quiet(d, 1);
  o.max_points = 2;
  run_sweep(cfg, o);
  edit_file(in + "/gains.yaml", "k_x_per_s: 0.2", "k_x_per_s: 0.3");
  const std::string msg = input_error([&] { run_sweep(cfg, o); });
  EXPECT_NE(msg.find("different sweep"), std::string::npos) << msg;
  EXPECT_NE(msg.find("controllers.cl.gains.k_x (was 0.2, now 0.3)"), std::string::npos) << msg;
  EXPECT_EQ(msg.find("controllers.qv"), std::string::npos) << msg;  // QV's gains did not change
  // The fingerprint holds values, not file names: the same gains under another name resume.
  edit_file(in + "/gains.yaml", "k_x_per_s: 0.3", "k_x_per_s: 0.2");
  fs::copy_file(data("gains/eq26-qv-linear.yaml"), in + "/same-qv.yaml");
  cfg.gains_files[0] = in + "/same-qv.yaml";
  o.max_points = -1;
  EXPECT_TRUE(run_sweep(cfg, o).complete());
}

TEST(SweepFingerprint, CoversVehicleScenarioAxesRequirementsAndNotFlags) {
  const std::string in = fresh_dir("fp2-inputs");
  SweepConfig cfg = small_config();
  fs::create_directories(in);
  fs::copy_file(data("vehicles/ropos.yaml"), in + "/vehicle.yaml");
  cfg.scenario_file = scenario_copy(in, in + "/vehicle.yaml");
  const auto fp = nlohmann::json::parse(sweep_fingerprint_json(cfg));
  EXPECT_EQ(fp["vehicle"]["parameters"]["actuator_limits.tau_u_N"].get<double>(), 1400.0);
  EXPECT_EQ(fp["controllers"]["qv"]["gains"]["k_x"].get<double>(), 0.2);
  EXPECT_EQ(fp["scenario"]["duration_s"].get<double>(), 200.0);
  EXPECT_EQ(fp["axes"][1]["values"].size(), 3u);
  EXPECT_EQ(fp["requirements"], nlohmann::json::array({"RMS_e_L<=1"}));
  EXPECT_EQ(sweep_fingerprint_json(cfg).find(in), std::string::npos);  // no file names
  edit_file(in + "/vehicle.yaml", "tau_u_N: 1400", "tau_u_N: 900");
  const auto fp2 = nlohmann::json::parse(sweep_fingerprint_json(cfg));
  EXPECT_EQ(fp2["vehicle"]["parameters"]["actuator_limits.tau_u_N"].get<double>(), 900.0);
  edit_file(in + "/scenario.yaml", "duration_s: 200", "duration_s: 150");
  EXPECT_EQ(nlohmann::json::parse(sweep_fingerprint_json(cfg))["scenario"]["duration_s"], 150.0);
}

// Finding: a hand-edited checkpoint line was accepted as a finished run. The store's records
// carry the same checksum: a record edited with sqlite3 is dropped and its row recomputed.
TEST(SweepCheckpoint, EditedRecordIsDroppedAndRecomputed) {
  const SweepConfig cfg = small_config();
  const std::string ref = fresh_dir("ck-ref"), d = fresh_dir("ck-edit");
  ASSERT_TRUE(run_sweep(cfg, quiet(ref, 2)).complete());
  ExecutionOptions o = quiet(d, 1);
  o.max_points = 5;
  run_sweep(cfg, o);
  // Change the first record's first index without breaking the JSON.
  exec_sql(store_path(d),
           "UPDATE runs SET record = replace(record, '\"indices\":[', '\"indices\":[12345.5,') "
           "WHERE point = (SELECT min(point) FROM runs)");
  exec_sql(store_path(d),
           "UPDATE runs SET record = replace(record, '12345.5,' || "
           "substr(record, instr(record, '12345.5,') + 8, "
           "instr(substr(record, instr(record, '12345.5,') + 8), ',')), '12345.5,') "
           "WHERE point = (SELECT min(point) FROM runs)");
  std::vector<std::string> notices;
  o.max_points = -1;
  o.notice = [&](const std::string& s) { notices.push_back(s); };
  const SweepResult r = run_sweep(cfg, o);
  ASSERT_TRUE(r.complete());
  EXPECT_EQ(r.outcome.dropped, 1u);
  EXPECT_EQ(r.outcome.resumed, 4u);
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_NE(notices[0].find("dropped 1 record"), std::string::npos) << notices[0];
  EXPECT_EQ(slurp(d + "/sweep.csv"), slurp(ref + "/sweep.csv"));
}

// A directory holding the JSONL checkpoint of an earlier auvdx is not mixed into a store.
TEST(SweepCheckpoint, DirectoryOfAnEarlierCheckpointIsRefused) {
  const std::string d = fresh_dir("legacy");
  fs::create_directories(d);
  write_text(d + "/command.json", "{}\n");
  write_text(d + "/checkpoint.jsonl", "");
  const std::string msg = input_error([&] { run_sweep(small_config(), quiet(d, 1)); });
  EXPECT_NE(msg.find("earlier auvdx"), std::string::npos) << msg;
  EXPECT_NE(msg.find("another --out DIR"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(store_path(d)));
}

// Finding: two sweeps on one --out ran at once.
TEST(SweepOutputs, SecondWriterFailsNamingThePidAndOutputsAreOneSet) {
  const SweepConfig cfg = small_config();
  const std::string d = fresh_dir("lock");
  {
    const OutputSet holder(d, "auvdx sweep", store_files());
    const std::string msg = input_error([&] { run_sweep(cfg, quiet(d, 1)); });
    EXPECT_NE(msg.find("pid " + std::to_string(::getpid())), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(store_path(d)));
  }
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete());
  std::vector<std::string> set = manifest_files(d);
  std::sort(set.begin(), set.end());
  EXPECT_EQ(set, (std::vector<std::string>{"envelope-cl.csv", "envelope-intervals.csv",
                                           "envelope-qv.csv", "summary.json", "sweep.csv"}));
}

// Finding: a 2-million-run grid was accepted without a word.
TEST(SweepOutputs, GridAboveTheRunLimitNeedsMaxRuns) {
  SweepConfig big = small_config();
  big.axes[0] = make_cg_axis("x_g", "-0.3:0.3:1001");
  big.axes[1] = make_cg_axis("z_g", "0:0.4:1001");
  const std::string d = fresh_dir("max-runs");
  const std::string msg = input_error([&] { run_sweep(big, quiet(d, 1)); });
  EXPECT_NE(msg.find("--max-runs"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2004002"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(d));  // refused before anything is written
  SweepConfig small = small_config();
  small.max_runs = 17;  // the small grid has 18 runs
  EXPECT_NE(input_error([&] { run_sweep(small, quiet(d, 1)); }).find("18"), std::string::npos);
  small.max_runs = 18;
  EXPECT_TRUE(run_sweep(small, quiet(d, 1)).complete());
}

// Findings: --gains qv=A --gains qv=B kept the last; NaN passed --threshold of report.
// Requirements and their deprecated spelling refuse non-finite values in both commands.
TEST(SweepCli, RepeatedGainsAndNonFiniteNumbersRefused) {
  const std::string d = fresh_dir("cli");
  const std::string sc = data("scenarios/qv-linear.yaml");
  const std::string qv = data("gains/eq26-qv-linear.yaml");
  const std::string twice = cli_error({"sweep", "--scenario", sc, "--xg", "0", "--zg", "0",
                                       "--gains", "qv=" + qv, "--gains", "qv=" + qv, "--out", d});
  EXPECT_NE(twice.find("--gains"), std::string::npos) << twice;
  EXPECT_NE(twice.find("twice"), std::string::npos) << twice;
  for (const char* thr : {"RMS_e_L=nan", "RMS_e_L=inf"}) {
    const std::string m = cli_error(
        {"sweep", "--scenario", sc, "--xg", "0", "--zg", "0", "--threshold", thr, "--out", d});
    EXPECT_NE(m.find("not a finite number"), std::string::npos) << m;
  }
  for (const char* req : {"RMS_e_L<=nan", "RMS_e_L>-inf"}) {
    const std::string m = cli_error(
        {"sweep", "--scenario", sc, "--xg", "0", "--zg", "0", "--require", req, "--out", d});
    EXPECT_NE(m.find("not a finite number"), std::string::npos) << m;
    EXPECT_NE(m.find("--require"), std::string::npos) << m;
  }
  EXPECT_NE(cli_error({"sweep", "--scenario", sc, "--xg", "nan", "--out", d}).find("--xg"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(d));
  SweepConfig cfg = small_config();
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete());
  for (const char* bad : {"nan", "inf", "-inf"}) {
    const std::string m = cli_error({"report", d, std::string("--threshold=") + bad});
    EXPECT_NE(m.find("--threshold"), std::string::npos) << bad << ": " << m;
  }
}

// Finding: report --out overwrote whatever it was pointed at.
TEST(SweepReportTarget, RefusesFilesThatAreNotItsReports) {
  const SweepConfig cfg = small_config();
  const std::string d = fresh_dir("target");
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete());
  const SweepTable t = read_sweep(d);
  const std::string csv = slurp(d + "/sweep.csv");
  ReportOptions ro;
  ro.out_html = d + "/sweep.csv";
  EXPECT_NE(input_error([&] { write_report(t, ro); }).find("not a coupling-sensitivity report"),
            std::string::npos);
  EXPECT_EQ(slurp(d + "/sweep.csv"), csv);
  const std::string fifo = d + "/fifo.html";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  ro.out_html = fifo;
  EXPECT_NE(input_error([&] { write_report(t, ro); }).find("not a regular file"),
            std::string::npos);
  EXPECT_TRUE(fs::is_fifo(fifo));
  fs::create_symlink(d + "/sweep.csv", d + "/link.html");
  ro.out_html = d + "/link.html";
  EXPECT_NE(input_error([&] { write_report(t, ro); }).find("not a regular file"),
            std::string::npos);
  EXPECT_NE(cli_error({"report", d, "--out", d + "/summary.json"}).find("--out"),
            std::string::npos);
  // A report it wrote may be replaced.
  ro.out_html = d + "/r.html";
  write_report(t, ro);
  EXPECT_NO_THROW(write_report(t, ro));
  for (const auto& e : fs::directory_iterator(d))  // no staging left behind
    EXPECT_EQ(e.path().filename().string().find(".report-staging"), std::string::npos);
}

// The report states the limits the sweep used, not the ROPOS defaults.
TEST(SweepReport, StatesTheActuatorLimitsTheSweepUsed) {
  const std::string in = fresh_dir("limits-inputs");
  fs::create_directories(in);
  fs::copy_file(data("vehicles/ropos.yaml"), in + "/vehicle.yaml");
  edit_file(in + "/vehicle.yaml", "tau_u_N: 1400", "tau_u_N: 900");
  SweepConfig cfg = small_config();
  cfg.scenario_file = scenario_copy(in, in + "/vehicle.yaml");
  const std::string d = fresh_dir("limits"), dn = fresh_dir("limits-off");
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete());
  const SweepTable t = read_sweep(d);
  EXPECT_TRUE(t.limits.known && t.limits.enforced);
  EXPECT_EQ(t.limits.tau_u_N, 900.0);
  const std::string html = slurp(write_report(t, ReportOptions{}));
  EXPECT_NE(html.find("|τ_u| ≤ 900 N"), std::string::npos);
  EXPECT_EQ(html.find("1400"), std::string::npos);
  cfg.run_params.add("--no-limits", "limits_enforced", 0.0);
  ASSERT_TRUE(run_sweep(cfg, quiet(dn, 2)).complete());
  const std::string off = slurp(write_report(read_sweep(dn), ReportOptions{}));
  EXPECT_NE(off.find("not enforced"), std::string::npos);
}

namespace {

// The files in DIR with their contents.
std::map<std::string, std::string> files_in(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out[e.path().filename().string()] = slurp(e.path().string());
  return out;
}

}  // namespace

// The report's table is the sweep's typed result: every row's status and indices as the
// sweep computed them, bit for bit, whatever sweep.csv holds.
TEST(SweepReport, TheTableIsTheSweepsResultNotItsCsv) {
  const std::string d = fresh_dir("typed");
  const SweepConfig cfg = small_config();
  const SweepResult res = run_sweep(cfg, quiet(d, 2));
  ASSERT_TRUE(res.complete());
  const SweepTable t = read_sweep(d);
  ASSERT_EQ(t.controllers, (std::vector<std::string>{"qv", "cl"}));
  ASSERT_EQ(t.columns, Indices::names());
  ASSERT_EQ(t.axis_values.size(), cfg.axes.size());
  for (std::size_t k = 0; k < cfg.axes.size(); ++k) {
    EXPECT_EQ(t.axis_names[k], cfg.axes[k].param.name);
    EXPECT_EQ(t.axis_values[k], cfg.axes[k].values);
  }
  ASSERT_EQ(res.rows.size(), 18u);
  for (std::size_t row = 0; row < res.rows.size(); ++row) {
    const RunOutcome& r = res.rows[row];
    EXPECT_EQ(t.status[row % 2][row / 2], r.status) << row;
    ASSERT_EQ(t.values[row % 2][row / 2].size(), r.indices.size()) << row;
    for (std::size_t i = 0; i < r.indices.size(); ++i)
      EXPECT_EQ(std::memcmp(&t.values[row % 2][row / 2][i], &r.indices[i], sizeof(double)), 0)
          << row << " " << Indices::names()[i];
  }
  const Requirements miae_y = parse_requirements({"MIAE_y_e<=0.5"}, "code", "requirements");
  const std::vector<std::string> before = summary_sentences(t, "MIAE_y_e", miae_y);
  const ReportFigureScript fig = report_figure_script(t, "RMS_e_L", t.requirements);
  write_text(d + "/sweep.csv", "point,controller,status\n0,qv,diverged\n");
  const SweepTable again = read_sweep(d);
  EXPECT_EQ(summary_sentences(again, "MIAE_y_e", miae_y), before);
  EXPECT_EQ(report_figure_script(again, "RMS_e_L", again.requirements).data_files, fig.data_files);
}

// A sweep run from code and the same sweep run by the CLI give the same report.
TEST(SweepReport, ASweepFromCodeAndFromTheCliGiveTheSameReport) {
  const std::string code = fresh_dir("from-code"), cli = fresh_dir("from-cli");
  SweepConfig cfg = small_config();
  ASSERT_TRUE(run_sweep(cfg, quiet(code, 2)).complete());
  ASSERT_EQ(cli_error({"sweep", "--scenario", data("scenarios/qv-linear.yaml"), "--xg",
                       "-0.1:0.1:3", "--zg", "0:0.3:3", "--param", "duration_s=40", "--require",
                       "RMS_e_L<=1.0", "--jobs", "1", "--out", cli}),
            "");
  const SweepTable a = read_sweep(code), b = read_sweep(cli);
  EXPECT_EQ(summary_sentences(a, "RMS_e_L", a.requirements),
            summary_sentences(b, "RMS_e_L", b.requirements));
  const ReportFigureScript fa = report_figure_script(a, "RMS_e_L", a.requirements);
  const ReportFigureScript fb = report_figure_script(b, "RMS_e_L", b.requirements);
  EXPECT_EQ(fa.script, fb.script);
  EXPECT_EQ(fa.data_files, fb.data_files);
  ASSERT_FALSE(fa.data_files.empty());
  std::string html_a = slurp(write_report(a, ReportOptions{}));
  std::string html_b = slurp(write_report(b, ReportOptions{}));
  for (std::size_t at; (at = html_a.find(code)) != std::string::npos;)
    html_a.replace(at, code.size(), "DIR");
  for (std::size_t at; (at = html_b.find(cli)) != std::string::npos;)
    html_b.replace(at, cli.size(), "DIR");
  EXPECT_EQ(html_a, html_b);
}

// The store is read read-only, and a store edited by hand, a sweep missing a run, a shard,
// another study's store or a summary.json of another grid are refused, naming the file.
TEST(SweepReport, RefusesAStoreThatIsNotAFinishedSweepNamingTheFile) {
  const std::string d = fresh_dir("tampered");
  ASSERT_TRUE(run_sweep(small_config(), quiet(d, 2)).complete());
  const std::string store = d + "/store.sqlite";
  const std::map<std::string, std::string> before = files_in(d);
  read_sweep(d);
  EXPECT_EQ(files_in(d), before);  // nothing written, no -wal or -shm created

  std::vector<StoredRecord> records;
  const StoreMetadata md = read_store(store, records);
  const std::string summary = slurp(d + "/summary.json");
  const auto refusal = [&](const StoreMetadata& m, const std::vector<StoredRecord>& r,
                           const std::string& sum) {
    try {
      sweep_table(sum, m, r, d);
    } catch (const InputError& e) {
      return std::vector<std::string>{e.file(), e.key(), e.problem()};
    }
    return std::vector<std::string>{};
  };
  ASSERT_EQ(refusal(md, records, summary), std::vector<std::string>{});
  StoreMetadata other = md;
  other.study = "montecarlo";
  EXPECT_EQ(refusal(other, records, summary)[1], "study");
  other = md;
  other.shard = parse_shard("1/2");
  EXPECT_NE(refusal(other, records, summary)[2].find("auvdx merge"), std::string::npos);
  std::string moved = summary;
  const std::size_t at = moved.find("-0.1,");
  ASSERT_NE(at, std::string::npos);
  moved.replace(at, 5, "-0.2,");
  const std::vector<std::string> grid = refusal(md, records, moved);
  ASSERT_EQ(grid.size(), 3u);
  EXPECT_EQ(grid[0], d + "/summary.json");
  EXPECT_EQ(grid[1], "axes");

  // A record edited with sqlite3: refused by its checksum, naming the store and the point.
  exec_sql(store, "UPDATE runs SET record = replace(record, '}', ' }') WHERE point = 3");
  const std::string edited = input_error([&] { read_sweep(d); });
  EXPECT_NE(edited.find(store), std::string::npos) << edited;
  EXPECT_NE(edited.find("point 3"), std::string::npos) << edited;
  EXPECT_NE(edited.find("checksum"), std::string::npos) << edited;
  // A row removed: the sweep is not finished.
  exec_sql(store, "DELETE FROM runs WHERE point = 3");
  const std::string missing = input_error([&] { read_sweep(d); });
  EXPECT_NE(missing.find(store), std::string::npos) << missing;
  EXPECT_NE(missing.find("17 of 18"), std::string::npos) << missing;
  EXPECT_NE(missing.find("resume"), std::string::npos) << missing;
  // No store beside sweep.csv.
  for (const std::string& f : store_files()) fs::remove(d + "/" + f);
  const std::string gone = input_error([&] { read_sweep(d); });
  EXPECT_NE(gone.find("store.sqlite"), std::string::npos) << gone;
  EXPECT_NE(gone.find("run the sweep again"), std::string::npos) << gone;

  // A shard of a sweep: it writes no outputs; the message says to merge.
  const std::string sh = fresh_dir("shard");
  ExecutionOptions o = quiet(sh, 1);
  o.shard = parse_shard("1/2");
  run_sweep(small_config(), o);
  const std::string shard = input_error([&] { read_sweep(sh); });
  EXPECT_NE(shard.find("shard 1/2"), std::string::npos) << shard;
  EXPECT_NE(shard.find("auvdx merge"), std::string::npos) << shard;
}
