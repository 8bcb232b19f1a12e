// `auvdx sensitivity` (studies/sensitivity.hpp) and the derivative maps of `auvdx report`:
// Morris gives μ* = 0 to a factor that cannot act, Sobol through the command is identical for
// 1 and 2 threads, the command's elasticities and grid derivatives are the library's, the
// report places derivative maps beside a sweep's only on the same grid, and bad input is
// refused naming the flag or file and key.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/sensitivity.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep.hpp"
#include "auvdx/studies/sweep_report.hpp"
#include "auvdx/tuning/local.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx;
using namespace auvdx::studies;

using auvdx::test::data;

std::string slurp(const std::string& path) {
  return auvdx::test::read_all(path);
}

/// One temporary directory per test process, removed at exit.
const fs::path& temp_root() {
  struct Root {
    fs::path p;
    Root() {
      std::string t = (fs::temp_directory_path() / "auvdx-test-sensitivity-XXXXXX").string();
      AUVDX_ASSERT(::mkdtemp(t.data()) != nullptr, "mkdtemp");
      p = t;
    }
    ~Root() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  };
  static Root root;
  return root.p;
}

std::string fresh(const std::string& name) {
  const fs::path d = temp_root() / name;
  fs::remove_all(d);
  return d.string();
}

std::string write_file(const std::string& name, const std::string& text) {
  const std::string p = (temp_root() / name).string();
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

/// Rows of a CSV file as maps column → cell (no quoted commas in the files read here).
std::vector<std::map<std::string, std::string>> read_csv(const std::string& path) {
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> head = split(line, ',');
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> f = split(line, ',');
    std::map<std::string, std::string> r;
    for (std::size_t i = 0; i < head.size() && i < f.size(); ++i) r[head[i]] = f[i];
    rows.push_back(std::move(r));
  }
  return rows;
}

ExecutionOptions quiet(const std::string& out, int jobs = 1) {
  ExecutionOptions o;
  o.store_dir = out;
  o.jobs = jobs;
  o.show_progress = false;
  return o;
}

/// The InputError of f as (source, key, problem); source "" when nothing was thrown.
template <class F>
std::array<std::string, 3> input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return {e.file(), e.key(), e.problem()};
  }
  return {"", "", ""};
}

/// Runs `auvdx sensitivity ARGS` in process (the CLI parse and the command).
void run_cli(std::vector<std::string> args) {
  CLI::App app;
  CliContext ctx;
  register_sensitivity(app, ctx);
  args.insert(args.begin(), "sensitivity");
  std::reverse(args.begin(), args.end());
  app.parse(args);
}

TEST(Sensitivity, MorrisGivesZeroToAFactorThatCannotAct) {
  // With the limits monitored but not enforced (--no-limits), the plant receives the
  // commanded τ unchanged; the τ_q limit then enters only the saturation count and the
  // divergence bound on the command. With no run diverging (checked), it cannot act on
  // RMS_e_L, so every elementary effect of it is exactly 0.
  const std::string unc = write_file("inactive.yaml", R"(
parameters:
  - {name: k_x, relative: true, uniform: {lo: 0.8, hi: 1.25}}
  - {name: lambda1, relative: true, uniform: {lo: 0.8, hi: 1.25}}
  - {name: tau_q_N_m, relative: true, uniform: {lo: 0.5, hi: 2}}
)");
  SensitivityConfig cfg;
  cfg.method = SensMethod::kMorris;
  cfg.scenario_file = data("scenarios/qv-linear.yaml");
  cfg.controllers = {ControllerKind::kQV};
  cfg.run_params.add("--no-limits", "limits_enforced", 0.0);
  cfg.run_params.add("--duration", "duration_s", 30.0);
  cfg.uncertainty_file = unc;
  cfg.trajectories = 6;
  cfg.indices = {"RMS_e_L", "saturated_s_tau_q"};
  const std::string out = fresh("morris");
  const SensitivityResult r = run_sensitivity(cfg, quiet(out, 2));
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.diverged, 0u);
  EXPECT_EQ(r.runs, 6u * 4u);
  std::map<std::string, double> mu_star, sat;
  for (const auto& row : read_csv(out + "/morris.csv")) {
    if (row.at("index") == "RMS_e_L") mu_star[row.at("factor")] = std::stod(row.at("mu_star"));
    if (row.at("index") == "saturated_s_tau_q")
      sat[row.at("factor")] = std::stod(row.at("mu_star"));
  }
  EXPECT_EQ(mu_star.at("tau_q_N_m"), 0.0);
  EXPECT_GT(mu_star.at("k_x"), 1e-3);
  EXPECT_GT(mu_star.at("lambda1"), 1e-3);
  // The same limit does act on the saturation time it is counted against.
  EXPECT_GT(sat.at("tau_q_N_m"), 0.0);
  EXPECT_TRUE(fs::exists(out + "/report.html"));
  EXPECT_NE(slurp(out + "/report.html").find("tau_q_N_m does not matter"), std::string::npos);
}

TEST(Sensitivity, SobolThroughTheCommandIsTheSameForOneAndTwoThreads) {
  std::vector<std::string> files;
  for (int jobs : {1, 2}) {
    const std::string out = fresh("sobol-" + std::to_string(jobs));
    run_cli({"--method", "sobol", "--scenario", data("scenarios/qv-complex-1.yaml"),
             "--uncertainty", data("uncertainty/groups-6.yaml"), "--samples", "16", "--duration",
             "20", "--bootstrap", "200", "--jobs", std::to_string(jobs), "--out", out});
    files.push_back(slurp(out + "/sobol.csv") + slurp(out + "/samples.csv") +
                    slurp(out + "/sobol-convergence.csv") + slurp(out + "/summary.json"));
    EXPECT_EQ(read_csv(out + "/samples.csv").size(), 16u * 8u * 2u);
  }
  EXPECT_EQ(files[0], files[1]);
}

TEST(Sensitivity, ShardsMergedAndResumedGiveTheUnshardedOutputs) {
  SensitivityConfig cfg;
  cfg.method = SensMethod::kSobol;
  cfg.scenario_file = data("scenarios/qv-complex-1.yaml");
  cfg.controllers = {ControllerKind::kCL};
  cfg.run_params.add("--duration", "duration_s", 10.0);
  cfg.uncertainty_file = data("uncertainty/groups-6.yaml");
  cfg.samples = 16;
  cfg.resamples = 100;
  const std::string whole = fresh("shard-whole");
  ASSERT_TRUE(run_sensitivity(cfg, quiet(whole)).complete);
  std::vector<std::string> shards;
  for (int k = 1; k <= 2; ++k) {
    shards.push_back(fresh("shard-" + std::to_string(k)));
    ExecutionOptions o = quiet(shards.back());
    o.shard = parse_shard(std::to_string(k) + "/2");
    const SensitivityResult r = run_sensitivity(cfg, o);
    EXPECT_TRUE(r.sharded);
    EXPECT_EQ(r.runs, 64u);
    EXPECT_FALSE(fs::exists(shards.back() + "/sobol.csv"));
  }
  const std::string merged = fresh("shard-merged");
  merge_stores(merged, shards);
  // Every run is in the merged store: nothing is computed, the outputs are the same bytes.
  const SensitivityResult r = run_sensitivity(cfg, quiet(merged));
  ASSERT_TRUE(r.complete);
  EXPECT_EQ(r.runs, 0u);
  EXPECT_EQ(r.resumed, 128u);
  for (const char* f : {"sobol.csv", "samples.csv", "sobol-convergence.csv", "summary.json"})
    EXPECT_EQ(slurp(merged + "/" + f), slurp(whole + "/" + f)) << f;
  // Other inputs on the same store are refused, naming what differs.
  cfg.samples = 32;
  const auto e = input_error([&] { run_sensitivity(cfg, quiet(merged)); });
  EXPECT_NE(e[2].find("base_rows (was 16, now 32)"), std::string::npos) << e[2];
}

TEST(Sensitivity, LocalElasticitiesAreTheLibrarys) {
  const std::string out = fresh("local");
  SensitivityConfig cfg;
  cfg.method = SensMethod::kLocal;
  cfg.scenario_file = data("scenarios/cl-linear.yaml");
  cfg.controllers = {ControllerKind::kCL};
  cfg.run_params.add("--duration", "duration_s", 20.0);
  cfg.params = {"k_x", "lambda2", "x_g", "z_g"};
  ASSERT_TRUE(run_sensitivity(cfg, quiet(out)).complete);
  ScenarioFile sf = load_scenario(cfg.scenario_file);
  sf.scenario.duration_s = 20;
  RunOverrides ov;
  ov.controller = ControllerKind::kCL;
  const tuning::LocalSensitivity ls =
      tuning::local_sensitivity(make_run(sf, ov), Binding(cfg.params, "test"));
  const auto rows = read_csv(out + "/local.csv");
  ASSERT_EQ(rows.size(), ls.indices.size() * cfg.params.size());
  for (const auto& row : rows) {
    const std::size_t i = ls.index_position(row.at("index"));
    const std::size_t j = static_cast<std::size_t>(
        std::find(cfg.params.begin(), cfg.params.end(), row.at("parameter")) - cfg.params.begin());
    ASSERT_LT(j, cfg.params.size());
    EXPECT_EQ(std::stod(row.at("derivative")), ls.derivative(i, j));
    const auto e = ls.elasticity(i, j);
    EXPECT_EQ(row.at("elasticity").empty(), !e.has_value());
    if (e) {
      EXPECT_EQ(std::stod(row.at("elasticity")), *e);
    }
  }
}

TEST(Sensitivity, GridDerivativesAreTheLibrarysAndTheReportShowsThem) {
  const std::string scen = data("scenarios/qv-linear.yaml");
  const std::string sens = fresh("grid");
  run_cli({"--method", "local", "--scenario", scen, "--duration", "10", "--grid", "x_g=-0.1:0.1:3",
           "--grid", "z_g=0.05:0.15:3", "--out", sens});
  const auto rows = read_csv(sens + "/derivatives.csv");
  ASSERT_EQ(rows.size(), 9u * 2u);
  // Point 5 = (x_g 0, z_g 0.15) for CL (row 11): the library's exact derivatives there.
  const auto& row = rows[11];
  ASSERT_EQ(row.at("controller"), "cl");
  ScenarioFile sf = load_scenario(scen);
  sf.scenario.duration_s = 10;
  RunOverrides ov;
  ov.controller = ControllerKind::kCL;
  const Binding cg({"x_g", "z_g"}, "test");
  const double at[2] = {0.0, 0.15};
  const tuning::LocalSensitivity ls = tuning::local_sensitivity(cg.apply(make_run(sf, ov), at), cg);
  const std::size_t L = ls.index_position("RMS_e_L");
  EXPECT_EQ(std::stod(row.at("x_g")), 0.0);
  EXPECT_EQ(std::stod(row.at("z_g")), 0.15);
  EXPECT_EQ(std::stod(row.at("RMS_e_L")), ls.value[L]);
  EXPECT_EQ(std::stod(row.at("d_RMS_e_L_d_x_g")), ls.derivative(L, 0));
  EXPECT_EQ(std::stod(row.at("d_RMS_e_L_d_z_g")), ls.derivative(L, 1));

  // A sweep on the same grid: the report gains the derivative maps.
  SweepConfig sc;
  sc.scenario_file = scen;
  sc.axes = {make_cg_axis("x_g", "-0.1:0.1:3"), make_cg_axis("z_g", "0.05:0.15:3"),
             parse_param_axis("duration_s=10")};
  ExecutionOptions so;
  so.store_dir = fresh("sweep");
  so.jobs = 2;
  so.show_progress = false;
  ASSERT_TRUE(run_sweep(sc, so).complete());
  ReportOptions ro;
  ro.derivatives_dir = sens;
  const std::string html = slurp(write_report(read_sweep(so.store_dir), ro));
  EXPECT_NE(html.find("Exact derivative maps"), std::string::npos);
  ASSERT_TRUE(gnuplot_available()) << "the report's figures need gnuplot (gnuplot-nox)";
  for (const char* stem : {"dmap-qv-d_RMS_e_L_d_x_g", "dmap-cl-d_RMS_e_L_d_z_g"}) {
    EXPECT_NE(html.find(std::string(stem) + ".svg"), std::string::npos) << stem;
    EXPECT_TRUE(fs::exists(so.store_dir + "/" + stem + ".png")) << stem;
  }

  // Another grid, or other controllers: refused, naming the axis or the controllers.
  const std::string other = fresh("grid-other");
  run_cli({"--method", "local", "--scenario", scen, "--duration", "5", "--controllers", "qv",
           "--grid", "x_g=-0.1:0.1:3", "--grid", "z_g=0.05:0.25:3", "--out", other});
  ro.derivatives_dir = other;
  const auto e = input_error([&] { write_report(read_sweep(so.store_dir), ro); });
  EXPECT_EQ(e[0], "--derivatives");
  EXPECT_EQ(e[1], "z_g");
  EXPECT_NE(e[2].find("z_g=0.05:0.15:3"), std::string::npos) << e[2];
  const std::string ctrl = fresh("grid-ctrl");
  run_cli({"--method", "local", "--scenario", scen, "--duration", "5", "--controllers", "qv",
           "--grid", "x_g=-0.1:0.1:3", "--grid", "z_g=0.05:0.15:3", "--out", ctrl});
  ro.derivatives_dir = ctrl;
  EXPECT_EQ(input_error([&] { write_report(read_sweep(so.store_dir), ro); })[1], "controllers");
  ro.derivatives_dir = so.store_dir;  // a sweep is not a derivative grid
  EXPECT_EQ(input_error([&] { write_report(read_sweep(so.store_dir), ro); })[0], so.store_dir);
}

// The grid's store holds every point as computed: a second run resumes all of them, and
// report --derivatives reads them back bit for bit (typed, from the store, not
// derivatives.csv); an edited record is refused, naming the store and the point.
TEST(Sensitivity, GridStoreResumesAndIsReadBackBitForBit) {
  SensitivityConfig cfg;
  cfg.scenario_file = data("scenarios/qv-linear.yaml");
  cfg.run_params.add("--duration", "duration_s", 5.0);
  cfg.indices = {"RMS_e_L", "RMS_e_A"};
  cfg.grid = {parse_grid_axis("x_g=-0.1:0.1:3", {})};
  cfg.grid.push_back(parse_grid_axis("z_g=0.05:0.15:2", cfg.grid));
  const std::string out = fresh("grid-store");
  const SensitivityResult first = run_sensitivity(cfg, quiet(out, 2));
  ASSERT_TRUE(first.complete);
  ASSERT_EQ(first.grid.size(), 12u);
  const SensitivityResult again = run_sensitivity(cfg, quiet(out, 2));
  EXPECT_EQ(again.resumed, 12u);
  EXPECT_EQ(again.runs, 0u);

  std::ofstream(out + "/derivatives.csv") << "point\n";  // the report does not read it
  const SweepTable t = read_derivative_grid(out);
  EXPECT_EQ(t.controllers, (std::vector<std::string>{"qv", "cl"}));
  EXPECT_EQ(t.columns, (std::vector<std::string>{"RMS_e_L", "d_RMS_e_L_d_x_g", "d_RMS_e_L_d_z_g",
                                                 "RMS_e_A", "d_RMS_e_A_d_x_g", "d_RMS_e_A_d_z_g"}));
  EXPECT_EQ(derivative_columns(t),
            (std::vector<std::string>{"d_RMS_e_L_d_x_g", "d_RMS_e_L_d_z_g", "d_RMS_e_A_d_x_g",
                                      "d_RMS_e_A_d_z_g"}));
  for (std::size_t row = 0; row < first.grid.size(); ++row) {
    const DerivativePoint& g = first.grid[row];
    EXPECT_EQ(t.status[row % 2][row / 2], g.status) << row;
    ASSERT_EQ(t.values[row % 2][row / 2].size(), g.values.size()) << row;
    for (std::size_t k = 0; k < g.values.size(); ++k)
      EXPECT_EQ(std::memcmp(&t.values[row % 2][row / 2][k], &g.values[k], sizeof(double)), 0)
          << row << " " << k;
  }

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((out + "/store.sqlite").c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(db, "UPDATE runs SET record = replace(record, '}', ' }') WHERE point = 5",
                         nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  const auto e = input_error([&] { read_derivative_grid(out); });
  EXPECT_EQ(e[0], out + "/store.sqlite");
  EXPECT_EQ(e[1], "point 5");
  EXPECT_NE(e[2].find("checksum"), std::string::npos) << e[2];
}

TEST(Sensitivity, BadInputNamesTheFlagAndWhatIsAllowed) {
  const std::string scen = data("scenarios/qv-linear.yaml");
  const std::string unc = data("uncertainty/groups-6.yaml");
  const std::string out = fresh("bad");
  struct Case {
    std::vector<std::string> args;
    std::string source, key, allowed;
  };
  const std::string normal = write_file("normal.yaml", R"(
parameters:
  - {name: x_g, normal: {mean: 0.05, std: 0.01}}
)");
  const std::vector<Case> cases{
      {{"--method", "fast"}, "--method", "method", "morris"},
      {{"--method", "local", "--index", "RMS_e_X"}, "--index", "RMS_e_X", "RMS_e_L"},
      {{"--method", "local", "--index", "peak_x_e"}, "--index", "peak_x_e", "MIAE_x_e"},
      {{"--method", "local", "--params", "k_x,W"}, "--params", "W", "x_g, z_g"},
      {{"--method", "local", "--params", "k_x,no_such"}, "--params", "no_such", "k_x"},
      {{"--method", "local", "--grid", "W=0:1:3"}, "--grid", "W", "x_g=LO:HI:N"},
      {{"--method", "morris", "--uncertainty", normal},
       normal,
       "parameters[0].normal",
       "uniform, truncated_normal"},
      {{"--method", "morris", "--uncertainty", unc, "--trajectories", "1"},
       "--trajectories",
       "trajectories",
       "at least 2"},
      {{"--method", "morris", "--uncertainty", unc, "--levels", "3"}, "--levels", "levels", "even"},
      {{"--method", "sobol", "--uncertainty", unc, "--samples", "8"},
       "--samples",
       "samples",
       "at least 16"},
      {{"--method", "sobol", "--uncertainty", unc, "--samples", "24"},
       "--samples",
       "samples",
       "power of two"},
      {{"--method", "sobol"}, "--uncertainty", "uncertainty", "uncertainty file"},
      {{"--method", "local", "--uncertainty", unc}, "--uncertainty", "uncertainty", "morris"},
      {{"--method", "local", "--controllers", "qv,open-loop"},
       "--controllers",
       "open-loop",
       "qv, cl"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--scenario", scen, "--duration", "5", "--out", out});
    const auto e = input_error([&] { run_cli(args); });
    EXPECT_EQ(e[0], c.source) << join(c.args, " ");
    EXPECT_EQ(e[1], c.key) << join(c.args, " ");
    EXPECT_NE(e[2].find(c.allowed), std::string::npos) << join(c.args, " ") << ": " << e[2];
  }
  // Nothing was written by any refused command.
  EXPECT_FALSE(fs::exists(out + "/manifest.json"));
}

}  // namespace
