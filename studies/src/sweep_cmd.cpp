// `auvdx sweep`: a grid over the CG offset (x_g, z_g) and other parameters by name, one
// closed-loop run per point and controller, in parallel, resumable; writes sweep.csv,
// summary.json and the per-controller envelopes.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/sweep.hpp"

namespace auvdx::studies {

namespace {

struct SweepCmdOptions {
  std::string scenario, xg, zg, controllers = "qv,cl", threshold = "RMS_e_L=1.5", out;
  std::vector<std::string> params, gains;
  std::string retune_space, retune_method = "nlopt:LN_BOBYQA";
  long retune_budget = 60;
  int jobs = 0;
  long max_points = -1;
  bool no_limits = false;
};

ControllerKind parse_controller(const std::string& s) {
  if (s == "qv") return ControllerKind::kQV;
  if (s == "cl") return ControllerKind::kCL;
  throw InputError("--controllers", s, "unknown controller; allowed: qv, cl");
}

SweepConfig make_config(const SweepCmdOptions& o) {
  SweepConfig cfg;
  cfg.scenario_file = o.scenario;
  cfg.no_limits = o.no_limits;
  cfg.controllers.clear();
  std::size_t start = 0;
  while (start <= o.controllers.size()) {
    const std::size_t comma = o.controllers.find(',', start);
    const std::string name =
        o.controllers.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const ControllerKind k = parse_controller(name);
    for (ControllerKind seen : cfg.controllers)
      if (seen == k)
        throw InputError("--controllers", o.controllers, "controller '" + name + "' given twice");
    cfg.controllers.push_back(k);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  // --gains FILE (all controllers) or --gains qv=FILE --gains cl=FILE.
  if (!o.gains.empty()) {
    const bool all = o.gains.size() == 1 && o.gains[0].find('=') == std::string::npos;
    if (all) {
      cfg.gains_files = o.gains;
    } else {
      cfg.gains_files.assign(cfg.controllers.size(), "");
      for (const std::string& g : o.gains) {
        const std::size_t eq = g.find('=');
        if (eq == std::string::npos)
          throw InputError("--gains", g,
                           "with several --gains give each as CONTROLLER=FILE (qv=…, cl=…)");
        const ControllerKind k = parse_controller(g.substr(0, eq));
        bool found = false;
        for (std::size_t c = 0; c < cfg.controllers.size(); ++c) {
          if (cfg.controllers[c] == k) {
            cfg.gains_files[c] = g.substr(eq + 1);
            found = true;
          }
        }
        if (!found)
          throw InputError("--gains", g, "controller not in --controllers " + o.controllers);
      }
    }
  }
  std::optional<double> xg0, zg0;
  if (o.xg.empty() || o.zg.empty()) {
    // A CG axis not given is the scenario's (or vehicle's) CG, a single value.
    const RunSpec s = load_run(o.scenario);
    xg0 = s.vehicle().x_g_m();
    zg0 = s.vehicle().z_g_m();
  }
  cfg.axes.push_back(make_cg_axis("x_g", o.xg.empty() ? fmt_exact(*xg0) : o.xg));
  cfg.axes.push_back(make_cg_axis("z_g", o.zg.empty() ? fmt_exact(*zg0) : o.zg));
  for (const std::string& p : o.params) {
    Axis a = parse_param_axis(p);
    for (const Axis& b : cfg.axes)
      if (b.param.name == a.param.name) throw InputError("--param", p, "parameter swept twice");
    cfg.axes.push_back(std::move(a));
  }
  cfg.threshold = parse_threshold(o.threshold);
  if (!o.retune_space.empty()) {
    RetuneSettings rs;
    rs.space_file = o.retune_space;
    rs.budget = o.retune_budget;
    rs.method = o.retune_method;
    cfg.retune = rs;
  }
  return cfg;
}

int run_sweep_cmd(const SweepCmdOptions& o, const StopToken& stop) {
  const SweepConfig cfg = make_config(o);
  SweepRunOptions ro;
  ro.out_dir = o.out;
  ro.jobs = o.jobs;
  ro.max_points = o.max_points;
  ro.stop = stop;
  const SweepOutcome r = run_sweep(cfg, ro);
  if (!r.complete) {
    std::cerr << "auvdx sweep: stopped "
              << (r.interrupted_by_signal ? "by a signal" : "after --max-points") << " with "
              << (r.rows_resumed + r.rows_computed) << " of " << r.rows_total
              << " runs done (checkpointed in " << o.out
              << "/checkpoint.jsonl); run the same command again to resume\n";
    return 1;
  }
  std::cout << "sweep: " << r.rows_total << " runs (" << r.rows_resumed << " resumed, "
            << r.rows_computed << " computed) in " << fmt_num(r.wall_s, 3) << " s\n";
  std::cout << "wrote " << o.out << "/sweep.csv, " << o.out << "/summary.json, " << o.out
            << "/envelope-*.csv; render with: auvdx report " << o.out << "\n";
  return 0;
}

}  // namespace

void register_sweep(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<SweepCmdOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Map QV and CL performance over the CG offset (x_g, z_g) and other parameters");
  std::string footer =
      "A range is a:b:n (n evenly spaced values, both ends included) or a single value.\n"
      "Each grid point is one closed-loop run per controller, run in parallel (TBB).\n"
      "Writes DIR/sweep.csv (one row per point and controller: parameters, status, every\n"
      "index incl. saturation times), DIR/summary.json (envelope fraction and boundary per\n"
      "controller) and DIR/envelope-<controller>.csv. Points where M is not positive\n"
      "definite (or the CG lies outside the hull) get status 'infeasible'.\n"
      "Envelope: points with status ok and INDEX <= VALUE (--threshold); its boundary: the\n"
      "envelope points with a grid neighbour (one step along any axis) outside it.\n"
      "Resumable: finished runs are appended to DIR/checkpoint.jsonl; after Ctrl-C (or a\n"
      "kill) run the same command again. A different command on the same DIR is refused.\n\n"
      "--param names: x_g/z_g are --xg/--zg; scenario: W, disturbance_scale, initial_x_m,\n"
      "initial_y_m, initial_z_m, initial_theta_rad, initial_psi_rad (offsets added to the\n"
      "scenario's initial pose), duration_s; vehicle fields by key or section.key, e.g.\n"
      "X_u_Ns_per_m, damping_linear.N_r_Nms, tau_r_N_m, mass_kg.\n\n"
      "Examples:\n"
      "  auvdx sweep --scenario data/scenarios/qv-complex-1.yaml --no-limits \\\n"
      "      --xg -0.3:0.3:21 --zg 0:0.4:21 --controllers qv,cl \\\n"
      "      --gains qv=data/gains/eq27-qv-complex.yaml --gains cl=data/gains/eq28-cl.yaml \\\n"
      "      --out out/sweep-complex && auvdx report out/sweep-complex\n"
      "  auvdx sweep --scenario data/scenarios/qv-linear.yaml --xg 0.05 --zg 0:0.4:9 \\\n"
      "      --param W=0:0.4:5 --threshold RMS_e_L=0.5 --out out/sweep-W";
  if (retune_available()) {
    footer +=
        "\n  auvdx sweep --scenario data/scenarios/qv-linear.yaml --xg -0.2:0.2:5 --zg 0:0.3:4 \\\n"
        "      --retune SPACE.yaml --retune-budget 60 --out out/envelope";
  }
  sub->footer(footer);
  sub->add_option("--scenario", opt->scenario, "Scenario file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--xg", opt->xg, "x_g range a:b:n in m (default: the scenario's CG)");
  sub->add_option("--zg", opt->zg, "z_g range a:b:n in m, positive down (default: the scenario's)");
  sub->add_option("--param", opt->params, "NAME=a:b:n, another swept parameter (repeatable)");
  sub->add_option("--controllers", opt->controllers, "Comma-separated: qv,cl (default qv,cl)");
  sub->add_option("--gains", opt->gains,
                  "Gains FILE for every controller, or CONTROLLER=FILE (repeatable); default: "
                  "the scenario's gains");
  sub->add_option("--threshold", opt->threshold,
                  "Envelope criterion INDEX=VALUE (default RMS_e_L=1.5)");
  sub->add_option("--jobs", opt->jobs, "Threads (default: all cores)")->check(CLI::Range(0, 1024));
  sub->add_flag("--no-limits", opt->no_limits, "Do not apply the actuator limits");
  sub->add_option("--max-points", opt->max_points,
                  "Stop after N newly computed runs (for testing interruption)")
      ->check(CLI::Range(0L, 1000000000L));
  if (retune_available()) {
    sub->add_option("--retune", opt->retune_space,
                    "Search-space file: tune every point before scoring it (performance envelope)")
        ->check(CLI::ExistingFile);
    sub->add_option("--retune-budget", opt->retune_budget,
                    "Cost evaluations per point and controller (default 60)")
        ->check(CLI::Range(1L, 1000000L));
    sub->add_option("--retune-method", opt->retune_method,
                    "Tuning method (default nlopt:LN_BOBYQA)");
  }
  sub->add_option("--out", opt->out, "Output directory")->required();
  sub->callback([opt, &ctx] { ctx.exit_code = run_sweep_cmd(*opt, ctx.stop); });
}

}  // namespace auvdx::studies
