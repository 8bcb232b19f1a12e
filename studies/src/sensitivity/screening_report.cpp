// What `sensitivity --method morris|sobol` shows of its estimates: the μ*–σ plot, the Sobol
// bar chart and convergence figures, and the one-sentence reading of each controller and index
// on the report page (the study itself is in screening.cpp).
#include <algorithm>
#include <sstream>

#include "auvdx/studies/gnuplot.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies::sens_detail {

/// The μ*–σ plot of one controller and index, μ* with its bootstrap interval.
SensFigure morris_figure(const std::string& ctrl, const std::string& index,
                         const std::vector<std::string>& names,
                         const std::vector<tuning::MorrisEffects>& me) {
  std::ostringstream gp;
  gp.precision(10);
  gp << "$d << EOD\n";
  for (std::size_t i = 0; i < me.size(); ++i)
    gp << gp_data_text(names[i]) << ' ' << me[i].mu_star.value << ' ' << me[i].sigma.value << ' '
       << me[i].mu_star.lo << ' ' << me[i].mu_star.hi << '\n';
  gp << "EOD\nset grid\nset key top left\nset xrange [0:*]\nset yrange [0:*]\n"
     << "set title " << gp_quote(upper_name(ctrl) + ": Morris screening of " + index) << "\n"
     << "set xlabel " << gp_quote("μ* (mean |elementary effect|, " + index + " per unit range)")
     << "\nset ylabel 'σ (spread of the effects)'\n"
     << "plot $d using 2:3:4:5 with xerrorbars pt 7 ps 1.2 lc rgb '#1f77b4' title 'μ* with 95 % "
        "bootstrap interval', \\\n     $d using 2:3:1 with labels offset char 1,0.7 left "
        "notitle, \\\n     x with lines dt 2 lc rgb '#888888' title 'σ = μ*'\n";
  return {"morris-" + ctrl + "-" + index,
          upper_name(ctrl) + ": μ* against σ of " + index +
              " per factor. Right: factors that matter; near the origin: factors that do not; "
              "above the dashed line σ = μ*: effects that change with the other factors "
              "(non-linear or interacting). Effects are per unit of each factor's range (the "
              "unit cube).",
          gp.str(), 820, 600};
}

SensFigure sobol_figure(const std::string& ctrl, const std::string& index,
                        const std::vector<std::string>& names, const tuning::SobolIndices& s) {
  std::ostringstream gp;
  gp.precision(10);
  gp << "$d << EOD\n";
  for (std::size_t i = 0; i < s.d; ++i)
    gp << gp_data_text(names[i]) << ' ' << s.first[i].value << ' ' << s.first[i].lo << ' '
       << s.first[i].hi << ' ' << s.total[i].value << ' ' << s.total[i].lo << ' ' << s.total[i].hi
       << '\n';
  gp << "EOD\nset style data histograms\nset style histogram errorbars gap 2 lw 1\n"
     << "set style fill solid 0.85 border -1\nset boxwidth 0.9\nset grid ytics\n"
     << "set xtics rotate by -30\nset key top right\nset yrange [0:*]\n"
     << "set title "
     << gp_quote(upper_name(ctrl) + ": Sobol indices of " + index + " (N = " + std::to_string(s.n) +
                 ")")
     << "\nset ylabel 'share of the variance'\n"
     << "plot $d using 2:3:4:xtic(1) lc rgb '#1f77b4' title 'first order S_i', '' using 5:6:7 "
        "lc rgb '#d62728' title 'total S_Ti'\n";
  return {"sobol-" + ctrl + "-" + index,
          upper_name(ctrl) +
              ": first-order (Saltelli 2010) and total (Jansen 1999) Sobol "
              "indices of " +
              index +
              " with 95 % bootstrap intervals over the base rows. S_i: the share of "
              "the variance the factor explains alone; S_Ti: including its "
              "interactions.",
          gp.str(), 860, 560};
}

SensFigure convergence_figure(const std::string& ctrl, const std::string& index,
                              const std::vector<std::string>& names,
                              const std::vector<std::pair<std::size_t, tuning::SobolIndices>>& cv) {
  std::ostringstream gp;
  gp.precision(10);
  gp << "$d << EOD\n";
  for (const auto& [n, s] : cv) {
    gp << n;
    for (std::size_t i = 0; i < s.d; ++i) gp << ' ' << s.total[i].value;
    gp << '\n';
  }
  gp << "EOD\nset logscale x 2\nset grid\nset key outside right\n"
     << "set title "
     << gp_quote(upper_name(ctrl) + ": total Sobol indices of " + index + " as N grows")
     << "\nset xlabel 'base rows N'\nset ylabel 'S_T'\n";
  std::vector<std::string> plots;
  for (std::size_t i = 0; i < names.size(); ++i)
    plots.push_back(std::string(i == 0 ? "$d" : "''") + " using 1:" + std::to_string(i + 2) +
                    " with linespoints lw 2 title " + gp_quote(names[i]));
  gp << "plot " << join(plots, ", ") << "\n";
  return {"sobol-convergence-" + ctrl + "-" + index,
          upper_name(ctrl) + ": the total indices of " + index +
              " estimated on the first N base rows of the design (each prefix is a design of "
              "its own). Flat lines: N is large enough.",
          gp.str(), 860, 520};
}

std::string morris_reading(const std::string& ctrl, const std::string& index,
                           const std::vector<std::string>& names,
                           const std::vector<tuning::MorrisEffects>& me) {
  double top = 0;
  for (const auto& e : me) top = std::max(top, e.mu_star.value);
  std::vector<std::pair<double, std::string>> strong;
  std::vector<std::string> weak, bent;
  for (std::size_t i = 0; i < me.size(); ++i) {
    const double m = me[i].mu_star.value;
    if (top > 0 && m >= 0.1 * top)
      strong.emplace_back(-m, names[i] + " (μ* " + fmt_num(m, 3) + ")");
    if (top == 0 || m < 0.01 * top) weak.push_back(names[i]);
    if (m > 0 && top > 0 && m >= 0.1 * top && me[i].sigma.value > m) bent.push_back(names[i]);
  }
  std::sort(strong.begin(), strong.end());
  std::vector<std::string> s;
  for (const auto& [k, v] : strong) s.push_back(v);
  std::string out = upper_name(ctrl) + ", " + index + ": ";
  out += s.empty() ? "no factor moves it" : "the factors that matter are " + join(s);
  if (!weak.empty())
    out += "; " + join(weak) + (weak.size() == 1 ? " does" : " do") +
           " not matter (μ* below 1 % of the largest)";
  if (!bent.empty())
    out += "; " + join(bent) + " act non-linearly or through interactions (σ > μ*)";
  return out + ".";
}

std::string sobol_reading(const std::string& ctrl, const std::string& index,
                          const std::vector<std::string>& names, const tuning::SobolIndices& s) {
  if (s.variance == 0) return upper_name(ctrl) + ", " + index + ": constant over the design.";
  std::vector<std::pair<double, std::string>> strong;
  std::vector<std::string> weak;
  double sum1 = 0;
  for (std::size_t i = 0; i < s.d; ++i) {
    sum1 += s.first[i].value;
    const double t = s.total[i].value;
    if (t >= 0.05)
      strong.emplace_back(
          -t, names[i] + " (S_T " + fmt_num(t, 2) + ", S_1 " + fmt_num(s.first[i].value, 2) + ")");
    if (s.total[i].hi < 0.01) weak.push_back(names[i]);
  }
  std::sort(strong.begin(), strong.end());
  std::vector<std::string> v;
  for (const auto& [k, x] : strong) v.push_back(x);
  std::string out = upper_name(ctrl) + ", " + index + ": ";
  out += v.empty() ? "no factor explains 5 % of the variance"
                   : "most of the variance comes from " + join(v);
  if (!weak.empty())
    out += "; " + join(weak) + " explain" + (weak.size() == 1 ? "s" : "") +
           " less than 1 % (upper bound of S_T below 0.01)";
  out += "; the first-order indices add up to " + fmt_num(sum1, 2) +
         (sum1 > 1.1   ? " (more than 1: the estimates have not settled, increase --samples)"
          : sum1 < 0.9 ? " (interactions carry the rest)"
                       : " (nearly additive)");
  return out + ".";
}

}  // namespace auvdx::studies::sens_detail
