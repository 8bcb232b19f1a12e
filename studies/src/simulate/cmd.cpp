// `auvdx simulate`: one closed-loop (or open-loop) run, written as timeseries.csv and
// summary.json (one output set), with a short table on stdout. Every flag, every string that
// reaches summary.json and the memory the run needs are checked before anything is written.
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/simulate/memory.hpp"

namespace auvdx::studies {

namespace {
struct SimulateOptions {
  std::string scenario, vehicle, gains, controller, out;
  std::vector<std::string> sets;
  std::optional<double> xg, zg, dt, duration, max_memory_mb;
  bool no_limits = false;
  bool anti_windup = false;
  bool replace = false;
};

/// The parameters the flags set, each checked against its range.
ParamSettings run_params(const SimulateOptions& o) {
  ParamSettings p;
  p.add_set_flags(o.sets);
  p.add("--xg", "x_g", o.xg);
  p.add("--zg", "z_g", o.zg);
  p.add("--dt", "time_step_s", o.dt);
  p.add("--duration", "duration_s", o.duration);
  if (o.no_limits) p.add("--no-limits", "limits_enforced", 0.0);
  return p;
}

/// The run the flags describe; every string of it that reaches summary.json is UTF-8.
RunSpec make_setup(const SimulateOptions& o, const ParamSettings& params) {
  ScenarioFile sf = load_scenario(o.scenario);
  if (o.anti_windup) sf.anti_windup = true;
  RunOverrides ov;
  ov.vehicle_file = o.vehicle;
  ov.gains_file = o.gains;
  if (!o.controller.empty()) {
    ov.controller = kControllerNames.parse(o.controller, "--controller", "controller");
  }
  return make_checked_run(sf, ov, params);
}

// One run is one point: spreading it over processes gains nothing. Under mpirun every process
// checks the inputs (so a bad flag is the same error everywhere), then only the writer runs and
// writes; the other processes lock nothing, write nothing and end with 0.
void run_simulate(const SimulateOptions& o, const CliContext& ctx) {
  const ParamSettings params = run_params(o);
  require_utf8("--scenario", "scenario", o.scenario);
  const std::size_t limit = memory_limit_bytes(o.max_memory_mb, "--max-memory-mb");
  const RunSpec setup = make_setup(o, params);
  const MemoryEstimate need = estimate_run_memory(setup, true);
  check_memory(need.total(), need.samples, limit, "--max-memory-mb");
  if (!ctx.writer()) return;
  OutputSet set(o.out, "auvdx simulate", {}, "", o.replace);
  const RunResult r = run(setup, true);
  const std::string summary = json_text(summary_json(setup, r), "summary.json");
  stage_timeseries_csv(set, "timeseries.csv", r.timeseries);
  set.write("summary.json", summary);
  set.commit();
  std::cout << run_table(setup, r);
  std::cout << "wrote " << o.out << "/timeseries.csv, " << o.out << "/summary.json\n";
}
}  // namespace

void register_simulate(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<SimulateOptions>();
  CLI::App* sub = app.add_subcommand("simulate", "Run one closed-loop (or open-loop) simulation");
  sub->footer(
      "Writes DIR/timeseries.csv (every sample) and DIR/summary.json (status, diverged_at_s,\n"
      "indices of §4.1) as one set and prints a short table. A run whose time series would\n"
      "need more memory than the limit (--max-memory-mb, default a quarter of RAM) is refused\n"
      "with the estimate before anything runs.\n"
      "MPI: one run has nothing to distribute; under mpirun rank 0 runs and writes, the other\n"
      "ranks exit at once with 0 and print nothing.\n\n"
      "Examples:\n"
      "  auvdx simulate --scenario data/scenarios/qv-linear.yaml --out out/qv-linear\n"
      "  auvdx simulate --scenario data/scenarios/qv-complex-1.yaml --no-limits --out out/c1\n"
      "  auvdx simulate --scenario data/scenarios/qv-linear.yaml --controller cl \\\n"
      "                 --gains data/gains/eq28-cl.yaml --xg 0 --zg 0.3 --out out/cl-zg03");
  add_scenario_option(sub, opt->scenario);
  add_vehicle_option(sub, opt->vehicle);
  add_gains_option(sub, opt->gains);
  sub->add_option("--controller", opt->controller, "qv | cl | open-loop (default: the scenario's)")
      ->check(CLI::IsMember(kControllerNames.names()));
  sub->add_option("--xg", opt->xg,
                  "CG x offset x_g in m (overrides vehicle and scenario); the same as --set x_g");
  sub->add_option("--zg", opt->zg, "CG z offset z_g in m, positive down; the same as --set z_g");
  sub->add_option("--dt", opt->dt,
                  "Integration step Δt in s, in (0, " + fmt_value(ScenarioLimits::kMaxTimeStep_s) +
                      "] (default: the scenario's, 0.05); the same as --set time_step_s");
  add_duration_option(sub, opt->duration);
  sub->add_option("--max-memory-mb", opt->max_memory_mb,
                  "Refuse a run whose time series needs more memory (default: a quarter of RAM)");
  add_no_limits_option(sub, opt->no_limits);
  add_set_option(sub, opt->sets);
  sub->add_flag("--anti-windup", opt->anti_windup, "Freeze ∫ζ_e and f̂ of a saturated channel");
  sub->add_option("--out", opt->out, "Output directory")->required();
  add_replace_option(sub, opt->replace);
  sub->callback([opt, &ctx] { run_simulate(*opt, ctx); });
}

}  // namespace auvdx::studies
