// `auvdx simulate`: one closed-loop (or open-loop) run, written as timeseries.csv and
// summary.json, with a short table on stdout.
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/output.hpp"

namespace auvdx::studies {

namespace {
struct SimulateOptions {
  std::string scenario, vehicle, gains, controller, out;
  std::optional<double> xg, zg, dt, duration;
  bool no_limits = false;
  bool anti_windup = false;
};

void run_simulate(const SimulateOptions& o) {
  ScenarioFile sf = load_scenario(o.scenario);
  if (o.dt) {
    check_positive("--dt", "dt", *o.dt, ScenarioLimits::kMaxTimeStep_s);
    sf.scenario.time_step_s = *o.dt;
  }
  if (o.duration) {
    check_positive("--duration", "duration", *o.duration, ScenarioLimits::kMaxDuration_s);
    sf.scenario.duration_s = *o.duration;
  }
  if (o.anti_windup) sf.anti_windup = true;
  RunOverrides ov;
  ov.vehicle_file = o.vehicle;
  ov.gains_file = o.gains;
  if (!o.controller.empty()) {
    ov.controller = kControllerNames.parse(o.controller, "--controller", "controller");
  }
  ov.x_g_m = o.xg;
  ov.z_g_m = o.zg;
  ov.no_limits = o.no_limits;
  const RunSpec setup = make_run(sf, ov);
  ensure_output_dir(o.out);
  const RunResult r = run(setup, true);
  write_file_atomic(o.out + "/timeseries.csv", timeseries_csv(r.timeseries));
  write_file_atomic(o.out + "/summary.json", summary_json(setup, r).dump(2) + "\n");
  std::cout << run_table(setup, r);
  std::cout << "wrote " << o.out << "/timeseries.csv, " << o.out << "/summary.json\n";
}
}  // namespace

void register_simulate(CLI::App& app, CliContext&) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub =
      app.add_subcommand("simulate", "RunSpec one closed-loop (or open-loop) simulation");
  sub->footer(
      "Writes DIR/timeseries.csv (every sample) and DIR/summary.json (status, diverged_at_s,\n"
      "indices of §4.1) and prints a short table.\n\n"
      "Examples:\n"
      "  auvdx simulate --scenario data/scenarios/qv-linear.yaml --out out/qv-linear\n"
      "  auvdx simulate --scenario data/scenarios/qv-complex-1.yaml --no-limits --out out/c1\n"
      "  auvdx simulate --scenario data/scenarios/qv-linear.yaml --controller cl \\\n"
      "                 --gains data/gains/eq28-cl.yaml --xg 0 --zg 0.3 --out out/cl-zg03");
  sub->add_option("--scenario", opt->scenario, "Scenario file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--vehicle", opt->vehicle, "Vehicle file (default: the scenario's)")
      ->check(CLI::ExistingFile);
  sub->add_option("--gains", opt->gains, "Gains file (default: the scenario's)")
      ->check(CLI::ExistingFile);
  sub->add_option("--controller", opt->controller, "qv | cl | open-loop (default: the scenario's)")
      ->check(CLI::IsMember({"qv", "cl", "open-loop"}));
  sub->add_option("--xg", opt->xg, "CG x offset x_g in m (overrides vehicle and scenario)");
  sub->add_option("--zg", opt->zg, "CG z offset z_g in m, positive down");
  sub->add_option("--dt", opt->dt, "Integration step Δt in s (default: the scenario's, 0.05)")
      ->check(CLI::Range(1e-5, 10.0));
  sub->add_option("--duration", opt->duration, "Duration in s (default: the scenario's)")
      ->check(CLI::Range(1e-3, 1e6));
  sub->add_flag("--no-limits", opt->no_limits, "Do not apply the actuator limits");
  sub->add_flag("--anti-windup", opt->anti_windup, "Freeze ∫ζ_e and f̂ of a saturated channel");
  sub->add_option("--out", opt->out, "Output directory")->required();
  sub->callback([opt] { run_simulate(*opt); });
}

}  // namespace auvdx::studies
