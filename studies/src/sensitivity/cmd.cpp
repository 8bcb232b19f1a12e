// `auvdx sensitivity --method morris|sobol|local`: flags → SensitivityConfig, then the study
// (sensitivity.hpp).
#include <iostream>
#include <memory>
#include <optional>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/controllers.hpp"
#include "auvdx/studies/common/flags.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/sensitivity.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/tuning/uncertainty.hpp"

namespace auvdx::studies {

namespace {

struct SensCmdOptions {
  std::string method, scenario, vehicle, controllers = "qv,cl", uncertainty, sampling = "sobol",
                                         seed = "1", out, shard;
  std::vector<std::string> gains, indices, params, grid, sets;
  std::optional<double> duration, max_memory_mb;
  long trajectories = 10, samples = 256, resamples = 1000;
  int levels = 4, jobs = 0;
  bool no_limits = false, second_order = false, replace = false;
};

SensitivityConfig make_config(const SensCmdOptions& o) {
  SensitivityConfig cfg;
  if (o.method.empty())
    throw InputError("--method", "method", "missing; allowed: " + join(kSensMethodNames.names()));
  cfg.method = kSensMethodNames.parse(o.method, "--method", "method");
  cfg.scenario_file = o.scenario;
  cfg.vehicle_file = o.vehicle;
  cfg.controllers = parse_controllers(o.controllers);
  cfg.gains_files = parse_gains(o.gains, cfg.controllers);
  cfg.run_params.add_set_flags(o.sets);
  cfg.run_params.add("--duration", "duration_s", o.duration);
  if (o.no_limits) cfg.run_params.add("--no-limits", "limits_enforced", 0.0);
  if (!o.indices.empty()) {
    cfg.indices.clear();
    for (const std::string& s : o.indices)
      for (const std::string& ix : split(s, ',')) cfg.indices.push_back(ix);
  }
  cfg.uncertainty_file = o.uncertainty;
  if (o.trajectories < 1)
    throw InputError("--trajectories", "trajectories", "allowed: an integer ≥ 2");
  cfg.trajectories = static_cast<std::size_t>(o.trajectories);
  cfg.levels = o.levels;
  if (o.samples < 1) throw InputError("--samples", "samples", "allowed: an integer ≥ 16");
  cfg.samples = static_cast<std::size_t>(o.samples);
  cfg.sampling = tuning::kSampleMethodNames.parse(o.sampling, "--sampling", "sampling");
  cfg.second_order = o.second_order;
  cfg.seed = parse_seed("--seed", "seed", o.seed);
  if (o.resamples < 10) throw InputError("--bootstrap", "bootstrap", "allowed: an integer ≥ 10");
  cfg.resamples = static_cast<std::size_t>(o.resamples);
  for (const std::string& s : o.params)
    for (const std::string& p : split(s, ',')) cfg.params.push_back(p);
  for (const std::string& g : o.grid) cfg.grid.push_back(parse_grid_axis(g, cfg.grid));
  if (cfg.method != SensMethod::kLocal && !cfg.grid.empty())
    throw InputError("--grid", "grid", "allowed with --method local only");
  std::vector<Parameter> grid;
  for (const Axis& a : cfg.grid) grid.push_back(a.param);
  cfg.run_params.refuse_varied(grid, "an axis of the --grid",
                               "--set of a parameter --grid does not vary");
  if (!cfg.run_params.empty() && cfg.method != SensMethod::kLocal && !cfg.uncertainty_file.empty())
    cfg.run_params.refuse_varied(
        tuning::load_uncertainty(cfg.uncertainty_file).binding.parameters(),
        "a factor of " + cfg.uncertainty_file,
        "--set of a parameter the uncertainty file does not vary");
  return cfg;
}

int run_cmd(const SensCmdOptions& o, const CliContext& ctx) {
  SensitivityConfig cfg = make_config(o);
  cfg.memory_limit = memory_limit_bytes(o.max_memory_mb, "--max-memory-mb");
  ExecutionOptions ro = ctx.execution(o.jobs, o.out);
  ro.shard = parse_shard(o.shard);
  if (ro.shard.active() && cfg.method == SensMethod::kLocal && cfg.grid.empty())
    throw InputError("--shard", "shard",
                     "--method local without --grid is one exact run per controller, which is "
                     "not split into shards; allowed: --shard with --method morris, sobol or "
                     "local --grid, or no --shard");
  const SensitivityResult r = run_sensitivity(cfg, ro, o.replace);
  if (r.sharded) {
    if (ctx.writer()) std::cout << "sensitivity " << r.notice << "\n";
    return 0;
  }
  if (!r.complete) {
    std::cerr << "auvdx sensitivity: stopped after " << r.runs << " new runs ("
              << "stored in " << store_path(o.out) << "; run the same command to resume)\n";
    return 1;
  }
  if (!ctx.writer()) return 0;
  for (const std::string& s : r.reading) std::cout << s << "\n";
  std::cout << "sensitivity: " << r.runs << " runs computed, " << r.resumed << " resumed, in "
            << fmt_num(r.wall_s, 3) << " s; wrote " << o.out << "/"
            << join(r.files, ", " + o.out + "/") << "\n";
  return 0;
}

}  // namespace

void register_sensitivity(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<SensCmdOptions>();
  CLI::App* sub =
      app.add_subcommand("sensitivity", "Morris, Sobol and local sensitivity of the indices");
  sub->footer(
      "Methods:\n"
      "  morris  elementary effects (Morris 1991) of the factors of --uncertainty: r\n"
      "          trajectories (--trajectories) on a p-level grid (--levels); μ, μ*, σ with\n"
      "          bootstrap intervals and the μ*–σ plot. Bounded distributions only (the grid\n"
      "          reaches the unit points 0 and 1).\n"
      "  sobol   first-order (Saltelli 2010) and total (Jansen 1999) indices from a Saltelli\n"
      "          design of N base rows (--samples, --sampling sobol|random; N(d+2) runs per\n"
      "          controller, N(2d+2) with --second-order); bootstrap intervals, bar charts and\n"
      "          the estimates on N/8, N/4, N/2, N rows (convergence).\n"
      "  local   exact derivatives and elasticities d ln(index)/d ln(p) of every smooth index\n"
      "          with respect to --params (gains, x_g, z_g; default the 15 gains) at the run's\n"
      "          point, one Jet run per controller. With --grid x_g=LO:HI:N --grid z_g=LO:HI:N:\n"
      "          the exact derivatives in x_g and z_g at every CG grid point (derivatives.csv\n"
      "          and heat maps; 'auvdx report SWEEP --derivatives DIR' shows them beside a\n"
      "          sweep's heat maps).\n"
      "Smooth indices: MIAE_*, mean_*, std_*, MIAC_*, RMS_e_L, RMS_e_A, mean_K; settling\n"
      "times, peak_* and saturated_s_* have no derivative. Every controller sees the same\n"
      "design rows; results are the same for any --jobs (and MPI ranks). Writes one output\n"
      "set in --out: tables (CSV), summary.json, figures (SVG/PNG) and report.html.\n"
      "morris, sobol and --grid commit each run into DIR/store.sqlite: after Ctrl-C run the\n"
      "same command to resume; --shard K/N computes the runs r with r mod N = K-1 into its own\n"
      "DIR (no outputs) and 'auvdx merge --out DIR SHARD_DIR...' writes the outputs; --method\n"
      "local without --grid refuses --shard. A design (trajectories, base rows, bootstrap\n"
      "resamples, grid points) that would need more memory than --max-memory-mb (default a\n"
      "quarter of RAM) is refused with the estimate before anything is written.\n"
      "MPI: under mpirun every rank runs design rows and rank 0 writes (the bytes of one\n"
      "process).\n\n"
      "Examples:\n"
      "  auvdx sensitivity --method local --scenario data/scenarios/qv-linear.yaml \\\n"
      "      --controllers qv --index RMS_e_L --index RMS_e_A --out out/local-eq26\n"
      "  auvdx sensitivity --method morris --scenario data/scenarios/qv-complex-1.yaml \\\n"
      "      --uncertainty data/uncertainty/coefficients-20pct.yaml --trajectories 20 \\\n"
      "      --out out/morris-c1\n"
      "  auvdx sensitivity --method sobol --scenario data/scenarios/qv-complex-1.yaml \\\n"
      "      --controllers qv --uncertainty data/uncertainty/groups-6.yaml --samples 1024 \\\n"
      "      --out out/sobol-c1\n"
      "  auvdx sensitivity --method local --scenario data/scenarios/qv-complex-1.yaml \\\n"
      "      --grid x_g=-0.3:0.3:13 --grid z_g=0:0.4:9 --out out/dmaps");
  sub->add_option("--method", opt->method, "morris | sobol | local")->required();
  add_scenario_option(sub, opt->scenario);
  add_vehicle_option(sub, opt->vehicle);
  add_gains_option(sub, opt->gains);
  add_controllers_option(sub, opt->controllers);
  sub->add_option("--index", opt->indices,
                  "Index to analyse (repeatable or comma-separated; default RMS_e_L)");
  add_duration_option(sub, opt->duration);
  add_no_limits_option(sub, opt->no_limits);
  add_set_option(sub, opt->sets);
  sub->add_option("--uncertainty", opt->uncertainty, "Uncertainty file: factors (morris, sobol)")
      ->check(CLI::ExistingFile);
  integer_flag<long>(
      sub->add_option("--trajectories", opt->trajectories, "Morris trajectories r (default 10)"),
      0);
  integer_flag<int>(
      sub->add_option("--levels", opt->levels, "Morris grid levels p, even (default 4)"), 0);
  integer_flag<long>(sub->add_option("--samples", opt->samples, "Sobol base rows N (default 256)"),
                     0);
  sub->add_option("--sampling", opt->sampling, "Sobol base points: sobol | random (default sobol)");
  sub->add_flag("--second-order", opt->second_order, "Sobol: also the second-order indices");
  add_seed_option(sub, opt->seed, "the design and the bootstrap");
  integer_flag<long>(
      sub->add_option("--bootstrap", opt->resamples, "Bootstrap resamples (default 1000)"), 0);
  sub->add_option("--params", opt->params,
                  "local: parameters to differentiate (gains, x_g, z_g; default the 15 gains)");
  sub->add_option("--grid", opt->grid, "local: x_g=LO:HI:N or z_g=LO:HI:N (CG grid)");
  add_shard_option(sub, opt->shard);
  add_jobs_option(sub, opt->jobs);
  sub->add_option("--max-memory-mb", opt->max_memory_mb,
                  "Refuse a study whose design needs more memory (default: a quarter of RAM)");
  sub->add_option("--out", opt->out, "Output directory")->required();
  add_replace_option(sub, opt->replace);
  sub->callback([opt, &ctx] { ctx.exit_code = run_cmd(*opt, ctx); });
}

}  // namespace auvdx::studies
