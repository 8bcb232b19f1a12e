// The tables of `auvdx reproduce`: table2.csv, table2.md and the table printed on stdout.
#include <cmath>
#include <iomanip>
#include <sstream>

#include "auvdx/studies/output.hpp"
#include "detail.hpp"

namespace auvdx::studies {

using namespace reproduce_detail;

std::string table2_csv(const std::vector<ComparisonRow>& rows) {
  std::ostringstream os;
  os << std::setprecision(10);
  os << "case,limits,index,paper,auvdx,ratio\n";
  for (const ComparisonRow& r : rows) {
    os << r.case_id << ',' << r.limits << ',' << r.index << ',' << r.paper << ',';
    if (std::isfinite(r.auvdx)) os << r.auvdx;
    os << ',';
    if (std::isfinite(r.ratio)) os << r.ratio;
    os << '\n';
  }
  return os.str();
}

namespace {

std::string pad(const std::string& s, std::size_t w, bool left = false) {
  // Width in code points (the labels contain Greek letters and ‖).
  std::size_t cps = 0;
  for (unsigned char ch : s) cps += (ch & 0xC0) != 0x80;
  if (cps >= w) return s;
  const std::string sp(w - cps, ' ');
  return left ? s + sp : sp + s;
}

void text_header(const Reproduction& r, std::ostream& os, std::size_t lab, std::size_t w) {
  os << pad("", lab, true);
  for (const CaseResult& c : r.cases) os << " | " << pad(c.label, 4 * w, true);
  os << "\n" << pad("index", lab, true);
  for (std::size_t i = 0; i < r.cases.size(); ++i) {
    os << " | " << pad("paper", w) << pad("on", w) << pad("off", w) << pad("on/pap", w);
  }
  os << "\n";
}

}  // namespace

std::string table2_text(const Reproduction& r) {
  std::ostringstream os;
  constexpr std::size_t kLab = 17, kW = 9;
  if (!r.reading.empty()) os << "reading changed from the bundled scenarios: " << r.reading << "\n";
  text_header(r, os, kLab, kW);
  for (const std::string& k : table2_index_names()) {
    os << pad(table2_index_label(k), kLab, true);
    for (const CaseResult& c : r.cases) {
      const ComparisonRow& on = find_row(r, c.id, "on", k);
      const ComparisonRow& off = find_row(r, c.id, "off", k);
      const bool d = differs(on.paper, on.auvdx, r.rules.tolerance);
      os << " | " << pad(fmt_num(on.paper), kW) << pad(fmt_num(on.auvdx), kW)
         << pad(fmt_num(off.auvdx), kW) << pad(fmt_ratio(on.ratio) + (d ? "*" : " "), kW);
    }
    os << "\n";
  }
  os << "(* = limits-on value differs from the paper by more than " << fmt_pct(r.rules.tolerance)
     << ")\n";
  for (const CaseVerdict& v : r.verdicts) {
    os << "  " << v.label << ": limits on " << v.status_on << ", off " << v.status_off;
    if (v.lost_with_limits) {
      os << "; trajectory LOST with limits on";
      if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
    }
    os << "\n";
  }
  os << claims_lines(r, false);
  return os.str();
}

namespace {

void markdown_table(const Reproduction& r, std::ostream& os) {
  os << "| index |";
  for (const CaseResult& c : r.cases) os << " " << c.label << " paper | on | off |";
  os << "\n|---|";
  for (std::size_t i = 0; i < r.cases.size(); ++i) os << "---:|---:|---:|";
  os << "\n";
  for (const std::string& k : table2_index_names()) {
    os << "| " << table2_index_label(k) << " |";
    for (const CaseResult& c : r.cases) {
      os << " " << fmt_num(find_row(r, c.id, "on", k).paper) << " |";
      for (const char* lim : {"on", "off"}) {
        const ComparisonRow& row = find_row(r, c.id, lim, k);
        const bool d = differs(row.paper, row.auvdx, r.rules.tolerance);
        const std::string cell = fmt_num(row.auvdx) + " (" + fmt_ratio(row.ratio) + ")";
        os << " " << (d ? "**" + cell + "**" : cell) << " |";
      }
    }
    os << "\n";
  }
}

}  // namespace

std::string table2_markdown(const Reproduction& r) {
  std::ostringstream os;
  os << "Table 2 of Herman (2024) beside auvdx: for each case the paper's value, auvdx with the "
        "actuator limits on (as in the paper; "
     << limits_used(r)
     << ") and off; in parentheses auvdx/paper. **Bold**: differs from the paper by more than "
     << fmt_pct(r.rules.tolerance) << ".\n\n";
  if (!r.reading.empty())
    os << "**Reading changed from the bundled scenarios:** " << r.reading << ".\n\n";
  markdown_table(r, os);
  os << "\n";
  for (const CaseVerdict& v : r.verdicts) {
    os << "- **" << v.label << "**: limits on " << v.status_on << ", off " << v.status_off;
    if (v.lost_with_limits) {
      os << "; trajectory lost with limits on";
      if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
    }
    os << "; saturated (limits on) τ_u " << fmt_num(v.saturated_on_s[0]) << " s, τ_q "
       << fmt_num(v.saturated_on_s[1]) << " s, τ_r " << fmt_num(v.saturated_on_s[2]) << " s\n";
  }
  os << claims_lines(r, true);
  os << "\n" << r.rules.describe() << "\n";
  return os.str();
}

}  // namespace auvdx::studies
