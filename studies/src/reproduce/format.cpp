// Formatting shared by the verdicts, the tables and the report of `auvdx reproduce`.
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/output.hpp"
#include "detail.hpp"

namespace auvdx::studies::reproduce_detail {

double index_of(const RunSummary& s, const std::string& k) {
  const auto it = s.indices.find(k);
  return it == s.indices.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
}

double ratio_of(double auvdx, double paper) {
  return paper == 0 ? std::numeric_limits<double>::quiet_NaN() : auvdx / paper;
}

std::string fmt_ratio(double r) {
  if (!std::isfinite(r)) return "—";
  std::ostringstream os;
  os << std::fixed << std::setprecision(std::abs(r) >= 100 ? 0 : 2) << r;
  return os.str();
}

std::string fmt_pct(double tol) {
  std::ostringstream os;
  os << tol * 100 << " %";
  return os.str();
}

std::string status_text(const RunSummary& s) {
  if (!s.diverged) return "ok";
  std::ostringstream os;
  os << "diverged at " << fmt_num(s.diverged_at_s) << " s (" << s.reason << ")";
  return os.str();
}

std::string limits_text(const std::array<double, 3>& l) {
  return "|τ_u| ≤ " + fmt_value(l[0]) + " N, |τ_q| ≤ " + fmt_value(l[1]) + " N·m, |τ_r| ≤ " +
         fmt_value(l[2]) + " N·m";
}

std::string limits_used(const Reproduction& r) {
  if (r.cases.empty()) return "";
  const std::array<double, 3>& first = r.cases.front().limits;
  bool same = true;
  for (const CaseResult& c : r.cases) same = same && c.limits == first;
  if (same) return limits_text(first);
  std::string s;
  for (const CaseResult& c : r.cases)
    s += (s.empty() ? "" : "; ") + c.label + ": " + limits_text(c.limits);
  return s;
}

const ComparisonRow& find_row(const Reproduction& r, const std::string& id, const std::string& lim,
                              const std::string& idx) {
  for (const ComparisonRow& row : r.rows) {
    if (row.case_id == id && row.limits == lim && row.index == idx) return row;
  }
  AUVDX_ASSERT(false, "every case has a comparison row per limit setting and index");
  return r.rows.front();
}

std::string claims_lines(const Reproduction& r, bool markdown) {
  std::ostringstream os;
  for (const Claim& c : r.claims) {
    os << (markdown ? "- " : "  ") << c.text << ": " << (c.holds ? "holds" : "does NOT hold")
       << " (QV " << fmt_num(c.qv) << " vs CL " << fmt_num(c.cl)
       << " m; paper: " << (c.holds_in_paper ? "holds" : "does not hold") << ")\n";
  }
  return os.str();
}

}  // namespace auvdx::studies::reproduce_detail
