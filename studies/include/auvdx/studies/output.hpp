#pragma once
/// \file output.hpp
/// Output helpers shared by every subcommand: atomic file writes (temp file + rename, so an
/// interrupted or failed command never leaves a half-written output), the summary.json and
/// timeseries.csv formats of `auvdx simulate`, and a plain-text table.
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/studies/output_set.hpp"

namespace auvdx::studies {

/// Writes `content` to `path` atomically (creates parent directories).
void write_file_atomic(const std::string& path, const std::string& content);

/// Creates an output directory (and parents); InputError if it is a file or not writable.
void ensure_output_dir(const std::string& dir);

/// A JSON number, or null for a non-finite value (JSON has no NaN).
nlohmann::json finite_or_null(double x);

/// The summary.json of one run: status, diverged_at_s, run description, indices.
nlohmann::json summary_json(const RunSpec& setup, const RunResult& r);

/// The indices object {"MIAE_x_e": …, …} of one run.
nlohmann::json indices_json(const Indices& ix);

/// The columns of timeseries.csv, in order, each name with its unit ("t_s", "x_m", …).
const std::vector<std::string>& timeseries_columns();

/// The 1-based position of column `name` in `header` (for gnuplot's `using`); asserts that
/// it is there (figures name columns the code itself wrote).
std::size_t column_number(const std::vector<std::string>& header, const std::string& name);

/// timeseries.csv: one row per sample t_k (header row names every column with its unit).
std::string timeseries_csv(const std::vector<Sample<double>>& samples);
/// The same, streamed to `out` (no copy of the whole text in memory).
void write_timeseries_csv(std::ostream& out, const std::vector<Sample<double>>& samples);
/// Streams timeseries.csv into the staging area of `set` as `name` and registers it; a write
/// error (disk full) throws before anything in the output directory changes.
void stage_timeseries_csv(OutputSet& set, const std::string& name,
                          const std::vector<Sample<double>>& samples);

/// The JSON text of `j` (indented by 2, newline at the end). Every string in it must be
/// valid UTF-8: the inputs are checked before a run (common/checks.hpp); one that is not
/// anyway is an InputError naming `what` and the JSON key, never a JSON library exception.
std::string json_text(const nlohmann::json& j, const std::string& what);

/// A short human-readable table of a run's status and main indices.
std::string run_table(const RunSpec& setup, const RunResult& r);

/// Number formatting used in tables: 4 significant digits for small values, fixed otherwise.
std::string fmt_num(double x, int significant = 4);

}  // namespace auvdx::studies
