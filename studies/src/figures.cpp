#include "auvdx/studies/figures.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "auvdx/core/text.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

namespace {

/// Columns of the .dat files, by name; plots look them up with col() (gnuplot is 1-based).
const std::vector<std::string>& dat_columns() {
  static const std::vector<std::string> cols{
      "t",     "x", "y",      "z",      "theta",  "psi",     "u",     "v",     "w",
      "q",     "r", "x_e",    "y_e",    "z_e",    "theta_e", "psi_e", "tau_u", "tau_q",
      "tau_r", "K", "dzeta1", "dzeta2", "dzeta3", "x_d",     "y_d",   "z_d"};
  return cols;
}

std::size_t col(const std::string& name) {
  return column_number(dat_columns(), name);
}

const char* kRunStyles[] = {"lc rgb '#1f77b4' lw 1.6 dt 1", "lc rgb '#d62728' lw 1.3 dt 2",
                            "lc rgb '#2ca02c' lw 1.3 dt 3", "lc rgb '#9467bd' lw 1.3 dt 4"};

std::string run_style(std::size_t i) {
  return kRunStyles[i % 4];
}

std::string dat_file(const std::string& prefix, std::size_t i) {
  return prefix + "_run" + std::to_string(i + 1) + ".dat";
}

/// One row per drawn sample; every `stride`-th sample plus the last one.
std::string dat_content(const std::vector<Sample<double>>& s, int max_points) {
  std::ostringstream os;
  os << std::setprecision(7);
  os << "# " << join(dat_columns(), " ") << "   (SI units: s, m, rad, m/s, rad/s, N, N m, J)\n";
  const std::size_t n = s.size();
  const std::size_t stride =
      std::max<std::size_t>(1, (n + static_cast<std::size_t>(max_points) - 1) /
                                   static_cast<std::size_t>(std::max(1, max_points)));
  for (std::size_t k = 0; k < n; ++k) {
    if (k % stride != 0 && k + 1 != n) continue;
    const Sample<double>& x = s[k];
    os << x.t;
    for (int i = 0; i < 5; ++i) os << ' ' << x.eta[i];
    for (int i = 0; i < 5; ++i) os << ' ' << x.nu[i];
    for (int i = 0; i < 5; ++i) os << ' ' << x.error[i];
    for (int i = 0; i < 3; ++i) os << ' ' << x.tau[i];
    os << ' ' << x.kinetic_energy;
    // Δζ_i = ζ_i − ν_i, i = 1, 2, 3 (zero for ζ_4, ζ_5 by construction).
    for (int i = 0; i < 3; ++i) os << ' ' << (x.zeta[i] - x.nu[i]);
    for (int i = 0; i < 3; ++i) os << ' ' << x.p_d[i];
    os << '\n';
  }
  return os.str();
}

struct Panel {
  std::string column;  ///< a name of dat_columns()
  std::string ylabel;
  double limit = 0;  ///< > 0: draw ±limit
};

class BodyBuilder {
 public:
  BodyBuilder(const RunFigureInput& in, const std::string& prefix, double t_end)
      : in_(in), prefix_(prefix), t_end_(t_end) {}

  /// Stacked panels sharing the time axis, one line per run.
  std::string stacked(const std::string& title, const std::vector<Panel>& panels) const {
    std::ostringstream os;
    os << "set multiplot layout " << panels.size() << ",1 title " << gp_quote(title) << "\n";
    os << "set grid\nset key outside right top font ',9'\nset xrange [0:" << t_end_ << "]\n";
    os << "set lmargin 12\n";
    for (std::size_t p = 0; p < panels.size(); ++p) {
      os << "set ylabel " << gp_quote(panels[p].ylabel) << "\n";
      if (p + 1 == panels.size())
        os << "set xlabel 't [s]'\n";
      else
        os << "unset xlabel\n";
      os << "plot ";
      for (std::size_t r = 0; r < in_.runs.size(); ++r) {
        if (r) os << ", ";
        os << gp_quote(dat_file(prefix_, r)) << " using " << col("t") << ":"
           << col(panels[p].column) << " with lines " << run_style(r) << " title "
           << gp_quote(gp_enhanced_literal(in_.runs[r].label));
      }
      if (panels[p].limit > 0) {
        os << ", " << panels[p].limit << " with lines lc rgb '#444444' dt 3 lw 1 title 'limit'"
           << ", " << -panels[p].limit << " with lines lc rgb '#444444' dt 3 lw 1 notitle";
      }
      os << "\n";
    }
    os << "unset multiplot\n";
    return os.str();
  }

  /// One panel with one line per (run, column).
  std::string single(const std::string& title, const std::string& ylabel,
                     const std::string& column) const {
    std::ostringstream os;
    os << "set title " << gp_quote(title) << "\nset grid\nset key top right\n";
    os << "set xrange [0:" << t_end_ << "]\nset xlabel 't [s]'\nset ylabel " << gp_quote(ylabel)
       << "\n";
    os << "plot ";
    for (std::size_t r = 0; r < in_.runs.size(); ++r) {
      if (r) os << ", ";
      os << gp_quote(dat_file(prefix_, r)) << " using " << col("t") << ":" << col(column)
         << " with lines " << run_style(r) << " title "
         << gp_quote(gp_enhanced_literal(in_.runs[r].label));
    }
    os << "\n";
    return os.str();
  }

  std::string trajectory_3d(const std::string& title) const {
    std::ostringstream os;
    os << "set title " << gp_quote(title) << "\nset grid\nset key top left\n";
    os << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset zlabel 'z [m] (down)' rotate parallel\n";
    os << "set zrange [*:*] reverse\nset view 60,30\nset xyplane relative 0\n";
    os << "splot " << gp_quote(dat_file(prefix_, 0)) << " using " << col("x_d") << ":" << col("y_d")
       << ":" << col("z_d") << " with lines lc rgb '#000000' lw 2 dt 1 title 'p_d (desired)'";
    for (std::size_t r = 0; r < in_.runs.size(); ++r) {
      os << ", " << gp_quote(dat_file(prefix_, r)) << " using " << col("x") << ":" << col("y")
         << ":" << col("z") << " with lines " << run_style(r) << " title "
         << gp_quote("p, " + gp_enhanced_literal(in_.runs[r].label));
    }
    os << "\n";
    return os.str();
  }

  std::string plan(const std::string& title) const {
    std::ostringstream os;
    os << "set title " << gp_quote(title) << "\nset grid\nset key top left\n";
    os << "set xlabel 'x [m]'\nset ylabel 'y [m]'\n";
    os << "plot " << gp_quote(dat_file(prefix_, 0)) << " using " << col("x_d") << ":" << col("y_d")
       << " with lines lc rgb '#000000' lw 2 dt 1 title 'p_d (desired)'";
    for (std::size_t r = 0; r < in_.runs.size(); ++r) {
      os << ", " << gp_quote(dat_file(prefix_, r)) << " using " << col("x") << ":" << col("y")
         << " with lines " << run_style(r) << " title "
         << gp_quote("p, " + gp_enhanced_literal(in_.runs[r].label));
    }
    os << "\n";
    return os.str();
  }

 private:
  const RunFigureInput& in_;
  std::string prefix_;
  double t_end_;
};

struct FigureSpec {
  std::string key, caption, body;
  int w, h;
};

/// Every figure of run_figure_keys(): key, caption, gnuplot body, size.
std::vector<FigureSpec> figure_specs(const BodyBuilder& b, const RunFigureInput& in) {
  const std::string T = gp_enhanced_literal(in.title);
  return {
      {"trajectory_3d", "Desired p_d and actual p trajectory in 3-D (z down), m",
       b.trajectory_3d(T + ": trajectory p_d vs p"), 800, 650},
      {"plan", "Desired and actual trajectory, plan view x–y, m", b.plan(T + ": plan view"), 1000,
       520},
      {"errors_linear", "Linear position errors x_e, y_e, z_e (body frame, (15)–(17)), m",
       b.stacked(T + ": linear errors",
                 {{"x_e", "x_e [m]"}, {"y_e", "y_e [m]"}, {"z_e", "z_e [m]"}}),
       900, 750},
      {"errors_angular", "Angular position errors θ_e, ψ_e, rad",
       b.stacked(T + ": angular errors",
                 {{"theta_e", "{/Symbol q}_e [rad]"}, {"psi_e", "{/Symbol y}_e [rad]"}}),
       900, 560},
      {"velocities_linear", "Linear velocities u, v, w, m/s",
       b.stacked(T + ": linear velocities", {{"u", "u [m/s]"}, {"v", "v [m/s]"}, {"w", "w [m/s]"}}),
       900, 750},
      {"velocities_angular", "Angular velocities q, r, rad/s",
       b.stacked(T + ": angular velocities", {{"q", "q [rad/s]"}, {"r", "r [rad/s]"}}), 900, 560},
      {"forces",
       "Applied force τ_u (N) and torques τ_q, τ_r (N·m), actuator limits dotted (with "
       "limits off the applied value is the command)",
       b.stacked(T + ": force and torques applied",
                 {{"tau_u", "{/Symbol t}_u [N]", in.limits[0]},
                  {"tau_q", "{/Symbol t}_q [N m]", in.limits[1]},
                  {"tau_r", "{/Symbol t}_r [N m]", in.limits[2]}}),
       900, 750},
      {"energy", "Kinetic energy K = ½νᵀMν (true M), J",
       b.single(T + ": kinetic energy", "K [J]", "K"), 900, 450},
      {"dzeta", "Velocity deformation Δζ_i = ζ_i − ν_i (i = 1, 2, 3), m/s",
       b.stacked(T + ": {/Symbol D}{/Symbol z}_i = {/Symbol z}_i - {/Symbol n}_i",
                 {{"dzeta1", "{/Symbol D}{/Symbol z}_1 [m/s]"},
                  {"dzeta2", "{/Symbol D}{/Symbol z}_2 [m/s]"},
                  {"dzeta3", "{/Symbol D}{/Symbol z}_3 [m/s]"}}),
       900, 750},
  };
}

}  // namespace

const std::vector<std::string>& run_figure_keys() {
  static const std::vector<std::string> keys{
      "trajectory_3d",      "plan",   "errors_linear", "errors_angular", "velocities_linear",
      "velocities_angular", "forces", "energy",        "dzeta"};
  return keys;
}

std::string figure_batch_script(const std::vector<FigureJob>& jobs, std::vector<int>* first_lines) {
  std::string script;
  int line = 1;
  for (const FigureJob& j : jobs) {
    if (first_lines) first_lines->push_back(line);
    const std::string size = std::to_string(j.width) + "," + std::to_string(j.height);
    const std::string part = "reset\nset terminal svg size " + size +
                             " dynamic enhanced font 'Sans,11' background '#ffffff'\n"
                             "set output " +
                             gp_quote(j.stem + ".svg.tmp") + "\n" + j.body +
                             "\nunset output\n"
                             "reset\nset terminal pngcairo size " +
                             size + " enhanced font 'Sans,10'\nset output " +
                             gp_quote(j.stem + ".png.tmp") + "\n" + j.body + "\nunset output\n";
    line += static_cast<int>(std::count(part.begin(), part.end(), '\n'));
    script += part;
  }
  return script;
}

namespace {

/// Why a rendered figure file is not whole ("" when it is): an SVG ends with </svg>, a PNG
/// with its IEND chunk; a full disk or a file-size limit cuts them short.
std::string incomplete(const fs::path& file, const std::string& ext) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec)) return "was not written";
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec || size == 0) return "is empty (is the disk full?)";
  std::ifstream in(file, std::ios::binary);
  const std::size_t tail = static_cast<std::size_t>(std::min<std::uintmax_t>(size, 64));
  std::string end(tail, '\0');
  in.seekg(static_cast<std::streamoff>(size - tail));
  in.read(end.data(), static_cast<std::streamsize>(tail));
  if (!in) return "cannot be read back";
  bool whole = false;
  if (ext == ".png") {
    static const std::string iend("\0\0\0\0IEND\xae\x42\x60\x82", 12);
    whole =
        end.size() >= iend.size() && end.compare(end.size() - iend.size(), iend.size(), iend) == 0;
  } else {
    while (!end.empty() && std::isspace(static_cast<unsigned char>(end.back()))) end.pop_back();
    whole = end.size() >= 6 && end.compare(end.size() - 6, 6, "</svg>") == 0;
  }
  if (whole) return "";
  return "is cut short at " + std::to_string(size) + " bytes (" +
         (ext == ".png" ? "no PNG end chunk" : "no closing </svg>") +
         "): the disk is full or a file-size limit was reached";
}

}  // namespace

void render_figure_batch(const std::vector<FigureJob>& jobs, const std::string& dir_in) {
  if (jobs.empty()) return;
  // run_gnuplot changes into the directory and names its script by path: make it absolute so
  // a relative output directory (e.g. the default out/reproduce) works.
  const std::string dir = fs::absolute(dir_in).lexically_normal().string();
  std::vector<int> first;
  const GnuplotRun run = run_gnuplot(figure_batch_script(jobs, &first), dir);
  std::string failure;
  if (!run.ok) {
    // Name the figure whose commands gnuplot stopped at, and its message (never the log).
    const auto [line, msg] = gnuplot_error_line(run.log);
    std::size_t k = 0;
    while (line > 0 && k + 1 < jobs.size() && first[k + 1] <= line) ++k;
    failure = "cannot draw figure " + jobs[k].stem + " in " + dir + ": " + run.cause +
              (msg.empty() ? "" : " (" + msg + ")");
  }
  for (std::size_t k = 0; failure.empty() && k < jobs.size(); ++k) {
    for (const char* ext : {".svg", ".png"}) {
      const std::string why = incomplete(fs::path(dir) / (jobs[k].stem + ext + ".tmp"), ext);
      if (!why.empty()) {
        failure = "figure " + jobs[k].stem + ext + " in " + dir + " " + why;
        break;
      }
    }
  }
  std::error_code ec;
  for (const FigureJob& j : jobs) {
    for (const char* ext : {".svg", ".png"}) {
      const fs::path tmp = fs::path(dir) / (j.stem + ext + ".tmp");
      if (failure.empty()) fs::rename(tmp, fs::path(dir) / (j.stem + ext), ec);
      if (failure.empty() && ec)
        failure = "figure " + j.stem + ext + " in " + dir +
                  " cannot be moved into place: " + ec.message();
      if (!failure.empty()) fs::remove(tmp, ec);
    }
  }
  if (!failure.empty()) throw std::runtime_error(failure);
}

std::vector<FigureFile> write_run_figures(const RunFigureInput& in, const std::string& dir,
                                          const std::string& prefix, std::string* error) {
  if (!gnuplot_available()) {
    if (error) *error = "gnuplot not found on PATH (install Debian package gnuplot-nox)";
    return {};
  }
  double t_end = 0;
  for (const FigureRun& r : in.runs) {
    if (r.samples && !r.samples->empty()) t_end = std::max(t_end, r.samples->back().t);
  }
  if (in.runs.empty() || t_end <= 0 || !in.runs.front().samples ||
      in.runs.front().samples->empty()) {
    if (error) *error = "no samples to draw";
    return {};
  }
  ensure_output_dir(dir);
  static const std::vector<Sample<double>> kEmpty;
  for (std::size_t r = 0; r < in.runs.size(); ++r) {
    const auto& s = in.runs[r].samples ? *in.runs[r].samples : kEmpty;
    write_file_atomic((fs::path(dir) / dat_file(prefix, r)).string(),
                      dat_content(s, in.max_points));
  }
  const BodyBuilder b(in, prefix, t_end);
  const std::vector<FigureSpec> specs = figure_specs(b, in);

  std::vector<FigureJob> jobs;
  for (const FigureSpec& s : specs) jobs.push_back({prefix + "_" + s.key, s.body, s.w, s.h});
  render_figure_batch(jobs, dir);
  std::vector<FigureFile> out;
  for (const FigureSpec& s : specs) out.push_back({s.key, prefix + "_" + s.key, s.caption});
  return out;
}

}  // namespace auvdx::studies
