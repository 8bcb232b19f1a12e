// report.html of `auvdx reproduce`, built with the one page writer (HtmlPage): the table
// beside the paper, the §4.4 claims, a verdict per case and the figures that were rendered.
#include "auvdx/core/text.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/output.hpp"
#include "detail.hpp"

namespace auvdx::studies {

using namespace reproduce_detail;

namespace {

void intro(const Reproduction& r, HtmlPage& page) {
  page.heading(1, "Table 2 of Herman (2024) reproduced by auvdx");
  page.paragraph("Source of the paper's values: " + r.paper.source + " (" + r.paper.file +
                 "). Every case was run as the paper states it, with the actuator limits on (" +
                 limits_used(r) +
                 "), and with the limits off. Every verdict on this page is computed from the "
                 "numbers.");
  if (!r.reading.empty()) {
    page.paragraph_html("<b>Reading changed from the bundled scenarios:</b> " +
                        html_escape(r.reading) + ".");
  }
  page.paragraph_html("<b>Rules.</b> " + html_escape(r.rules.describe()));
}

void comparison_table(const Reproduction& r, HtmlPage& page) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header.push_back("index");
  for (const CaseResult& c : r.cases) {
    t.header.insert(t.header.end(), {c.label + ": paper", "limits on", "limits off", "on / paper"});
  }
  for (const std::string& k : table2_index_names()) {
    std::vector<std::string> row{table2_index_label(k)}, cls{""};
    for (const CaseResult& c : r.cases) {
      const ComparisonRow& on = find_row(r, c.id, "on", k);
      const ComparisonRow& off = find_row(r, c.id, "off", k);
      row.insert(row.end(),
                 {fmt_num(on.paper), fmt_num(on.auvdx), fmt_num(off.auvdx), fmt_ratio(on.ratio)});
      const double tol = r.rules.tolerance;
      cls.insert(cls.end(), {"", differs(on.paper, on.auvdx, tol) ? "dev" : "",
                             differs(off.paper, off.auvdx, tol) ? "dev" : "", ""});
    }
    t.rows.push_back(std::move(row));
    t.cell_class.push_back(std::move(cls));
  }
  page.heading(2, "Table 2");
  page.table(t);
  page.paragraph("Shaded: differs from the paper by more than " + fmt_pct(r.rules.tolerance) + ".");
}

void claims(const Reproduction& r, HtmlPage& page) {
  std::vector<std::string> items;
  for (const Claim& c : r.claims) {
    items.push_back(c.text + ": " + (c.holds ? "holds" : "does not hold") + " (QV " +
                    fmt_num(c.qv) + " m vs CL " + fmt_num(c.cl) + " m; in the paper it " +
                    (c.holds_in_paper ? "holds" : "does not hold") + ")");
  }
  page.heading(2, "The paper's QV vs CL claims (§4.4)");
  page.list(items);
}

void saturation_table(const CaseVerdict& v, HtmlPage& page) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"seconds saturated", "τ_u", "τ_q", "τ_r"};
  for (int on = 1; on >= 0; --on) {
    const auto& s = on ? v.saturated_on_s : v.saturated_off_s;
    t.rows.push_back({on ? "limits on" : "limits off (would saturate)", fmt_num(s[0]),
                      fmt_num(s[1]), fmt_num(s[2])});
  }
  page.table(t);
}

void verdict(const Reproduction& r, const CaseVerdict& v, const std::string& figure_dir,
             HtmlPage& page) {
  page.heading(3, v.label);
  std::string status = "Status: limits on <b>" + html_escape(v.status_on) + "</b>, limits off <b>" +
                       html_escape(v.status_off) + "</b>. ";
  if (v.lost_with_limits) {
    status += "<span class=\"lost\">Trajectory lost with limits on";
    if (v.lost_at_s) status += " at t = " + html_escape(fmt_num(*v.lost_at_s)) + " s";
    status += "</span> (" + html_escape(v.lost_because) + "). ";
  } else {
    status += "<span class=\"ok\">Trajectory kept with limits on.</span> ";
  }
  if (v.within_tolerance) status += "<span class=\"ok\">All indices within tolerance.</span>";
  page.paragraph_html(status);
  page.paragraph(v.text);
  saturation_table(v, page);
  if (!v.deviations_on.empty()) {
    std::vector<std::string> names;
    for (const Deviation& d : v.deviations_on) {
      names.push_back(table2_index_label(d.index) + " (" + fmt_num(d.auvdx) + " vs " +
                      fmt_num(d.paper) + ")");
    }
    page.paragraph("Indices differing from the paper by more than " + fmt_pct(r.rules.tolerance) +
                   " (limits on): " + join(names) + ".");
  }
  const auto it = r.figures.find(v.id);
  if (it == r.figures.end()) return;
  for (const FigureFile& f : it->second) {
    page.figure(figure_dir + "/" + v.id + "/" + f.stem + ".png",
                f.caption + " — solid: limits on, dashed: limits off.");
  }
}

}  // namespace

std::string report_html(const Reproduction& r, const std::string& figure_dir) {
  HtmlPage page("auvdx reproduce: Table 2 of Herman (2024)");
  intro(r, page);
  comparison_table(r, page);
  claims(r, page);
  page.heading(2, "Verdict per case");
  if (!r.figures_note.empty())
    page.paragraph_html("<i>Figures: " + html_escape(r.figures_note) + "</i>");
  for (const CaseVerdict& v : r.verdicts) verdict(r, v, figure_dir, page);
  return page.str();
}

}  // namespace auvdx::studies
