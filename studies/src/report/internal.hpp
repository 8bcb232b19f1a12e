#pragma once
// Functions shared by the report's source files (not part of the public API).
#include <optional>
#include <string>
#include <vector>

#include "auvdx/studies/sweep_report.hpp"

namespace auvdx::studies::report_detail {

/// Envelope of controller c: status ok and every requirement met (the sweep's definition,
/// sweep.hpp).
Envelope envelope_of(const SweepTable& t, std::size_t c, const Requirements& req);

/// "QV" for "qv".
std::string upper(const std::string& s);

/// "78 %".
std::string pct(double fraction);

/// The limits in a few words for figure titles: "limits enforced" / "no limits".
std::string limits_label(const SweepLimits& l);

/// Writes the figures' data into `workdir` and renders them there with one gnuplot process
/// (line plots for a 1-D sweep, heat maps otherwise). Returns the figures; notes (slices not
/// drawn) are appended to `notes`. Throws std::runtime_error when a figure cannot be rendered
/// (render_figure_batch).
std::vector<ReportFigure> render_figures(const SweepTable& t, const std::string& index,
                                         const Requirements& req, const std::string& workdir,
                                         std::string* notes);

}  // namespace auvdx::studies::report_detail
