// `auvdx tune`: auto-tunes the controller gains (and optionally the CG offset) for one or
// several scenarios with NLopt, Ceres or the role-ranked heuristic; writes gains.yaml,
// history.csv, summary.json and a small report (cost history, before/after trajectories).
#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace auvdx::studies {

namespace {
struct TuneCmdOptions {
  std::vector<std::string> scenarios;
  std::string space, vehicle, gains, method = "nlopt:LN_BOBYQA", out;
  long budget = 200;
  std::uint64_t seed = 1;
  int jobs = 0, starts = 1;
  double wall_s = 0;
  std::optional<double> duration;
  bool no_limits = false;
};

nlohmann::json case_json(const RunSpec& s, const tuning::CaseCost& c) {
  nlohmann::json j;
  j["scenario"] = s.scenario().file;
  j["cost"] = finite_or_null(c.cost);
  j["status"] = c.diverged ? "diverged" : "ok";
  j["diverged_at_s"] = c.diverged ? nlohmann::json(c.diverged_at_s) : nlohmann::json(nullptr);
  j["indices"] = indices_json(c.indices);
  return j;
}

std::string history_csv(const tuning::SearchSpace& sp, const tuning::TuneResult& r) {
  std::ostringstream os;
  os << std::setprecision(10) << "evaluation,cost,best_cost";
  for (const auto& p : sp.free) os << ',' << p.name;
  os << '\n';
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < r.history_cost.size(); ++i) {
    best = std::min(best, r.history_cost[i]);
    os << i + 1 << ',' << r.history_cost[i] << ',' << best;
    for (double v : r.history_params[i]) os << ',' << v;
    os << '\n';
  }
  return os.str();
}

/// Figures and report.html; without gnuplot, the page says so and lists the data files.
void write_report(const std::string& out, const tuning::SearchSpace& sp,
                  const tuning::TuneResult& r, const nlohmann::json& summary) {
  std::vector<std::string> figs;
  std::string note;
  if (gnuplot_available()) {
    std::string err;
    const std::string common = "set datafile separator ','\nset key autotitle columnhead\n";
    auto add = [&](const std::string& body, const std::string& stem, int w, int h) {
      const auto files = render_svg_png(common + body, out, stem, w, h, &err);
      if (!files.empty()) figs.push_back(stem);
    };
    add("set title 'cost history'\nset xlabel 'evaluation'\nset ylabel 'cost'\nset logscale y\n"
        "plot 'history.csv' using 1:2 with points pt 7 ps 0.4 title 'cost', "
        "'' using 1:3 with lines lw 2 title 'best so far'\n",
        "cost-history", 800, 450);
    add("set title 'plan view (first scenario)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
        "set key outside bottom center horizontal\n"
        "plot 'timeseries-before.csv' using 38:39 with lines lw 4 lc 'gray70' title 'desired', "
        "'' using 2:3 with lines lw 1.5 lc 'red' title 'before', "
        "'timeseries-after.csv' using 2:3 with lines lw 1.5 lc 'blue' title 'after'\n",
        "plan-before-after", 700, 600);
    add("set title '‖e_L‖ (first scenario)'\nset xlabel 't (s)'\nset ylabel '‖e_L‖ (m)'\n"
        "plot 'timeseries-before.csv' using 1:(sqrt($17**2+$18**2+$19**2)) with lines lc 'red' "
        "title 'before', 'timeseries-after.csv' using 1:(sqrt($17**2+$18**2+$19**2)) with "
        "lines lc 'blue' title 'after'\n",
        "errors-before-after", 800, 400);
    if (!err.empty()) note = "gnuplot reported: " + err;
  } else {
    note = "gnuplot not found: figures skipped (the CSV files hold the data).";
  }
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset='utf-8'><title>auvdx tune</title>"
    << "<style>body{font-family:sans-serif;max-width:60em}td,th{padding:2px 8px}</style>"
    << "</head><body><h1>auvdx tune — " << html_escape(r.method) << "</h1>"
    << "<p>cost " << fmt_num(r.start_cost) << " → " << fmt_num(r.final_cost) << " in "
    << r.evaluations << " evaluations, " << fmt_num(r.wall_s) << " s; "
    << html_escape(r.termination) << "</p><table border='1'><tr><th>parameter</th>"
    << "<th>start</th><th>tuned</th><th>bounds</th></tr>";
  for (std::size_t i = 0; i < sp.free.size(); ++i) {
    h << "<tr><td>" << sp.free[i].name << "</td><td>" << fmt_num(r.start_params[i]) << "</td><td>"
      << fmt_num(r.final_params[i]) << "</td><td>[" << fmt_num(sp.free[i].lo) << ", "
      << fmt_num(sp.free[i].hi) << "] " << (sp.free[i].log ? "log" : "linear") << "</td></tr>";
  }
  h << "</table><h2>Cases</h2><table border='1'><tr><th>scenario</th><th>cost before</th>"
    << "<th>cost after</th><th>RMS e_L before</th><th>after</th><th>RMS e_A before</th>"
    << "<th>after</th></tr>";
  for (const auto& c : summary["cases"]) {
    h << "<tr><td>" << html_escape(c["scenario"].get<std::string>()) << "</td><td>"
      << c["before"]["cost"].dump() << " (" << c["before"]["status"].get<std::string>()
      << ")</td><td>" << c["after"]["cost"].dump() << " ("
      << c["after"]["status"].get<std::string>() << ")</td><td>"
      << c["before"]["indices"]["RMS_e_L"].dump() << "</td><td>"
      << c["after"]["indices"]["RMS_e_L"].dump() << "</td><td>"
      << c["before"]["indices"]["RMS_e_A"].dump() << "</td><td>"
      << c["after"]["indices"]["RMS_e_A"].dump() << "</td></tr>";
  }
  h << "</table>";
  for (const auto& f : figs) h << "<p><img src='" << f << ".svg' alt='" << f << "'></p>";
  if (!note.empty()) h << "<p><em>" << html_escape(note) << "</em></p>";
  h << "<p>Files: gains.yaml, history.csv, summary.json, timeseries-before.csv, "
       "timeseries-after.csv.</p></body></html>\n";
  write_file_atomic(out + "/report.html", h.str());
  if (!note.empty()) std::cerr << "auvdx tune: " << note << "\n";
}

int run_tune(const TuneCmdOptions& o, const StopToken& stop) {
  tuning::check_method(o.method);
  const tuning::SearchSpace sp = tuning::load_space(o.space);
  std::vector<RunSpec> cases;
  for (const auto& f : o.scenarios) {
    ScenarioFile sf = load_scenario(f);
    if (o.duration) {
      check_positive("--duration", "duration", *o.duration, ScenarioLimits::kMaxDuration_s);
      sf.scenario.duration_s = *o.duration;
    }
    RunOverrides ov;
    ov.vehicle_file = o.vehicle;
    ov.gains_file = o.gains;
    ov.no_limits = o.no_limits;
    cases.push_back(make_run(sf, ov));
  }
  ensure_output_dir(o.out);
  tuning::TuneOptions to;
  to.method = o.method;
  to.budget = o.budget;
  to.seed = o.seed;
  to.jobs = o.jobs;
  to.max_wall_s = o.wall_s;
  to.starts = o.starts;
  Progress progress("tune " + o.method, o.budget);
  to.show_progress = progress.enabled();
  to.on_evaluation = [&progress](long, double) { progress.advance(); };
  // Ctrl-C / SIGTERM (the CLI sets the token) end the search at the next evaluation; the best
  // point so far is written.
  to.stop = stop;
  const tuning::TuneResult r = tuning::tune(cases, sp, to);
  std::ostringstream fin;
  fin << "cost " << fmt_num(r.start_cost) << " -> " << fmt_num(r.final_cost);
  progress.finish(fin.str());

  const std::vector<double> x0 = r.start_params;
  const auto before = tuning::case_costs(cases, sp, x0);
  const auto after = tuning::case_costs(cases, sp, r.final_params);
  nlohmann::json s;
  s["method"] = r.method;
  s["space"] = sp.file;
  s["aggregate"] = tuning::kAggregateNames.name(sp.aggregate);
  s["start_cost"] = finite_or_null(r.start_cost);
  s["final_cost"] = finite_or_null(r.final_cost);
  s["evaluations"] = r.evaluations;
  if (o.method == "ceres") {
    s["jacobian_evaluations"] = r.jacobian_evaluations;
    s["ceres_half_sq_norm_start"] = r.ceres_start_cost;
    s["ceres_half_sq_norm_best_start_final"] = r.ceres_final_cost;
  }
  s["wall_s"] = r.wall_s;
  s["termination"] = r.termination;
  s["budget"] = o.budget;
  s["seed"] = o.seed;
  s["starts"] = o.starts;
  s["best_start"] = r.best_start;
  s["jobs"] = o.jobs;
  s["weights"] = {{"rms_e_L", sp.weights.rms_e_L},
                  {"rms_e_A", sp.weights.rms_e_A},
                  {"effort", sp.weights.effort},
                  {"saturation", sp.weights.saturation},
                  {"divergence_penalty", sp.weights.divergence_penalty}};
  nlohmann::json params = nlohmann::json::array();
  for (std::size_t i = 0; i < sp.free.size(); ++i) {
    params.push_back({{"name", sp.free[i].name},
                      {"lo", sp.free[i].lo},
                      {"hi", sp.free[i].hi},
                      {"scale", sp.free[i].log ? "log" : "linear"},
                      {"start", x0[i]},
                      {"tuned", r.final_params[i]}});
  }
  s["parameters"] = params;
  s["x_g_m"] = r.x_g_m;
  s["z_g_m"] = r.z_g_m;
  nlohmann::json cj = nlohmann::json::array();
  for (std::size_t c = 0; c < cases.size(); ++c) {
    cj.push_back({{"scenario", cases[c].scenario().file},
                  {"before", case_json(cases[c], before[c])},
                  {"after", case_json(cases[c], after[c])}});
  }
  s["cases"] = cj;

  save_gains(r.gains, o.out + "/gains.yaml");
  write_file_atomic(o.out + "/history.csv", history_csv(sp, r));
  const RunSpec b = tuning::apply_point({cases[0]}, sp, x0).front();
  const RunSpec a = tuning::apply_point({cases[0]}, sp, r.final_params).front();
  write_file_atomic(o.out + "/timeseries-before.csv", timeseries_csv(run(b, true).timeseries));
  write_file_atomic(o.out + "/timeseries-after.csv", timeseries_csv(run(a, true).timeseries));
  write_file_atomic(o.out + "/summary.json", s.dump(2) + "\n");
  write_report(o.out, sp, r, s);

  std::cout << "method " << r.method << ": cost " << fmt_num(r.start_cost) << " -> "
            << fmt_num(r.final_cost) << " in " << r.evaluations << " evaluations, "
            << fmt_num(r.wall_s) << " s (" << r.termination << ")\n";
  for (std::size_t i = 0; i < sp.free.size(); ++i) {
    std::cout << "  " << std::left << std::setw(8) << sp.free[i].name << std::right << std::setw(12)
              << fmt_num(x0[i]) << " -> " << std::setw(12) << fmt_num(r.final_params[i]) << "\n";
  }
  for (std::size_t c = 0; c < cases.size(); ++c) {
    std::cout << "  " << cases[c].scenario().name << ": RMS e_L "
              << fmt_num(before[c].indices.rms_e_L) << " -> " << fmt_num(after[c].indices.rms_e_L)
              << " m, RMS e_A " << fmt_num(before[c].indices.rms_e_A) << " -> "
              << fmt_num(after[c].indices.rms_e_A) << " rad"
              << (after[c].diverged ? " (tuned run diverged)" : "") << "\n";
  }
  const bool cg = std::any_of(sp.free.begin(), sp.free.end(),
                              [](const auto& p) { return p.name == "x_g" || p.name == "z_g"; });
  if (cg) {
    std::cout << "  tuned CG: x_g = " << r.x_g_m << " m, z_g = " << r.z_g_m
              << " m (pass --xg/--zg to simulate)\n";
  }
  std::cout << "wrote " << o.out << "/{gains.yaml,history.csv,summary.json,report.html}\n";
  if (stop.stop_requested()) {
    std::cerr << "auvdx tune: interrupted after " << r.evaluations
              << " evaluations; the best point so far is written to " << o.out
              << " (start again from it with --gains " << o.out << "/gains.yaml)\n";
    return 1;
  }
  return 0;
}
}  // namespace

void register_tune(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<TuneCmdOptions>();
  CLI::App* sub =
      app.add_subcommand("tune", "Auto-tune the controller gains (and CG offset) for scenarios");
  sub->footer(
      "Cost (space file weights): rms_e_L·RMS‖e_L‖ + rms_e_A·RMS‖e_A‖ + effort·Σ MIAC_i/τ_i,max\n"
      "+ saturation·Σ t_sat,i/T, mean or worst over the scenarios; a diverged run costs\n"
      "P·(1 + (T − t_div)/T) more. Writes DIR/gains.yaml (loadable by simulate and reproduce),\n"
      "DIR/history.csv, DIR/summary.json, DIR/report.html with figures (gnuplot).\n"
      "Methods: nlopt:ALG[+LOCAL] (any derivative-free NLopt algorithm, e.g. LN_BOBYQA,\n"
      "LN_SBPLX, LN_NELDERMEAD, GN_CRS2_LM, GN_ISRES, GN_DIRECT_L, GN_MLSL_LDS+LN_BOBYQA),\n"
      "ceres (Levenberg–Marquardt, exact Jacobians through ceres::Jet), heuristic (role-ranked\n"
      "1-D log-grid search k → λ → Γ → β → φ → CG).\n\n"
      "Examples:\n"
      "  auvdx tune --scenario data/scenarios/qv-linear.yaml --space data/spaces/gains-qv.yaml \\\n"
      "             --method nlopt:LN_BOBYQA --budget 200 --out out/tune-bobyqa\n"
      "  auvdx tune --scenario data/scenarios/qv-complex-1.yaml \\\n"
      "             --scenario data/scenarios/qv-complex-2.yaml --space data/spaces/gains-qv.yaml "
      "\\\n"
      "             --method ceres --budget 40 --out out/tune-ceres\n"
      "  auvdx tune --scenario data/scenarios/remus-complex.yaml --space "
      "data/spaces/remus-gains.yaml \\\n"
      "             --method heuristic --budget 300 --out out/remus\n"
      "  auvdx tune --scenario data/scenarios/qv-linear.yaml --space data/spaces/gains-and-cg.yaml "
      "\\\n"
      "             --method nlopt:GN_MLSL_LDS+LN_BOBYQA --starts 4 --jobs 2 --seed 7 --out "
      "out/cg");
  sub->add_option("--scenario", opt->scenarios, "Scenario file(s) (YAML); repeat for several")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--space", opt->space, "Search-space file (YAML)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--vehicle", opt->vehicle, "Vehicle file (default: each scenario's)")
      ->check(CLI::ExistingFile);
  sub->add_option("--gains", opt->gains, "Start gains (default: each scenario's)")
      ->check(CLI::ExistingFile);
  sub->add_option("--method", opt->method, "nlopt:ALG[+LOCAL] | ceres | heuristic")
      ->capture_default_str();
  sub->add_option("--budget", opt->budget, "Max cost evaluations (all starts)")
      ->capture_default_str()
      ->check(CLI::Range(1L, 100000000L));
  sub->add_option("--wall", opt->wall_s, "Wall-time limit per start in s (0 = none)")
      ->check(CLI::Range(0.0, 1e7));
  sub->add_option("--starts", opt->starts,
                  "Multi-start: number of starts (the first from --gains, the others random\n"
                  "in the box)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  sub->add_option("--seed", opt->seed, "Seed (random starts, stochastic NLopt algorithms)")
      ->capture_default_str();
  sub->add_option("--jobs", opt->jobs, "Threads (0 = all cores, 1 = serial)")
      ->capture_default_str()
      ->check(CLI::Range(0, 4096));
  sub->add_option("--duration", opt->duration, "Override every scenario's duration in s")
      ->check(CLI::Range(1e-3, 1e6));
  sub->add_flag("--no-limits", opt->no_limits, "Do not apply the actuator limits");
  sub->add_option("--out", opt->out, "Output directory")->required();
  sub->callback([opt, &ctx] { ctx.exit_code = run_tune(*opt, ctx.stop); });
}

}  // namespace auvdx::studies
