// The report's figures: heat maps of one index over the first two varying axes per
// controller and QV − CL (diverged and infeasible points marked, envelope boundaries drawn),
// or a line plot for a 1-D sweep. Data files and gnuplot bodies; one gnuplot process.
#include "auvdx/studies/figures.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies::report_detail {

namespace {

/// A text of the sweep (an index or axis name, a unit, a controller) as a gnuplot string
/// drawn as written by the enhanced terminals.
std::string gp_text(const std::string& s) {
  return gp_quote(gp_enhanced_literal(s));
}

std::string axis_label(const SweepTable& t, std::size_t k) {
  return gp_text(t.axis_names[k] + (t.axis_units[k].empty() ? "" : " [" + t.axis_units[k] + "]"));
}

/// The figures of one render: the gnuplot jobs, the data files they read (name, content),
/// and the figures with their captions.
struct Plan {
  std::vector<FigureJob> jobs;
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<ReportFigure> figs;
  void file(const std::string& name, std::string content) {
    files.emplace_back(name, std::move(content));
  }
};

/// One 2-D slice: axes (i, j) vary, every other axis fixed at `base` coordinates.
struct Slice {
  std::size_t ax_i, ax_j;
  std::vector<std::size_t> base;
  std::string label;  ///< "" or "W = 0.2, …"
};

std::size_t slice_point(const SweepTable& t, const Slice& s, std::size_t i, std::size_t j) {
  std::vector<std::size_t> c = s.base;
  c[s.ax_i] = i;
  c[s.ax_j] = j;
  return point_index(t.dims(), c);
}

double step(const std::vector<double>& v) {
  return v.size() > 1 ? v[1] - v[0] : 1.0;
}

/// Cell edges between points in and out of the envelope, as gnuplot line segments.
std::string boundary_segments(const SweepTable& t, const Slice& s, const Envelope& e) {
  const auto& xv = t.axis_values[s.ax_i];
  const auto& yv = t.axis_values[s.ax_j];
  const double hx = 0.5 * step(xv), hy = 0.5 * step(yv);
  std::ostringstream os;
  os.precision(10);
  for (std::size_t i = 0; i < xv.size(); ++i) {
    for (std::size_t j = 0; j < yv.size(); ++j) {
      const bool in = e.inside[slice_point(t, s, i, j)];
      if (i + 1 < xv.size() && in != static_cast<bool>(e.inside[slice_point(t, s, i + 1, j)])) {
        const double x = xv[i] + hx;
        os << x << ' ' << yv[j] - hy << '\n' << x << ' ' << yv[j] + hy << "\n\n";
      }
      if (j + 1 < yv.size() && in != static_cast<bool>(e.inside[slice_point(t, s, i, j + 1)])) {
        const double y = yv[j] + hy;
        os << xv[i] - hx << ' ' << y << '\n' << xv[i] + hx << ' ' << y << "\n\n";
      }
    }
  }
  return os.str();
}

const char* kPalette =
    "set palette defined (0 '#440154', 0.25 '#3b528b', 0.5 '#21918c', 0.75 '#5ec962', 1 "
    "'#fde725')\n";
const char* kDiffPalette = "set palette defined (0 '#2166ac', 0.5 '#f7f7f7', 1 '#b2182b')\n";

/// What one heat map shows: a value per grid point, the points to mark, the envelopes.
struct HeatData {
  std::string stem, title, cb_label;
  std::vector<double> value;
  std::vector<char> diverged, infeasible;
  std::vector<const Envelope*> env;
  bool difference = false;
};

/// Writes stem.dat, stem-diverged.dat and stem-infeasible.dat; returns the value range.
std::pair<double, double> write_heat_data(const SweepTable& t, const Slice& s, const HeatData& h,
                                          Plan& plan, bool* any_div, bool* any_inf) {
  const auto& xv = t.axis_values[s.ax_i];
  const auto& yv = t.axis_values[s.ax_j];
  std::ostringstream img, div, inf;
  img.precision(17);
  div.precision(17);
  inf.precision(17);
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < xv.size(); ++i) {
    for (std::size_t j = 0; j < yv.size(); ++j) {
      const std::size_t p = slice_point(t, s, i, j);
      const double v = h.value[p];
      img << xv[i] << ' ' << yv[j] << ' ';
      if (std::isfinite(v)) {
        img << v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      } else {
        img << "NaN";
      }
      img << '\n';
      if (h.diverged[p]) div << xv[i] << ' ' << yv[j] << '\n';
      if (h.infeasible[p]) inf << xv[i] << ' ' << yv[j] << '\n';
    }
    img << '\n';
  }
  *any_div = !div.str().empty();
  *any_inf = !inf.str().empty();
  plan.file(h.stem + ".dat", img.str());
  plan.file(h.stem + "-diverged.dat", div.str() + "\n");
  plan.file(h.stem + "-infeasible.dat", inf.str() + "\n");
  return {lo, hi};
}

FigureJob heat_map(const SweepTable& t, const Slice& s, const HeatData& h, Plan& plan) {
  bool any_div = false, any_inf = false;
  const auto [lo, hi] = write_heat_data(t, s, h, plan, &any_div, &any_inf);
  const auto& xv = t.axis_values[s.ax_i];
  const auto& yv = t.axis_values[s.ax_j];
  std::ostringstream gp;
  gp << "set title " << gp_text(h.title) << "\n"
     << "set xlabel " << axis_label(t, s.ax_i) << "\nset ylabel " << axis_label(t, s.ax_j)
     << "\nset cblabel " << gp_text(h.cb_label) << "\n"
     << "set xrange [" << xv.front() - 0.5 * step(xv) << ":" << xv.back() + 0.5 * step(xv)
     << "]\nset yrange [" << yv.front() - 0.5 * step(yv) << ":" << yv.back() + 0.5 * step(yv)
     << "]\nset key outside bottom center horizontal\n";
  if (h.difference) {
    const double m = std::isfinite(lo) ? std::max(std::abs(lo), std::abs(hi)) : 1.0;
    gp << kDiffPalette << "set cbrange [" << -(m > 0 ? m : 1.0) << ":" << (m > 0 ? m : 1.0)
       << "]\n";
  } else {
    gp << kPalette;
    if (std::isfinite(lo) && lo > 0 && hi / lo > 20) gp << "set logscale cb\n";
  }
  std::vector<std::string> plots{gp_quote(h.stem + ".dat") + " using 1:2:3 with image notitle"};
  const char* colours[] = {"#ff2d2d", "#ff9f1c", "#ffffff"};
  for (std::size_t k = 0; k < h.env.size(); ++k) {
    const std::string seg = boundary_segments(t, s, *h.env[k]);
    const std::string f = h.stem + "-boundary" + std::to_string(k) + ".dat";
    plan.file(f, seg.empty() ? "\n" : seg);
    if (seg.empty()) continue;
    plots.push_back(gp_quote(f) + " with lines lw 3 lc rgb '" + colours[k % 3] + "' title " +
                    gp_text((h.env.size() > 1 ? upper(t.controllers[k]) + " " : std::string()) +
                            "envelope boundary"));
  }
  if (any_div)
    plots.push_back(gp_quote(h.stem + "-diverged.dat") +
                    " with points pt 2 ps 1.2 lw 2 lc rgb 'black' title 'diverged'");
  if (any_inf)
    plots.push_back(gp_quote(h.stem + "-infeasible.dat") +
                    " with points pt 4 ps 1.2 lc rgb '#777777' title 'infeasible'");
  gp << "plot " << join(plots, ", \\\n     ") << "\n";
  return {h.stem, gp.str(), 760, 620};
}

/// Writes one controller's line data (ok values, diverged x); returns the largest value.
double write_line_data(const SweepTable& t, std::size_t ax, std::size_t c, std::size_t col,
                       Plan& plan, bool* any_div) {
  const auto& xv = t.axis_values[ax];
  std::ostringstream ok, div;
  ok.precision(17);
  div.precision(17);
  double ymax = -INFINITY;
  for (std::size_t i = 0; i < xv.size(); ++i) {
    std::vector<std::size_t> co(t.dims().size(), 0);
    co[ax] = i;
    const std::size_t p = point_index(t.dims(), co);
    const double v = t.value(c, p, col);
    ok << xv[i] << ' ' << (t.status[c][p] == RunStatus::kOk ? v : NAN) << '\n';
    if (t.status[c][p] == RunStatus::kOk && std::isfinite(v)) ymax = std::max(ymax, v);
    if (t.status[c][p] == RunStatus::kDiverged) div << xv[i] << '\n';
  }
  *any_div = !div.str().empty();
  plan.file("lines-" + t.controllers[c] + ".dat", ok.str());
  plan.file("lines-" + t.controllers[c] + "-diverged.dat", div.str() + "\n");
  return ymax;
}

FigureJob line_plot(const SweepTable& t, std::size_t ax, const std::string& index, std::size_t col,
                    const Requirements& req, Plan& plan) {
  // The requirements on the plotted index, drawn as dashed lines at their values.
  std::vector<const Requirement*> on_index;
  for (const Requirement& r : req.all)
    if (index == index_info(r.index).name) on_index.push_back(&r);
  std::ostringstream gp;
  gp << "set title "
     << gp_text(index + " over " + t.axis_names[ax] + " (" + limits_label(t.limits) + ")")
     << "\nset xlabel " << axis_label(t, ax) << "\nset ylabel " << gp_text(index) << "\n"
     << "set key outside bottom center horizontal\nset grid\nset datafile missing 'NaN'\n";
  double ymax = -INFINITY;
  std::vector<std::string> plots;
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c"};
  for (std::size_t c = 0; c < t.controllers.size(); ++c) {
    bool any_div = false;
    ymax = std::max(ymax, write_line_data(t, ax, c, col, plan, &any_div));
    const std::string name = upper(t.controllers[c]), colour = colours[c % 3];
    plots.push_back(gp_quote("lines-" + t.controllers[c] + ".dat") +
                    " using 1:2 with linespoints lw 2 pt 7 lc rgb '" + colour + "' title " +
                    gp_text(name));
    if (any_div)
      plots.push_back(gp_quote("lines-" + t.controllers[c] + "-diverged.dat") +
                      " using 1:(YMARK) with points pt 2 ps 1.5 lw 2 lc rgb '" + colour +
                      "' title " + gp_text(name + " diverged"));
  }
  const bool no_value = !std::isfinite(ymax);
  if (no_value) {
    // Nothing to draw but marks: fixed ranges, so gnuplot draws the empty axes, and a note.
    const auto& xv = t.axis_values[ax];
    const auto [x0, x1] = std::minmax_element(xv.begin(), xv.end());
    gp << "set xrange [" << *x0 - 0.5 * step(xv) << ":" << *x1 + 0.5 * step(xv) << "]\n"
       << "set label 1 'no run with status ok' at graph 0.5, 0.5 center\n";
    ymax = on_index.empty() ? 1.0 : on_index.front()->value;
  }
  // Only finite values count, but 1.08 × a value near the largest double overflows.
  gp << "YMARK = " << (std::isfinite(1.08 * ymax) ? 1.08 * ymax : ymax) << "\n";
  if (no_value) {
    const double top = ymax > 0 && std::isfinite(1.2 * ymax) ? 1.2 * ymax : ymax > 0 ? ymax : 1.0;
    gp << "set yrange [" << std::min(0.0, ymax) << ":" << top << "]\n";
  }
  for (const Requirement* r : on_index)
    plots.push_back(fmt_exact(r->value) + " with lines dt 2 lw 2 lc rgb 'black' title " +
                    gp_text("required " + r->sentence()));
  gp << "plot " << join(plots, ", \\\n     ") << "\n";
  return {"lines", gp.str(), 760, 480};
}

std::string limits_caption(const SweepLimits& l) {
  std::string s(1, ' ');
  s += limits_sentence(l);
  return s;
}

/// A heat map of `np` points with no value and no marks yet.
HeatData empty_heat(std::size_t np) {
  HeatData h;
  h.value.assign(np, NAN);
  h.diverged.assign(np, 0);
  h.infeasible.assign(np, 0);
  return h;
}

/// Values and marks of controller c's heat map.
HeatData controller_heat(const SweepTable& t, std::size_t c, std::size_t col) {
  const std::size_t np = grid_size(t.dims());
  HeatData h = empty_heat(np);
  for (std::size_t p = 0; p < np; ++p) {
    if (t.status[c][p] == RunStatus::kOk) h.value[p] = t.value(c, p, col);
    h.diverged[p] = t.status[c][p] == RunStatus::kDiverged;
    h.infeasible[p] = t.status[c][p] == RunStatus::kInfeasible;
  }
  return h;
}

/// Values and marks of the QV − CL heat map (a, b: positions of qv and cl).
HeatData difference_heat(const SweepTable& t, std::size_t a, std::size_t b, std::size_t col) {
  const std::size_t np = grid_size(t.dims());
  HeatData h = empty_heat(np);
  for (std::size_t p = 0; p < np; ++p) {
    const bool oa = t.status[a][p] == RunStatus::kOk, ob = t.status[b][p] == RunStatus::kOk;
    if (oa && ob) h.value[p] = t.value(a, p, col) - t.value(b, p, col);
    h.diverged[p] =
        t.status[a][p] == RunStatus::kDiverged || t.status[b][p] == RunStatus::kDiverged;
    h.infeasible[p] = t.status[a][p] == RunStatus::kInfeasible;
  }
  h.difference = true;
  return h;
}

/// What every figure of one render needs.
struct FigureContext {
  const SweepTable& t;
  const std::string& index;
  std::size_t col;
  const Requirements& req;
  const std::vector<Envelope>& env;
  Plan& plan;
};

/// The heat maps of one slice: one per controller, then QV − CL when both were swept.
void slice_figures(const FigureContext& x, const Slice& s, const std::string& suffix) {
  const SweepTable& t = x.t;
  const std::string where = s.label.empty() ? "" : " (" + s.label + ")";
  const std::string lim = " (" + limits_label(t.limits) + ")";
  for (std::size_t c = 0; c < t.controllers.size(); ++c) {
    HeatData h = controller_heat(t, c, x.col);
    h.stem = "heatmap-" + t.controllers[c] + suffix;
    h.title = upper(t.controllers[c]) + ": " + x.index + where + lim;
    h.cb_label = x.index;
    if (!x.req.empty()) h.env.push_back(&x.env[c]);
    x.plan.jobs.push_back(heat_map(t, s, h, x.plan));
    x.plan.figs.push_back(
        {h.stem, upper(t.controllers[c]) + ": " + x.index + where +
                     ". Blank cells with black crosses: diverged runs; grey squares: "
                     "infeasible CG (M not positive definite or CG outside the hull)" +
                     (x.req.empty() ? std::string()
                                    : "; red line: the envelope boundary (inside it " +
                                          x.req.sentence() + ")") +
                     "." + limits_caption(t.limits)});
  }
  const auto qv = std::find(t.controllers.begin(), t.controllers.end(), "qv");
  const auto cl = std::find(t.controllers.begin(), t.controllers.end(), "cl");
  if (qv == t.controllers.end() || cl == t.controllers.end()) return;
  const std::size_t a = qv - t.controllers.begin(), b = cl - t.controllers.begin();
  HeatData h = difference_heat(t, a, b, x.col);
  h.stem = "heatmap-qv-minus-cl" + suffix;
  h.title = "QV − CL: " + x.index + where + lim;
  h.cb_label = "QV − CL " + x.index;
  if (!x.req.empty()) h.env = {&x.env[a], &x.env[b]};
  x.plan.jobs.push_back(heat_map(t, s, h, x.plan));
  x.plan.figs.push_back(
      {h.stem, "Difference QV − CL of " + x.index + where +
                   ": blue where QV is lower (better for an error or effort index), "
                   "red where CL is; crosses: either run diverged" +
                   (x.req.empty() ? std::string()
                                  : "; lines: the QV (red) and CL (orange) envelope boundaries") +
                   "." + limits_caption(t.limits)});
}

/// Slice number si of the axes after the first two varying ones (`rest`).
Slice make_slice(const SweepTable& t, std::size_t ai, std::size_t aj,
                 const std::vector<std::size_t>& rest, std::size_t si) {
  const std::vector<std::size_t> dims = t.dims();
  Slice s{ai, aj, std::vector<std::size_t>(dims.size(), 0), ""};
  for (std::size_t q = rest.size(); q-- > 0;) {
    s.base[rest[q]] = si % dims[rest[q]];
    si /= dims[rest[q]];
  }
  for (std::size_t k : rest) {
    s.label += (s.label.empty() ? "" : ", ") + t.axis_names[k] + " = " +
               fmt_num(t.axis_values[k][s.base[k]]);
  }
  return s;
}

/// Heat maps over the first two varying axes, one set per combination of the others (at
/// most 8 slices; the notes say how many were left out).
void heat_maps(const FigureContext& x, const std::vector<std::size_t>& varying,
               std::string* notes) {
  const std::vector<std::size_t> dims = x.t.dims();
  const std::vector<std::size_t> rest(varying.begin() + 2, varying.end());
  std::size_t n_slices = 1;
  for (std::size_t k : rest) n_slices *= dims[k];
  const std::size_t shown = std::min<std::size_t>(n_slices, 8);
  for (std::size_t si = 0; si < shown; ++si) {
    const Slice s = make_slice(x.t, varying[0], varying[1], rest, si);
    slice_figures(x, s, n_slices > 1 ? "-s" + std::to_string(si) : "");
  }
  if (shown < n_slices) {
    *notes += "only the first " + std::to_string(shown) + " of " + std::to_string(n_slices) +
              " slices are drawn. ";
  }
}

/// Writes the plan's data files into `workdir` and renders its figures there.
void render_plan(const Plan& plan, const std::string& workdir) {
  for (const auto& [name, content] : plan.files) write_file_atomic(workdir + "/" + name, content);
  render_figure_batch(plan.jobs, workdir);
}

Plan plan_figures(const SweepTable& t, const std::string& index, const Requirements& req,
                  std::string* notes) {
  const std::size_t col = t.column(index);
  const std::vector<std::size_t> dims = t.dims();
  std::vector<std::size_t> varying;
  for (std::size_t k = 0; k < dims.size(); ++k)
    if (dims[k] > 1) varying.push_back(k);
  std::vector<Envelope> env;
  for (std::size_t c = 0; !req.empty() && c < t.controllers.size(); ++c)
    env.push_back(envelope_of(t, c, req));
  Plan plan;
  if (varying.size() == 1) {
    plan.jobs.push_back(line_plot(t, varying[0], index, col, req, plan));
    plan.figs.push_back({"lines", index + " against " + t.axis_names[varying[0]] +
                                      " per controller; crosses above the curves mark diverged "
                                      "runs" +
                                      (req.empty() ? "" : "; dashed: the requirements") + "." +
                                      limits_caption(t.limits)});
  } else if (varying.size() >= 2) {
    heat_maps({t, index, col, req, env, plan}, varying, notes);
  }
  return plan;
}

}  // namespace

std::vector<ReportFigure> render_figures(const SweepTable& t, const std::string& index,
                                         const Requirements& req, const std::string& workdir,
                                         std::string* notes) {
  const Plan plan = plan_figures(t, index, req, notes);
  render_plan(plan, workdir);
  return plan.figs;
}

}  // namespace auvdx::studies::report_detail

namespace auvdx::studies {

std::vector<DerivativeMap> render_derivative_maps(const SweepTable& d, const std::string& workdir,
                                                  const std::string& stem_prefix,
                                                  std::string* notes) {
  using namespace report_detail;
  const std::vector<std::size_t> dims = d.dims();
  if (dims.size() != 2 || dims[0] < 2 || dims[1] < 2) {
    *notes += "no derivative maps: the grid needs at least two values of both x_g and z_g. ";
    return {};
  }
  const Slice s{0, 1, {0, 0}, ""};
  Plan plan;
  std::vector<DerivativeMap> maps;
  for (const std::string& col : derivative_columns(d)) {
    const std::size_t k = d.column(col);
    // "d_RMS_e_L_d_x_g" → "∂RMS_e_L/∂x_g".
    const std::string index = col.substr(2, col.size() - 8), wrt = col.substr(col.size() - 3);
    const std::string label = "∂" + index + "/∂" + wrt;
    for (std::size_t c = 0; c < d.controllers.size(); ++c) {
      HeatData h = controller_heat(d, c, k);
      h.stem = stem_prefix + d.controllers[c] + "-" + col;
      h.title = upper(d.controllers[c]) + ": " + label + " (exact, " + limits_label(d.limits) + ")";
      h.cb_label = label + " [per m]";
      h.difference = true;
      plan.jobs.push_back(heat_map(d, s, h, plan));
      maps.push_back({h.stem, upper(d.controllers[c]) + ": exact derivative " + label +
                                  " over the CG grid (forward-mode automatic differentiation, "
                                  "not finite differences), in " +
                                  index + " per m of CG offset; red where moving the CG in +" +
                                  wrt +
                                  " raises the index, blue where it lowers it. Black crosses: "
                                  "diverged runs; grey squares: infeasible CG." +
                                  limits_caption(d.limits)});
    }
  }
  render_plan(plan, workdir);
  return maps;
}

ReportFigureScript report_figure_script(const SweepTable& t, const std::string& index,
                                        const Requirements& req) {
  using namespace report_detail;
  ReportFigureScript out;
  Plan plan = plan_figures(t, index, req, &out.notes);
  out.script = figure_batch_script(plan.jobs);
  out.data_files = std::move(plan.files);
  out.figures = std::move(plan.figs);
  return out;
}

}  // namespace auvdx::studies
