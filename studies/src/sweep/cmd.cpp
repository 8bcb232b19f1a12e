// `auvdx sweep`: a grid over the CG offset (x_g, z_g) and other parameters by name, one
// closed-loop run per point and controller, in parallel, resumable; writes sweep.csv,
// summary.json and the per-controller envelopes.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/controllers.hpp"
#include "auvdx/studies/common/flags.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace auvdx::studies {

namespace {

struct SweepCmdOptions {
  std::string scenario, xg, zg, controllers = "qv,cl", out;
  std::vector<std::string> params, gains, sets;
  RequireFlags require;
  std::string retune_space, retune_method = "nlopt:LN_BOBYQA";
  long retune_budget = 60;
  int jobs = 0;
  long max_points = -1;
  long max_runs = static_cast<long>(kDefaultMaxRuns);
  std::optional<double> max_memory_mb, boundary_tol;
  bool no_limits = false, replace = false;
  std::string shard;
};

std::vector<Axis> make_axes(const SweepCmdOptions& o) {
  std::optional<double> xg0, zg0;
  if (o.xg.empty() || o.zg.empty()) {
    // A CG axis not given is the scenario's (or vehicle's) CG, a single value.
    const RunSpec s = load_run(o.scenario);
    xg0 = s.vehicle().x_g_m();
    zg0 = s.vehicle().z_g_m();
  }
  std::vector<Axis> axes;
  axes.push_back(make_cg_axis("x_g", o.xg.empty() ? fmt_exact(*xg0) : o.xg));
  axes.push_back(make_cg_axis("z_g", o.zg.empty() ? fmt_exact(*zg0) : o.zg));
  for (const std::string& p : o.params) {
    Axis a = parse_param_axis(p);
    for (const Axis& b : axes)
      if (b.param.name == a.param.name)
        throw InputError("--param", a.param.name, "parameter swept twice; allowed: once");
    axes.push_back(std::move(a));
  }
  return axes;
}

/// The rows a sweep holds while it runs and writes: one per grid point and controller.
StudySize sweep_size(const SweepConfig& cfg) {
  const std::size_t n_indices = kIndexCount, n_axes = cfg.axes.size();
  StudySize z;
  z.flag = "--xg/--zg/--param";
  z.key = "grid";
  z.unit = "grid points";
  z.value = static_cast<double>(grid_size(grid_dims(cfg.axes)));
  z.records_per_unit = static_cast<double>(cfg.controllers.size());
  // The result (indices, and the gains a retune finds), its sweep.csv row (~24 bytes a cell)
  // and its envelope entries.
  z.bytes_per_record = sizeof(std::optional<RunOutcome>) + 8 * (n_indices + kGainInfo.size()) +
                       24 * (n_axes + n_indices + 5) + 2;
  z.record = "a run's result and sweep.csv row, for each controller";
  return z;
}

SweepConfig make_config(const SweepCmdOptions& o) {
  SweepConfig cfg;
  cfg.scenario_file = o.scenario;
  cfg.run_params.add_set_flags(o.sets);
  if (o.no_limits) cfg.run_params.add("--no-limits", "limits_enforced", 0.0);
  cfg.controllers = parse_controllers(o.controllers);
  cfg.gains_files = parse_gains(o.gains, cfg.controllers);
  cfg.axes = make_axes(o);
  std::vector<Parameter> swept;
  for (const Axis& a : cfg.axes) swept.push_back(a.param);
  cfg.run_params.refuse_varied(swept, "an axis of the sweep (x_g and z_g are always axes)",
                               "--xg, --zg or --param NAME=VALUE for one value");
  const Requirements from_file = load_scenario(o.scenario).requirements;
  cfg.requirements = resolve_requirements(
      o.require, from_file.empty() ? default_sweep_requirements() : from_file, std::cerr);
  check_study_size(sweep_size(cfg), memory_limit_bytes(o.max_memory_mb, "--max-memory-mb"));
  if (!o.retune_space.empty()) {
    try {
      tuning::parse_tune_method(o.retune_method);
    } catch (const InputError& e) {
      throw InputError("--retune-method", "retune-method", e.problem());
    }
    RetuneSettings rs;
    rs.space_file = o.retune_space;
    rs.budget = o.retune_budget;
    rs.method = o.retune_method;
    cfg.retune = rs;
  }
  return cfg;
}

int run_sweep_cmd(const SweepCmdOptions& o, const CliContext& ctx) {
  SweepConfig cfg = make_config(o);
  cfg.max_runs = static_cast<std::size_t>(o.max_runs);
  if (o.boundary_tol) {
    if (!(*o.boundary_tol > 0) || !std::isfinite(*o.boundary_tol))
      throw InputError("--boundary-tol", "boundary_tol",
                       "value " + fmt_value(*o.boundary_tol) +
                           " m; allowed: a finite length > 0 in m (default a tenth of the x_g "
                           "spacing)");
    cfg.boundary_tol_m = *o.boundary_tol;
  }
  ExecutionOptions ro = ctx.execution(o.jobs, o.out);
  ro.shard = parse_shard(o.shard);
  ro.max_points = o.max_points;
  const SweepResult res = run_sweep(cfg, ro, o.replace);
  const StoredOutcome& r = res.outcome;
  if (!r.complete) {
    std::cerr << "auvdx sweep: stopped " << (r.stopped ? "by a signal" : "after --max-points")
              << " with " << (r.resumed + r.computed) << " of " << r.total
              << " runs done (stored in " << store_path(o.out)
              << "); run the same command again to resume\n";
    return 1;
  }
  if (res.sharded) {
    std::cout << "sweep " << shard_notice(o.out, ro.shard, r) << "\n";
    return 0;
  }
  std::cout << "sweep: " << r.total << " runs (" << r.resumed << " resumed, " << r.computed
            << " computed) in " << fmt_num(res.wall_s, 3) << " s\n";
  for (const std::string& s : interval_sentences(cfg, res)) std::cout << s << "\n";
  for (const std::string& s : res.warnings) std::cout << "warning: " << s << "\n";
  std::cout << "wrote " << o.out << "/sweep.csv, " << o.out << "/summary.json, " << o.out
            << "/envelope-*.csv, " << o.out << "/envelope-intervals.csv; render with: auvdx report "
            << o.out << "\n";
  return 0;
}

std::string sweep_footer() {
  std::string footer =
      "A range is a:b:n (n evenly spaced values, both ends included) or a single value.\n"
      "Each grid point is one closed-loop run per controller, run in parallel (TBB).\n"
      "Writes DIR/sweep.csv (one row per point and controller: parameters, status, every\n"
      "index incl. saturation times), DIR/summary.json (envelope fraction and boundary per\n"
      "controller, the actuator limits used, the answer in sentences), DIR/envelope-\n"
      "<controller>.csv and DIR/envelope-intervals.csv (per controller and grid line along\n"
      "x_g, the intervals where the requirements hold, each end bisected between the grid's\n"
      "passing and failing points to --boundary-tol), together as one set. Points where M is\n"
      "not positive definite (or the CG lies outside the hull) get status 'infeasible'.\n"
      "Envelope: points with status ok that meet every requirement (--require; else the\n"
      "scenario's 'requirements:'; else RMS_e_L<=1.5); its boundary: the envelope points with a\n"
      "grid neighbour (one step along any axis) outside it.\n"
      "Resumable: each finished run is committed into DIR/store.sqlite (SQLite, table runs:\n"
      "point, grid_point, controller, each axis, status, every index; query it with sqlite3);\n"
      "after Ctrl-C (or a kill) run the same command again. A sweep with other inputs (gains,\n"
      "vehicle, scenario, axes, requirements, retune settings) on the same DIR is refused, naming\n"
      "what differs; one process writes a DIR at a time. A grid above 1000000 runs needs\n"
      "--max-runs; one whose runs need more memory than --max-memory-mb (default a quarter of\n"
      "RAM) is refused with the estimate.\n"
      "MPI: under mpirun every rank evaluates runs and rank 0 writes (same bytes for any\n"
      "number of ranks). Many machines: or --shard K/N per job (runs r with r mod N = K-1, no\n"
      "outputs)\n"
      "and auvdx merge --out DIR SHARD_DIR... to write the outputs.\n\n"
      "--param names: x_g/z_g are --xg/--zg; scenario: W, disturbance_scale, initial_x_m,\n"
      "initial_y_m, initial_z_m, initial_theta_rad, initial_psi_rad (offsets added to the\n"
      "scenario's initial pose), duration_s, time_step_s, limits_enforced (0:1:2: off and\n"
      "on); vehicle fields by key or section.key, e.g. X_u_Ns_per_m, damping_linear.N_r_Nms,\n"
      "tau_r_N_m, mass_kg. --set NAME=VALUE sets a parameter that is not swept.\n\n"
      "Examples:\n"
      "  auvdx sweep --scenario data/scenarios/qv-complex-1.yaml --no-limits \\\n"
      "      --xg -0.3:0.3:21 --zg 0:0.4:21 --controllers qv,cl \\\n"
      "      --gains qv=data/gains/eq27-qv-complex.yaml --gains cl=data/gains/eq28-cl.yaml \\\n"
      "      --out out/sweep-complex && auvdx report out/sweep-complex\n"
      "  auvdx sweep --scenario data/scenarios/qv-linear.yaml --xg 0.05 --zg 0:0.4:9 \\\n"
      "      --param W=0:0.4:5 --require 'RMS_e_L<=0.5' --out out/sweep-W\n"
      "  mpirun -np 4 auvdx sweep --scenario data/scenarios/qv-complex-1.yaml --no-limits \\\n"
      "      --xg -0.3:0.3:41 --zg 0:0.4:41 --jobs 1 --out out/sweep-mpi\n"
      "  for k in 1 2 3; do auvdx sweep --scenario data/scenarios/qv-linear.yaml \\\n"
      "      --zg 0:0.4:9 --shard $k/3 --out out/shard-$k; done\n"
      "  auvdx merge --out out/merged out/shard-1 out/shard-2 out/shard-3";
  if (retune_available()) {
    footer +=
        "\n  auvdx sweep --scenario data/scenarios/qv-linear.yaml --xg -0.2:0.2:5 --zg 0:0.3:4 \\\n"
        "      --retune SPACE.yaml --retune-budget 60 --out out/envelope";
  }
  return footer;
}

void add_retune_options(CLI::App* sub, SweepCmdOptions& o) {
  sub->add_option("--retune", o.retune_space,
                  "Search-space file: tune every point before scoring it (performance envelope)")
      ->check(CLI::ExistingFile);
  integer_flag<long>(sub->add_option("--retune-budget", o.retune_budget,
                                     "Cost evaluations per point and controller (default 60)"),
                     0)
      ->check(CLI::Range(1L, 1000000L));
  sub->add_option("--retune-method", o.retune_method, "Tuning method (default nlopt:LN_BOBYQA)");
}

}  // namespace

void register_sweep(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<SweepCmdOptions>();
  CLI::App* sub = app.add_subcommand(
      "sweep", "Map QV and CL performance over the CG offset (x_g, z_g) and other parameters");
  sub->footer(sweep_footer());
  add_scenario_option(sub, opt->scenario);
  sub->add_option("--xg", opt->xg, "x_g range a:b:n in m (default: the scenario's CG)");
  sub->add_option("--zg", opt->zg, "z_g range a:b:n in m, positive down (default: the scenario's)");
  sub->add_option("--param", opt->params, "NAME=a:b:n, another swept parameter (repeatable)");
  add_controllers_option(sub, opt->controllers);
  add_gains_option(sub, opt->gains);
  add_require_options(sub, opt->require,
                      "the envelope is where every one holds (default: the scenario's "
                      "'requirements:', else RMS_e_L<=1.5)");
  sub->add_option("--boundary-tol", opt->boundary_tol,
                  "Locate each envelope interval's ends along x_g to within this length, in m "
                  "(bisection; default a tenth of the x_g spacing)");
  add_jobs_option(sub, opt->jobs);
  add_no_limits_option(sub, opt->no_limits);
  add_set_option(sub, opt->sets);
  integer_flag<long>(sub->add_option("--max-points", opt->max_points,
                                     "Stop after N newly computed runs (for testing interruption)"),
                     0)
      ->check(CLI::Range(0L, 1000000000L));
  integer_flag<long>(
      sub->add_option("--max-runs", opt->max_runs,
                      "Largest grid (points x controllers) to accept (default 1000000)"),
      0)
      ->check(CLI::Range(1L, 1000000000000L));
  sub->add_option("--max-memory-mb", opt->max_memory_mb,
                  "Refuse a grid whose runs need more memory (default: a quarter of RAM)");
  if (retune_available()) add_retune_options(sub, *opt);
  add_shard_option(sub, opt->shard);
  sub->add_option("--out", opt->out, "Output directory")->required();
  add_replace_option(sub, opt->replace);
  sub->callback([opt, &ctx] { ctx.exit_code = run_sweep_cmd(*opt, ctx); });
}

}  // namespace auvdx::studies
