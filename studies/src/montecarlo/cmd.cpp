// `auvdx montecarlo`: N draws of an uncertainty file, run by each controller on the same draws
// (common random numbers), through the study engine; writes samples.csv, summary.json,
// report.html and figures as one set.
#include <algorithm>
#include <iostream>
#include <memory>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/controllers.hpp"
#include "auvdx/studies/common/flags.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

namespace {

struct MonteCarloCmdOptions {
  std::string scenario, vehicle, uncertainty, controllers = "qv,cl", sampling = "random";
  std::string seed = "1", out, shard;
  std::vector<std::string> gains, sets;
  RequireFlags require;
  long samples = 1000;
  int jobs = 0;
  long max_points = -1;
  std::optional<double> max_memory_mb;
  bool no_limits = false, replace = false;
};

MonteCarloConfig make_config(const MonteCarloCmdOptions& o) {
  MonteCarloConfig cfg;
  require_utf8("--scenario", "scenario", o.scenario);
  cfg.scenario_file = o.scenario;
  cfg.vehicle_file = o.vehicle;
  cfg.uncertainty_file = o.uncertainty;
  cfg.run_params.add_set_flags(o.sets);
  if (o.no_limits) cfg.run_params.add("--no-limits", "limits_enforced", 0.0);
  cfg.controllers = parse_controllers(o.controllers);
  cfg.gains_files = parse_gains(o.gains, cfg.controllers);
  if (o.samples < 2)
    throw InputError("--samples", "samples",
                     std::to_string(o.samples) + " draws cannot give an interval; allowed: N >= 2");
  cfg.settings.samples = static_cast<std::size_t>(o.samples);
  cfg.settings.sampling = tuning::kSampleMethodNames.parse(o.sampling, "--sampling", "sampling");
  cfg.settings.seed = parse_seed("--seed", "seed", o.seed);
  cfg.settings.requirements =
      resolve_requirements(o.require, load_scenario(o.scenario).requirements, std::cerr);
  return cfg;
}

int run_montecarlo_cmd(const MonteCarloCmdOptions& o, CliContext& ctx) {
  const MonteCarloConfig cfg = make_config(o);
  const ShardSpec shard = parse_shard(o.shard);
  const MonteCarloInputs in = load_montecarlo_inputs(cfg);
  cfg.run_params.refuse_varied(in.uncertainty.binding.parameters(),
                               "drawn from " + cfg.uncertainty_file,
                               "--set of a parameter the uncertainty file does not draw");
  check_study_size(
      montecarlo_size(cfg.settings.samples, in.cases.size(), in.uncertainty.dimension()),
      memory_limit_bytes(o.max_memory_mb, "--max-memory-mb"));
  std::optional<OutputSet> set;  // the lock first: a second writer fails before any run
  if (ctx.writer()) set.emplace(o.out, "auvdx montecarlo", store_files(), "", o.replace);
  ExecutionOptions ro = ctx.execution(o.jobs, o.out);
  ro.max_points = o.max_points;
  ro.show_progress = ctx.writer();
  ro.shard = shard;
  const MonteCarloResult r = run_montecarlo(in, cfg.settings, ro);
  if (shard.active()) {
    if (ctx.writer()) std::cerr << shard_notice(o.out, shard, r.outcome) << "\n";
    return r.outcome.complete || !r.outcome.stopped ? 0 : 1;
  }
  if (!r.outcome.complete) {
    if (ctx.writer())
      std::cerr << "auvdx montecarlo: stopped "
                << (r.outcome.stopped ? "by a signal" : "after --max-points") << " with "
                << (r.outcome.resumed + r.outcome.computed) << " of " << r.outcome.total
                << " runs stored in " << store_path(o.out)
                << "; run the same command again to resume\n";
    return 1;
  }
  if (!ctx.writer()) return 0;
  const MonteCarloSummary sum = stage_montecarlo_outputs(*set, "", in, cfg.settings, r);
  set->commit();
  std::cout << montecarlo_verdict(in, cfg.settings, sum) << "\n";
  std::cout << "montecarlo: " << r.outcome.total << " runs (" << r.outcome.resumed << " resumed, "
            << r.outcome.computed << " computed) in " << fmt_num(r.wall_s, 3) << " s; wrote "
            << o.out << "/samples.csv, " << o.out << "/summary.json, " << o.out << "/report.html\n";
  return 0;
}

const char* kFooter =
    "N unit points (--sampling random: seeded pseudo-random; sobol: scrambled Sobol, N a power\n"
    "of two, refused otherwise) become N draws of the uncertain parameters of FILE (format:\n"
    "tuning/uncertainty.hpp, e.g. data/uncertainty/*.yaml); every controller runs the SAME\n"
    "draws (common random numbers). Runs go through the study engine in parallel; the results\n"
    "are identical for any --jobs. A run fails when it diverges or breaks a requirement\n"
    "(--require 'INDEX<=VALUE', repeatable, also <, >=, >; else the scenario's\n"
    "'requirements:'); a draw whose vehicle cannot exist is 'infeasible' and left out of the\n"
    "estimates.\n"
    "Writes, as one set: DIR/samples.csv (one row per draw and controller: sample, case, each\n"
    "parameter's value, status, diverged_at_s, failed, every index, reason), DIR/summary.json\n"
    "(per controller: P(failure) with its Wilson 95 % interval; per index the 5/25/50/75/95 %\n"
    "quantiles and the std with bootstrap intervals, the mean with its t interval, Spearman\n"
    "rank correlation with each parameter; paired differences of the first controller minus\n"
    "the second; the estimates at N = 2, 4, 8, ...), DIR/report.html with a verdict, how the\n"
    "estimates settle as N grows, ECDFs, histograms and the indices against their most\n"
    "influential parameters (DIR/figures/).\n"
    "Resumable: every finished run is committed to DIR/store.sqlite; after Ctrl-C (or a kill)\n"
    "run the same command again. Other inputs on the same DIR are refused, naming what\n"
    "differs (a resume may change --require: it changes the outputs, not the runs). --shard\n"
    "K/N runs every N-th point into its own DIR; `auvdx merge --out DIR SHARD_DIR...` joins\n"
    "them (shards of other --require values are refused) and writes the outputs, byte for\n"
    "byte those of one run. Draws whose runs would need more\n"
    "memory than --max-memory-mb (default a quarter of RAM) are refused with the estimate.\n"
    "MPI: under mpirun every rank runs draws and rank 0 writes (the bytes of one process).\n\n"
    "Examples:\n"
    "  auvdx montecarlo --scenario data/scenarios/qv-complex-1.yaml \\\n"
    "      --uncertainty data/uncertainty/coefficients-20pct.yaml --samples 1000 \\\n"
    "      --gains qv=data/gains/eq27-qv-complex.yaml --gains cl=data/gains/eq28-cl.yaml \\\n"
    "      --out out/mc-complex\n"
    "  auvdx montecarlo --scenario data/scenarios/qv-linear.yaml --controllers qv \\\n"
    "      --uncertainty data/uncertainty/operating-conditions.yaml --sampling sobol \\\n"
    "      --samples 512 --require 'RMS_e_L<=1.1' --require 'RMS_e_A<=0.19' --out out/mc-ops";

}  // namespace

void register_montecarlo(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<MonteCarloCmdOptions>();
  CLI::App* sub =
      app.add_subcommand("montecarlo", "Monte Carlo robustness over uncertain parameters");
  sub->footer(kFooter);
  add_scenario_option(sub, opt->scenario);
  add_vehicle_option(sub, opt->vehicle);
  sub->add_option("--uncertainty", opt->uncertainty, "Uncertainty file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  integer_flag<long>(
      sub->add_option("--samples", opt->samples, "Draws N (default 1000; sobol: a power of two)"),
      0);
  add_controllers_option(sub, opt->controllers);
  add_gains_option(sub, opt->gains);
  sub->add_option("--sampling", opt->sampling, "random | sobol (default random)");
  add_seed_option(sub, opt->seed, "the draws and the bootstrap");
  add_require_options(sub, opt->require,
                      "a run that breaks one fails (default: the scenario's 'requirements:')");
  add_jobs_option(sub, opt->jobs);
  add_no_limits_option(sub, opt->no_limits);
  add_set_option(sub, opt->sets);
  integer_flag<long>(sub->add_option("--max-points", opt->max_points,
                                     "Stop after N newly computed runs (for testing interruption)"),
                     0)
      ->check(CLI::Range(0L, 1000000000L));
  sub->add_option("--max-memory-mb", opt->max_memory_mb,
                  "Refuse a study whose runs need more memory (default: a quarter of RAM)");
  add_shard_option(sub, opt->shard);
  sub->add_option("--out", opt->out, "Output directory")->required();
  add_replace_option(sub, opt->replace);
  sub->callback([opt, &ctx] { ctx.exit_code = run_montecarlo_cmd(*opt, ctx); });
}

}  // namespace auvdx::studies
