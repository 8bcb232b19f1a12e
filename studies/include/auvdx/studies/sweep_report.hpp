#pragma once
/// \file sweep_report.hpp
/// The coupling-sensitivity report of a finished sweep (`auvdx report DIR`): heat maps of one
/// index over the first two swept axes (normally x_g, z_g) per controller and their difference
/// QV − CL, diverged and infeasible points marked, envelope boundaries drawn; line plots for a
/// 1-D sweep; computed summary sentences; one HTML page with SVG/PNG figures from gnuplot.
#include <optional>
#include <string>
#include <vector>

#include "auvdx/studies/sweep.hpp"

namespace auvdx::studies {

/// A finished sweep read back from DIR/summary.json and DIR/sweep.csv.
struct SweepTable {
  std::string dir;
  std::vector<std::string> axis_names, axis_units;
  std::vector<std::vector<double>> axis_values;
  std::vector<std::string> controllers;  ///< "qv", "cl" in sweep order
  Threshold threshold;                   ///< the sweep's
  std::vector<std::string> columns;      ///< sweep.csv header
  /// Per controller, per grid point: status and the row's cells (by column).
  std::vector<std::vector<RowStatus>> status;
  std::vector<std::vector<std::vector<std::string>>> cells;

  std::vector<std::size_t> dims() const;
  /// Column position of an index name; InputError listing the allowed names if unknown.
  std::size_t column(const std::string& name) const;
  /// Value of a numeric column for (controller, point); NaN when the cell is empty.
  double value(std::size_t controller, std::size_t point, std::size_t column) const;
};

/// Reads DIR; InputError when DIR holds no finished sweep (says to run or resume it).
SweepTable read_sweep(const std::string& dir);

struct ReportOptions {
  std::string index;                ///< default: the sweep's threshold index
  std::optional<double> threshold;  ///< default: the sweep's value when index is its index
  std::string out_html;             ///< default: DIR/report.html (figures beside it)
};

/// One summary sentence per line, e.g. "QV meets RMS_e_L ≤ 1.5 on 78 % of the grid (…)".
std::vector<std::string> summary_sentences(const SweepTable& t, const std::string& index,
                                           std::optional<double> threshold);

/// Writes the report; returns the HTML path. Without gnuplot the page has no figures and a
/// note goes to stderr.
std::string write_report(const SweepTable& t, const ReportOptions& opt);

}  // namespace auvdx::studies
