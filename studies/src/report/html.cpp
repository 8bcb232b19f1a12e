// The report page (built with the one page writer, HtmlPage) and how it is written: figures
// rendered in a staging directory beside the page, moved into place, the page last.
#include "auvdx/studies/html.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/output_set.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using namespace report_detail;

namespace {

constexpr const char* kTitle = "auvdx coupling-sensitivity report";

HtmlPage::Table grid_table(const SweepTable& t) {
  HtmlPage::Table tab;
  tab.header = {"parameter", "values"};
  for (std::size_t k = 0; k < t.axis_names.size(); ++k) {
    const auto& v = t.axis_values[k];
    const std::string name =
        t.axis_names[k] + (t.axis_units[k].empty() ? "" : " [" + t.axis_units[k] + "]");
    tab.rows.push_back({name, v.size() == 1 ? fmt_num(v[0])
                                            : std::to_string(v.size()) + " values from " +
                                                  fmt_num(v.front()) + " to " + fmt_num(v.back())});
  }
  return tab;
}

/// Link prefix from the page's directory to the sweep's ("" when they are the same).
std::string data_prefix(const SweepTable& t, const fs::path& html_dir) {
  std::error_code ec;
  const std::string rel = fs::relative(fs::path(t.dir), html_dir, ec).string();
  return ec || rel.empty() || rel == "." ? "" : rel + "/";
}

/// The derivative maps beside the heat maps (an empty `dir`: none).
struct DerivativeSection {
  std::string dir;
  std::vector<DerivativeMap> maps;
  std::string notes;
};

void derivative_section(HtmlPage& pg, const DerivativeSection& d, bool plots) {
  if (d.dir.empty()) return;
  pg.heading(2, "Exact derivative maps");
  pg.paragraph_html(
      "From <code>" + html_escape(d.dir) +
      "</code> (<code>auvdx sensitivity --method local --grid</code>): at each CG grid point "
      "the closed loop was run once in forward-mode automatic differentiation, so ∂index/∂x_g "
      "and ∂index/∂z_g are exact, not differences between neighbouring cells. Where a "
      "derivative is large the heat map above changes fast; its sign says which way to move "
      "the CG to lower the index.");
  if (!plots) pg.paragraph("No figures: gnuplot was not found on PATH (install gnuplot-nox).");
  if (!d.notes.empty()) pg.paragraph(d.notes);
  for (const DerivativeMap& m : d.maps) {
    pg.figure(m.stem + ".svg", m.caption);
    pg.paragraph_html("<a href=\"" + html_escape(m.stem) + ".png\">" + html_escape(m.stem) +
                      ".png</a>");
  }
}

std::string page(const SweepTable& t, const std::string& index, const Requirements& req,
                 const std::vector<ReportFigure>& figs, bool plots, const fs::path& html_dir,
                 const DerivativeSection& deriv) {
  HtmlPage pg(kTitle);
  pg.heading(1, "Coupling-sensitivity report");
  pg.paragraph_html(
      "Sweep in <code>" + html_escape(t.dir) + "</code>, index <b>" + html_escape(index) + "</b>" +
      (req.empty() ? std::string() : ", envelope: status ok and " + html_escape(req.sentence())) +
      ".");
  pg.paragraph(limits_sentence(t.limits));
  if (!t.answer.empty() || !t.warnings.empty()) {
    std::vector<std::string> items = t.answer;
    for (const std::string& w : t.warnings) items.push_back("Warning: " + w);
    pg.heading(2, "Answer")
        .paragraph("From the sweep, for its requirements (" + t.requirements.text() +
                   "); the intervals along x_g are in envelope-intervals.csv.")
        .list(items);
  }
  pg.heading(2, "Summary").list(summary_sentences(t, index, req));
  pg.heading(2, "Grid").table(grid_table(t));
  if (!req.empty()) {
    pg.paragraph(
        "How to read the envelope: a grid point belongs to a controller's envelope "
        "when its run ended normally (no divergence) and " +
        req.sentence() +
        ". The boundary line separates envelope cells from neighbouring cells outside "
        "it; the edge of the swept region is not a boundary. A CG offset inside the "
        "envelope is one where that controller, with these gains and these actuator "
        "limits, meets the requirement.");
  }
  pg.heading(2, "Figures");
  if (!plots) pg.paragraph("No figures: gnuplot was not found on PATH (install gnuplot-nox).");
  if (plots && figs.empty()) pg.paragraph("No figures (a single grid point, or none rendered).");
  for (const ReportFigure& f : figs) {
    pg.figure(f.stem + ".svg", f.caption);
    pg.paragraph_html("<a href=\"" + html_escape(f.stem) + ".png\">" + html_escape(f.stem) +
                      ".png</a>");
  }
  derivative_section(pg, deriv, plots);
  const std::string pre = html_escape(data_prefix(t, html_dir));
  pg.paragraph_html("Data: <a href=\"" + pre + "sweep.csv\">sweep.csv</a>, <a href=\"" + pre +
                    "summary.json\">summary.json</a>.");
  return pg.str();
}

}  // namespace

void check_report_target(const std::string& path, const std::string& flag) {
  // The page is an output set of its own named after the file: a plain name, never one of
  // the hidden names (.staging-*, .auvdx.lock, …) the output sets keep beside their files.
  const std::string name = fs::path(path).filename().string();
  if (name.empty() || name.front() == '.') {
    throw InputError(flag, "out",
                     "'" + path + "' " +
                         (name.empty() ? "names a directory, not a file"
                                       : "is a file name starting with '.' (those are kept "
                                         "for auvdx's staging and lock files)") +
                         "; allowed: an HTML file whose name does not start with '.', e.g. "
                         "report.html");
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(path, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_regular_file(st)) {
    throw InputError(flag, "out",
                     "'" + path +
                         "' is not a regular file (a device, FIFO, directory or "
                         "symbolic link); allowed: a new file or a report auvdx wrote");
  }
  std::ifstream in(path, std::ios::binary);
  std::string head(65536, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  const std::string title = std::string("<title>") + kTitle + "</title>";
  if (head.rfind("<!DOCTYPE html>", 0) != 0 || head.find(title) == std::string::npos) {
    throw InputError(flag, "out",
                     "'" + path +
                         "' exists and is not a coupling-sensitivity report auvdx "
                         "wrote; allowed: a new file or such a report (choose another --out)");
  }
}

std::string report_index(const SweepTable& t, const ReportOptions& opt) {
  const Requirements& req = report_requirements(t, opt);
  const std::string index =
      !opt.index.empty() || req.empty() ? opt.index : index_info(req.all.front().index).name;
  t.column(index);
  return index;
}

const Requirements& report_requirements(const SweepTable& t, const ReportOptions& opt) {
  return opt.requirements ? *opt.requirements : t.requirements;
}

std::string write_report(const SweepTable& t, const ReportOptions& opt) {
  const std::string index = report_index(t, opt);
  const Requirements& req = report_requirements(t, opt);
  DerivativeSection deriv;
  std::optional<SweepTable> dgrid;
  if (!opt.derivatives_dir.empty()) {
    dgrid = read_derivative_grid(opt.derivatives_dir);
    check_derivatives_match(t, *dgrid, "--derivatives");
    deriv.dir = opt.derivatives_dir;
  }
  const std::string html_path = opt.out_html.empty() ? t.dir + "/report.html" : opt.out_html;
  check_report_target(html_path, opt.out_html.empty() ? "DIR" : "--out");
  const fs::path html_dir =
      fs::path(html_path).has_parent_path() ? fs::path(html_path).parent_path() : fs::path(".");
  const std::string page_name = fs::path(html_path).filename().string();
  // The page and its figures are one output set of their own (named after the page), beside
  // the sweep's set: they appear together or not at all, under the directory's lock.
  OutputSet set(html_dir.string(), "auvdx report", {}, page_name, opt.replace);
  std::error_code ec;
  const bool old_report = fs::is_regular_file(html_path, ec);  // check_report_target passed
  std::vector<ReportFigure> figs;
  std::string notes;
  const bool plots = gnuplot_available();
  if (plots) {
    figs = render_figures(t, index, req, set.staging_dir(), &notes);
    if (!notes.empty()) std::cerr << "auvdx report: " << notes << "\n";
    if (dgrid)
      deriv.maps = render_derivative_maps(*dgrid, set.staging_dir(), "dmap-", &deriv.notes);
  } else {
    std::cerr << "auvdx report: gnuplot not found on PATH (install gnuplot-nox); writing the "
                 "report without figures\n";
  }
  for (const ReportFigure& f : figs) {
    for (const char* ext : {".svg", ".png"}) {
      if (old_report) set.adopt(f.stem + ext);
      set.staged_path(f.stem + ext);  // refuses a file of another kind in the way
      set.add_existing(f.stem + ext);
    }
  }
  for (const DerivativeMap& m : deriv.maps) {
    for (const char* ext : {".svg", ".png"}) {
      if (old_report) set.adopt(m.stem + ext);
      set.staged_path(m.stem + ext);
      set.add_existing(m.stem + ext);
    }
  }
  if (old_report) set.adopt(page_name);
  set.write(page_name, page(t, index, req, figs, plots, html_dir, deriv));
  set.commit();
  return html_path;
}

}  // namespace auvdx::studies
