// `sensitivity --method local`: exact elasticities at the run's point (one Jet run per
// controller), and with --grid the exact ∂index/∂x_g, ∂index/∂z_g at every CG grid point.
#include "auvdx/tuning/local.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/sweep_report.hpp"
#include "internal.hpp"

namespace auvdx::studies {

std::string encode_derivative_point(const DerivativePoint& g) {
  return RecordWriter()
      .text("s", to_string(g.status))
      .number("t", g.diverged_at_s)
      .text("r", g.reason)
      .numbers("x", g.values)
      .str();
}

DerivativePoint decode_derivative_point(const std::string& text, std::size_t indices) {
  const RecordReader j(text);
  DerivativePoint g;
  g.status = parse_run_status(j.text("s"), "store record");
  g.diverged_at_s = j.number("t");
  g.reason = j.text("r");
  g.values = j.numbers("x", g.status == RunStatus::kInfeasible ? 0 : 3 * indices);
  return g;
}

}  // namespace auvdx::studies

namespace auvdx::studies::sens_detail {

using nlohmann::json;

namespace {

Binding local_binding(const SensitivityConfig& cfg) {
  std::vector<std::string> names = cfg.params;
  if (names.empty())
    for (const GainInfo& g : kGainInfo) names.emplace_back(g.name);
  const Binding b(names, "--params");
  tuning::check_differentiable(b, "--params");
  return b;
}

std::string encode_local(const tuning::LocalSensitivity& s) {
  return RecordWriter()
      .numbers("point", s.point)
      .numbers("value", s.value)
      .numbers("gradient", s.gradient)
      .integer("diverged", s.status.diverged ? 1 : 0)
      .number("diverged_at_s", s.status.diverged_at_s)
      .text("reason", s.status.reason)
      .integer("saturated", s.saturated ? 1 : 0)
      .str();
}

/// Every field checked (RecordReader): one point value per parameter, one value per smooth
/// index and one derivative per index and parameter.
tuning::LocalSensitivity decode_local(const std::string& text, const Binding& b) {
  const RecordReader j(text);
  tuning::LocalSensitivity s;
  s.params = b.names();
  s.indices = tuning::smooth_index_names();
  s.point = j.numbers("point", b.size());
  s.value = j.numbers("value", s.indices.size());
  s.gradient = j.numbers("gradient", s.indices.size() * b.size());
  s.status.diverged = j.integer("diverged") != 0;
  s.status.diverged_at_s = j.number("diverged_at_s");
  s.status.reason = j.text("reason");
  s.saturated = j.integer("saturated") != 0;
  return s;
}

std::string opt_num(const std::optional<double>& v) {
  return v ? fmt_exact(*v) : std::string();
}

std::string local_csv(const SensInputs& in, const std::vector<tuning::LocalSensitivity>& res) {
  std::string out =
      "controller,index,parameter,parameter_value,index_value,derivative,elasticity\n";
  for (std::size_t c = 0; c < res.size(); ++c) {
    const auto& s = res[c];
    for (std::size_t i = 0; i < s.indices.size(); ++i) {
      for (std::size_t j = 0; j < s.params.size(); ++j) {
        out += in.controller_names[c] + "," + s.indices[i] + "," + s.params[j] + "," +
               fmt_exact(s.point[j]) + "," + fmt_exact(s.value[i]) + "," +
               fmt_exact(s.derivative(i, j)) + "," + opt_num(s.elasticity(i, j)) + "\n";
      }
    }
  }
  return out;
}

/// Clustered bars of the elasticities of one index, one cluster per parameter, one bar per
/// controller.
SensFigure elasticity_chart(const SensInputs& in, const std::vector<tuning::LocalSensitivity>& res,
                            const std::string& index) {
  std::ostringstream gp;
  gp.precision(10);
  gp << "$d << EOD\n";
  const std::size_t ix = res.front().index_position(index);
  for (std::size_t j = 0; j < res.front().params.size(); ++j) {
    gp << gp_data_text(res.front().params[j]);
    for (const auto& s : res) {
      const auto e = s.elasticity(ix, j);
      gp << ' ' << (e ? *e : NAN);
    }
    gp << '\n';
  }
  gp << "EOD\nset datafile missing 'NaN'\nset style data histograms\n"
     << "set style histogram clustered gap 1\nset style fill solid 0.85 border -1\n"
     << "set boxwidth 0.9\nset grid ytics\nset xtics rotate by -45\nset key top right\n"
     << "set title " << gp_quote("Elasticity of " + index + " (d ln index / d ln p)") << "\n"
     << "set ylabel 'elasticity'\nset xzeroaxis lt -1\n";
  const char* colours[] = {"#1f77b4", "#d62728"};
  std::vector<std::string> plots;
  for (std::size_t c = 0; c < res.size(); ++c) {
    plots.push_back(std::string(c == 0 ? "$d" : "''") + " using " + std::to_string(c + 2) +
                    (c == 0 ? ":xtic(1)" : "") + " lc rgb '" + colours[c % 2] + "' title " +
                    gp_quote(upper_name(in.controller_names[c])));
  }
  gp << "plot " << join(plots, ", ") << "\n";
  return {
      "local-" + index,
      "Elasticity ∂ln(" + index +
          ")/∂ln(p) at the run's point, per parameter and "
          "controller (exact, one Jet run each). A bar of 0.5 means +1 % on the parameter moves "
          "the index by +0.5 %. Missing bars: p = 0 or index = 0 (undefined; see local.csv "
          "for the plain derivative).",
      gp.str(), 900, 560};
}

/// The plain-language reading of one controller and index.
std::string local_reading(const std::string& ctrl, const tuning::LocalSensitivity& s,
                          const std::string& index) {
  const std::size_t ix = s.index_position(index);
  std::vector<std::pair<double, std::string>> strong, weak;
  for (std::size_t j = 0; j < s.params.size(); ++j) {
    const auto e = s.elasticity(ix, j);
    if (!e) continue;
    const std::string item = s.params[j] + " (" + fmt_num(*e, 2) + ")";
    if (std::abs(*e) >= 0.1) strong.emplace_back(-std::abs(*e), item);
    if (std::abs(*e) < 0.01) weak.emplace_back(-std::abs(*e), s.params[j]);
  }
  std::sort(strong.begin(), strong.end());
  std::vector<std::string> a, b;
  for (const auto& [k, v] : strong) a.push_back(v);
  for (const auto& [k, v] : weak) b.push_back(v);
  std::string out = upper_name(ctrl) + ", " + index + " = " + fmt_num(s.value[ix]) + ": ";
  out += a.empty() ? "no parameter has an elasticity of 0.1 or more"
                   : "it follows " + join(a) + " (|elasticity| ≥ 0.1)";
  if (!b.empty())
    out += "; it barely depends on " + join(b) +
           " (|elasticity| < 0.01: a 10 % change moves it by less than 0.1 %)";
  if (s.saturated)
    out +=
        ". Some samples saturate: the index is only piecewise smooth there and the "
        "derivatives are those of the branch the run is on";
  if (s.status.diverged) out += ". The run DIVERGED at " + fmt_num(s.status.diverged_at_s) + " s";
  return out + ".";
}

}  // namespace

namespace {

/// Writes local.csv, summary.json, the elasticity charts and report.html (the caller commits).
void write_local(OutputSet& set, const SensitivityConfig& cfg, const SensInputs& in,
                 const Binding& b, const SensitivityResult& r) {
  const std::vector<tuning::LocalSensitivity>& res = r.local;
  const std::size_t nc = in.base.size();
  json sum = summary_base(cfg, in);
  sum["format"] = "auvdx-sensitivity-local-1";
  sum["parameters"] = b.names();
  json per = json::object();
  for (std::size_t c = 0; c < nc; ++c) {
    per[in.controller_names[c]] = {{"status", res[c].status.diverged ? "diverged" : "ok"},
                                   {"saturated", res[c].saturated},
                                   {"point", res[c].point}};
  }
  sum["runs"] = per;
  set.write("local.csv", local_csv(in, res));
  set.write("summary.json", json_text(sum, "summary.json"));
  std::vector<SensFigure> figs;
  for (const std::string& ix : cfg.indices) figs.push_back(elasticity_chart(in, res, ix));
  std::string note;
  figs = stage_figures(set, figs, &note);
  HtmlPage pg("auvdx sensitivity: local elasticities");
  pg.heading(1, "Local sensitivity: exact elasticities");
  pg.paragraph("Scenario " + in.base.front().name() + " (" + cfg.scenario_file +
               "). Every derivative is exact: the closed loop is run once per controller in "
               "forward-mode automatic differentiation (ceres::Jet) seeded in the parameters, "
               "not by finite differences. Elasticity = (p / index)·∂index/∂p: the % change of "
               "the index per % change of the parameter.");
  pg.heading(2, "Reading").list(r.reading);
  for (const std::string& ix : cfg.indices) {
    HtmlPage::Table t;
    t.numeric = true;
    t.header = {"parameter", "value"};
    for (const std::string& c : in.controller_names) {
      t.header.push_back(upper_name(c) + " ∂" + ix + "/∂p");
      t.header.push_back(upper_name(c) + " elasticity");
    }
    for (std::size_t j = 0; j < b.size(); ++j) {
      std::vector<std::string> row{b[j].name, fmt_num(res.front().point[j])};
      for (const auto& s : res) {
        const std::size_t i = s.index_position(ix);
        const auto e = s.elasticity(i, j);
        row.push_back(fmt_num(s.derivative(i, j)));
        row.push_back(e ? fmt_num(*e, 3) : "undefined (p or index is 0)");
      }
      t.rows.push_back(std::move(row));
    }
    pg.heading(2, ix).table(t);
  }
  pg.heading(2, "Figures");
  add_figures(pg, figs, note);
  pg.paragraph(
      "Not differentiated: the settling times and the saturation times (piecewise constant in "
      "the parameters) and the peak errors (a maximum over samples, with kinks).");
  pg.paragraph_html(
      "Data: <a href=\"local.csv\">local.csv</a> (every smooth index and parameter), "
      "<a href=\"summary.json\">summary.json</a>.");
  set.write("report.html", pg.str());
}

}  // namespace

SensitivityResult run_local(const SensitivityConfig& cfg, const SensInputs& in,
                            const ExecutionOptions& exec, bool replace) {
  const Binding b = local_binding(cfg);
  const std::size_t nc = in.base.size();
  StudyPlan<tuning::LocalSensitivity> plan;
  plan.study.size = nc;
  plan.study.evaluate = [&](std::size_t c) {
    return tuning::local_sensitivity(in.base[c], b, "--params");
  };
  plan.study.encode = encode_local;
  plan.study.decode = [&b](const std::string& t) { return decode_local(t, b); };
  plan.name = "sensitivity";
  plan.label = "sensitivity local";
  plan.fingerprint = fingerprint_base(cfg, in);
  plan.fingerprint["parameters"] = b.names();
  plan.columns = {{"controller", ColumnType::kText}, {"status", ColumnType::kText}};
  plan.values = [&in](std::size_t c, const tuning::LocalSensitivity& s) {
    return std::vector<Value>{in.controller_names[c],
                              std::string(s.status.diverged ? "diverged" : "ok")};
  };
  std::unique_ptr<OutputSet> set = open_output_set(exec, replace);
  std::vector<std::optional<tuning::LocalSensitivity>> stored;
  SensitivityResult out;
  if (!run_sens_plan(plan, exec, stored, out)) return out;
  out.complete = true;
  out.local = take_results(std::move(stored));
  const std::vector<tuning::LocalSensitivity>& res = out.local;
  for (std::size_t c = 0; c < nc; ++c) {
    out.diverged += res[c].status.diverged ? 1 : 0;
    for (const std::string& ix : cfg.indices)
      out.reading.push_back(local_reading(in.controller_names[c], res[c], ix));
  }
  if (!set) return out;
  write_local(*set, cfg, in, b, out);
  set->commit();
  out.files = set->files();
  return out;
}

// ---- grid mode ---------------------------------------------------------------------------

namespace {

/// The x_g and z_g axes: the given grids, the run's CG for an axis not given.
std::vector<Axis> grid_axes(const SensitivityConfig& cfg, const SensInputs& in) {
  std::vector<Axis> axes;
  for (const char* name : {"x_g", "z_g"}) {
    const auto it = std::find_if(cfg.grid.begin(), cfg.grid.end(),
                                 [&](const Axis& a) { return a.param.name == name; });
    if (it != cfg.grid.end()) {
      axes.push_back(*it);
    } else {
      const Vehicle& v = in.base.front().vehicle();
      axes.push_back(
          make_cg_axis(name, fmt_exact(std::string(name) == "x_g" ? v.x_g_m() : v.z_g_m())));
    }
  }
  return axes;
}

std::string grid_csv(const SensitivityConfig& cfg, const SensInputs& in,
                     const std::vector<Axis>& axes, const std::vector<DerivativePoint>& res) {
  std::string out = "point,x_g,z_g,controller,status,diverged_at_s";
  for (const std::string& ix : cfg.indices)
    (out += ',') += ix + ",d_" + ix + "_d_x_g,d_" + ix + "_d_z_g";
  out += ",reason\n";
  const std::size_t nc = in.base.size();
  const std::vector<std::size_t> dims = grid_dims(axes);
  for (std::size_t row = 0; row < res.size(); ++row) {
    const std::size_t p = row / nc;
    const std::vector<std::size_t> co = point_coords(dims, p);
    const DerivativePoint& g = res[row];
    out += std::to_string(p) + "," + fmt_exact(axes[0].values[co[0]]) + "," +
           fmt_exact(axes[1].values[co[1]]) + "," + in.controller_names[row % nc] + "," +
           to_string(g.status) + ",";
    if (g.status == RunStatus::kDiverged) out += fmt_exact(g.diverged_at_s);
    for (std::size_t k = 0; k < 3 * cfg.indices.size(); ++k)
      (out += ',') += (k < g.values.size() ? fmt_exact(g.values[k]) : std::string());
    std::string reason = g.reason;
    std::replace(reason.begin(), reason.end(), '"', '\'');
    std::replace(reason.begin(), reason.end(), '\n', ' ');
    out += ",\"" + reason + "\"\n";
  }
  return out;
}

}  // namespace

namespace {

/// The CG grid as a plan: point = grid point · controllers + controller, each one Jet run
/// seeded in x_g and z_g (value, ∂/∂x_g, ∂/∂z_g of every analysed index).
StudyPlan<DerivativePoint> grid_plan(const SensitivityConfig& cfg, const SensInputs& in,
                                     const std::vector<Axis>& axes, const Binding& b) {
  const std::size_t nc = in.base.size();
  StudyPlan<DerivativePoint> plan;
  plan.study.size = grid_size(grid_dims(axes)) * nc;
  plan.study.evaluate = [&cfg, &in, &axes, &b, nc](std::size_t row) {
    const std::vector<std::size_t> co = point_coords(grid_dims(axes), row / nc);
    const std::vector<double> xz{axes[0].values[co[0]], axes[1].values[co[1]]};
    DerivativePoint g;
    std::optional<RunSpec> r;
    try {
      r = b.apply(in.base[row % nc], xz, "grid point");
    } catch (const InputError& e) {
      g.status = RunStatus::kInfeasible;
      g.reason = e.key() + ": " + e.problem();
      return g;
    }
    const tuning::LocalSensitivity s = tuning::local_sensitivity(*r, b, "--grid");
    g.status = s.status.diverged ? RunStatus::kDiverged : RunStatus::kOk;
    g.diverged_at_s = s.status.diverged_at_s;
    g.reason = s.status.reason;
    for (const std::string& ix : cfg.indices) {
      const std::size_t i = s.index_position(ix);
      g.values.insert(g.values.end(), {s.value[i], s.derivative(i, 0), s.derivative(i, 1)});
    }
    return g;
  };
  plan.study.encode = encode_derivative_point;
  plan.study.decode = [ni = cfg.indices.size()](const std::string& t) {
    return decode_derivative_point(t, ni);
  };
  plan.name = "sensitivity";
  plan.label = "sensitivity grid";
  plan.columns = {{"x_g", ColumnType::kReal},
                  {"z_g", ColumnType::kReal},
                  {"controller", ColumnType::kText},
                  {"status", ColumnType::kText}};
  for (const std::string& ix : cfg.indices) {
    plan.columns.push_back({ix, ColumnType::kReal});
    plan.columns.push_back({"d_" + ix + "_d_x_g", ColumnType::kReal});
    plan.columns.push_back({"d_" + ix + "_d_z_g", ColumnType::kReal});
  }
  plan.values = [&cfg, &in, &axes, nc](std::size_t row, const DerivativePoint& g) {
    const std::vector<std::size_t> co = point_coords(grid_dims(axes), row / nc);
    std::vector<Value> v{axes[0].values[co[0]], axes[1].values[co[1]],
                         in.controller_names[row % nc], std::string(to_string(g.status))};
    for (std::size_t k = 0; k < 3 * cfg.indices.size(); ++k)
      v.push_back(k < g.values.size() ? Value(g.values[k]) : Value());
    return v;
  };
  plan.fingerprint = fingerprint_base(cfg, in);
  json ja = json::array();
  for (const Axis& a : axes) ja.push_back({{"name", a.param.name}, {"values", a.values}});
  plan.fingerprint["grid"] = ja;
  return plan;
}

/// The reading: the range of each derivative per controller over the grid's ok points.
std::vector<std::string> grid_reading(const SweepTable& t) {
  std::vector<std::string> out;
  for (std::size_t c = 0; c < t.controllers.size(); ++c) {
    for (const std::string& col : derivative_columns(t)) {
      const std::size_t k = t.column(col);
      double lo = INFINITY, hi = -INFINITY;
      for (std::size_t p = 0; p < t.status[c].size(); ++p) {
        const double v = t.value(c, p, k);
        if (t.status[c][p] != RunStatus::kOk || !std::isfinite(v)) continue;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      if (std::isfinite(lo))
        out.push_back(upper_name(t.controllers[c]) + ": " + col + " ranges from " + fmt_num(lo) +
                      " to " + fmt_num(hi) + " over the grid.");
    }
  }
  return out;
}

/// Writes derivatives.csv, summary.json, the maps and report.html (the caller commits).
void write_grid(OutputSet& set, const SensitivityConfig& cfg, const SensInputs& in,
                const SweepTable& t, const nlohmann::json& sum, const SensitivityResult& r,
                const std::string& dir) {
  set.write("derivatives.csv", grid_csv(cfg, in, r.grid_axes, r.grid));
  set.write("summary.json", json_text(sum, "summary.json"));
  std::string notes;
  const std::vector<DerivativeMap> maps =
      render_derivative_maps(t, set.staging_dir(), "dmap-", &notes);
  for (const DerivativeMap& m : maps) {
    set.add_existing(m.stem + ".svg");
    set.add_existing(m.stem + ".png");
  }
  HtmlPage pg("auvdx sensitivity: derivative maps");
  pg.heading(1, "Exact CG derivative maps");
  pg.paragraph("Scenario " + in.base.front().name() + " (" + cfg.scenario_file +
               "). At each CG grid point the closed loop is run once in forward-mode automatic "
               "differentiation seeded in x_g and z_g, giving the index and its exact "
               "derivatives ∂/∂x_g and ∂/∂z_g (units: index per m).");
  pg.heading(2, "Reading").list(r.reading);
  pg.heading(2, "Figures");
  if (!notes.empty()) pg.paragraph(notes);
  for (const DerivativeMap& m : maps) {
    pg.figure(m.stem + ".svg", m.caption);
    pg.paragraph_html("<a href=\"" + html_escape(m.stem) + ".png\">" + html_escape(m.stem) +
                      ".png</a>");
  }
  pg.paragraph_html(
      "Data: <a href=\"derivatives.csv\">derivatives.csv</a>, <a "
      "href=\"summary.json\">summary.json</a>. Show these maps beside a sweep's heat maps with "
      "<code>auvdx report SWEEP_DIR --derivatives " +
      html_escape(dir) + "</code>.");
  set.write("report.html", pg.str());
}

}  // namespace

SensitivityResult run_local_grid(const SensitivityConfig& cfg, const SensInputs& in,
                                 const ExecutionOptions& exec, bool replace) {
  if (!cfg.params.empty())
    throw InputError("--params", "params",
                     "with --grid the derivatives are those in x_g and z_g; allowed: --params "
                     "without --grid");
  const std::vector<Axis> axes = grid_axes(cfg, in);
  const Binding b({"x_g", "z_g"}, "--grid");
  std::unique_ptr<OutputSet> set = open_output_set(exec, replace);
  std::vector<std::optional<DerivativePoint>> stored;
  SensitivityResult out;
  if (!run_sens_plan(grid_plan(cfg, in, axes, b), exec, stored, out)) return out;
  out.complete = true;
  out.grid_axes = axes;
  out.grid = take_results(std::move(stored));
  for (const DerivativePoint& g : out.grid) out.diverged += g.status == RunStatus::kDiverged;
  json sum = summary_base(cfg, in);
  sum["format"] = "auvdx-derivatives-1";
  json jaxes = json::array();
  for (const Axis& a : axes)
    jaxes.push_back({{"name", a.param.name}, {"unit", "m"}, {"values", a.values}});
  sum["axes"] = jaxes;
  const Vehicle& v = in.base.front().vehicle();
  const std::array<double, 3> lim = v.actuator_limits();
  const SweepLimits limits{true, v.limits_enforced(), lim[0], lim[1], lim[2], v.name(), {}};
  const SweepTable t = derivative_table({axes[0].values, axes[1].values}, in.controller_names,
                                        cfg.indices, limits, out.grid, exec.store_dir);
  out.reading = grid_reading(t);
  if (!set) return out;
  write_grid(*set, cfg, in, t, sum, out, exec.store_dir);
  set->commit();
  out.files = set->files();
  return out;
}

}  // namespace auvdx::studies::sens_detail
