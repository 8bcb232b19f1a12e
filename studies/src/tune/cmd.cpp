// `auvdx tune`: the command line, the checks made before anything is written, and the
// command's sequence (prepare, lock, tune, stage, commit).
#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/flags.hpp"
#include "auvdx/studies/common/settings.hpp"
#include "auvdx/studies/common/shared_options.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/tune/tune.hpp"

namespace auvdx::studies {

namespace {

void check_flags(const TuneCommandOptions& o) {
  if (tuning::parse_tune_method(o.method).kind == tuning::TuneMethodKind::kCeres && o.resume) {
    throw InputError("--resume", "resume",
                     "ceres does not resume (its evaluations need the residuals and their "
                     "Jacobian, not the cost alone); allowed: --resume with nlopt:ALG[+LOCAL] "
                     "or heuristic");
  }
  if (o.budget < 1) {
    throw InputError(
        "--budget", "budget",
        "value " + std::to_string(o.budget) + " is too small; allowed: an integer >= 1");
  }
  require_finite("--wall", "wall", o.wall_s, "a wall-time limit in s in [0, 1e7]");
  if (o.wall_s < 0) {
    throw InputError("--wall", "wall", "value " + fmt_value(o.wall_s) + "; allowed: [0, 1e7] s");
  }
  require_utf8("--space", "space", o.space);
  for (const std::string& f : o.scenarios) require_utf8("--scenario", "scenario", f);
  if (o.mc_samples && (*o.mc_samples < 0 || *o.mc_samples == 1 || *o.mc_samples > 10000000)) {
    throw InputError("--mc-samples", "mc-samples",
                     "value " + std::to_string(*o.mc_samples) +
                         "; allowed: 0 (no Monte Carlo report) or an integer in [2, 10000000]");
  }
}

/// The Monte Carlo report's settings of a robust space (samples 0 without draws or when
/// --mc-samples is 0): the space's sampling, the seed of its draws + 1.
MonteCarloSettings montecarlo_settings(const TuneCommandOptions& o, const tuning::SearchSpace& sp) {
  MonteCarloSettings m;
  m.samples = 0;
  if (!sp.draws) {
    const bool req = !o.require.require.empty() || !o.require.threshold.empty();
    if ((o.mc_samples && *o.mc_samples > 0) || req) {
      const bool samples = o.mc_samples && *o.mc_samples > 0;
      throw InputError(samples ? "--mc-samples" : "--require", samples ? "mc-samples" : "require",
                       "the space '" + sp.file +
                           "' has no sampled draws, so there is no Monte Carlo report; allowed: "
                           "--mc-samples and --require with a space that sets uncertainty and "
                           "draws");
    }
    return m;
  }
  m.requirements = resolve_requirements(
      o.require, o.scenarios.empty() ? Requirements{} : load_scenario(o.scenarios[0]).requirements,
      std::cerr);
  const long n = o.mc_samples.value_or(kTuneMonteCarloSamples);
  if (n == 0) return m;
  const tuning::SampledDraws& d = *sp.draws;
  if (d.sampling == tuning::SampleMethod::kSobol && (n & (n - 1)) != 0) {
    throw InputError("--mc-samples", "mc-samples",
                     "value " + std::to_string(n) +
                         " with the space's sobol sampling; allowed: a "
                         "power of two (scrambled Sobol points are balanced only for 2^k points)");
  }
  m.samples = static_cast<std::size_t>(n);
  m.sampling = d.sampling;
  m.seed = d.seed + 1;
  check_montecarlo_settings(m, d.spec);
  return m;
}

/// The parameters the flags set on every scenario, each checked against its range.
ParamSettings run_params(const TuneCommandOptions& o) {
  ParamSettings p;
  p.add_set_flags(o.sets);
  p.add("--duration", "duration_s", o.duration);
  if (o.no_limits) p.add("--no-limits", "limits_enforced", 0.0);
  return p;
}

/// The cases: each scenario with the files and parameters of the command line.
std::vector<RunSpec> load_cases(const TuneCommandOptions& o, const ParamSettings& params) {
  std::vector<RunSpec> cases;
  for (const auto& f : o.scenarios) {
    RunOverrides ov;
    ov.vehicle_file = o.vehicle;
    ov.gains_file = o.gains;
    cases.push_back(make_checked_run(load_scenario(f), ov, params));
  }
  return cases;
}

/// Memory of the evaluations running at once (metrics) and of the two kept time series.
void check_tune_memory(const TuneCommandOptions& o, const std::vector<RunSpec>& cases) {
  const std::size_t limit = memory_limit_bytes(o.max_memory_mb, "--max-memory-mb");
  const std::size_t threads = o.jobs > 0 ? static_cast<std::size_t>(o.jobs)
                                         : std::max(1u, std::thread::hardware_concurrency());
  std::size_t need = 0;
  long samples = 0;
  for (const RunSpec& c : cases) {
    const MemoryEstimate e = estimate_run_memory(c, false);
    need = std::max(need, e.metrics_bytes * threads);
    samples = std::max(samples, e.samples);
  }
  need += 2 * estimate_run_memory(cases.front(), true).timeseries_bytes;
  check_memory(need, samples, limit, "--max-memory-mb");
}

/// A tuning without --resume starts over: a tune store in DIR is removed (after the checks
/// of store.hpp: a file that is not an auvdx store, or a link, is refused and left as it is;
/// another study's store is refused).
void start_over(const std::string& dir) {
  const std::string path = store_path(dir);
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return;
  const StoreMetadata md = read_store_metadata(path);
  if (md.study != "tune") {
    throw InputError(
        path, "study",
        "holds the store of a " + md.study + " study; allowed: another --out DIR for the tuning");
  }
  for (const std::string& f : store_files()) std::filesystem::remove(dir + "/" + f);
}

void print_outcome(const TuneCommandOptions& o, const TuneInputs& in, const TuneOutcome& out) {
  const tuning::TuneResult& r = out.result;
  const tuning::SearchSpace& sp = *in.space;
  std::cout << "method " << r.method.spelling() << ": cost " << fmt_num(r.start_cost) << " -> "
            << fmt_num(r.final_cost) << " in " << r.evaluations << " evaluations, "
            << fmt_num(r.wall_s) << " s (" << r.termination << ")\n";
  for (std::size_t i = 0; i < sp.free.size(); ++i) {
    std::cout << "  " << std::left << std::setw(8) << sp.free[i].name << std::right << std::setw(12)
              << fmt_num(r.start_params[i]) << " -> " << std::setw(12) << fmt_num(r.final_params[i])
              << "\n";
  }
  for (std::size_t c = 0; c < in.cases.size(); ++c) {
    std::cout << "  " << in.cases[c].scenario().name << ": RMS e_L "
              << fmt_num(out.before[c].indices.rms_e_L) << " -> "
              << fmt_num(out.after[c].indices.rms_e_L) << " m, RMS e_A "
              << fmt_num(out.before[c].indices.rms_e_A) << " -> "
              << fmt_num(out.after[c].indices.rms_e_A) << " rad"
              << (out.after[c].diverged ? " (tuned run diverged)" : "") << "\n";
  }
  const bool cg = std::any_of(sp.free.begin(), sp.free.end(),
                              [](const auto& p) { return p.name == "x_g" || p.name == "z_g"; });
  if (cg) {
    std::cout << "  tuned CG: x_g = " << r.x_g_m << " m, z_g = " << r.z_g_m
              << " m (pass --xg/--zg to simulate)\n";
  }
  std::cout << "wrote " << o.out << "/{gains.yaml,history.csv,summary.json,report.html}\n";
  if (out.mc) {
    const MonteCarloSummary sum = summarize_montecarlo(*out.mc_inputs, in.montecarlo, *out.mc);
    std::cout << "Monte Carlo of the tuned and start gains, " << in.montecarlo.samples
              << " fresh draws of '" << sp.draws->spec.file << "':\n"
              << montecarlo_verdict(*out.mc_inputs, in.montecarlo, sum) << "\nwrote " << o.out
              << "/montecarlo/{samples.csv,summary.json,report.html}\n";
  }
}

}  // namespace

TuneInputs prepare_tune(const TuneCommandOptions& o) {
  check_flags(o);
  const ParamSettings params = run_params(o);
  TuneInputs in;
  in.options.seed = parse_seed("--seed", "seed", o.seed);
  in.space.emplace(tuning::load_space(o.space));
  const tuning::TuneMethod method = tuning::parse_tune_method(o.method);
  if (method.kind == tuning::TuneMethodKind::kCeres) {
    tuning::check_least_squares(*in.space);  // before any output
  }
  if (in.space->draws)
    params.refuse_varied(in.space->draws->spec.binding.parameters(),
                         "drawn by the robust space " + in.space->file,
                         "--set of a parameter the space does not draw");
  in.cases = load_cases(o, params);
  check_tune_memory(o, in.cases);
  in.options.method = method;
  in.options.budget = o.budget;
  in.options.jobs = o.jobs;
  in.options.max_wall_s = o.wall_s;
  in.options.starts = o.starts;
  in.montecarlo = montecarlo_settings(o, *in.space);
  if (in.montecarlo.samples > 0) {
    // The report's runs: the tuned and the start gains of every scenario on each draw.
    StudySize z = montecarlo_size(in.montecarlo.samples, 2 * in.cases.size(),
                                  in.space->draws->spec.dimension());
    z.flag = "--mc-samples";
    z.key = "mc-samples";
    check_study_size(z, memory_limit_bytes(o.max_memory_mb, "--max-memory-mb"));
  }
  return in;
}

std::vector<MonteCarloCase> tune_montecarlo_cases(const TuneInputs& in,
                                                  const tuning::TuneResult& r) {
  const tuning::SearchSpace& sp = *in.space;
  const std::size_t n = in.cases.size();
  std::vector<MonteCarloCase> out;
  for (std::size_t c = 0; c < n; ++c) {
    const std::string tag = n == 1 ? "" : "-" + std::to_string(c);
    out.push_back({"tuned" + tag, tuning::apply_point({in.cases[c]}, sp, r.final_params).front()});
    out.push_back({"start" + tag, tuning::apply_point({in.cases[c]}, sp, r.start_params).front()});
  }
  return out;
}

TuneOutcome run_tune(const TuneInputs& in) {
  const tuning::SearchSpace& sp = *in.space;
  TuneOutcome out;
  tuning::TuneOptions topt = in.options;
  if (in.store) topt.memo = in.store;
  out.result = tuning::tune(in.cases, sp, topt);
  const tuning::TuneResult& r = out.result;
  // The nominal runs of every scenario before and after (from the store when it holds them).
  const auto costs_at = [&](const std::vector<double>& x) {
    if (in.store) {
      if (auto stored = in.store->find_cases(x)) return *stored;
    }
    std::vector<tuning::CaseCost> c = tuning::case_costs(in.cases, sp, x);
    if (in.store) in.store->add_cases(x, c);
    return c;
  };
  out.before = costs_at(r.start_params);
  out.after = costs_at(r.final_params);
  const RunSpec b = tuning::apply_point({in.cases[0]}, sp, r.start_params).front();
  const RunSpec a = tuning::apply_point({in.cases[0]}, sp, r.final_params).front();
  out.series_before = run(b, true).timeseries;
  out.series_after = run(a, true).timeseries;
  if (in.montecarlo.samples > 0 && !in.options.stop.stop_requested()) {
    // The Monte Carlo report of the tuned gains, through the one Monte Carlo study.
    MonteCarloInputs mi =
        make_montecarlo_inputs(tune_montecarlo_cases(in, r), sp.draws->spec, sp.file);
    ExecutionOptions mo;
    mo.jobs = in.options.jobs;
    mo.stop = in.options.stop;
    mo.backend = in.options.backend;
    mo.show_progress = in.options.show_progress;
    std::vector<std::optional<RunOutcome>> resumed;
    if (in.store) {
      resumed = in.store->montecarlo_rows(r.final_params, r.start_params,
                                          in.montecarlo.samples * mi.cases.size());
    }
    for (const auto& row : resumed) out.mc_resumed += row ? 1 : 0;
    if (in.store) {
      // Each run committed as it finishes (a kill loses only the runs in flight).
      mo.on_record = [&](std::size_t p, const std::string& record) {
        in.store->add_montecarlo_row(r.final_params, r.start_params, p, decode_outcome(record));
      };
    }
    MonteCarloResult mr = run_montecarlo(mi, in.montecarlo, mo, std::move(resumed));
    if (mr.outcome.complete) {
      out.mc_inputs.emplace(std::move(mi));
      out.mc.emplace(std::move(mr));
    }
  }
  return out;
}

int tune_command(const TuneCommandOptions& o, const StopToken& stop, Backend* backend) {
  TuneInputs in = prepare_tune(o);
  in.options.backend = backend;
  const bool writer = backend == nullptr || backend->writer();
  // Only the writer locks the output directory and writes; other processes compute.
  std::optional<OutputSet> set;
  if (writer) set.emplace(o.out, "auvdx tune", store_files(), "", o.replace);
  // The writer resumes from and commits to DIR/store.sqlite (not ceres: tune.hpp).
  std::unique_ptr<TuneStore> store;
  if (writer && in.options.method.kind != tuning::TuneMethodKind::kCeres) {
    if (!o.resume) start_over(o.out);
    store = std::make_unique<TuneStore>(
        o.out, in, [](const std::string& m) { std::cerr << "auvdx " << m << "\n"; });
    in.store = store.get();
    if (store->resumed_costs() > 0) {
      std::cerr << "tune: " << store->resumed_costs() << " cost evaluations stored in "
                << store->path() << "; replaying the search, simulating only the others\n";
    }
  }
  Progress progress("tune " + o.method, o.budget);
  in.options.show_progress = progress.enabled();
  in.options.on_evaluation = [&progress](long, double) { progress.advance(); };
  // Ctrl-C / SIGTERM (the CLI sets the token) end the search at the next evaluation; the
  // best point so far is written.
  in.options.stop = stop;
  const TuneOutcome out = run_tune(in);
  std::ostringstream fin;
  fin << "cost " << fmt_num(out.result.start_cost) << " -> " << fmt_num(out.result.final_cost);
  progress.finish(fin.str());
  if (!writer) return stop.stop_requested() ? 1 : 0;
  stage_tune_outputs(*set, o, in, out);
  set->commit();
  print_outcome(o, in, out);
  if (store && (store->resumed_costs() > 0 || out.mc_resumed > 0)) {
    std::cerr << "tune: " << out.result.evaluations << " evaluations ("
              << out.result.evaluations - out.result.computed << " from " << store->path() << ", "
              << out.result.computed << " simulated)";
    if (out.mc_resumed > 0) std::cerr << "; " << out.mc_resumed << " Monte Carlo runs stored";
    std::cerr << "\n";
  }
  if (stop.stop_requested()) {
    std::cerr << "auvdx tune: interrupted after " << out.result.evaluations
              << " evaluations; the best point so far is written to " << o.out;
    if (store) {
      std::cerr
          << " and every finished evaluation is stored in " << store->path()
          << ": run the same command with --resume to continue (or start a new tuning from it with "
             "--gains "
          << o.out << "/gains.yaml)\n";
    } else {
      std::cerr << " (start again from it with --gains " << o.out << "/gains.yaml)\n";
    }
    return 1;
  }
  return 0;
}

namespace {

const char* const kFooter =
    "Cost (space file weights): rms_e_L·RMS‖e_L‖ + rms_e_A·RMS‖e_A‖ + effort·Σ MIAC_i/τ_i,max\n"
    "+ saturation·Σ t_sat,i/T, mean or worst over the scenarios; a diverged run costs\n"
    "P·(1 + (T − t_div)/T) more. Writes DIR/gains.yaml (loadable by simulate and reproduce),\n"
    "DIR/history.csv, DIR/summary.json, DIR/report.html with figures (gnuplot), replacing the\n"
    "previous files of DIR as one set (an interrupted or failed run leaves the previous set).\n"
    "Robust spaces (keys uncertainty: FILE, draws: K, sampling, seed) run every scenario under\n"
    "the same K draws of the uncertainty file at every point and aggregate the K × scenarios\n"
    "costs: mean, worst, quantile:Q, cvar:Q (mean of the worst 1 − Q share) or mean+K*std.\n"
    "Their tuning also writes DIR/montecarlo/ (samples.csv, summary.json, report.html): the\n"
    "Monte Carlo of the tuned against the start gains on --mc-samples fresh draws (seed + 1);\n"
    "a run fails when it diverges or breaks a --require 'INDEX<=VALUE'.\n"
    "Methods: nlopt:ALG[+LOCAL] (any derivative-free NLopt algorithm, e.g. LN_BOBYQA,\n"
    "LN_SBPLX, LN_NELDERMEAD, GN_CRS2_LM, GN_ISRES, GN_DIRECT_L, GN_MLSL_LDS+LN_BOBYQA),\n"
    "ceres (Levenberg–Marquardt, exact Jacobians through ceres::Jet), heuristic (role-ranked\n"
    "1-D log-grid search k → λ → Γ → β → φ → CG).\n"
    "Resumable: every finished cost evaluation (and each run of the Monte Carlo report) is\n"
    "committed to DIR/store.sqlite; after Ctrl-C (or a kill) run the same command with\n"
    "--resume. The searches are deterministic for a --seed, so it replays the search, takes\n"
    "each cost whose point is stored instead of simulating it, and writes the files of an\n"
    "uninterrupted run (the wall-clock seconds of summary.json and report.html aside); on a\n"
    "finished tuning it simulates no cost and no Monte Carlo run, only the two time series\n"
    "of the report (the first scenario before and after). --resume with other inputs\n"
    "(scenarios, vehicle, gains, --set, space, method, seed, budget, starts, --wall,\n"
    "--mc-samples) is refused, naming what differs (--require may change: it changes the\n"
    "report, not the runs). Without --resume a tuning starts over and replaces a tune store\n"
    "in DIR. ceres does not resume (its evaluations need the residuals and their Jacobian,\n"
    "not the cost alone): --resume is refused with it, and it leaves a store in DIR as it is.\n"
    "With --wall the search depends on the time taken, so a resumed run may take another\n"
    "path (its stored costs still hold).\n"
    "MPI: under mpirun every rank evaluates the cost's runs and rank 0 writes (a resume\n"
    "skips only the stored costs of the starts rank 0 runs).\n\n"
    "Examples:\n"
    "  auvdx tune --scenario data/scenarios/qv-linear.yaml --space data/spaces/gains-qv.yaml \\\n"
    "             --method nlopt:LN_BOBYQA --budget 200 --out out/tune-bobyqa\n"
    "  auvdx tune --scenario data/scenarios/qv-complex-1.yaml \\\n"
    "             --scenario data/scenarios/qv-complex-2.yaml --space data/spaces/gains-qv.yaml "
    "\\\n"
    "             --method ceres --budget 40 --out out/tune-ceres\n"
    "  auvdx tune --scenario data/scenarios/remus-complex.yaml \\\n"
    "             --space data/spaces/remus-gains.yaml --method heuristic --budget 300 \\\n"
    "             --out out/remus\n"
    "  auvdx tune --scenario data/scenarios/qv-linear.yaml --space data/spaces/gains-and-cg.yaml "
    "\\\n"
    "             --method nlopt:GN_MLSL_LDS+LN_BOBYQA --starts 4 --jobs 2 --seed 7 --out out/cg\n"
    "  auvdx tune --scenario data/scenarios/qv-complex-1.yaml \\\n"
    "             --space data/spaces/gains-qv-robust-cvar.yaml --method nlopt:LN_BOBYQA \\\n"
    "             --budget 60 --mc-samples 128 --require 'RMS_e_L<=5' --out out/robust\n"
    "  (after Ctrl-C, the same command with --resume continues it)";

}  // namespace

void register_tune(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<TuneCommandOptions>();
  CLI::App* sub =
      app.add_subcommand("tune", "Auto-tune the controller gains (and CG offset) for scenarios");
  sub->footer(kFooter);
  add_scenario_option(sub, opt->scenarios);
  sub->add_option("--space", opt->space, "Search-space file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  add_vehicle_option(sub, opt->vehicle);
  add_gains_option(sub, opt->gains);
  sub->add_option("--method", opt->method, "nlopt:ALG[+LOCAL] | ceres | heuristic")
      ->capture_default_str();
  integer_flag<long>(sub->add_option("--budget", opt->budget, "Max cost evaluations (all starts)"),
                     0)
      ->capture_default_str()
      ->check(CLI::Range(1L, 100000000L));
  sub->add_option("--wall", opt->wall_s, "Wall-time limit per start in s (0 = none)")
      ->check(CLI::Range(0.0, 1e7));
  integer_flag<int>(sub->add_option("--starts", opt->starts,
                                    "Multi-start: number of starts (the first from --gains, the "
                                    "others random\nin the box)"),
                    0)
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  add_seed_option(sub, opt->seed, "the random starts and the stochastic NLopt algorithms");
  add_jobs_option(sub, opt->jobs);
  add_duration_option(sub, opt->duration);
  sub->add_option("--max-memory-mb", opt->max_memory_mb,
                  "Refuse a tuning whose runs need more memory (default: a quarter of RAM)");
  add_no_limits_option(sub, opt->no_limits);
  add_set_option(sub, opt->sets);
  integer_flag<long>(
      sub->add_option("--mc-samples", opt->mc_samples,
                      "Robust space only: Monte Carlo samples of the report of the tuned gains\n"
                      "in DIR/montecarlo (default 256; 0 = no report)"),
      0);
  add_require_options(sub, opt->require,
                      "robust space only: a run of the Monte Carlo report that breaks one fails "
                      "(default: the first scenario's 'requirements:')");
  sub->add_option("--out", opt->out, "Output directory")->required();
  add_replace_option(sub, opt->replace);
  sub->add_flag("--resume", opt->resume,
                "Continue the tuning stored in DIR/store.sqlite (the same inputs; not ceres)");
  sub->callback([opt, &ctx] { ctx.exit_code = tune_command(*opt, ctx.stop, ctx.backend); });
}

}  // namespace auvdx::studies
