#pragma once
// Private to the reproduce study: formatting shared by the verdicts, the tables and the
// report.
#include <array>
#include <string>

#include "auvdx/studies/reproduce.hpp"

namespace auvdx::studies::reproduce_detail {

/// The index `k` of a run, NaN when absent.
double index_of(const RunSummary& s, const std::string& k);
/// auvdx / paper, NaN when paper = 0.
double ratio_of(double auvdx, double paper);
/// "0.97", "123" (no decimals from 100 on), "—" when not finite.
std::string fmt_ratio(double r);
/// 0.25 → "25 %".
std::string fmt_pct(double tol);
/// "ok" or "diverged at T s (reason)".
std::string status_text(const RunSummary& s);
/// "|τ_u| ≤ 1400 N, |τ_q| ≤ 1768 N·m, |τ_r| ≤ 350 N·m" for the given limits.
std::string limits_text(const std::array<double, 3>& limits);
/// The limits of the limits-on runs: one limits_text when every case used the same, else
/// "label: limits; …".
std::string limits_used(const Reproduction& r);
/// The row of (case, limits, index); asserts that it exists (rows come from the same cases).
const ComparisonRow& find_row(const Reproduction& r, const std::string& id, const std::string& lim,
                              const std::string& idx);
/// The §4.4 claims, one line each ("- " in Markdown, indented otherwise).
std::string claims_lines(const Reproduction& r, bool markdown);

}  // namespace auvdx::studies::reproduce_detail
