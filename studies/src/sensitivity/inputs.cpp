// Sensitivity inputs: the flags every method shares, the base runs, the summary's common part,
// figures and engine options, and the dispatch to the method.
#include <algorithm>
#include <chrono>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/loader.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/common/checks.hpp"
#include "auvdx/studies/common/controllers.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/progress.hpp"
#include "auvdx/studies/simulate/memory.hpp"
#include "auvdx/tuning/local.hpp"
#include "internal.hpp"

namespace auvdx::studies {

using nlohmann::json;

Axis parse_grid_axis(const std::string& arg, const std::vector<Axis>& earlier) {
  const std::size_t eq = arg.find('=');
  const std::string name = arg.substr(0, eq);
  if (eq == std::string::npos || (name != "x_g" && name != "z_g"))
    throw InputError("--grid", eq == std::string::npos ? "grid" : name,
                     "'" + arg + "' is not a CG grid; allowed: x_g=LO:HI:N or z_g=LO:HI:N");
  for (const Axis& a : earlier)
    if (a.param.name == name) throw InputError("--grid", name, "given twice; allowed: once");
  return make_cg_axis(name, arg.substr(eq + 1));
}

namespace sens_detail {

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void check_indices(const SensitivityConfig& cfg) {
  if (cfg.indices.empty())
    throw InputError("--index", "index", "no index given; allowed: " + join(Indices::names()));
  for (const std::string& ix : cfg.indices) {
    resolve_index(ix, "--index");
    if (cfg.method == SensMethod::kLocal && !tuning::is_smooth_index(ix))
      throw InputError("--index", ix,
                       "has no derivative (it is " + tuning::non_smooth_reason(ix) +
                           "); allowed with --method local: " + join(tuning::smooth_index_names()));
    if (std::count(cfg.indices.begin(), cfg.indices.end(), ix) > 1)
      throw InputError("--index", ix, "given twice; allowed: each index once");
  }
}

/// Flags that belong to another method are refused rather than ignored.
void check_method_flags(const SensitivityConfig& cfg) {
  const std::string m = kSensMethodNames.name(cfg.method);
  if (cfg.method == SensMethod::kLocal) {
    if (!cfg.uncertainty_file.empty())
      throw InputError("--uncertainty", "uncertainty",
                       "not used by --method local (it differentiates at the run's point); "
                       "allowed with --method morris or sobol");
    if (cfg.second_order)
      throw InputError("--second-order", "second_order", "allowed with --method sobol only");
    return;
  }
  if (cfg.uncertainty_file.empty())
    throw InputError("--uncertainty", "uncertainty",
                     "--method " + m + " needs an uncertainty file (the factors and ranges)");
  if (!cfg.params.empty())
    throw InputError("--params", "params",
                     "allowed with --method local only (morris and sobol take the factors of "
                     "--uncertainty)");
  if (!cfg.grid.empty()) throw InputError("--grid", "grid", "allowed with --method local only");
  if (cfg.method == SensMethod::kMorris && cfg.second_order)
    throw InputError("--second-order", "second_order", "allowed with --method sobol only");
}

}  // namespace

SensInputs load_sens_inputs(const SensitivityConfig& cfg) {
  check_indices(cfg);
  check_method_flags(cfg);
  require_utf8("--scenario", "scenario", cfg.scenario_file);
  const ScenarioFile sf = load_scenario(cfg.scenario_file);
  SensInputs in;
  RunOverrides ov;
  ov.vehicle_file = cfg.vehicle_file;
  in.base = base_runs(sf, cfg.controllers, cfg.gains_files, ov, cfg.run_params);
  for (ControllerKind k : cfg.controllers)
    in.controller_names.emplace_back(kControllerNames.name(k));
  return in;
}

void check_design_size(const SensitivityConfig& cfg, std::size_t factors, std::size_t controllers) {
  const std::size_t limit = cfg.memory_limit > 0 ? cfg.memory_limit : default_memory_limit_bytes();
  const double d = static_cast<double>(factors), ni = static_cast<double>(cfg.indices.size());
  StudySize z;
  z.records_per_unit = static_cast<double>(controllers);
  // Per run: the result record and its values (the factors and indices of a design row, or
  // each index and its two derivatives at a grid point) and its CSV row (~24 bytes a cell).
  const double values = cfg.method == SensMethod::kLocal ? 3 * ni : d + ni;
  z.bytes_per_record = sizeof(std::string) + 2 * sizeof(std::vector<double>) + 3 * sizeof(double) +
                       static_cast<std::size_t>(32 * (values + 4));
  z.record = "a run's result and its CSV row, for each controller";
  if (cfg.method == SensMethod::kLocal) {
    if (cfg.grid.empty()) return;
    z.flag = "--grid";
    z.key = "grid";
    z.unit = "grid points";
    z.value = 1;
    for (const Axis& a : cfg.grid) z.value *= static_cast<double>(a.values.size());
  } else if (cfg.method == SensMethod::kMorris) {
    z.flag = "--trajectories";
    z.key = "trajectories";
    z.unit = "trajectories";
    z.min = 2;
    z.value = static_cast<double>(cfg.trajectories);
    z.records_per_unit *= d + 1;  // a trajectory is d + 1 design rows
    z.record = std::to_string(factors + 1) + " design rows (d + 1) × " + z.record;
  } else {
    z.flag = "--samples";
    z.key = "samples";
    z.unit = "base rows";
    z.min = 16;
    z.value = static_cast<double>(cfg.samples);
    const std::size_t rows = cfg.second_order ? 2 * factors + 2 : factors + 2;
    z.records_per_unit *= static_cast<double>(rows);
    z.record = std::to_string(rows) + " design rows × " + z.record;
  }
  check_study_size(z, limit);
  if (cfg.method == SensMethod::kLocal) return;
  // The bootstrap keeps every resample of each statistic (μ, μ*, σ or S1, ST, S2 per factor).
  StudySize b;
  b.flag = "--bootstrap";
  b.key = "bootstrap";
  b.unit = "resamples";
  b.min = 10;
  b.value = static_cast<double>(cfg.resamples);
  b.records_per_unit = cfg.method == SensMethod::kMorris ? 3 * d
                       : cfg.second_order                ? 2 * d + d * (d - 1) / 2
                                                         : 2 * d;
  b.bytes_per_record = sizeof(double);
  b.record = "one value of each statistic per resample";
  check_study_size(b, limit);
}

json summary_base(const SensitivityConfig& cfg, const SensInputs& in) {
  const Vehicle& v = in.base.front().vehicle();
  const std::array<double, 3> lim = v.actuator_limits();
  json gains = json::array();
  for (const RunSpec& r : in.base) gains.push_back(r.controller().gains.name);
  return {{"method", kSensMethodNames.name(cfg.method)},
          {"scenario", cfg.scenario_file},
          {"scenario_name", in.base.front().name()},
          {"duration_s", in.base.front().scenario().duration_s},
          {"controllers", in.controller_names},
          {"gains", gains},
          {"indices", cfg.indices},
          {"actuator_limits",
           {{"vehicle", v.name()},
            {"enforced", v.limits_enforced()},
            {"tau_u_N", lim[0]},
            {"tau_q_N_m", lim[1]},
            {"tau_r_N_m", lim[2]},
            {"swept", json::array()}}}};
}

json fingerprint_base(const SensitivityConfig& cfg, const SensInputs& in) {
  SweepConfig sc;
  sc.scenario_file = cfg.scenario_file;
  sc.gains_files = cfg.gains_files;
  sc.controllers = cfg.controllers;
  // The fingerprint keeps its form for the flags it has always held: the duration as a
  // one-value axis, --no-limits in the runs' vehicle. Any other parameter set is listed by
  // name and value (the runs of the fingerprint are the scenario's, whose vehicle --vehicle
  // may replace, so they could not take it).
  std::optional<double> duration_s;
  json set = json::array();
  for (const ParamSetting& s : cfg.run_params.items()) {
    if (s.param.kind == ParamKind::kDuration)
      duration_s = s.value;
    else if (s.param.kind == ParamKind::kLimitsEnforced)
      sc.run_params.add(s.flag, s.param.name, s.value);
    else
      set.push_back({{"name", s.param.name}, {"value", s.value}});
  }
  const Vehicle& v = in.base.front().vehicle();
  sc.axes = {make_cg_axis("x_g", fmt_exact(v.x_g_m())), make_cg_axis("z_g", fmt_exact(v.z_g_m()))};
  if (duration_s) sc.axes.push_back(parse_param_axis("duration_s=" + fmt_exact(*duration_s)));
  json j;
  j["runs"] = json::parse(sweep_fingerprint_json(sc));
  j["vehicle_file_text"] =
      cfg.vehicle_file.empty() ? json(nullptr) : json(read_text(cfg.vehicle_file));
  j["method"] = kSensMethodNames.name(cfg.method);
  j["indices"] = cfg.indices;
  if (!set.empty()) j["set"] = set;
  return j;
}

std::unique_ptr<OutputSet> open_output_set(const ExecutionOptions& exec, bool replace) {
  if (!exec.writer() || exec.store_dir.empty()) return nullptr;
  return std::make_unique<OutputSet>(exec.store_dir, "auvdx sensitivity", store_files(), "",
                                     replace);
}

std::string upper_name(const std::string& s) {
  std::string o = s;
  for (char& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return o;
}

std::vector<SensFigure> stage_figures(OutputSet& set, const std::vector<SensFigure>& figs,
                                      std::string* note) {
  if (figs.empty()) return {};
  if (!gnuplot_available()) {
    *note = "No figures: gnuplot was not found on PATH (install gnuplot-nox).";
    return {};
  }
  std::vector<FigureJob> jobs;
  // Plain text: names such as RMS_e_L keep their underscores in titles, tics and labels.
  for (const SensFigure& f : figs)
    jobs.push_back({f.stem, "set termoption noenhanced\n" + f.body, f.width, f.height});
  render_figure_batch(jobs, set.staging_dir());
  for (const SensFigure& f : figs) {
    set.add_existing(f.stem + ".svg");
    set.add_existing(f.stem + ".png");
  }
  return figs;
}

void add_figures(HtmlPage& pg, const std::vector<SensFigure>& figs, const std::string& note) {
  if (!note.empty()) pg.paragraph(note);
  for (const SensFigure& f : figs) {
    pg.figure(f.stem + ".svg", f.caption);
    pg.paragraph_html("<a href=\"" + html_escape(f.stem) + ".png\">" + html_escape(f.stem) +
                      ".png</a>");
  }
}

}  // namespace sens_detail

SensitivityResult run_sensitivity(const SensitivityConfig& cfg, const ExecutionOptions& exec,
                                  bool replace) {
  using namespace sens_detail;
  const auto t0 = std::chrono::steady_clock::now();
  const SensInputs in = load_sens_inputs(cfg);
  SensitivityResult out;
  if (cfg.method == SensMethod::kLocal) {
    check_design_size(cfg, 0, in.base.size());
    out = cfg.grid.empty() ? run_local(cfg, in, exec, replace)
                           : run_local_grid(cfg, in, exec, replace);
  } else {
    out = run_screening(cfg, in, exec, replace);
  }
  out.controllers = in.controller_names;
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace auvdx::studies
