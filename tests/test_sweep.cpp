// Coupling sweeps: range parsing, parameter binding, the envelope on a hand-checkable grid,
// 1 vs 2 threads bit-identical, interruption (point budget, signal, torn checkpoint line) and
// resume equal to an uninterrupted run, and a different command on the same DIR refused.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/sweep.hpp"
#include "auvdx/studies/sweep/checkpoint.hpp"
#include "auvdx/studies/sweep_report.hpp"

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;

namespace {

std::string data(const std::string& rel) {
  return std::string(AUVDX_DATA_DIR) + "/" + rel;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One unique temporary directory per test process, removed when the process ends; each
// test's directories live inside it.
class TempRoot {
 public:
  TempRoot() {
    std::string tmpl = (fs::temp_directory_path() / "auvdx-test-sweep-XXXXXX").string();
    AUVDX_ASSERT(::mkdtemp(tmpl.data()) != nullptr, "mkdtemp");
    path_ = tmpl;
  }
  ~TempRoot() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

const fs::path& temp_root() {
  static TempRoot root;
  return root.path();
}

std::string fresh_dir(const std::string& name) {
  const fs::path d = temp_root() / name;
  fs::remove_all(d);
  return d.string();
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Message of the InputError thrown by f ("" if none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// 3 × 3 (x_g, z_g) grid on the linear trajectory, 40 s per run, QV and CL with gains (26).
SweepConfig small_config() {
  SweepConfig cfg;
  cfg.scenario_file = data("scenarios/qv-linear.yaml");
  cfg.axes.push_back(make_cg_axis("x_g", "-0.1:0.1:3"));
  cfg.axes.push_back(make_cg_axis("z_g", "0:0.3:3"));
  cfg.axes.push_back(parse_param_axis("duration_s=40"));
  cfg.threshold = parse_threshold("RMS_e_L=1.0");
  return cfg;
}

SweepRunOptions quiet(const std::string& dir, int jobs) {
  SweepRunOptions o;
  o.out_dir = dir;
  o.jobs = jobs;
  o.show_progress = false;
  return o;
}

}  // namespace

TEST(SweepRange, EvenlySpacedWithExactEnds) {
  const std::vector<double> v = parse_range("-0.3:0.3:21", "--xg", "x_g");
  ASSERT_EQ(v.size(), 21u);
  EXPECT_EQ(v.front(), -0.3);
  EXPECT_EQ(v.back(), 0.3);
  EXPECT_NEAR(v[10], 0.0, 1e-16);
  EXPECT_NEAR(v[1] - v[0], 0.03, 1e-15);
  EXPECT_EQ(parse_range("0:1:3", "--zg", "z_g"), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(parse_range("0.25", "--zg", "z_g"), (std::vector<double>{0.25}));
  EXPECT_EQ(parse_range("2:2:1", "--zg", "z_g"), (std::vector<double>{2.0}));
}

TEST(SweepRange, BadRangesFailClearly) {
  for (const char* bad : {"0:1", "0:1:0", "0:1:x", "0:1:2.5", "1:0:3", "a:1:3", "0:1:3:4", "",
                          "0:1:1", "nan:1:3", "0:inf:3", "-inf", "nan"}) {
    try {
      parse_range(bad, "--xg", "x_g");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const InputError& e) {
      // The flag is the source, the parameter the key, the bad value is in the problem.
      EXPECT_EQ(e.file(), "--xg") << bad;
      EXPECT_EQ(e.key(), "x_g") << bad;
      EXPECT_NE(e.problem().find("'" + std::string(bad) + "'"), std::string::npos) << e.what();
      EXPECT_NE(e.problem().find("a:b:n"), std::string::npos) << e.what();
    }
  }
}

TEST(SweepParams, BindsScenarioAndVehicleNames) {
  EXPECT_EQ(bind_param("W").kind, ParamKind::kErrorW);
  EXPECT_EQ(bind_param("disturbance_scale").kind, ParamKind::kDisturbanceScale);
  EXPECT_EQ(bind_param("initial_y_m").index, 1);
  EXPECT_EQ(bind_param("X_u_Ns_per_m").kind, ParamKind::kVehicleField);
  EXPECT_EQ(bind_param("damping_linear.X_u_Ns_per_m").field, bind_param("X_u_Ns_per_m").field);

  const RunSpec base = load_run(data("scenarios/qv-complex-1.yaml"));
  const double x0 = base.scenario().initial_pose[0];
  const Binding b({"tau_r_N_m", "initial_x_m", "W", "x_g"}, "--param");
  const std::vector<double> v{500.0, 1.5, 0.1, -0.2};
  const RunSpec s = b.apply(base, v);
  EXPECT_EQ(s.vehicle().params().tau_r_limit_N_m, 500.0);
  EXPECT_EQ(s.vehicle().actuator_limits()[2], 500.0);  // what the plant actually saturates at
  EXPECT_EQ(s.scenario().initial_pose[0], x0 + 1.5);
  EXPECT_EQ(s.controller().nominal.error_W, 0.1);
  EXPECT_EQ(s.vehicle().x_g_m(), -0.2);
  EXPECT_EQ(base.vehicle().x_g_m(), 0.05);  // the base run is unchanged
}

TEST(SweepParams, BadNamesAndValuesFailClearly) {
  const std::string unknown = input_error([] { parse_param_axis("foo=0:1:3"); });
  EXPECT_NE(unknown.find("unknown parameter"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("disturbance_scale"), std::string::npos) << unknown;  // lists allowed
  EXPECT_NE(unknown.find("actuator_limits.tau_r_N_m"), std::string::npos) << unknown;
  EXPECT_NE(input_error([] { parse_param_axis("x_g_m=0:1:3"); }).find("--xg"), std::string::npos);
  EXPECT_NE(input_error([] { parse_param_axis("x_g=0:1:3"); }).find("--xg"), std::string::npos);
  EXPECT_NE(input_error([] { parse_param_axis("K_p_Nms=0:1:3"); }).find("not used"),
            std::string::npos);
  EXPECT_NE(input_error([] { parse_param_axis("W"); }).find("NAME=a:b:n"), std::string::npos);
  const std::string range = input_error([] { parse_param_axis("tau_r_N_m=0:100:3"); });
  EXPECT_NE(range.find("outside the allowed range"), std::string::npos) << range;
  EXPECT_NE(input_error([] { parse_param_axis("W=0:1.5:4"); }).find("outside"), std::string::npos);
  EXPECT_NE(input_error([] { parse_threshold("RMS_e_X=1"); }).find("RMS_e_L"), std::string::npos);
  EXPECT_NE(input_error([] { parse_threshold("RMS_e_L=abc"); }).find("not a finite number"),
            std::string::npos);
  const Threshold t = parse_threshold("MIAE_y_e=0.25");
  EXPECT_EQ(t.index, "MIAE_y_e");
  EXPECT_EQ(t.value, 0.25);
}

TEST(SweepGrid, LastAxisFastest) {
  const std::vector<std::size_t> dims{3, 4, 2};
  EXPECT_EQ(grid_size(dims), 24u);
  EXPECT_EQ(point_coords(dims, 1), (std::vector<std::size_t>{0, 0, 1}));
  EXPECT_EQ(point_coords(dims, 2), (std::vector<std::size_t>{0, 1, 0}));
  EXPECT_EQ(point_coords(dims, 23), (std::vector<std::size_t>{2, 3, 1}));
  for (std::size_t p = 0; p < 24; ++p) EXPECT_EQ(point_index(dims, point_coords(dims, p)), p);
}

// Hand-checkable 4 × 5 grid (rows = x_g index, columns = z_g index); 1 = meets the threshold:
//   x0: 0 1 1 1 0        boundary:  0 1 0 1 0
//   x1: 0 1 1 1 1                   0 1 0 0 1
//   x2: 0 1 1 1 1                   0 1 1 0 0
//   x3: 0 0 0 1 1                   0 0 0 1 0
// A point of E is on the boundary when a 4-neighbour inside the grid is not in E; the grid's
// own edge does not count: (0,2), (2,4) and (3,4) touch the edge but all their in-grid
// neighbours are in E, so they are interior.
TEST(SweepEnvelope, HandCheckedGrid) {
  const std::vector<std::size_t> dims{4, 5};
  const std::vector<char> meets{0, 1, 1, 1, 0,  //
                                0, 1, 1, 1, 1,  //
                                0, 1, 1, 1, 1,  //
                                0, 0, 0, 1, 1};
  const Envelope e = compute_envelope(dims, meets);
  EXPECT_EQ(e.count, 13u);
  EXPECT_DOUBLE_EQ(e.fraction, 13.0 / 20.0);
  const std::vector<char> boundary{0, 1, 0, 1, 0,  //
                                   0, 1, 0, 0, 1,  //
                                   0, 1, 1, 0, 0,  //
                                   0, 0, 0, 1, 0};
  for (std::size_t p = 0; p < 20; ++p) {
    EXPECT_EQ(e.inside[p], meets[p]) << "point " << p;
    EXPECT_EQ(e.boundary[p], boundary[p]) << "point " << p;
  }
}

TEST(SweepEnvelope, OneDimensionalAndThreshold) {
  const Envelope e = compute_envelope({5}, {1, 1, 0, 1, 1});
  EXPECT_EQ(e.boundary, (std::vector<char>{0, 1, 0, 1, 0}));
  RowResult ok;
  ok.indices = {0.5};
  EXPECT_TRUE(meets_threshold(ok, 0, Threshold{"x", 0.5}));
  EXPECT_FALSE(meets_threshold(ok, 0, Threshold{"x", 0.49}));
  ok.status = RowStatus::kDiverged;  // a diverged run never meets it, whatever its index
  EXPECT_FALSE(meets_threshold(ok, 0, Threshold{"x", 10.0}));
}

TEST(SweepRun, OneAndTwoThreadsBitIdenticalAndEnvelopeMatchesCsv) {
  const SweepConfig cfg = small_config();
  const std::string d1 = fresh_dir("j1"), d2 = fresh_dir("j2");
  const SweepOutcome r1 = run_sweep(cfg, quiet(d1, 1));
  const SweepOutcome r2 = run_sweep(cfg, quiet(d2, 2));
  ASSERT_TRUE(r1.complete && r2.complete);
  EXPECT_EQ(r1.rows_computed, 18u);
  const std::string csv = slurp(d1 + "/sweep.csv");
  EXPECT_EQ(csv, slurp(d2 + "/sweep.csv"));
  EXPECT_EQ(slurp(d1 + "/summary.json"), slurp(d2 + "/summary.json"));
  EXPECT_EQ(slurp(d1 + "/envelope-qv.csv"), slurp(d2 + "/envelope-qv.csv"));

  // Recompute the QV envelope fraction from the CSV text alone.
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream hs(line);
    std::string h;
    while (std::getline(hs, h, ',')) header.push_back(h);
  }
  const auto col = [&](const std::string& name) {
    return std::find(header.begin(), header.end(), name) - header.begin();
  };
  long rows = 0, qv_in = 0, statuses_ok = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string x;
    while (std::getline(ls, x, ',')) f.push_back(x);
    ++rows;
    if (f[col("status")] == "ok") ++statuses_ok;
    if (f[col("controller")] == "qv" && f[col("status")] == "ok" &&
        std::stod(f[col("RMS_e_L")]) <= 1.0)
      ++qv_in;
  }
  EXPECT_EQ(rows, 18);
  EXPECT_GT(statuses_ok, 0);
  const auto sum = nlohmann::json::parse(slurp(d1 + "/summary.json"));
  EXPECT_EQ(sum["controllers"]["qv"]["envelope_points"].get<long>(), qv_in);
  EXPECT_DOUBLE_EQ(sum["controllers"]["qv"]["envelope_fraction"].get<double>(), qv_in / 9.0);
}

TEST(SweepRun, InterruptedByBudgetTornLineAndSignalResumesIdentically) {
  const SweepConfig cfg = small_config();
  const std::string ref = fresh_dir("ref"), d = fresh_dir("resume");
  ASSERT_TRUE(run_sweep(cfg, quiet(ref, 2)).complete);

  // 1) a point budget: 5 new rows, no final outputs yet.
  SweepRunOptions o = quiet(d, 2);
  o.max_points = 5;
  SweepOutcome r = run_sweep(cfg, o);
  EXPECT_FALSE(r.complete);
  EXPECT_EQ(r.rows_computed, 5u);
  EXPECT_FALSE(fs::exists(d + "/sweep.csv"));

  // 2) a torn last line, as after kill -9 in the middle of a write.
  {
    std::ofstream app(d + "/checkpoint.jsonl", std::ios::app);
    app << "{\"row\":17,\"status\":\"ok\",\"diverged_at_s\":0,\"reas";
  }

  // 3) a stop request (what the CLI's SIGINT handler sets) after 3 more rows: stops
  // scheduling, keeps what finished.
  o.max_points = -1;
  long seen = 0;
  std::atomic<bool> stop{false};
  o.stop = StopToken(&stop);
  o.on_row_done = [&](std::size_t) {
    if (++seen == 3) stop.store(true);
  };
  r = run_sweep(cfg, o);
  EXPECT_FALSE(r.complete);
  EXPECT_TRUE(r.interrupted_by_signal);
  EXPECT_EQ(r.rows_resumed, 5u);  // the torn line was dropped
  EXPECT_GE(r.rows_computed, 3u);
  const std::size_t after_signal = r.rows_resumed + r.rows_computed;

  // 4) resume to the end: nothing finished is recomputed; result identical.
  o.on_row_done = nullptr;
  stop.store(false);
  r = run_sweep(cfg, o);
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.rows_resumed, after_signal);
  EXPECT_EQ(r.rows_resumed + r.rows_computed, 18u);
  EXPECT_EQ(slurp(d + "/sweep.csv"), slurp(ref + "/sweep.csv"));
  EXPECT_EQ(slurp(d + "/summary.json"), slurp(ref + "/summary.json"));

  // 5) running again computes nothing.
  r = run_sweep(cfg, o);
  EXPECT_EQ(r.rows_computed, 0u);
  EXPECT_EQ(r.rows_resumed, 18u);
}

TEST(SweepRun, DifferentCommandOnSameDirRefused) {
  const std::string d = fresh_dir("refuse");
  SweepConfig cfg = small_config();
  SweepRunOptions o = quiet(d, 1);
  o.max_points = 2;
  run_sweep(cfg, o);
  SweepConfig other = cfg;
  other.axes[1] = make_cg_axis("z_g", "0:0.3:4");
  const std::string msg = input_error([&] { run_sweep(other, o); });
  EXPECT_NE(msg.find("different sweep"), std::string::npos) << msg;
  EXPECT_NE(msg.find("axes"), std::string::npos) << msg;
  EXPECT_NE(msg.find(d), std::string::npos) << msg;
  SweepConfig no_limits = cfg;
  no_limits.no_limits = true;
  EXPECT_NE(input_error([&] { run_sweep(no_limits, o); }).find("vehicle.limits_enforced"),
            std::string::npos);
  // --jobs and --max-points are not part of the command: the same sweep resumes.
  o.jobs = 2;
  o.max_points = -1;
  EXPECT_TRUE(run_sweep(cfg, o).complete);
}

TEST(SweepRun, CgOutsideTheHullIsAnInfeasiblePoint) {
  SweepConfig cfg = small_config();
  const VehicleParams v = load_vehicle(data("vehicles/ropos.yaml")).params();
  const double outside = 0.5 * v.length_m + 0.1;
  cfg.axes[0] = make_cg_axis("x_g", "0:" + fmt_exact(outside) + ":2");
  const SweepInputs in = load_inputs(cfg);
  // Rows: point 0 = (x_g 0, z_g 0) …; point 3 = (x_g outside, z_g 0).
  const RowResult inside = run_row(cfg, in, 0);
  const RowResult out = run_row(cfg, in, 3 * 2);
  EXPECT_NE(inside.status, RowStatus::kInfeasible);
  EXPECT_EQ(out.status, RowStatus::kInfeasible);
  EXPECT_TRUE(out.indices.empty());
  EXPECT_NE(out.reason.find("x_g"), std::string::npos) << out.reason;
  EXPECT_FALSE(meets_threshold(out, 0, Threshold{"RMS_e_L", 1e9}));
}

TEST(SweepReport, SentencesFiguresAndUnfinishedDir) {
  const SweepConfig cfg = small_config();
  const std::string d = fresh_dir("report");
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete);
  const SweepTable t = read_sweep(d);
  ASSERT_EQ(t.controllers, (std::vector<std::string>{"qv", "cl"}));
  EXPECT_EQ(t.threshold.index, "RMS_e_L");
  const auto sum = nlohmann::json::parse(slurp(d + "/summary.json"));
  const long n_qv = sum["controllers"]["qv"]["envelope_points"].get<long>();
  const std::vector<std::string> s = summary_sentences(t, "RMS_e_L", 1.0);
  ASSERT_FALSE(s.empty());
  char pct[16];
  std::snprintf(pct, sizeof pct, "%.0f %%", 100.0 * n_qv / 9.0);
  EXPECT_EQ(s[0], "QV meets RMS_e_L ≤ 1.000 on " + std::string(pct) + " of the grid (" +
                      std::to_string(n_qv) + " of 9 points).");
  // A tighter threshold than any value: nobody meets it.
  EXPECT_NE(summary_sentences(t, "RMS_e_L", 0.0)[0].find("0 %"), std::string::npos);
  EXPECT_NE(input_error([&] { summary_sentences(t, "RMS_e_X", 1.0); }).find("RMS_e_L"),
            std::string::npos);

  ReportOptions ro;
  const std::string html = slurp(write_report(t, ro));
  EXPECT_NE(html.find(s[0]), std::string::npos);
  if (gnuplot_available()) {
    for (const char* f : {"heatmap-qv.svg", "heatmap-cl.png", "heatmap-qv-minus-cl.svg"}) {
      EXPECT_TRUE(fs::exists(d + "/" + f)) << f;
      EXPECT_NE(html.find(std::string(f).substr(0, std::string(f).size() - 4)), std::string::npos);
    }
  }

  // A 1-D sweep gets a line plot instead of heat maps.
  SweepConfig one = cfg;
  one.axes[0] = make_cg_axis("x_g", "0.05");
  const std::string d1 = fresh_dir("report-1d");
  ASSERT_TRUE(run_sweep(one, quiet(d1, 2)).complete);
  write_report(read_sweep(d1), ro);
  if (gnuplot_available()) {
    EXPECT_TRUE(fs::exists(d1 + "/lines.svg"));
    EXPECT_FALSE(fs::exists(d1 + "/heatmap-qv.svg"));
  }

  // An unfinished sweep is not reported; the message says how to finish it.
  const std::string du = fresh_dir("report-unfinished");
  SweepRunOptions o = quiet(du, 1);
  o.max_points = 3;
  run_sweep(cfg, o);
  EXPECT_NE(input_error([&] { read_sweep(du); }).find("resume"), std::string::npos);
}

TEST(SweepRetune, TunesEachPointAndRefusesAFreeCg) {
  if (!retune_available()) GTEST_SKIP() << "built without the tuning library";
  SweepConfig cfg = small_config();
  cfg.retune = RetuneSettings{data("spaces/gains-and-cg.yaml"), 10, "nlopt:LN_BOBYQA", 1};
  const std::string msg = input_error([&] { load_inputs(cfg); });
  EXPECT_NE(msg.find("x_g"), std::string::npos) << msg;
  cfg.retune->space_file = data("spaces/gains-qv.yaml");
  const SweepInputs in = load_inputs(cfg);
  const std::size_t row = 4 * 2;  // point 4 = (x_g 0, z_g 0.15), QV
  const RowResult tuned = run_row(cfg, in, row);
  SweepConfig plain = cfg;
  plain.retune.reset();
  const RowResult untuned = run_row(plain, load_inputs(plain), row);
  ASSERT_TRUE(tuned.tuned);
  EXPECT_FALSE(untuned.tuned);
  EXPECT_EQ(tuned.tuned_gains.size(), kGainInfo.size());
  EXPECT_LE(tuned.tune_evaluations, 10);
  EXPECT_LE(tuned.tune_final_cost, tuned.tune_start_cost);
  // The tuner starts from the base gains and reports the gains it scored, which moved.
  std::vector<double> start;
  for (std::size_t i = 0; i < kGainInfo.size(); ++i)
    start.push_back(gain_ref(in.base[0].controller().gains.gains, static_cast<int>(i)));
  EXPECT_NE(tuned.tuned_gains, start);
  if (tuned.tune_final_cost < tuned.tune_start_cost) {
    EXPECT_NE(tuned.indices, untuned.indices);
  }
  EXPECT_EQ(run_row(cfg, in, row).indices, tuned.indices);  // deterministic
}

// ---------------------------------------------------------------------------------------
// Reliability (resolved fingerprint, checksummed records, lock, output set, report target,
// run limit, repeated flags, non-finite numbers, parsers that only throw).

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
  SweepRunOptions o = quiet(d, 1);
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
  EXPECT_TRUE(run_sweep(cfg, o).complete);
}

TEST(SweepFingerprint, CoversVehicleScenarioAxesThresholdAndNotFlags) {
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
  EXPECT_EQ(fp["threshold"]["value"].get<double>(), 1.0);
  EXPECT_EQ(sweep_fingerprint_json(cfg).find(in), std::string::npos);  // no file names
  edit_file(in + "/vehicle.yaml", "tau_u_N: 1400", "tau_u_N: 900");
  const auto fp2 = nlohmann::json::parse(sweep_fingerprint_json(cfg));
  EXPECT_EQ(fp2["vehicle"]["parameters"]["actuator_limits.tau_u_N"].get<double>(), 900.0);
  edit_file(in + "/scenario.yaml", "duration_s: 200", "duration_s: 150");
  EXPECT_EQ(nlohmann::json::parse(sweep_fingerprint_json(cfg))["scenario"]["duration_s"], 150.0);
}

// Finding: a hand-edited checkpoint line was accepted as a finished run.
TEST(SweepCheckpoint, EditedRecordIsDroppedAndRecomputed) {
  const SweepConfig cfg = small_config();
  const std::string ref = fresh_dir("ck-ref"), d = fresh_dir("ck-edit");
  ASSERT_TRUE(run_sweep(cfg, quiet(ref, 2)).complete);
  SweepRunOptions o = quiet(d, 1);
  o.max_points = 5;
  run_sweep(cfg, o);
  // Change the first record's RMS_e_L-like numbers without breaking the JSON.
  const std::string ck = d + "/checkpoint.jsonl";
  std::string text = slurp(ck);
  const std::size_t at = text.find("\"indices\":[") + 11;
  text.insert(at, "12345.5");
  text.erase(at + 7, text.find(',', at + 7) - (at + 7));
  write_text(ck, text);
  std::vector<std::string> notices;
  o.max_points = -1;
  o.notice = [&](const std::string& s) { notices.push_back(s); };
  const SweepOutcome r = run_sweep(cfg, o);
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.rows_dropped, 1u);
  EXPECT_EQ(r.rows_resumed, 4u);
  ASSERT_EQ(notices.size(), 1u);
  EXPECT_NE(notices[0].find("dropped 1 checkpoint record"), std::string::npos) << notices[0];
  EXPECT_EQ(slurp(d + "/sweep.csv"), slurp(ref + "/sweep.csv"));
}

TEST(SweepCheckpoint, RecordRoundTripAndMalformedRecordsThrow) {
  RowResult r;
  r.indices.assign(Indices::names().size(), 0.25);
  r.reason = "x";
  const std::string line = format_checkpoint_record(7, r);
  const CheckpointRecord back = parse_checkpoint_record(line, r.indices.size());
  EXPECT_EQ(back.row, 7u);
  EXPECT_EQ(back.result.indices, r.indices);
  std::string edited = line;
  edited.replace(edited.find("\"row\":7"), 7, "\"row\":8");
  EXPECT_NE(
      input_error([&] { parse_checkpoint_record(edited, r.indices.size()); }).find("checksum"),
      std::string::npos);
  const std::string deep(100000, '[');
  for (const std::string& bad :
       {std::string(), std::string("{"), std::string("null"), std::string("[1,2]"), deep,
        std::string("{\"row\":-1,\"checksum\":\"0\"}"), std::string("\xff\xfe"),
        line.substr(0, line.size() / 2)}) {
    EXPECT_THROW(parse_checkpoint_record(bad, r.indices.size()), InputError) << bad.substr(0, 40);
  }
  // Wrong number of indices for an ok run.
  EXPECT_THROW(parse_checkpoint_record(line, r.indices.size() + 1), InputError);
}

// Finding: two sweeps on one --out ran at once.
TEST(SweepOutputs, SecondWriterFailsNamingThePidAndOutputsAreOneSet) {
  const SweepConfig cfg = small_config();
  const std::string d = fresh_dir("lock");
  {
    const OutputSet holder(d, "auvdx sweep", {"command.json", "checkpoint.jsonl"});
    const std::string msg = input_error([&] { run_sweep(cfg, quiet(d, 1)); });
    EXPECT_NE(msg.find("pid " + std::to_string(::getpid())), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(d + "/command.json"));
  }
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete);
  std::vector<std::string> set = manifest_files(d);
  std::sort(set.begin(), set.end());
  EXPECT_EQ(set, (std::vector<std::string>{"envelope-cl.csv", "envelope-qv.csv", "summary.json",
                                           "sweep.csv"}));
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
  SweepRunOptions o = quiet(d, 1);
  o.max_runs = 17;  // the small grid has 18 runs
  EXPECT_NE(input_error([&] { run_sweep(small_config(), o); }).find("18"), std::string::npos);
  o.max_runs = 18;
  EXPECT_TRUE(run_sweep(small_config(), o).complete);
}

// Findings: --gains qv=A --gains qv=B kept the last; NaN passed --threshold of report.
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
  EXPECT_NE(cli_error({"sweep", "--scenario", sc, "--xg", "nan", "--out", d}).find("--xg"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(d));
  SweepConfig cfg = small_config();
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete);
  for (const char* bad : {"nan", "inf", "-inf"}) {
    const std::string m = cli_error({"report", d, std::string("--threshold=") + bad});
    EXPECT_NE(m.find("--threshold"), std::string::npos) << bad << ": " << m;
  }
}

// Finding: report --out overwrote whatever it was pointed at.
TEST(SweepReportTarget, RefusesFilesThatAreNotItsReports) {
  const SweepConfig cfg = small_config();
  const std::string d = fresh_dir("target");
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete);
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

// Issue 8: the report states the limits the sweep used, not the ROPOS defaults.
TEST(SweepReport, StatesTheActuatorLimitsTheSweepUsed) {
  const std::string in = fresh_dir("limits-inputs");
  fs::create_directories(in);
  fs::copy_file(data("vehicles/ropos.yaml"), in + "/vehicle.yaml");
  edit_file(in + "/vehicle.yaml", "tau_u_N: 1400", "tau_u_N: 900");
  SweepConfig cfg = small_config();
  cfg.scenario_file = scenario_copy(in, in + "/vehicle.yaml");
  const std::string d = fresh_dir("limits"), dn = fresh_dir("limits-off");
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete);
  const SweepTable t = read_sweep(d);
  EXPECT_TRUE(t.limits.known && t.limits.enforced);
  EXPECT_EQ(t.limits.tau_u_N, 900.0);
  const std::string html = slurp(write_report(t, ReportOptions{}));
  EXPECT_NE(html.find("|τ_u| ≤ 900 N"), std::string::npos);
  EXPECT_EQ(html.find("1400"), std::string::npos);
  cfg.no_limits = true;
  ASSERT_TRUE(run_sweep(cfg, quiet(dn, 2)).complete);
  const std::string off = slurp(write_report(read_sweep(dn), ReportOptions{}));
  EXPECT_NE(off.find("not enforced"), std::string::npos);
}

TEST(SweepReport, ColumnsAreReadByName) {
  const std::string d = fresh_dir("by-name");
  ASSERT_TRUE(run_sweep(small_config(), quiet(d, 2)).complete);
  const std::vector<std::string> before = summary_sentences(read_sweep(d), "MIAE_y_e", 0.5);
  // Reverse the column order of every line.
  const SweepCsv csv = parse_sweep_csv(slurp(d + "/sweep.csv"), "sweep.csv");
  std::string out;
  auto line = [&](std::vector<std::string> f) {
    std::reverse(f.begin(), f.end());
    for (std::string& x : f) x = "\"" + x + "\"";
    out += auvdx::join(f, ",") + "\n";
  };
  line(csv.columns);
  for (const auto& r : csv.rows) line(r);
  write_text(d + "/sweep.csv", out);
  EXPECT_EQ(summary_sentences(read_sweep(d), "MIAE_y_e", 0.5), before);
}

TEST(SweepReport, SweepCsvParserThrowsOnMalformedText) {
  const std::string ok = "point,x_g,controller,status,RMS_e_L,reason\n0,0,qv,ok,1.5,\"\"\n";
  const SweepCsv csv = parse_sweep_csv(ok, "s.csv");
  ASSERT_EQ(csv.rows.size(), 1u);
  EXPECT_EQ(csv.rows[0][csv.column("RMS_e_L", "s.csv")], "1.5");
  for (const std::string& bad :
       {std::string(), std::string("point,controller\n0,qv\n"),
        std::string("point,controller,status\n0,qv\n"),
        std::string("point,controller,status\n-1,qv,ok\n"),
        std::string("point,controller,status\n0,qv,fine\n"),
        std::string("point,point,controller,status\n0,0,qv,ok\n"),
        std::string("point,controller,status\n99999999999999999999,qv,ok\n"),
        std::string("\"point,controller,status\n")}) {
    EXPECT_THROW(parse_sweep_csv(bad, "s.csv"), InputError) << bad;
  }
}
