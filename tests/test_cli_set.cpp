// `--set NAME=VALUE` and the shared options through the auvdx command: a --set run is the run of
// the scenario file edited the same way, bit for bit; the flags that stand for one parameter
// (--xg, --zg, --duration, --no-limits) are that parameter's --set; unknown names, bad values
// and parameters a study varies itself are refused naming --set and the name; a stored study
// does not resume with another --set; the shared options read the same in every command.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli_run_support.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace auvdx::test;

/// `text` with `from` replaced by `to` (present exactly once).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// A bundled scenario copied into `dir` (its file references made absolute), with `edits`
/// (from → to) applied; returns its path.
std::string scenario_copy(const std::string& dir, const std::string& scenario,
                          const std::vector<std::pair<std::string, std::string>>& edits,
                          const std::string& name) {
  fs::create_directories(dir);
  std::string text = read_all(data("scenarios/" + scenario));
  const std::string root = std::string(AUVDX_DATA_DIR) + "/";
  for (std::size_t at; (at = text.find("../")) != std::string::npos;) text.replace(at, 3, root);
  for (const auto& [from, to] : edits) text = replaced(text, from, to);
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// The "indices" object of a summary.json, as written (the rest names the scenario file).
std::string indices_text(const std::string& summary_file) {
  const std::string s = read_all(summary_file);
  const std::size_t at = s.find("\"indices\"");
  EXPECT_NE(at, std::string::npos) << summary_file;
  return at == std::string::npos ? std::string() : s.substr(at, s.find('}', at) - at);
}

void expect_refused(const CliResult& r, const std::vector<std::string>& phrases) {
  EXPECT_EQ(r.code, 2) << r.out;
  for (const std::string& p : phrases)
    EXPECT_NE(r.out.find(p), std::string::npos) << "no '" << p << "' in: " << r.out;
}

TEST(CliSet, SimulateWithSetIsTheRunOfTheEditedScenarioBitForBit) {
  const std::string dir = fresh_path("set-simulate");
  const std::string original = data("scenarios/qv-linear.yaml");
  const std::string edited =
      scenario_copy(dir, "qv-linear.yaml",
                    {{"duration_s: 200", "duration_s: 30"},
                     {"error_W: 0.2", "error_W: 0.1"},
                     {"initial_pose: {x_m: -4,", "initial_pose: {x_m: -3.5,"},
                     {"actuator_limits: true",
                      "actuator_limits: false\ncentre_of_gravity: {x_g_m: -0.1, z_g_m: 0.2}"}},
                    "edited.yaml");
  const CliResult a = run_auvdx({"simulate", "--scenario", edited, "--out", dir + "/file"});
  ASSERT_EQ(a.code, 0) << a.out;
  const CliResult b =
      run_auvdx({"simulate", "--scenario", original, "--set", "duration_s=30", "--set", "W=0.1",
                 "--set", "initial_x_m=0.5", "--set", "limits_enforced=0", "--set", "x_g=-0.1",
                 "--set", "z_g=0.2", "--out", dir + "/set"});
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_EQ(read_all(dir + "/file/timeseries.csv"), read_all(dir + "/set/timeseries.csv"));
  EXPECT_EQ(indices_text(dir + "/file/summary.json"), indices_text(dir + "/set/summary.json"));
  // The flags that stand for one parameter give the same run as its --set.
  const CliResult c = run_auvdx({"simulate", "--scenario", original, "--duration", "30", "--set",
                                 "W=0.1", "--set", "initial_x_m=0.5", "--no-limits", "--xg", "-0.1",
                                 "--zg", "0.2", "--out", dir + "/flags"});
  ASSERT_EQ(c.code, 0) << c.out;
  for (const char* f : {"timeseries.csv", "summary.json"})  // the manifest holds a pid
    EXPECT_EQ(read_all(dir + "/set/" + f), read_all(dir + "/flags/" + f)) << f;
  // And the run did change: the scenario's own run differs.
  const CliResult d =
      run_auvdx({"simulate", "--scenario", original, "--duration", "30", "--out", dir + "/plain"});
  ASSERT_EQ(d.code, 0) << d.out;
  EXPECT_NE(read_all(dir + "/plain/timeseries.csv"), read_all(dir + "/set/timeseries.csv"));
  fs::remove_all(dir);
}

TEST(CliSet, SweepWithSetIsTheSweepOfTheEditedScenarioAndDoesNotResumeWithAnother) {
  const std::string dir = fresh_path("set-sweep");
  const std::string edited = scenario_copy(
      dir, "qv-linear.yaml",
      {{"duration_s: 200", "duration_s: 10"}, {"error_W: 0.2", "error_W: 0.1"}}, "edited.yaml");
  const std::vector<std::string> grid = {"--controllers", "qv",        "--xg",   "0.05",
                                         "--zg",          "0.1:0.2:2", "--jobs", "1"};
  auto sweep = [&](std::vector<std::string> args, const std::string& out) {
    std::vector<std::string> all = {"sweep"};
    all.insert(all.end(), args.begin(), args.end());
    all.insert(all.end(), grid.begin(), grid.end());
    all.push_back("--out");
    all.push_back(dir + "/" + out);
    return run_auvdx(all);
  };
  ASSERT_EQ(sweep({"--scenario", edited}, "file").code, 0);
  const std::string original = data("scenarios/qv-linear.yaml");
  const CliResult s =
      sweep({"--scenario", original, "--set", "duration_s=10", "--set", "W=0.1"}, "set");
  ASSERT_EQ(s.code, 0) << s.out;
  EXPECT_EQ(read_all(dir + "/file/sweep.csv"), read_all(dir + "/set/sweep.csv"));
  // An interrupted sweep resumes with the same --set only.
  const CliResult part = sweep(
      {"--scenario", original, "--set", "duration_s=10", "--set", "W=0.1", "--max-points", "1"},
      "resume");
  EXPECT_EQ(part.code, 1) << part.out;
  const CliResult other =
      sweep({"--scenario", original, "--set", "duration_s=10", "--set", "W=0.15"}, "resume");
  EXPECT_NE(other.code, 0) << other.out;
  EXPECT_NE(other.out.find("error_W"), std::string::npos) << other.out;
  const CliResult same =
      sweep({"--scenario", original, "--set", "duration_s=10", "--set", "W=0.1"}, "resume");
  ASSERT_EQ(same.code, 0) << same.out;
  EXPECT_EQ(read_all(dir + "/set/sweep.csv"), read_all(dir + "/resume/sweep.csv"));
  // Shards run with --set merge into the same sweep (merge reads the recorded --set).
  for (const char* k : {"1/2", "2/2"}) {
    const CliResult sh =
        sweep({"--scenario", original, "--set", "duration_s=10", "--set", "W=0.1", "--shard", k},
              std::string("shard-") + k[0]);
    ASSERT_EQ(sh.code, 0) << sh.out;
  }
  const CliResult merged =
      run_auvdx({"merge", "--out", dir + "/merged", dir + "/shard-1", dir + "/shard-2"});
  ASSERT_EQ(merged.code, 0) << merged.out;
  EXPECT_EQ(read_all(dir + "/set/sweep.csv"), read_all(dir + "/merged/sweep.csv"));
  fs::remove_all(dir);
}

TEST(CliSet, MonteCarloAndSensitivityStoresDoNotResumeWithAnotherSet) {
  const std::string dir = fresh_path("set-stores");
  const std::string scenario = data("scenarios/qv-linear.yaml");
  const std::vector<std::string> mc = {"montecarlo",
                                       "--scenario",
                                       scenario,
                                       "--controllers",
                                       "qv",
                                       "--uncertainty",
                                       data("uncertainty/gains-x2.yaml"),
                                       "--samples",
                                       "4",
                                       "--jobs",
                                       "1",
                                       "--set",
                                       "duration_s=5",
                                       "--out",
                                       dir + "/mc"};
  auto with = [](std::vector<std::string> args, std::vector<std::string> more) {
    args.insert(args.end(), more.begin(), more.end());
    return run_auvdx(args);
  };
  EXPECT_EQ(with(mc, {"--set", "W=0.1", "--max-points", "1"}).code, 1);
  const CliResult other = with(mc, {"--set", "W=0.15"});
  EXPECT_NE(other.code, 0) << other.out;
  EXPECT_NE(other.out.find("error_W"), std::string::npos) << other.out;
  EXPECT_EQ(with(mc, {"--set", "W=0.1"}).code, 0);
  const std::vector<std::string> sens = {"sensitivity",
                                         "--method",
                                         "morris",
                                         "--scenario",
                                         scenario,
                                         "--controllers",
                                         "qv",
                                         "--uncertainty",
                                         data("uncertainty/gains-x2.yaml"),
                                         "--trajectories",
                                         "2",
                                         "--bootstrap",
                                         "10",
                                         "--duration",
                                         "5",
                                         "--jobs",
                                         "1",
                                         "--out",
                                         dir + "/sens"};
  const CliResult first = with(sens, {"--set", "W=0.1"});
  ASSERT_EQ(first.code, 0) << first.out;
  const CliResult changed = with(sens, {"--set", "W=0.15"});
  EXPECT_NE(changed.code, 0) << changed.out;
  EXPECT_NE(changed.out.find("set"), std::string::npos) << changed.out;
  fs::remove_all(dir);
}

TEST(CliSet, UnknownNamesAndBadValuesAreRefusedNamingSetAndTheName) {
  const std::string out = fresh_path("set-refused");
  const std::string scenario = data("scenarios/qv-linear.yaml");
  const std::map<std::string, std::vector<std::string>> commands = {
      {"simulate", {"--scenario", scenario}},
      {"sweep", {"--scenario", scenario}},
      {"montecarlo", {"--scenario", scenario, "--uncertainty", data("uncertainty/gains-x2.yaml")}},
      {"sensitivity", {"--method", "local", "--scenario", scenario}},
      {"tune", {"--scenario", scenario, "--space", data("spaces/gains-qv.yaml")}},
      {"reproduce", {"--no-figures"}}};
  for (const auto& [command, args] : commands) {
    const auto with = [&](const std::string& set) {
      std::vector<std::string> all = {command};
      all.insert(all.end(), args.begin(), args.end());
      all.insert(all.end(), {"--set", set, "--out", out});
      return run_auvdx(all);
    };
    SCOPED_TRACE(command);
    expect_refused(with("k_q=1"), {"--set: key 'k_q'", "unknown parameter; allowed:", "k_x",
                                   "limits_enforced", "mass_kg"});
    expect_refused(with("W=abc"), {"--set: key 'W'", "'abc' is not a finite number",
                                   "allowed: a number in [0, 0.95]"});
    expect_refused(with("W=nan"), {"--set: key 'W'", "'nan' is not a finite number"});
    expect_refused(with("W=0.1x"), {"--set: key 'W'", "'0.1x' is not a finite number"});
    expect_refused(with("W=2"),
                   {"--set: key 'W'", "value 2 is outside the allowed range [0, 0.95]"});
    expect_refused(with("duration_s=0"),
                   {"--set: key 'duration_s'", "outside the allowed range (0, 1e+06] s"});
    expect_refused(with("W"), {"--set: key 'W'", "is not NAME=VALUE"});
    EXPECT_FALSE(fs::exists(out));
  }
  expect_refused(
      run_auvdx({"simulate", "--scenario", scenario, "--set", "limits_enforced=0.5", "--out", out}),
      {"--set: key 'limits_enforced'", "not a switch value; allowed: 0 (off) or 1 (on)"});
  expect_refused(run_auvdx({"simulate", "--scenario", scenario, "--xg", "0.1", "--set", "x_g_m=0.2",
                            "--out", out}),
                 {"--xg: key 'x_g'", "already set by --set x_g_m"});
  expect_refused(
      run_auvdx({"simulate", "--scenario", scenario, "--duration", "0.01", "--out", out}),
      {"--duration: key 'duration'", "is shorter than the time_step_s 0.05 s"});
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliSet, ParametersAStudyVariesItselfAreRefused) {
  const std::string out = fresh_path("set-varied");
  const std::string scenario = data("scenarios/qv-linear.yaml");
  expect_refused(run_auvdx({"sweep", "--scenario", scenario, "--set", "x_g=0.1", "--out", out}),
                 {"--set: key 'x_g'", "is an axis of the sweep", "--xg"});
  expect_refused(run_auvdx({"sweep", "--scenario", scenario, "--param", "W=0:0.2:3", "--set",
                            "W=0.1", "--out", out}),
                 {"--set: key 'W'", "is an axis of the sweep"});
  expect_refused(run_auvdx({"montecarlo", "--scenario", scenario, "--uncertainty",
                            data("uncertainty/operating-conditions.yaml"), "--set", "z_g_m=0.1",
                            "--out", out}),
                 {"--set: key 'z_g_m'", "is drawn from", "operating-conditions.yaml"});
  expect_refused(run_auvdx({"sensitivity", "--method", "local", "--scenario", scenario, "--grid",
                            "z_g=0:0.2:3", "--set", "z_g=0.1", "--out", out}),
                 {"--set: key 'z_g'", "is an axis of the --grid"});
  expect_refused(
      run_auvdx({"reproduce", "--no-figures", "--set", "limits_enforced=0", "--out", out}),
      {"--set: key 'limits_enforced'", "limits on and off"});
  expect_refused(run_auvdx({"reproduce", "--no-figures", "--limits", "1400,1768,1e6", "--set",
                            "tau_u_N=100", "--out", out}),
                 {"tau_u_N", "already set by --set tau_u_N"});
  EXPECT_FALSE(fs::exists(out));
}

/// The help block of `option` in `auvdx command --help`: its lines up to the next option.
std::string help_of(const std::string& command, const std::string& option) {
  const CliResult r = run_auvdx({command, "--help"});
  EXPECT_EQ(r.code, 0) << r.out;
  const std::size_t at = r.out.find("\n  " + option + " ");
  if (at == std::string::npos) return "(no " + option + " in " + command + " --help)";
  const std::size_t end = r.out.find("\n  -", at + 1);
  return r.out.substr(at, end == std::string::npos ? std::string::npos : end - at);
}

TEST(CliSet, EverySharedOptionReadsTheSameInEveryCommand) {
  const std::map<std::string, std::vector<std::string>> shared = {
      {"--jobs", {"sweep", "montecarlo", "sensitivity", "tune", "reproduce"}},
      {"--no-limits", {"simulate", "sweep", "montecarlo", "sensitivity", "tune"}},
      {"--duration", {"simulate", "sensitivity", "tune"}},
      {"--vehicle", {"simulate", "montecarlo", "sensitivity", "tune"}},
      {"--set", {"simulate", "sweep", "montecarlo", "sensitivity", "tune", "reproduce"}},
      {"--controllers", {"sweep", "montecarlo", "sensitivity"}}};
  for (const auto& [option, commands] : shared) {
    const std::string first = help_of(commands.front(), option);
    EXPECT_EQ(first.find("(no "), std::string::npos) << first;
    for (const std::string& c : commands)
      EXPECT_EQ(help_of(c, option), first) << c << " " << option;
  }
  // One text, with a part for what differs: one gains file, or one per controller.
  for (const char* c : {"sweep", "montecarlo", "sensitivity"})
    EXPECT_EQ(help_of(c, "--gains"), help_of("sweep", "--gains")) << c;
  EXPECT_EQ(help_of("tune", "--gains"), help_of("simulate", "--gains"));
  for (const char* c : {"sweep", "montecarlo", "sensitivity"})
    EXPECT_EQ(help_of(c, "--scenario"), help_of("simulate", "--scenario")) << c;
  EXPECT_NE(help_of("tune", "--scenario").find("repeat for several"), std::string::npos);
  // The bound a help text states is the constant that enforces it.
  EXPECT_NE(help_of("simulate", "--duration").find("(0, 1e+06]"), std::string::npos);
  const std::string jobs = help_of("tune", "--jobs");
  EXPECT_NE(jobs.find("0 = all cores"), std::string::npos) << jobs;
  expect_refused(run_auvdx({"reproduce", "--jobs", "4097"}),
                 {"--jobs: key 'jobs'", "allowed: an integer in [0, 4096]"});
}

}  // namespace
