// Coupling sweeps: range parsing, parameter binding, the envelope on a hand-checkable grid,
// 1 vs 2 threads bit-identical, interruption (point budget, signal, torn checkpoint line) and
// resume equal to an uninterrupted run, a different command on the same DIR refused, the
// report, --retune.
#include <gtest/gtest.h>

#include "sweep_test_support.hpp"

using namespace sweep_test;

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
}

TEST(SweepGrid, LastAxisFastest) {
  const std::vector<std::size_t> dims{3, 4, 2};
  EXPECT_EQ(grid_size(dims), 24u);
  EXPECT_EQ(point_coords(dims, 1), (std::vector<std::size_t>{0, 0, 1}));
  EXPECT_EQ(point_coords(dims, 2), (std::vector<std::size_t>{0, 1, 0}));
  EXPECT_EQ(point_coords(dims, 23), (std::vector<std::size_t>{2, 3, 1}));
  for (std::size_t p = 0; p < 24; ++p) EXPECT_EQ(point_index(dims, point_coords(dims, p)), p);
}

// Hand-checkable 4 × 5 grid (rows = x_g index, columns = z_g index); 1 = meets the requirements:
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

TEST(SweepEnvelope, OneDimensionalAndRequirements) {
  const Envelope e = compute_envelope({5}, {1, 1, 0, 1, 1});
  EXPECT_EQ(e.boundary, (std::vector<char>{0, 1, 0, 1, 0}));
  RunOutcome ok;
  ok.indices.assign(kIndexCount, 0.0);
  ok.indices[index_position(IndexId::kRmsEL)] = 0.5;
  const auto req = [](const char* t) { return parse_requirements({t}, "--require", "require"); };
  EXPECT_TRUE(meets(ok, req("RMS_e_L<=0.5")));
  EXPECT_FALSE(meets(ok, req("RMS_e_L<=0.49")));
  EXPECT_FALSE(meets(ok, req("RMS_e_L<0.5")));
  EXPECT_FALSE(fails(ok, req("RMS_e_L<=0.5")));
  EXPECT_TRUE(fails(ok, req("RMS_e_L>0.5")));
  ok.status = RunStatus::kDiverged;  // a diverged run never meets them, whatever its index
  EXPECT_FALSE(meets(ok, req("RMS_e_L<=10")));
  EXPECT_TRUE(fails(ok, req("RMS_e_L<=10")));
  EXPECT_TRUE(fails(ok, Requirements{})) << "diverging fails even with no requirement";
  ok.status = RunStatus::kInfeasible;  // nothing ran: neither
  EXPECT_FALSE(meets(ok, req("RMS_e_L<=10")));
  EXPECT_FALSE(fails(ok, req("RMS_e_L<=10")));
}

TEST(SweepRun, OneAndTwoThreadsBitIdenticalAndEnvelopeMatchesCsv) {
  const SweepConfig cfg = small_config();
  const std::string d1 = fresh_dir("j1"), d2 = fresh_dir("j2");
  const SweepResult r1 = run_sweep(cfg, quiet(d1, 1));
  const SweepResult r2 = run_sweep(cfg, quiet(d2, 2));
  ASSERT_TRUE(r1.complete() && r2.complete());
  EXPECT_EQ(r1.outcome.computed, 18u);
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

TEST(SweepRun, InterruptedByBudgetAndSignalResumesIdentically) {
  const SweepConfig cfg = small_config();
  const std::string ref = fresh_dir("ref"), d = fresh_dir("resume");
  ASSERT_TRUE(run_sweep(cfg, quiet(ref, 2)).complete());

  // 1) a point budget: 5 new rows, no final outputs yet.
  ExecutionOptions o = quiet(d, 2);
  o.max_points = 5;
  SweepResult r = run_sweep(cfg, o);
  EXPECT_FALSE(r.complete());
  EXPECT_EQ(r.outcome.computed, 5u);
  EXPECT_FALSE(fs::exists(d + "/sweep.csv"));

  EXPECT_TRUE(fs::exists(store_path(d)));

  // 2) a stop request (what the CLI's SIGINT handler sets) after 3 more rows: stops
  // scheduling, keeps what finished (one row per batch, so the stop lands between rows).
  o.max_points = -1;
  o.batch = 1;
  long seen = 0;
  std::atomic<bool> stop{false};
  o.stop = StopToken(&stop);
  o.on_point = [&](std::size_t) {
    if (++seen == 3) stop.store(true);
  };
  r = run_sweep(cfg, o);
  EXPECT_FALSE(r.complete());
  EXPECT_TRUE(r.outcome.stopped);
  EXPECT_EQ(r.outcome.resumed, 5u);
  EXPECT_GE(r.outcome.computed, 3u);
  const std::size_t after_signal = r.outcome.resumed + r.outcome.computed;

  // 3) resume to the end: nothing finished is recomputed; result identical.
  o.on_point = nullptr;
  stop.store(false);
  r = run_sweep(cfg, o);
  ASSERT_TRUE(r.complete());
  EXPECT_EQ(r.outcome.resumed, after_signal);
  EXPECT_EQ(r.outcome.resumed + r.outcome.computed, 18u);
  EXPECT_EQ(slurp(d + "/sweep.csv"), slurp(ref + "/sweep.csv"));
  EXPECT_EQ(slurp(d + "/summary.json"), slurp(ref + "/summary.json"));

  // 4) running again computes nothing.
  r = run_sweep(cfg, o);
  EXPECT_EQ(r.outcome.computed, 0u);
  EXPECT_EQ(r.outcome.resumed, 18u);
}

// The sweep process is killed with SIGKILL while it commits rows: every row it committed is
// resumed, the rest computed, and the outputs are those of an uninterrupted sweep.
TEST(SweepRun, KilledProcessResumesWithoutLosingCommittedRows) {
  SweepConfig cfg = small_config();
  cfg.axes[1] = make_cg_axis("z_g", "0:0.3:12");  // 72 rows
  const std::string ref = fresh_dir("kill-ref"), d = fresh_dir("kill");
  ASSERT_TRUE(run_sweep(cfg, quiet(ref, 2)).complete());
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ExecutionOptions o = quiet(d, 1);  // serial: no threads after fork
    o.on_point = [](std::size_t) { ::usleep(20000); };
    run_sweep(cfg, o);
    ::_exit(0);
  }
  // Kill it once the store holds a few rows (read through a second SQLite connection).
  long seen = 0;
  for (int i = 0; i < 1500 && seen < 10; ++i) {
    ::usleep(10000);
    seen = committed_rows(store_path(d));
  }
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_GE(seen, 10);
  EXPECT_FALSE(fs::exists(d + "/sweep.csv"));
  const SweepResult r = run_sweep(cfg, quiet(d, 2));
  ASSERT_TRUE(r.complete());
  EXPECT_GE(r.outcome.resumed, static_cast<std::size_t>(seen));
  EXPECT_LT(r.outcome.resumed, 72u);
  EXPECT_EQ(r.outcome.dropped, 0u);
  EXPECT_EQ(r.outcome.resumed + r.outcome.computed, 72u);
  for (const char* f : {"sweep.csv", "summary.json", "envelope-qv.csv", "envelope-cl.csv"})
    EXPECT_EQ(slurp(d + "/" + f), slurp(ref + "/" + f)) << f;
}

// --shard K/N runs its rows into its own store and writes no outputs; merged, the shards
// give the unsharded sweep's bytes.
TEST(SweepRun, ShardsMergedGiveTheUnshardedOutputs) {
  const SweepConfig cfg = small_config();
  const std::string ref = fresh_dir("shard-ref");
  ASSERT_TRUE(run_sweep(cfg, quiet(ref, 2)).complete());
  std::vector<std::string> dirs;
  for (int k = 1; k <= 4; ++k) {
    const std::string d = fresh_dir("shard-" + std::to_string(k));
    ExecutionOptions o = quiet(d, 1);
    o.shard = parse_shard(std::to_string(k) + "/4");
    const SweepResult r = run_sweep(cfg, o);
    EXPECT_TRUE(r.complete() && r.sharded);
    EXPECT_EQ(r.outcome.total, k <= 2 ? 5u : 4u);  // 18 rows: 0,4,8,12,16 | 1,…,17 | …
    EXPECT_FALSE(fs::exists(d + "/sweep.csv"));
    dirs.push_back(d);
  }
  // merge_stores builds the unsharded store; the sweep on it computes nothing.
  const std::string merged = fresh_dir("shard-merged");
  merge_stores(merged, dirs);
  ExecutionOptions o = quiet(merged, 2);
  o.on_point = [](std::size_t) { ADD_FAILURE() << "a merged row was computed again"; };
  const SweepResult r = run_sweep(cfg, o);
  ASSERT_TRUE(r.complete());
  EXPECT_EQ(r.outcome.resumed, 18u);
  for (const char* f : {"sweep.csv", "summary.json", "envelope-qv.csv", "envelope-cl.csv"})
    EXPECT_EQ(slurp(merged + "/" + f), slurp(ref + "/" + f)) << f;
}

TEST(SweepRun, DifferentCommandOnSameDirRefused) {
  const std::string d = fresh_dir("refuse");
  SweepConfig cfg = small_config();
  ExecutionOptions o = quiet(d, 1);
  o.max_points = 2;
  run_sweep(cfg, o);
  SweepConfig other = cfg;
  other.axes[1] = make_cg_axis("z_g", "0:0.3:4");
  const std::string msg = input_error([&] { run_sweep(other, o); });
  EXPECT_NE(msg.find("different sweep"), std::string::npos) << msg;
  EXPECT_NE(msg.find("axes"), std::string::npos) << msg;
  EXPECT_NE(msg.find(d), std::string::npos) << msg;
  SweepConfig no_limits = cfg;
  no_limits.run_params.add("--no-limits", "limits_enforced", 0.0);
  EXPECT_NE(input_error([&] { run_sweep(no_limits, o); }).find("vehicle.limits_enforced"),
            std::string::npos);
  // --jobs and --max-points are not part of the command: the same sweep resumes.
  o.jobs = 2;
  o.max_points = -1;
  EXPECT_TRUE(run_sweep(cfg, o).complete());
}

TEST(SweepRun, CgOutsideTheHullIsAnInfeasiblePoint) {
  SweepConfig cfg = small_config();
  const VehicleParams v = load_vehicle(data("vehicles/ropos.yaml")).params();
  const double outside = 0.5 * v.length_m + 0.1;
  cfg.axes[0] = make_cg_axis("x_g", "0:" + fmt_exact(outside) + ":2");
  const SweepInputs in = load_inputs(cfg);
  // Rows: point 0 = (x_g 0, z_g 0) …; point 3 = (x_g outside, z_g 0).
  const RunOutcome inside = sweep_study(cfg, in).evaluate(0);
  const RunOutcome out = sweep_study(cfg, in).evaluate(3 * 2);
  EXPECT_NE(inside.status, RunStatus::kInfeasible);
  EXPECT_EQ(out.status, RunStatus::kInfeasible);
  EXPECT_TRUE(out.indices.empty());
  EXPECT_NE(out.reason.find("x_g"), std::string::npos) << out.reason;
  EXPECT_FALSE(meets(out, parse_requirements({"RMS_e_L<=1e9"}, "x", "y")));
}

TEST(SweepReport, SentencesFiguresAndUnfinishedDir) {
  const SweepConfig cfg = small_config();
  const std::string d = fresh_dir("report");
  ASSERT_TRUE(run_sweep(cfg, quiet(d, 2)).complete());
  const SweepTable t = read_sweep(d);
  ASSERT_EQ(t.controllers, (std::vector<std::string>{"qv", "cl"}));
  EXPECT_EQ(t.requirements.text(), "RMS_e_L<=1");
  const auto sum = nlohmann::json::parse(slurp(d + "/summary.json"));
  const long n_qv = sum["controllers"]["qv"]["envelope_points"].get<long>();
  const std::vector<std::string> s = summary_sentences(t, "RMS_e_L", t.requirements);
  ASSERT_FALSE(s.empty());
  char pct[16];
  std::snprintf(pct, sizeof pct, "%.0f %%", 100.0 * n_qv / 9.0);
  EXPECT_EQ(s[0], "QV meets RMS ‖e_L‖ ≤ 1 m on " + std::string(pct) + " of the grid (" +
                      std::to_string(n_qv) + " of 9 points).");
  // A tighter requirement than any value: nobody meets it.
  const Requirements none = parse_requirements({"RMS_e_L<=0"}, "x", "y");
  EXPECT_NE(summary_sentences(t, "RMS_e_L", none)[0].find("0 %"), std::string::npos);
  EXPECT_NE(input_error([&] { summary_sentences(t, "RMS_e_X", none); }).find("RMS_e_L"),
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
  ASSERT_TRUE(run_sweep(one, quiet(d1, 2)).complete());
  write_report(read_sweep(d1), ro);
  if (gnuplot_available()) {
    EXPECT_TRUE(fs::exists(d1 + "/lines.svg"));
    EXPECT_FALSE(fs::exists(d1 + "/heatmap-qv.svg"));
  }

  // An unfinished sweep is not reported; the message says how to finish it.
  const std::string du = fresh_dir("report-unfinished");
  ExecutionOptions o = quiet(du, 1);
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
  const RunOutcome tuned = sweep_study(cfg, in).evaluate(row);
  SweepConfig plain = cfg;
  plain.retune.reset();
  const RunOutcome untuned = sweep_study(plain, load_inputs(plain)).evaluate(row);
  ASSERT_TRUE(tuned.retune.has_value());
  EXPECT_FALSE(untuned.retune.has_value());
  EXPECT_EQ(tuned.retune->gains.size(), kGainInfo.size());
  EXPECT_LE(tuned.retune->evaluations, 10);
  EXPECT_LE(tuned.retune->final_cost, tuned.retune->start_cost);
  // The tuner starts from the base gains and reports the gains it scored, which moved.
  std::vector<double> start;
  for (std::size_t i = 0; i < kGainInfo.size(); ++i)
    start.push_back(gain_ref(in.base[0].controller().gains.gains, static_cast<int>(i)));
  EXPECT_NE(tuned.retune->gains, start);
  if (tuned.retune->final_cost < tuned.retune->start_cost) {
    EXPECT_NE(tuned.indices, untuned.indices);
  }
  EXPECT_EQ(sweep_study(cfg, in).evaluate(row).indices, tuned.indices);  // deterministic
}

// ---------------------------------------------------------------------------------------
// Reliability (resolved fingerprint, checksummed records, lock, output set, report target,
// run limit, repeated flags, non-finite numbers, parsers that only throw).
