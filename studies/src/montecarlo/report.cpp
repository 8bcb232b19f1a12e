// The Monte Carlo output set: samples.csv, summary.json, report.html (HtmlPage) and its
// figures (gnuplot, one process): ECDF and histogram of each key index per case, each key
// index against its most influential parameters, and the estimates as N grows. The figure
// data are inline gnuplot datablocks of the runs with status ok.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/figures.hpp"
#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/html.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using tuning::Estimate;

namespace {

using namespace montecarlo_detail;

constexpr const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e"};

const char* colour(std::size_t c) {
  return kColours[c % (sizeof(kColours) / sizeof(kColours[0]))];
}

std::size_t index_pos(const std::string& name) {
  return index_position(resolve_index(name));
}

/// A number of the figures' data (NaN, which gnuplot skips, for a non-finite one).
std::string num(double x) {
  if (!std::isfinite(x)) return "NaN";
  std::ostringstream os;
  os.precision(17);
  os << x;
  return os.str();
}

/// Everything the figures and tables draw from.
struct ReportData {
  const MonteCarloInputs& in;
  const MonteCarloSettings& s;
  const MonteCarloResult& r;
  const MonteCarloSummary& sum;
  std::vector<std::vector<std::vector<double>>> values;  ///< [case][sample][parameter]

  const RunOutcome& row(std::size_t sample, std::size_t c) const {
    return *r.rows[montecarlo_point(sample, c, in.cases.size())];
  }
  /// "$c<case>_<tag> << EOD … EOD" with one line per ok run of case c: the columns `cols`
  /// (−1 − j: parameter j, otherwise an index position).
  std::string datablock(std::size_t c, const std::string& tag,
                        const std::vector<long>& cols) const {
    std::string out = "$c" + std::to_string(c) + "_" + tag + " << EOD\n";
    for (std::size_t k = 0; k < r.unit.rows(); ++k) {
      const RunOutcome& rr = row(k, c);
      if (rr.status != RunStatus::kOk) continue;
      for (std::size_t i = 0; i < cols.size(); ++i) {
        if (i > 0) out += ' ';
        const long col = cols[i];
        out += num(col < 0 ? values[c][k][static_cast<std::size_t>(-1 - col)]
                           : rr.indices[static_cast<std::size_t>(col)]);
      }
      out += '\n';
    }
    return out + "EOD\n";
  }
  /// Cases with at least one ok run (the others have nothing to draw).
  std::vector<std::size_t> drawable() const {
    std::vector<std::size_t> out;
    for (std::size_t c = 0; c < sum.cases.size(); ++c)
      if (sum.cases[c].ok > 0) out.push_back(c);
    return out;
  }
};

struct Figure {
  FigureJob job;
  std::string caption;
};

const char* kCommon = "set termoption noenhanced\nset grid\nset key top left\n";

Figure ecdf_figure(const ReportData& d, const std::string& index) {
  const long pos = static_cast<long>(index_pos(index));
  std::string body = kCommon;
  std::string plot;
  for (std::size_t c : d.drawable()) {
    body += d.datablock(c, "x", {pos});
    if (!plot.empty()) plot += ", ";
    plot += "$c" + std::to_string(c) + "_x using 1:(1) smooth cnormal with steps lw 2 lc rgb '" +
            colour(c) + "' title " + gp_quote(d.in.cases[c].label);
  }
  body += "set title " + gp_quote("ECDF of " + index + " (runs with status ok)") + "\nset xlabel " +
          gp_quote(index) + "\nset ylabel 'fraction of runs <= x'\nset yrange [0:1]\nplot " + plot +
          "\n";
  return {{"figures/ecdf-" + index, body, 800, 500},
          "Empirical distribution function of " + index +
              " per case over the runs that did "
              "not diverge."};
}

Figure histogram_figure(const ReportData& d, const std::string& index) {
  const std::size_t pos = index_pos(index);
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t c : d.drawable())
    for (std::size_t k = 0; k < d.r.unit.rows(); ++k)
      if (d.row(k, c).status == RunStatus::kOk && std::isfinite(d.row(k, c).indices[pos])) {
        lo = std::min(lo, d.row(k, c).indices[pos]);
        hi = std::max(hi, d.row(k, c).indices[pos]);
      }
  if (!std::isfinite(lo)) lo = hi = 0;  // no finite value: an empty range around 0
  if (!(hi > lo)) {                     // one value: a bin around it
    const double w = std::max(1e-12, 1e-6 * std::abs(lo));
    lo -= w;
    hi += w;
  }
  std::string body = kCommon;
  body += "set style fill transparent solid 0.45 noborder\n";
  std::string plot;
  for (std::size_t c : d.drawable()) {
    body += d.datablock(c, "x", {static_cast<long>(pos)});
    if (!plot.empty()) plot += ", ";
    plot += "$c" + std::to_string(c) + "_x using 1:(1) bins=30 binrange [" + num(lo) + ":" +
            num(hi) + "] with boxes lc rgb '" + colour(c) + "' title " +
            gp_quote(d.in.cases[c].label);
  }
  body += "set title " + gp_quote("Histogram of " + index + " (30 bins)") + "\nset xlabel " +
          gp_quote(index) + "\nset ylabel 'runs'\nset key top right\nplot " + plot + "\n";
  return {{"figures/hist-" + index, body, 800, 500},
          "Histogram of " + index + " per case (30 equal bins over the range of all cases)."};
}

/// The parameters drawn against an index: the most influential of each case, first case first,
/// at most three in all.
std::vector<std::size_t> influential(const ReportData& d, std::size_t pos) {
  std::vector<std::size_t> out;
  for (const CaseSummary& c : d.sum.cases)
    for (std::size_t j : most_influential(c, pos, 3))
      if (out.size() < 3 && std::find(out.begin(), out.end(), j) == out.end()) out.push_back(j);
  return out;
}

std::optional<Figure> influence_figure(const ReportData& d, const std::string& index) {
  const std::size_t pos = index_pos(index);
  const std::vector<std::size_t> params = influential(d, pos);
  if (params.empty()) return std::nullopt;
  std::string body = kCommon;
  body += "set multiplot layout 1," + std::to_string(params.size()) + " title " +
          gp_quote(index + " against its most influential parameters (Spearman rho)") + "\n";
  for (std::size_t j : params) {
    std::string plot;
    std::vector<std::string> rhos;
    for (std::size_t c : d.drawable()) {
      const std::string tag = "p" + std::to_string(j);
      body += d.datablock(c, tag, {-1 - static_cast<long>(j), static_cast<long>(pos)});
      if (!plot.empty()) plot += ", ";
      plot += "$c" + std::to_string(c) + "_" + tag +
              " using 1:2 with points pt 7 ps 0.35 lc rgb '" + colour(c) + "' title " +
              gp_quote(d.in.cases[c].label);
      rhos.push_back(d.in.cases[c].label + " " +
                     fmt_num(d.sum.cases[c].indices[pos].rank_correlation[j], 2));
    }
    const Parameter& p = d.in.uncertainty.binding[j];
    body += "set title " + gp_quote("rho: " + join(rhos)) + "\nset xlabel " +
            gp_quote(p.name + (p.unit.empty() ? "" : " [" + p.unit + "]")) + "\nset ylabel " +
            gp_quote(index) + "\nplot " + plot + "\n";
  }
  body += "unset multiplot\n";
  return Figure{
      {"figures/influence-" + index, body, 400 * static_cast<int>(params.size()) + 100, 450},
      index +
          " of every run with status ok against the parameters with the largest "
          "|Spearman rank correlation|."};
}

/// The estimate of every case at the prefixes n = 2, 4, …, N, with interval bars; none (and
/// a sentence in `notes`) when no case has an estimate to draw (e.g. no run with status ok).
std::optional<Figure> settling_figure(
    const ReportData& d, const std::string& stem, const std::string& what,
    const std::function<Estimate(const PrefixEstimate&, std::size_t)>& get,
    const std::string& caption, std::vector<std::string>& notes) {
  std::string body = kCommon;
  std::string plot;
  bool any = false;
  for (std::size_t c = 0; c < d.in.cases.size(); ++c) {
    const std::string name = "$s" + std::to_string(c);
    body += name + " << EOD\n";
    for (const PrefixEstimate& p : d.sum.settling) {
      const Estimate e = get(p, c);
      if (!std::isfinite(e.value)) continue;
      any = true;
      body += num(static_cast<double>(p.n)) + " " + num(e.value) + " " + num(e.lo) + " " +
              num(e.hi) + "\n";
    }
    body += "EOD\n";
    if (!plot.empty()) plot += ", ";
    plot += name + " using 1:2:3:4 with yerrorlines lw 1.5 pt 7 ps 0.6 lc rgb '" + colour(c) +
            "' title " + gp_quote(d.in.cases[c].label);
  }
  if (!any) {
    notes.push_back("The figure of " + what +
                    " as N grows is not drawn: no case has an "
                    "estimate (no run with status ok).");
    return std::nullopt;
  }
  body += "set logscale x 2\nset format x '%.0f'\nset title " + gp_quote(what + " as N grows") +
          "\nset xlabel 'draws N'\nset ylabel " + gp_quote(what) + "\nset key top right\nplot " +
          plot + "\n";
  return Figure{{stem, body, 800, 450}, caption};
}

std::vector<Figure> figure_specs(const ReportData& d, std::vector<std::string>& notes) {
  std::vector<Figure> out;
  const std::string lvl = fmt_num(100 * d.s.level, 3) + " %";
  if (auto f = settling_figure(
          d, "figures/settling-failure", "P(failure)",
          [](const PrefixEstimate& p, std::size_t c) { return p.p_failure[c]; },
          "P(failure) of the first N draws with its Wilson " + lvl + " interval.", notes))
    out.push_back(std::move(*f));
  for (std::size_t i = 0; i < 2; ++i) {
    const std::string& k = montecarlo_key_indices()[i];
    if (auto f = settling_figure(
            d, "figures/settling-mean-" + k, "mean " + k,
            [i](const PrefixEstimate& p, std::size_t c) { return p.mean[c][i]; },
            "Mean " + k + " over the runs with status ok among the first N draws, with its " + lvl +
                " interval.",
            notes))
      out.push_back(std::move(*f));
  }
  if (d.drawable().empty()) notes.push_back("No distribution figures: no run with status ok.");
  if (d.drawable().empty()) return out;
  for (const std::string& k : montecarlo_key_indices()) {
    out.push_back(ecdf_figure(d, k));
    out.push_back(histogram_figure(d, k));
    if (auto f = influence_figure(d, k)) out.push_back(std::move(*f));
  }
  return out;
}

/// Renders the figures into the staging area beside the set's files under `dirp`; returns
/// them and fills `note` when gnuplot is missing or a figure has nothing to draw. Throws
/// (render_figure_batch) when a figure cannot be rendered.
std::vector<Figure> stage_figures(OutputSet& set, const std::string& dirp, const ReportData& d,
                                  std::string& note) {
  if (!gnuplot_available()) {
    note = "gnuplot not found: figures skipped (samples.csv holds the data).";
    return {};
  }
  std::vector<std::string> notes;
  const std::vector<Figure> specs = figure_specs(d, notes);
  note = join(notes, " ");
  std::vector<FigureJob> jobs;
  for (const Figure& f : specs) {
    set.staged_path(dirp + f.job.stem + ".svg");  // refuses a foreign file of that name
    set.staged_path(dirp + f.job.stem + ".png");
    jobs.push_back(f.job);
  }
  const std::string dir = fs::path(set.staged_path(dirp + "samples.csv")).parent_path().string();
  render_figure_batch(jobs, dir);
  for (const Figure& f : specs) {
    set.add_existing(dirp + f.job.stem + ".svg");
    set.add_existing(dirp + f.job.stem + ".png");
  }
  return specs;
}

std::string est(const Estimate& e, int digits = 4) {
  if (!std::isfinite(e.value)) return "—";
  return fmt_num(e.value, digits) + " [" + fmt_num(e.lo, digits) + ", " + fmt_num(e.hi, digits) +
         "]";
}

std::string pct_est(const Estimate& e) {
  if (!std::isfinite(e.value)) return "—";
  const auto p = [](double x) { return fmt_num(std::abs(x) < 1e-11 ? 0.0 : 100 * x, 3); };
  return p(e.value) + " % [" + p(e.lo) + ", " + p(e.hi) + "]";
}

HtmlPage::Table failure_table(const ReportData& d) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"case",           "gains",
              "feasible draws", "ok",
              "diverged",       "broke requirement",
              "infeasible",     "P(failure) [interval]"};
  for (std::size_t c = 0; c < d.in.cases.size(); ++c) {
    const CaseSummary& s = d.sum.cases[c];
    const ControllerConfig& cc = d.in.cases[c].nominal.controller();
    t.rows.push_back({s.label, cc.gains.name.empty() ? "—" : cc.gains.name,
                      std::to_string(s.ok + s.diverged), std::to_string(s.ok),
                      std::to_string(s.diverged), std::to_string(s.exceeded),
                      std::to_string(s.infeasible), pct_est(s.p_failure)});
  }
  return t;
}

HtmlPage::Table index_table(const ReportData& d, const std::string& index) {
  const std::size_t pos = index_pos(index);
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"case", "runs ok", "mean", "std", "5 %", "25 %", "median", "75 %", "95 %"};
  for (const CaseSummary& c : d.sum.cases) {
    const IndexSummary& s = c.indices[pos];
    std::vector<std::string> row{c.label, std::to_string(s.n), est(s.mean), est(s.stddev)};
    for (std::size_t q = 0; q < 5; ++q)
      row.push_back(q < s.quantiles.size() ? est(s.quantiles[q]) : "—");
    t.rows.push_back(std::move(row));
  }
  return t;
}

HtmlPage::Table paired_table(const PairedSummary& p) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"index", "paired draws", "mean " + p.a + " − " + p.b, "std of difference",
              "share with " + p.a + " lower"};
  for (const std::string& k : montecarlo_key_indices()) {
    const tuning::PairedComparison& c = p.indices[index_pos(k)];
    t.rows.push_back({k, std::to_string(c.n), est(c.mean_difference), fmt_num(c.stddev_difference),
                      pct_est(c.fraction_a_lower)});
  }
  return t;
}

HtmlPage::Table settling_table(const ReportData& d) {
  HtmlPage::Table t;
  t.numeric = true;
  t.header = {"N"};
  for (const MonteCarloCase& c : d.in.cases) {
    t.header.push_back(c.label + " P(failure)");
    t.header.push_back(c.label + " mean RMS_e_L");
  }
  for (const PrefixEstimate& p : d.sum.settling) {
    std::vector<std::string> row{std::to_string(p.n)};
    for (std::size_t c = 0; c < d.in.cases.size(); ++c) {
      row.push_back(pct_est(p.p_failure[c]));
      row.push_back(est(p.mean[c][0]));
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

HtmlPage::Table parameter_table(const ReportData& d) {
  const tuning::UncertaintySpec& u = d.in.uncertainty;
  const std::size_t pos = index_pos("RMS_e_L");
  HtmlPage::Table t;
  t.numeric = false;
  t.header = {"parameter", "distribution", "relative to nominal"};
  for (const CaseSummary& c : d.sum.cases) t.header.push_back("rho with RMS_e_L, " + c.label);
  for (std::size_t i = 0; i < u.dimension(); ++i) {
    std::vector<std::string> row{u.binding[i].name, u.params[i].dist.describe(),
                                 u.params[i].relative ? "yes" : "no"};
    for (const CaseSummary& c : d.sum.cases) {
      const double rho = c.indices[pos].rank_correlation[i];
      row.push_back(std::isfinite(rho) ? fmt_num(rho, 3) : "—");
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string report_html(const ReportData& d, const std::vector<Figure>& figs,
                        const std::string& note) {
  const std::string title = "auvdx montecarlo — " + d.in.cases.front().nominal.name();
  HtmlPage page(title);
  page.heading(1, title);
  const auto figure = [&](const std::string& stem) {
    for (const Figure& f : figs)
      if (f.job.stem == stem) page.figure(stem + ".png", f.caption);
  };
  page.heading(2, "Verdict");
  page.paragraph(montecarlo_verdict(d.in, d.s, d.sum));
  page.paragraph(std::to_string(d.s.samples) + " draws (" +
                 tuning::kSampleMethodNames.name(d.s.sampling) + ", seed " +
                 std::to_string(d.s.seed) + ") of " + std::to_string(d.in.uncertainty.dimension()) +
                 " uncertain parameters from " + d.in.uncertainty.file +
                 (d.in.uncertainty.name.empty() ? "" : " (" + d.in.uncertainty.name + ")") +
                 "; every case runs the same draws. A run fails when it " +
                 failure_definition(d.s) + ". Intervals: " + fmt_num(100 * d.s.level, 3) +
                 " % (P(failure): Wilson; mean: Student t; std and quantiles: percentile "
                 "bootstrap, " +
                 std::to_string(d.s.resamples) + " resamples).");
  page.heading(2, "Probability of failure");
  page.table(failure_table(d));
  page.heading(2, "How the estimates settle as N grows");
  page.paragraph(
      "The estimates from the first N draws. They have settled when the intervals shrink "
      "around a stable value; an interval still wide at the full N asks for more draws.");
  page.table(settling_table(d));
  for (const std::string stem : {"figures/settling-failure", "figures/settling-mean-RMS_e_L",
                                 "figures/settling-mean-RMS_e_A"})
    figure(stem);
  page.heading(2, "Indices (runs with status ok)");
  for (const std::string& k : montecarlo_key_indices()) {
    page.heading(3, k);
    page.table(index_table(d, k));
    for (const std::string kind : {"ecdf-", "hist-", "influence-"}) figure("figures/" + kind + k);
  }
  for (const PairedSummary& p : d.sum.paired) {
    page.heading(2, "Paired differences " + p.a + " − " + p.b + " (same draws)");
    page.paragraph("Draws where only " + p.a + " fails: " + std::to_string(p.only_a_failed) +
                   "; only " + p.b + ": " + std::to_string(p.only_b_failed) + ".");
    if (!p.indices.empty()) page.table(paired_table(p));
  }
  page.heading(2, "Uncertain parameters");
  page.table(parameter_table(d));
  if (!note.empty()) page.paragraph(note);
  page.paragraph(
      "Files: samples.csv (one row per draw and case), summary.json (every index: quantiles, "
      "mean, std with intervals, rank correlations; paired differences; settling), figures/.");
  return page.str();
}

}  // namespace

MonteCarloSummary stage_montecarlo_outputs(OutputSet& set, const std::string& prefix,
                                           const MonteCarloInputs& in, const MonteCarloSettings& s,
                                           const MonteCarloResult& r) {
  const std::string dirp = prefix.empty() ? "" : prefix + "/";
  const MonteCarloSummary sum = summarize_montecarlo(in, s, r);
  ReportData d{in, s, r, sum, {}};
  for (std::size_t c = 0; c < in.cases.size(); ++c) d.values.push_back(parameter_values(in, r, c));
  set.write(dirp + "samples.csv", montecarlo_samples_csv(in, s, r));
  set.write(dirp + "summary.json",
            json_text(montecarlo_summary_json(in, s, sum), dirp + "summary.json"));
  std::string note;
  const std::vector<Figure> figs = stage_figures(set, dirp, d, note);
  set.write(dirp + "report.html", report_html(d, figs, note));
  if (!note.empty()) std::cerr << "auvdx montecarlo: " << note << "\n";
  return sum;
}

}  // namespace auvdx::studies
