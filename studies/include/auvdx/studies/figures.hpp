#pragma once
/// \file figures.hpp
/// Time-series figures of one or more runs, laid out like the panels of Herman (2024),
/// Figures 2–7: desired vs actual trajectory (3-D and plan view), linear errors x_e, y_e, z_e
/// (15)–(17), angular errors θ_e, ψ_e, linear velocities u, v, w, angular velocities q, r,
/// applied τ_u, τ_q, τ_r with the actuator limits drawn, kinetic energy K = ½νᵀMν, and the
/// velocity deformation Δζ_i = ζ_i − ν_i (i = 1, 2, 3). Several runs of the same scenario are
/// overlaid (e.g. limits on solid, limits off dashed). Rendered by gnuplot to SVG and PNG.
#include <array>
#include <string>
#include <vector>

#include "auvdx/core/simulate.hpp"

namespace auvdx::studies {

/// One run to draw: its samples (not owned) and its legend label.
struct FigureRun {
  std::string label;
  const std::vector<Sample<double>>* samples = nullptr;
};

struct RunFigureInput {
  std::string title;            ///< e.g. "QV, linear t."
  std::vector<FigureRun> runs;  ///< first solid, then dashed, dotted
  /// The actuator limits drawn on the force panel: |τ_u| N, |τ_q| N·m, |τ_r| N·m (the run's
  /// vehicle's; a limit ≤ 0 is not drawn).
  std::array<double, 3> limits{};
  int max_points = 1500;  ///< samples per series drawn (evenly decimated; the data is exact)
};

/// A figure written to disk: `stem.svg` and `stem.png` exist in the output directory.
struct FigureFile {
  std::string key;      ///< "trajectory_3d", "plan", "errors_linear", …
  std::string stem;     ///< file stem relative to the output directory
  std::string caption;  ///< what it shows, with units
};

/// The figure keys write_run_figures produces, in order (Figure 2 panel order).
const std::vector<std::string>& run_figure_keys();

/// Writes `prefix_runN.dat` (gnuplot data, one row per drawn sample) and renders every figure
/// of run_figure_keys() as `prefix_KEY.svg/.png` into `dir` with one gnuplot process.
/// Returns the figures; empty (with `error` filled) when gnuplot is missing or there is
/// nothing to draw. Throws InputError when `dir` cannot be written and std::runtime_error
/// when a figure cannot be rendered (render_figure_batch).
std::vector<FigureFile> write_run_figures(const RunFigureInput& in, const std::string& dir,
                                          const std::string& prefix, std::string* error);

/// One figure to render: stem and gnuplot body (commands after `set terminal/output`). Text
/// in the body comes from gp_quote / gp_data_text (gnuplot.hpp).
struct FigureJob {
  std::string stem;
  std::string body;
  int width = 900, height = 600;
};

/// The one gnuplot script that renders every job to `stem.svg.tmp` and `stem.png.tmp`;
/// `first_lines` (if given) receives the script line where each job starts.
std::string figure_batch_script(const std::vector<FigureJob>& jobs,
                                std::vector<int>* first_lines = nullptr);

/// Renders every job to `stem.svg` and `stem.png` in `dir` with a single gnuplot process,
/// through temporary names renamed once all are complete. Throws std::runtime_error naming
/// the figure and the cause, after removing every temporary file, when gnuplot fails (exit
/// status, signal, a script error) or leaves a figure incomplete (an SVG without its closing
/// </svg>, a PNG without its end chunk: a full disk or a file-size limit), so a caller never
/// commits a partial set of figures.
void render_figure_batch(const std::vector<FigureJob>& jobs, const std::string& dir);

}  // namespace auvdx::studies
