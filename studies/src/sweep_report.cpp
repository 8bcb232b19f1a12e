// The coupling-sensitivity report of a finished sweep: heat maps, difference map, envelope
// boundaries, line plots for 1-D sweeps, summary sentences and one HTML page.
#include "auvdx/studies/sweep_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<std::string> parse_csv_line(const std::string& line) {
  std::vector<std::string> f;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        cur += '"';
        ++i;
      } else if (ch == '"') {
        quoted = false;
      } else {
        cur += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      f.push_back(cur);
      cur.clear();
    } else {
      cur += ch;
    }
  }
  f.push_back(cur);
  return f;
}

std::string upper(const std::string& s) {
  std::string o = s;
  for (char& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return o;
}

std::string pct(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", 100.0 * fraction);
  return buf;
}

// Index names as gnuplot enhanced text (RMS_e_L → RMS e_L without subscripting surprises).
std::string gp_text(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&') o += '\\';
    if (c == '\'') {
      o += "''";
      continue;
    }
    o += c;
  }
  return o;
}

}  // namespace

std::vector<std::size_t> SweepTable::dims() const {
  std::vector<std::size_t> d;
  for (const auto& v : axis_values) d.push_back(v.size());
  return d;
}

std::size_t SweepTable::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end() || name == "point" || name == "controller" || name == "status" ||
      name == "reason") {
    std::string allowed;
    for (const std::string& n : Indices::names()) allowed += (allowed.empty() ? "" : ", ") + n;
    throw InputError("--index", name, "not a column of " + dir + "/sweep.csv; allowed: " + allowed);
  }
  return static_cast<std::size_t>(it - columns.begin());
}

double SweepTable::value(std::size_t c, std::size_t p, std::size_t col) const {
  const std::string& s = cells[c][p][col];
  if (s.empty()) return NAN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() ? v : NAN;
}

SweepTable read_sweep(const std::string& dir) {
  SweepTable t;
  t.dir = dir;
  const std::string sum_path = dir + "/summary.json", csv_path = dir + "/sweep.csv";
  if (!fs::exists(sum_path) || !fs::exists(csv_path)) {
    const bool started = fs::exists(dir + "/checkpoint.jsonl");
    throw InputError(dir, "sweep.csv",
                     started ? "the sweep in this directory is not finished; run the same "
                               "'auvdx sweep' command again to resume it"
                             : "no sweep results here (expected summary.json and sweep.csv "
                               "written by 'auvdx sweep --out DIR')");
  }
  json sum;
  try {
    std::ifstream in(sum_path);
    sum = json::parse(in);
    if (sum.at("format").get<std::string>() != "auvdx-sweep-1") throw std::runtime_error("format");
    for (const auto& a : sum.at("axes")) {
      t.axis_names.push_back(a.at("name").get<std::string>());
      t.axis_units.push_back(a.at("unit").get<std::string>());
      t.axis_values.push_back(a.at("values").get<std::vector<double>>());
    }
    t.threshold.index = sum.at("threshold").at("index").get<std::string>();
    t.threshold.value = sum.at("threshold").at("value").get<double>();
  } catch (const std::exception& e) {
    throw InputError(sum_path, "", std::string("not a sweep summary (") + e.what() + ")");
  }
  std::ifstream in(csv_path);
  std::string line;
  if (!std::getline(in, line)) throw InputError(csv_path, "", "empty");
  t.columns = parse_csv_line(line);
  const auto col = [&](const char* n) {
    const auto it = std::find(t.columns.begin(), t.columns.end(), n);
    if (it == t.columns.end()) throw InputError(csv_path, n, "missing column");
    return static_cast<std::size_t>(it - t.columns.begin());
  };
  const std::size_t c_point = col("point"), c_ctrl = col("controller"), c_status = col("status");
  const std::size_t np = grid_size(t.dims());
  std::map<std::string, std::size_t> ctrl_pos;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    std::vector<std::string> f = parse_csv_line(line);
    if (f.size() != t.columns.size()) {
      throw InputError(csv_path, "line " + std::to_string(lineno),
                       "has " + std::to_string(f.size()) + " fields, header has " +
                           std::to_string(t.columns.size()));
    }
    const std::size_t p = std::stoul(f[c_point]);
    if (p >= np) throw InputError(csv_path, "line " + std::to_string(lineno), "point out of grid");
    auto it = ctrl_pos.find(f[c_ctrl]);
    if (it == ctrl_pos.end()) {
      it = ctrl_pos.emplace(f[c_ctrl], t.controllers.size()).first;
      t.controllers.push_back(f[c_ctrl]);
      t.status.emplace_back(np, RowStatus::kInfeasible);
      t.cells.emplace_back(np);
    }
    t.status[it->second][p] = parse_row_status(f[c_status], csv_path);
    t.cells[it->second][p] = std::move(f);
  }
  for (std::size_t c = 0; c < t.controllers.size(); ++c)
    for (std::size_t p = 0; p < np; ++p)
      if (t.cells[c][p].empty())
        throw InputError(csv_path, "point " + std::to_string(p), "missing for " + t.controllers[c]);
  return t;
}

namespace {

// Envelope of controller c over the whole grid (the sweep's definition, see sweep.hpp).
Envelope envelope_of(const SweepTable& t, std::size_t c, std::size_t col, double thr) {
  const std::size_t np = grid_size(t.dims());
  std::vector<char> meets(np);
  for (std::size_t p = 0; p < np; ++p)
    meets[p] = t.status[c][p] == RowStatus::kOk && t.value(c, p, col) <= thr;
  return compute_envelope(t.dims(), meets);
}

std::string axis_label(const SweepTable& t, std::size_t k) {
  return gp_text(t.axis_names[k]) + (t.axis_units[k].empty() ? "" : " [" + t.axis_units[k] + "]");
}

std::string point_where(const SweepTable& t, std::size_t p) {
  const std::vector<std::size_t> c = point_coords(t.dims(), p);
  std::string s;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (t.axis_values[k].size() < 2) continue;
    s += (s.empty() ? "" : ", ") + t.axis_names[k] + " = " + fmt_num(t.axis_values[k][c[k]]) +
         (t.axis_units[k].empty() ? "" : " " + t.axis_units[k]);
  }
  return s.empty() ? "the single point" : s;
}

}  // namespace

std::vector<std::string> summary_sentences(const SweepTable& t, const std::string& index,
                                           std::optional<double> thr) {
  const std::size_t col = t.column(index);
  const std::size_t np = grid_size(t.dims());
  std::vector<std::string> out;
  std::vector<double> frac(t.controllers.size(), 0);
  for (std::size_t c = 0; c < t.controllers.size(); ++c) {
    const std::string name = upper(t.controllers[c]);
    long ok = 0, div = 0, inf = 0;
    double best = INFINITY;
    std::size_t best_p = 0;
    for (std::size_t p = 0; p < np; ++p) {
      if (t.status[c][p] == RowStatus::kOk) {
        ++ok;
        const double v = t.value(c, p, col);
        if (v < best) {
          best = v;
          best_p = p;
        }
      } else if (t.status[c][p] == RowStatus::kDiverged) {
        ++div;
      } else {
        ++inf;
      }
    }
    if (thr) {
      const Envelope e = envelope_of(t, c, col, *thr);
      frac[c] = e.fraction;
      out.push_back(name + " meets " + index + " ≤ " + fmt_num(*thr) + " on " + pct(e.fraction) +
                    " of the grid (" + std::to_string(e.count) + " of " + std::to_string(np) +
                    " points).");
    }
    std::string s = name + ": " + std::to_string(ok) + " runs ok, " + std::to_string(div) +
                    " diverged, " + std::to_string(inf) + " infeasible";
    if (ok > 0) s += "; lowest " + index + " = " + fmt_num(best) + " at " + point_where(t, best_p);
    out.push_back(s + ".");
  }
  // QV against CL point by point.
  const auto qv = std::find(t.controllers.begin(), t.controllers.end(), "qv");
  const auto cl = std::find(t.controllers.begin(), t.controllers.end(), "cl");
  if (qv != t.controllers.end() && cl != t.controllers.end()) {
    const std::size_t a = qv - t.controllers.begin(), b = cl - t.controllers.begin();
    std::vector<double> d;
    long qv_only = 0, cl_only = 0;
    for (std::size_t p = 0; p < np; ++p) {
      const bool oa = t.status[a][p] == RowStatus::kOk, ob = t.status[b][p] == RowStatus::kOk;
      if (oa && ob) d.push_back(t.value(a, p, col) - t.value(b, p, col));
      if (oa && !ob && t.status[b][p] == RowStatus::kDiverged) ++qv_only;
      if (ob && !oa && t.status[a][p] == RowStatus::kDiverged) ++cl_only;
    }
    if (!d.empty()) {
      const long lower = std::count_if(d.begin(), d.end(), [](double x) { return x < 0; });
      std::vector<double> sorted = d;
      std::sort(sorted.begin(), sorted.end());
      const double median = sorted.size() % 2
                                ? sorted[sorted.size() / 2]
                                : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
      out.push_back("Where both ran to the end (" + std::to_string(d.size()) + " points), QV's " +
                    index + " is lower than CL's at " + std::to_string(lower) + " (" +
                    pct(static_cast<double>(lower) / d.size()) +
                    "); median QV − CL = " + fmt_num(median) + ".");
    }
    if (qv_only || cl_only) {
      out.push_back("QV tracks where CL diverges at " + std::to_string(qv_only) +
                    " points; CL tracks where QV diverges at " + std::to_string(cl_only) + ".");
    }
  }
  return out;
}

namespace {

struct Figure {
  std::string stem, caption;
  std::vector<std::string> files;
};

// One 2-D slice: axes (i, j) vary, every other axis fixed at `fixed` coordinates.
struct Slice {
  std::size_t ax_i, ax_j;
  std::vector<std::size_t> base;  ///< coordinates of the fixed axes (ax_i, ax_j ignored)
  std::string label;              ///< "" or "W = 0.2, …"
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

// Cell edges between points in and out of the envelope, as gnuplot line segments.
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

Figure heat_map(const SweepTable& t, const Slice& s, const std::string& workdir,
                const std::string& stem, const std::string& title, const std::string& cb_label,
                const std::vector<double>& value, const std::vector<char>& diverged,
                const std::vector<char>& infeasible, const std::vector<const Envelope*>& env,
                bool difference, std::string* err) {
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
      const double v = value[p];
      img << xv[i] << ' ' << yv[j] << ' ';
      if (std::isfinite(v)) {
        img << v;
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      } else {
        img << "NaN";
      }
      img << '\n';
      if (diverged[p]) div << xv[i] << ' ' << yv[j] << '\n';
      if (infeasible[p]) inf << xv[i] << ' ' << yv[j] << '\n';
    }
    img << '\n';
  }
  write_file_atomic(workdir + "/" + stem + ".dat", img.str());
  write_file_atomic(workdir + "/" + stem + "-diverged.dat", div.str() + "\n");
  write_file_atomic(workdir + "/" + stem + "-infeasible.dat", inf.str() + "\n");
  std::ostringstream gp;
  gp << "set title '" << gp_text(title) << "'\n"
     << "set xlabel '" << axis_label(t, s.ax_i) << "'\nset ylabel '" << axis_label(t, s.ax_j)
     << "'\nset cblabel '" << gp_text(cb_label) << "'\n"
     << "set xrange [" << xv.front() - 0.5 * step(xv) << ":" << xv.back() + 0.5 * step(xv)
     << "]\nset yrange [" << yv.front() - 0.5 * step(yv) << ":" << yv.back() + 0.5 * step(yv)
     << "]\nset key outside bottom center horizontal\n";
  if (difference) {
    const double m = std::isfinite(lo) ? std::max(std::abs(lo), std::abs(hi)) : 1.0;
    gp << kDiffPalette << "set cbrange [" << -(m > 0 ? m : 1.0) << ":" << (m > 0 ? m : 1.0)
       << "]\n";
  } else {
    gp << kPalette;
    if (std::isfinite(lo) && lo > 0 && hi / lo > 20) gp << "set logscale cb\n";
  }
  std::vector<std::string> plots;
  plots.push_back("'" + stem + ".dat' using 1:2:3 with image notitle");
  const char* colours[] = {"#ff2d2d", "#ff9f1c", "#ffffff"};
  for (std::size_t k = 0; k < env.size(); ++k) {
    const std::string seg = boundary_segments(t, s, *env[k]);
    const std::string f = stem + "-boundary" + std::to_string(k) + ".dat";
    write_file_atomic(workdir + "/" + f, seg.empty() ? "\n" : seg);
    if (!seg.empty()) {
      plots.push_back("'" + f + "' with lines lw 3 lc rgb '" + colours[k % 3] + "' title '" +
                      (env.size() > 1 ? upper(t.controllers[k]) + " " : std::string()) +
                      "envelope boundary'");
    }
  }
  if (!div.str().empty())
    plots.push_back("'" + stem +
                    "-diverged.dat' with points pt 2 ps 1.2 lw 2 lc rgb 'black' title 'diverged'");
  if (!inf.str().empty())
    plots.push_back("'" + stem +
                    "-infeasible.dat' with points pt 4 ps 1.2 lc rgb '#777777' title 'infeasible'");
  gp << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) gp << (k ? ", \\\n     " : "") << plots[k];
  gp << "\n";
  Figure f;
  f.stem = stem;
  f.files = render_svg_png(gp.str(), workdir, stem, 760, 620, err);
  return f;
}

Figure line_plot(const SweepTable& t, std::size_t ax, const std::string& index, std::size_t col,
                 std::optional<double> thr, const std::string& workdir, std::string* err) {
  const auto& xv = t.axis_values[ax];
  std::vector<std::size_t> base(t.dims().size(), 0);
  std::ostringstream gp;
  gp << "set title '" << gp_text(index) << " over " << gp_text(t.axis_names[ax]) << "'\n"
     << "set xlabel '" << axis_label(t, ax) << "'\nset ylabel '" << gp_text(index) << "'\n"
     << "set key outside bottom center horizontal\nset grid\nset datafile missing 'NaN'\n";
  double ymax = -INFINITY;
  std::vector<std::string> plots;
  const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c"};
  for (std::size_t c = 0; c < t.controllers.size(); ++c) {
    std::ostringstream ok, div;
    ok.precision(17);
    div.precision(17);
    for (std::size_t i = 0; i < xv.size(); ++i) {
      std::vector<std::size_t> co = base;
      co[ax] = i;
      const std::size_t p = point_index(t.dims(), co);
      const double v = t.value(c, p, col);
      ok << xv[i] << ' ' << (t.status[c][p] == RowStatus::kOk ? v : NAN) << '\n';
      if (t.status[c][p] == RowStatus::kOk && std::isfinite(v)) ymax = std::max(ymax, v);
      if (t.status[c][p] == RowStatus::kDiverged) div << xv[i] << '\n';
    }
    const std::string f = "lines-" + t.controllers[c] + ".dat";
    const std::string fd = "lines-" + t.controllers[c] + "-diverged.dat";
    write_file_atomic(workdir + "/" + f, ok.str());
    write_file_atomic(workdir + "/" + fd, div.str() + "\n");
    plots.push_back("'" + f + "' using 1:2 with linespoints lw 2 pt 7 lc rgb '" + colours[c % 3] +
                    "' title '" + upper(t.controllers[c]) + "'");
    if (!div.str().empty())
      plots.push_back("'" + fd + "' using 1:(YMARK) with points pt 2 ps 1.5 lw 2 lc rgb '" +
                      colours[c % 3] + "' title '" + upper(t.controllers[c]) + " diverged'");
  }
  if (!std::isfinite(ymax)) ymax = thr.value_or(1.0);
  gp << "YMARK = " << 1.08 * ymax << "\n";
  if (thr) {
    plots.push_back(std::to_string(*thr) +
                    " with lines dt 2 lw 2 lc rgb 'black' title 'threshold " + fmt_num(*thr) + "'");
  }
  gp << "plot ";
  for (std::size_t k = 0; k < plots.size(); ++k) gp << (k ? ", \\\n     " : "") << plots[k];
  gp << "\n";
  Figure fig;
  fig.stem = "lines";
  fig.files = render_svg_png(gp.str(), workdir, "lines", 760, 480, err);
  return fig;
}

}  // namespace

std::string write_report(const SweepTable& t, const ReportOptions& opt) {
  const std::string index = opt.index.empty() ? t.threshold.index : opt.index;
  const std::size_t col = t.column(index);
  std::optional<double> thr = opt.threshold;
  if (!thr && index == t.threshold.index) thr = t.threshold.value;
  const std::string html_path = opt.out_html.empty() ? t.dir + "/report.html" : opt.out_html;
  const fs::path html_dir =
      fs::path(html_path).has_parent_path() ? fs::path(html_path).parent_path() : fs::path(".");
  ensure_output_dir(html_dir.string());
  // Absolute: run_gnuplot changes into workdir before reading the script path.
  const std::string workdir = fs::absolute(html_dir).string();
  const std::vector<std::size_t> dims = t.dims();
  const std::size_t np = grid_size(dims);

  std::vector<std::size_t> varying;
  for (std::size_t k = 0; k < dims.size(); ++k)
    if (dims[k] > 1) varying.push_back(k);

  std::vector<Envelope> env;
  if (thr)
    for (std::size_t c = 0; c < t.controllers.size(); ++c)
      env.push_back(envelope_of(t, c, col, *thr));

  std::vector<Figure> figures;
  std::string gp_error;
  const bool plots = gnuplot_available();
  if (!plots) {
    std::cerr << "auvdx report: gnuplot not found on PATH (install gnuplot-nox); writing the "
                 "report without figures\n";
  } else if (varying.size() == 1) {
    Figure f = line_plot(t, varying[0], index, col, thr, workdir, &gp_error);
    f.caption = index + " against " + t.axis_names[varying[0]] +
                " per controller; crosses above the curves mark diverged runs" +
                (thr ? "; dashed: the threshold" : "") + ".";
    figures.push_back(f);
  } else if (varying.size() >= 2) {
    // Heat maps over the first two varying axes, one set per combination of the others
    // (at most 8 slices; the others are listed in the page).
    const std::size_t ai = varying[0], aj = varying[1];
    std::vector<std::size_t> rest(varying.begin() + 2, varying.end());
    std::size_t n_slices = 1;
    for (std::size_t k : rest) n_slices *= dims[k];
    const std::size_t shown = std::min<std::size_t>(n_slices, 8);
    for (std::size_t si = 0; si < shown; ++si) {
      Slice s{ai, aj, std::vector<std::size_t>(dims.size(), 0), ""};
      std::size_t r = si;
      for (std::size_t q = rest.size(); q-- > 0;) {
        s.base[rest[q]] = r % dims[rest[q]];
        r /= dims[rest[q]];
      }
      for (std::size_t k : rest) {
        s.label += (s.label.empty() ? "" : ", ") + t.axis_names[k] + " = " +
                   fmt_num(t.axis_values[k][s.base[k]]);
      }
      const std::string suffix = n_slices > 1 ? "-s" + std::to_string(si) : "";
      const std::string where = s.label.empty() ? "" : " (" + s.label + ")";
      for (std::size_t c = 0; c < t.controllers.size(); ++c) {
        std::vector<double> v(np, NAN);
        std::vector<char> div(np, 0), inf(np, 0);
        for (std::size_t p = 0; p < np; ++p) {
          if (t.status[c][p] == RowStatus::kOk) v[p] = t.value(c, p, col);
          div[p] = t.status[c][p] == RowStatus::kDiverged;
          inf[p] = t.status[c][p] == RowStatus::kInfeasible;
        }
        std::vector<const Envelope*> e;
        if (thr) e.push_back(&env[c]);
        Figure f = heat_map(t, s, workdir, "heatmap-" + t.controllers[c] + suffix,
                            upper(t.controllers[c]) + ": " + index + where, index, v, div, inf, e,
                            false, &gp_error);
        f.caption = upper(t.controllers[c]) + ": " + index + where +
                    ". Blank cells with black crosses: diverged runs; grey squares: infeasible "
                    "CG (M not positive definite or CG outside the hull)" +
                    (thr ? "; red line: the envelope boundary (" + index + " = " + fmt_num(*thr) +
                               ", the envelope is the side with the lower values)"
                         : std::string()) +
                    ".";
        figures.push_back(f);
      }
      const auto qv = std::find(t.controllers.begin(), t.controllers.end(), "qv");
      const auto cl = std::find(t.controllers.begin(), t.controllers.end(), "cl");
      if (qv != t.controllers.end() && cl != t.controllers.end()) {
        const std::size_t a = qv - t.controllers.begin(), b = cl - t.controllers.begin();
        std::vector<double> v(np, NAN);
        std::vector<char> div(np, 0), inf(np, 0);
        for (std::size_t p = 0; p < np; ++p) {
          const bool oa = t.status[a][p] == RowStatus::kOk, ob = t.status[b][p] == RowStatus::kOk;
          if (oa && ob) v[p] = t.value(a, p, col) - t.value(b, p, col);
          div[p] = t.status[a][p] == RowStatus::kDiverged || t.status[b][p] == RowStatus::kDiverged;
          inf[p] = t.status[a][p] == RowStatus::kInfeasible;
        }
        std::vector<const Envelope*> e;
        if (thr) e = {&env[a], &env[b]};
        Figure f =
            heat_map(t, s, workdir, "heatmap-qv-minus-cl" + suffix, "QV − CL: " + index + where,
                     "QV − CL " + index, v, div, inf, e, true, &gp_error);
        f.caption =
            "Difference QV − CL of " + index + where +
            ": blue where QV is lower (better for an error or effort index), red where CL "
            "is; crosses: either run diverged" +
            (thr ? "; lines: the QV (red) and CL (orange) envelope boundaries" : std::string()) +
            ".";
        figures.push_back(f);
      }
    }
    if (shown < n_slices) {
      gp_error += "only the first " + std::to_string(shown) + " of " + std::to_string(n_slices) +
                  " slices are drawn. ";
    }
  }
  if (plots && !gp_error.empty()) std::cerr << "auvdx report: " << gp_error << "\n";

  // HTML page.
  const std::vector<std::string> sentences = summary_sentences(t, index, thr);
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
    << "<title>auvdx coupling-sensitivity report</title>\n<style>body{font-family:sans-serif;"
       "max-width:1000px;margin:2em auto;line-height:1.45}img{max-width:100%}table{border-"
       "collapse:collapse}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left}"
       "figure{margin:1.5em 0}figcaption{color:#444;font-size:0.92em}</style></head><body>\n"
    << "<h1>Coupling-sensitivity report</h1>\n<p>Sweep in <code>" << html_escape(t.dir)
    << "</code>, index <b>" << html_escape(index) << "</b>";
  if (thr) h << ", envelope: status ok and " << html_escape(index) << " ≤ " << fmt_num(*thr);
  h << ".</p>\n<h2>Summary</h2>\n<ul>\n";
  for (const std::string& s : sentences) h << "<li>" << html_escape(s) << "</li>\n";
  h << "</ul>\n<h2>Grid</h2>\n<table><tr><th>parameter</th><th>values</th></tr>\n";
  for (std::size_t k = 0; k < dims.size(); ++k) {
    const auto& v = t.axis_values[k];
    h << "<tr><td>" << html_escape(t.axis_names[k])
      << (t.axis_units[k].empty() ? "" : " [" + t.axis_units[k] + "]") << "</td><td>";
    if (v.size() == 1)
      h << fmt_num(v[0]);
    else
      h << v.size() << " values from " << fmt_num(v.front()) << " to " << fmt_num(v.back());
    h << "</td></tr>\n";
  }
  h << "</table>\n";
  if (thr) {
    h << "<p>How to read the envelope: a grid point belongs to a controller's envelope when its "
         "run ended normally (no divergence) and "
      << html_escape(index) << " ≤ " << fmt_num(*thr)
      << ". The boundary line separates envelope cells from neighbouring cells outside it; the "
         "edge of the swept region is not a boundary. A CG offset inside the envelope is one "
         "where that controller, with these gains, meets the requirement.</p>\n";
  }
  h << "<h2>Figures</h2>\n";
  if (!plots) h << "<p>No figures: gnuplot was not found on PATH (install gnuplot-nox).</p>\n";
  if (plots && varying.empty()) h << "<p>A single grid point: nothing to plot.</p>\n";
  for (const Figure& f : figures) {
    const bool has_svg = std::any_of(f.files.begin(), f.files.end(), [](const std::string& s) {
      return s.size() > 4 && s.substr(s.size() - 4) == ".svg";
    });
    if (!has_svg) {
      h << "<p>Figure " << html_escape(f.stem) << " could not be rendered.</p>\n";
      continue;
    }
    h << "<figure><img src=\"" << html_escape(f.stem) << ".svg\" alt=\"" << html_escape(f.stem)
      << "\"><figcaption>" << html_escape(f.caption) << " (<a href=\"" << html_escape(f.stem)
      << ".png\">PNG</a>)</figcaption></figure>\n";
  }
  std::error_code ec;
  const std::string rel = fs::relative(fs::path(t.dir), html_dir, ec).string();
  const std::string prefix = ec || rel.empty() || rel == "." ? "" : rel + "/";
  h << "<p>Data: <a href=\"" << html_escape(prefix) << "sweep.csv\">sweep.csv</a>, <a href=\""
    << html_escape(prefix) << "summary.json\">summary.json</a>.</p>\n</body></html>\n";
  write_file_atomic(html_path, h.str());
  return html_path;
}

}  // namespace auvdx::studies
