// The report's computed summary: one sentence per controller and requirement set, the QV − CL
// comparison, and the actuator limits the runs used.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace report_detail {

Envelope envelope_of(const SweepTable& t, std::size_t c, const Requirements& req) {
  // A sweep's values are RunOutcome::indices (IndexId order), so the one test of a run applies.
  const std::size_t np = grid_size(t.dims());
  std::vector<char> meets(np);
  for (std::size_t p = 0; p < np; ++p)
    meets[p] = t.status[c][p] == RunStatus::kOk && req.hold(t.values[c][p]);
  return compute_envelope(t.dims(), meets);
}

std::string upper(const std::string& s) {
  std::string o = s;
  for (char& c : o) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return o;
}

std::string pct(double fraction) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f %%", 100.0 * fraction);
  return buf;
}

std::string limits_label(const SweepLimits& l) {
  if (!l.known) return "limits not recorded";
  return l.enforced ? "limits enforced" : "no limits";
}

}  // namespace report_detail

using namespace report_detail;

namespace {

std::string point_where(const SweepTable& t, std::size_t p) {
  const std::vector<std::size_t> c = point_coords(t.dims(), p);
  std::string s;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (t.axis_values[k].size() < 2) continue;
    s += (s.empty() ? "" : ", ") + t.axis_names[k] + " = " + fmt_num(t.axis_values[k][c[k]]) +
         (t.axis_units[k].empty() ? "" : " " + t.axis_units[k]);
  }
  return s.empty() ? "the single point" : s;
}

/// "QV: 9 runs ok, 0 diverged, 0 infeasible; lowest RMS_e_L = … at …."
std::string status_sentence(const SweepTable& t, std::size_t c, std::size_t col,
                            const std::string& index) {
  long n[3] = {0, 0, 0};
  double best = INFINITY;
  std::size_t best_p = 0;
  for (std::size_t p = 0; p < t.status[c].size(); ++p) {
    ++n[static_cast<int>(t.status[c][p])];
    const double v = t.value(c, p, col);
    if (t.status[c][p] == RunStatus::kOk && v < best) {
      best = v;
      best_p = p;
    }
  }
  std::string s = upper(t.controllers[c]) + ": " + std::to_string(n[0]) + " runs ok, " +
                  std::to_string(n[1]) + " diverged, " + std::to_string(n[2]) + " infeasible";
  if (n[0] > 0 && std::isfinite(best))
    s += "; lowest " + index + " = " + fmt_num(best) + " at " + point_where(t, best_p);
  return s + ".";
}

double median(std::vector<double> d) {
  std::sort(d.begin(), d.end());
  const std::size_t n = d.size();
  return n % 2 ? d[n / 2] : 0.5 * (d[n / 2 - 1] + d[n / 2]);
}

/// QV against CL point by point (nothing when the sweep lacks one of them).
std::vector<std::string> comparison(const SweepTable& t, std::size_t col,
                                    const std::string& index) {
  const auto qv = std::find(t.controllers.begin(), t.controllers.end(), "qv");
  const auto cl = std::find(t.controllers.begin(), t.controllers.end(), "cl");
  if (qv == t.controllers.end() || cl == t.controllers.end()) return {};
  const std::size_t a = qv - t.controllers.begin(), b = cl - t.controllers.begin();
  std::vector<double> d;
  long qv_only = 0, cl_only = 0;
  for (std::size_t p = 0; p < t.status[a].size(); ++p) {
    const bool oa = t.status[a][p] == RunStatus::kOk, ob = t.status[b][p] == RunStatus::kOk;
    if (oa && ob) d.push_back(t.value(a, p, col) - t.value(b, p, col));
    if (oa && !ob && t.status[b][p] == RunStatus::kDiverged) ++qv_only;
    if (ob && !oa && t.status[a][p] == RunStatus::kDiverged) ++cl_only;
  }
  std::vector<std::string> out;
  if (!d.empty()) {
    const long lower = std::count_if(d.begin(), d.end(), [](double x) { return x < 0; });
    out.push_back("Where both ran to the end (" + std::to_string(d.size()) + " points), QV's " +
                  index + " is lower than CL's at " + std::to_string(lower) + " (" +
                  pct(static_cast<double>(lower) / d.size()) +
                  "); median QV − CL = " + fmt_num(median(d)) + ".");
  }
  if (qv_only || cl_only) {
    out.push_back("QV tracks where CL diverges at " + std::to_string(qv_only) +
                  " points; CL tracks where QV diverges at " + std::to_string(cl_only) + ".");
  }
  return out;
}

std::string limit_values(const SweepLimits& l) {
  return "|τ_u| ≤ " + fmt_value(l.tau_u_N) + " N, |τ_q| ≤ " + fmt_value(l.tau_q_N_m) +
         " N·m, |τ_r| ≤ " + fmt_value(l.tau_r_N_m) + " N·m";
}

}  // namespace

std::string limits_sentence(const SweepLimits& l) {
  if (!l.known) {
    return "The actuator limits are not recorded in this sweep's summary.json (written by an "
           "older auvdx); run the sweep again to have them stated here.";
  }
  const std::string who = l.vehicle.empty() ? "" : " (vehicle " + l.vehicle + ")";
  std::string s = l.enforced
                      ? "Actuator limits" + who + ": " + limit_values(l) + ", enforced."
                      : "Actuator limits" + who +
                            " not enforced (--no-limits): the inputs are "
                            "not saturated; the saturation times count how long they exceed " +
                            limit_values(l) + ".";
  if (!l.swept.empty())
    s += " Swept over the grid (the values above are the base vehicle's): " + join(l.swept) + ".";
  return s;
}

std::vector<std::string> summary_sentences(const SweepTable& t, const std::string& index,
                                           const Requirements& req) {
  const std::size_t col = t.column(index);
  const std::size_t np = grid_size(t.dims());
  std::vector<std::string> out;
  for (std::size_t c = 0; c < t.controllers.size(); ++c) {
    if (!req.empty()) {
      const Envelope e = envelope_of(t, c, req);
      out.push_back(upper(t.controllers[c]) + " meets " + req.sentence() + " on " +
                    pct(e.fraction) + " of the grid (" + std::to_string(e.count) + " of " +
                    std::to_string(np) + " points).");
    }
    out.push_back(status_sentence(t, c, col, index));
  }
  for (std::string& s : comparison(t, col, index)) out.push_back(std::move(s));
  return out;
}

}  // namespace auvdx::studies
