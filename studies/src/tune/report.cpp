// report.html of `auvdx tune` (the one page writer, HtmlPage) and its figures: cost history,
// plan view and ‖e_L‖ of the first case before and after, rendered by gnuplot into the
// staging area. Data columns are found by name in the files' headers.
#include <filesystem>
#include <iostream>

#include "auvdx/core/text.hpp"
#include "auvdx/studies/figures.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/output.hpp"
#include "auvdx/studies/tune/tune.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

namespace {

struct Figure {
  std::string stem, caption, body;
  int width, height;
};

std::string col(const std::vector<std::string>& header, const std::string& name) {
  return std::to_string(column_number(header, name));
}

std::vector<Figure> figure_specs(const tuning::SearchSpace& sp) {
  std::vector<std::string> hist{"evaluation", "cost", "best_cost"};
  for (const auto& p : sp.free) hist.push_back(p.name);
  const std::vector<std::string>& ts = timeseries_columns();
  const std::string t = col(ts, "t_s"), x = col(ts, "x_m"), y = col(ts, "y_m");
  const std::string el = "(sqrt($" + col(ts, "x_e_m") + "**2+$" + col(ts, "y_e_m") + "**2+$" +
                         col(ts, "z_e_m") + "**2))";
  return {
      {"cost-history", "Cost of every evaluation and the best so far (log scale)",
       "set title 'cost history'\nset xlabel 'evaluation'\nset ylabel 'cost'\nset logscale y\n"
       "plot 'history.csv' using " +
           col(hist, "evaluation") + ":" + col(hist, "cost") +
           " with points pt 7 ps 0.4 title 'cost', '' using " + col(hist, "evaluation") + ":" +
           col(hist, "best_cost") + " with lines lw 2 title 'best so far'\n",
       800, 450},
      {"plan-before-after", "Plan view x–y of the first scenario before and after tuning, m",
       "set title 'plan view (first scenario)'\nset xlabel 'x (m)'\nset ylabel 'y (m)'\n"
       "set key outside bottom center horizontal\n"
       "plot 'timeseries-before.csv' using " +
           col(ts, "x_d_m") + ":" + col(ts, "y_d_m") +
           " with lines lw 4 lc 'gray70' title 'desired', '' using " + x + ":" + y +
           " with lines lw 1.5 lc 'red' title 'before', 'timeseries-after.csv' using " + x + ":" +
           y + " with lines lw 1.5 lc 'blue' title 'after'\n",
       700, 600},
      {"errors-before-after", "Linear error ‖e_L‖ of the first scenario before and after, m",
       "set title '‖e_L‖ (first scenario)'\nset xlabel 't (s)'\nset ylabel '‖e_L‖ (m)'\n"
       "plot 'timeseries-before.csv' using " +
           t + ":" + el + " with lines lc 'red' title 'before', 'timeseries-after.csv' using " + t +
           ":" + el + " with lines lc 'blue' title 'after'\n",
       800, 400},
  };
}

/// Renders the figures next to the staged data files (one gnuplot process); returns them, or
/// none with `note` filled without gnuplot. Throws (render_figure_batch) when a figure cannot
/// be rendered.
std::vector<Figure> stage_figures(OutputSet& set, const tuning::SearchSpace& sp,
                                  std::string& note) {
  if (!gnuplot_available()) {
    note = "gnuplot not found: figures skipped (the CSV files hold the data).";
    return {};
  }
  const std::string dir = fs::path(set.staged_path("history.csv")).parent_path().string();
  const std::string common = "set datafile separator ','\nset key autotitle columnhead\n";
  const std::vector<Figure> figs = figure_specs(sp);
  std::vector<FigureJob> jobs;
  for (const Figure& f : figs) {
    set.staged_path(f.stem + ".svg");  // refuses a foreign file of that name in DIR
    jobs.push_back({f.stem, common + f.body, f.width, f.height});
  }
  render_figure_batch(jobs, dir);
  for (const Figure& f : figs) {
    set.add_existing(f.stem + ".svg");
    set.add_existing(f.stem + ".png");
  }
  return figs;
}

std::string json_number(const nlohmann::json& j) {
  return j.is_number() ? fmt_num(j.get<double>()) : "—";
}

HtmlPage::Table parameter_table(const tuning::SearchSpace& sp, const tuning::TuneResult& r) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"parameter", "start", "tuned", "bounds"};
  for (std::size_t i = 0; i < sp.free.size(); ++i) {
    const tuning::ParamSpec& p = sp.free[i];
    std::string bounds = "[";
    bounds += fmt_num(p.lo) + ", " + fmt_num(p.hi) + "] " + (p.log ? "log" : "linear");
    t.rows.push_back({p.name, fmt_num(r.start_params[i]), fmt_num(r.final_params[i]), bounds});
  }
  return t;
}

HtmlPage::Table case_table(const nlohmann::json& summary) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"scenario",  "cost before",          "cost after", "RMS e_L before [m]",
              "after [m]", "RMS e_A before [rad]", "after [rad]"};
  for (const auto& c : summary["cases"]) {
    const auto& b = c["before"];
    const auto& a = c["after"];
    t.rows.push_back({c["scenario"].get<std::string>(),
                      json_number(b["cost"]) + " (" + b["status"].get<std::string>() + ")",
                      json_number(a["cost"]) + " (" + a["status"].get<std::string>() + ")",
                      json_number(b["indices"]["RMS_e_L"]), json_number(a["indices"]["RMS_e_L"]),
                      json_number(b["indices"]["RMS_e_A"]), json_number(a["indices"]["RMS_e_A"])});
  }
  return t;
}

std::string limits_sentence(const RunSpec& c) {
  const std::array<double, 3> l = c.vehicle().actuator_limits();
  if (!c.vehicle().limits_enforced()) return "Actuator limits off (--no-limits).";
  return "Actuator limits of " + c.vehicle().name() + ": |τ_u| ≤ " + fmt_num(l[0]) +
         " N, |τ_q| ≤ " + fmt_num(l[1]) + " N·m, |τ_r| ≤ " + fmt_num(l[2]) + " N·m.";
}

}  // namespace

void stage_tune_report(OutputSet& set, const TuneInputs& in, const TuneOutcome& out,
                       const nlohmann::json& summary) {
  const tuning::SearchSpace& sp = *in.space;
  const tuning::TuneResult& r = out.result;
  std::string note;
  const std::vector<Figure> figs = stage_figures(set, sp, note);
  HtmlPage page("auvdx tune — " + r.method.spelling());
  page.heading(1, "auvdx tune — " + r.method.spelling());
  page.paragraph("cost " + fmt_num(r.start_cost) + " → " + fmt_num(r.final_cost) + " in " +
                 std::to_string(r.evaluations) + " evaluations, " + fmt_num(r.wall_s) + " s; " +
                 r.termination + ". Space: " + sp.file + " (" + sp.aggregate_spelling() +
                 (sp.draws ? " over " + std::to_string(sp.draws->count) + " draws of " +
                                 sp.draws->spec.file +
                                 " × the scenarios; the cases below are "
                                 "the nominal runs). "
                           : " over the scenarios). ") +
                 limits_sentence(in.cases.front()));
  page.table(parameter_table(sp, r));
  page.heading(2, "Cases");
  page.table(case_table(summary));
  for (const Figure& f : figs) page.figure(f.stem + ".png", f.caption);
  if (!note.empty()) page.paragraph(note);
  page.paragraph(
      "Files: gains.yaml, history.csv, summary.json, timeseries-before.csv, "
      "timeseries-after.csv.");
  if (out.mc) {
    page.heading(2, "Monte Carlo of the tuned gains");
    page.paragraph_html("The tuned and the start gains under " +
                        std::to_string(in.montecarlo.samples) +
                        " fresh draws of the uncertainty file (seed of the tuning draws + 1): "
                        "<a href=\"montecarlo/report.html\">montecarlo/report.html</a>.");
  }
  set.write("report.html", page.str());
  if (!note.empty()) std::cerr << "auvdx tune: " << note << "\n";
}

}  // namespace auvdx::studies
