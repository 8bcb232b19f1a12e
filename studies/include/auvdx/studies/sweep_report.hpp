#pragma once
/// \file sweep_report.hpp
/// The coupling-sensitivity report of a finished sweep (`auvdx report DIR`): heat maps of one
/// index over the first two swept axes (normally x_g, z_g) per controller and their difference
/// QV − CL, diverged and infeasible points marked, envelope boundaries drawn; line plots for a
/// 1-D sweep; computed summary sentences; one HTML page with SVG/PNG figures from gnuplot.
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "auvdx/studies/sweep.hpp"

namespace auvdx::studies {

/// sweep.csv as text: the header and the rows of cells, each row as wide as the header.
struct SweepCsv {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
  /// Position of a column by name; InputError(file, name, "missing column") if absent.
  std::size_t column(const std::string& name, const std::string& file) const;
};

/// Parses sweep.csv text (`name` names it in errors): a header with unique column names
/// including point, controller and status, then rows as wide as the header (fields may be
/// "quoted", "" inside quotes is a quote), each with a point ≥ 0 and a known status. Throws
/// InputError (name, key, problem) on anything else; never crashes or hangs on any input.
SweepCsv parse_sweep_csv(const std::string& text, const std::string& name);

/// The actuator limits the sweep's runs used, as summary.json records them.
struct SweepLimits {
  bool known = false;  ///< false: summary.json does not record them (older auvdx)
  bool enforced = true;
  double tau_u_N = 0, tau_q_N_m = 0, tau_r_N_m = 0;
  std::string vehicle;
  std::vector<std::string> swept;  ///< axes that sweep one of the limits
};

/// A finished sweep read back from DIR/summary.json and DIR/sweep.csv.
struct SweepTable {
  std::string dir;
  std::vector<std::string> axis_names, axis_units;
  std::vector<std::vector<double>> axis_values;
  std::vector<std::string> controllers;  ///< "qv", "cl" in sweep order
  Requirements requirements;             ///< the sweep's (its envelope's)
  SweepLimits limits;                    ///< the actuator limits its runs used
  std::vector<std::string> columns;      ///< sweep.csv header
  /// Per controller, per grid point: status and the row's cells (by column).
  std::vector<std::vector<RunStatus>> status;
  std::vector<std::vector<std::vector<std::string>>> cells;

  std::vector<std::size_t> dims() const;
  /// Column position of an index name; InputError listing the allowed names if unknown.
  std::size_t column(const std::string& name) const;
  /// Value of a numeric column for (controller, point); NaN when the cell is empty.
  double value(std::size_t controller, std::size_t point, std::size_t column) const;
};

/// Parses summary.json text into the grid, threshold and limits of `t` (axes, units, values).
void parse_sweep_summary(const std::string& text, const std::string& name, SweepTable& t);

/// A finished sweep from the texts of its summary.json and sweep.csv (`dir` names them in
/// errors): InputError when they do not describe the same grid (read_sweep's checks).
SweepTable parse_sweep(const std::string& summary_text, const std::string& csv_text,
                       const std::string& dir);

/// Reads DIR; InputError when DIR holds no finished sweep (says to run or resume it), or
/// when sweep.csv does not match summary.json (columns by name, one row per point and
/// controller, axis values of each row at its point).
SweepTable read_sweep(const std::string& dir);

// ---- derivative maps (`auvdx sensitivity --method local --grid`) --------------------------

/// The derivative grid of a `sensitivity --method local --grid` output directory, read as a
/// table on the same grid model as a sweep: axes x_g, z_g (summary.json, format
/// "auvdx-derivatives-1"), rows of derivatives.csv (point, x_g, z_g, controller, status, then
/// per index INDEX, d_INDEX_d_x_g, d_INDEX_d_z_g). `requirements` is empty.
SweepTable parse_derivative_grid(const std::string& summary_text, const std::string& csv_text,
                                 const std::string& dir);
/// Reads DIR/summary.json and DIR/derivatives.csv; InputError naming DIR when they are not
/// the output of `auvdx sensitivity --method local --grid`.
SweepTable read_derivative_grid(const std::string& dir);
/// The derivative columns of a derivative grid ("d_RMS_e_L_d_x_g", …), in file order.
std::vector<std::string> derivative_columns(const SweepTable& d);
/// Refuses derivative maps that do not belong beside a sweep's: InputError(flag, key, …) unless
/// both vary x_g and z_g over the same values (the sweep's other axes single-valued) and list
/// the same controllers.
void check_derivatives_match(const SweepTable& sweep, const SweepTable& deriv,
                             const std::string& flag);

/// A rendered map: stem (stem.svg, stem.png) and caption.
struct DerivativeMap {
  std::string stem, caption;
};

/// A figure of the report: its file stem (stem.svg, stem.png) and caption.
struct ReportFigure {
  std::string stem, caption;
};

/// What the report's figures hand to gnuplot, without running it: the one script, the data
/// files it reads (name, content) and the figures it draws. Every text of the sweep in the
/// script is a quoted gnuplot string (gnuplot.hpp).
struct ReportFigureScript {
  std::string script;
  std::vector<std::pair<std::string, std::string>> data_files;
  std::vector<ReportFigure> figures;
  std::string notes;  ///< e.g. slices not drawn
};
ReportFigureScript report_figure_script(const SweepTable& t, const std::string& index,
                                        const Requirements& req);
/// Renders one heat map per controller and derivative column of `d` into `workdir` (one
/// gnuplot process; diverging palette centred on 0; diverged points crossed, infeasible ones
/// grey), stems "STEM_PREFIX<controller>-<column>". Needs x_g and z_g both varying; otherwise
/// `notes` says why and nothing is returned. Throws std::runtime_error when a map cannot be
/// rendered (render_figure_batch).
std::vector<DerivativeMap> render_derivative_maps(const SweepTable& d, const std::string& workdir,
                                                  const std::string& stem_prefix,
                                                  std::string* notes);

struct ReportOptions {
  std::string index;  ///< the index mapped; default: the first requirement's
  /// The envelope drawn on the maps (--require); default: the sweep's.
  std::optional<Requirements> requirements;
  std::string out_html;  ///< default: DIR/report.html (figures beside it)
  /// A `sensitivity --method local --grid` output directory whose derivative maps are shown
  /// beside the heat maps (checked with check_derivatives_match); "" = none.
  std::string derivatives_dir;
  bool replace = false;  ///< --replace: files auvdx did not write beside the page may be replaced
};

/// The actuator limits of the runs in one sentence, e.g. "Actuator limits (vehicle ROPOS):
/// |τ_u| ≤ 1400 N, |τ_q| ≤ 1768 N·m, |τ_r| ≤ 350 N·m, enforced."
std::string limits_sentence(const SweepLimits& l);

/// One summary sentence per line, e.g. "QV meets RMS ‖e_L‖ ≤ 1.5 m on 78 % of the grid (…)".
std::vector<std::string> summary_sentences(const SweepTable& t, const std::string& index,
                                           const Requirements& req);
/// The index a report maps (ReportOptions::index, else the first requirement's) and the
/// requirements of its envelope (ReportOptions::requirements, else the sweep's).
std::string report_index(const SweepTable& t, const ReportOptions& opt);
const Requirements& report_requirements(const SweepTable& t, const ReportOptions& opt);

/// Refuses a report target that is not a new file or a report auvdx wrote: InputError(flag,
/// "out", …) for a non-regular file (device, FIFO, directory, symbolic link) or an existing
/// file that is not an auvdx coupling-sensitivity report (e.g. the sweep's own sweep.csv).
void check_report_target(const std::string& path, const std::string& flag);

/// Writes the report; returns the HTML path. The figures are rendered into a staging
/// directory beside the page and moved into place, the page last (temp + rename), so a
/// failure leaves the previous report whole. Without gnuplot the page has no figures and a
/// note goes to stderr.
std::string write_report(const SweepTable& t, const ReportOptions& opt);

}  // namespace auvdx::studies
