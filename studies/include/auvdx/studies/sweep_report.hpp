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

#include "auvdx/studies/sensitivity.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep.hpp"

namespace auvdx::studies {

/// The actuator limits the sweep's runs used, as summary.json records them.
struct SweepLimits {
  bool known = false;  ///< false: summary.json does not record them (older auvdx)
  bool enforced = true;
  double tau_u_N = 0, tau_q_N_m = 0, tau_r_N_m = 0;
  std::string vehicle;
  std::vector<std::string> swept;  ///< axes that sweep one of the limits
};

/// A finished study's results on a grid, typed: the grid, the controllers and, per controller
/// and grid point, the run's status and its values by column. A sweep's columns are the
/// indices (Indices::names(), the values RunOutcome::indices); a derivative grid's are, per
/// analysed index, INDEX, d_INDEX_d_x_g, d_INDEX_d_z_g (DerivativePoint::values).
struct SweepTable {
  std::string dir;
  std::vector<std::string> axis_names, axis_units;
  std::vector<std::vector<double>> axis_values;
  std::vector<std::string> controllers;  ///< "qv", "cl" in the study's order
  Requirements requirements;             ///< the sweep's envelope's (none for a derivative grid)
  SweepLimits limits;                    ///< the actuator limits its runs used
  /// The sweep's own statement of its envelope intervals and its warnings (summary.json
  /// "answer" and "warnings"; empty for a sweep older than them).
  std::vector<std::string> answer, warnings;
  std::vector<std::string> columns;  ///< the names of the values
  /// Per controller, per grid point: status and values (by column; none when infeasible).
  std::vector<std::vector<RunStatus>> status;
  std::vector<std::vector<std::vector<double>>> values;

  std::vector<std::size_t> dims() const;
  /// Column position of an index name; InputError listing the allowed names if unknown.
  std::size_t column(const std::string& name) const;
  /// Value of a column for (controller, point); NaN when the run has none.
  double value(std::size_t controller, std::size_t point, std::size_t column) const;
};

/// A finished sweep from the text of its summary.json (the axes' units, the actuator limits)
/// and its store's metadata and records (the grid, threshold and controllers of the
/// fingerprint, every row's outcome); `dir` names the files in errors. InputError when the
/// store is not a finished, unsharded sweep (a record missing, refused by its checksum or not
/// decodable, another study) or summary.json does not describe the store's grid. Never crashes
/// or hangs on any input.
SweepTable sweep_table(const std::string& summary_text, const StoreMetadata& store,
                       const std::vector<StoredRecord>& records, const std::string& dir);

/// Reads DIR (its store read-only, and summary.json); InputError when DIR holds no finished
/// sweep (says to run or resume it, or to merge a shard), the results of another study, or
/// the refusals of sweep_table.
SweepTable read_sweep(const std::string& dir);

// ---- derivative maps (`auvdx sensitivity --method local --grid`) --------------------------

/// The derivative grid of a finished `sensitivity --method local --grid` as a table on the
/// sweep's grid model: axes x_g, z_g in m, one row per grid point and controller (`grid`,
/// SensitivityResult::grid's layout), columns per index of `indices`.
SweepTable derivative_table(const std::vector<std::vector<double>>& xz_values,
                            const std::vector<std::string>& controllers,
                            const std::vector<std::string>& indices, const SweepLimits& limits,
                            const std::vector<DerivativePoint>& grid, const std::string& dir);
/// Reads DIR's store read-only (the grid, indices and controllers of its fingerprint, every
/// point's record) and the actuator limits of DIR/summary.json; InputError naming DIR or the
/// file when they are not the finished output of `auvdx sensitivity --method local --grid`.
SweepTable read_derivative_grid(const std::string& dir);
/// The derivative columns of a derivative grid ("d_RMS_e_L_d_x_g", …), in column order.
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
