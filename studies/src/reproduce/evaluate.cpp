// The comparison of the runs with the paper and the verdicts computed from the numbers:
// comparison rows, per-case verdicts (deviations, lost trajectory) and the §4.4 claims.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/output.hpp"
#include "detail.hpp"

namespace auvdx::studies {

using namespace reproduce_detail;

RunSummary summarize_run(const RunResult& r) {
  RunSummary s;
  s.diverged = r.status.diverged;
  s.diverged_at_s = r.status.diverged_at_s;
  s.reason = r.status.reason;
  s.end_time_s = r.status.end_time_s;
  for (const auto& [k, v] : r.indices.named()) s.indices[k] = v;
  s.t_s.reserve(r.timeseries.size());
  s.e_L_m.reserve(r.timeseries.size());
  for (const Sample<double>& x : r.timeseries) {
    s.t_s.push_back(x.t);
    s.e_L_m.push_back(
        std::sqrt(x.error[0] * x.error[0] + x.error[1] * x.error[1] + x.error[2] * x.error[2]));
  }
  return s;
}

bool differs(double paper, double auvdx, double tolerance) {
  if (!std::isfinite(auvdx)) return true;
  if (paper == 0) return auvdx != 0;
  return std::abs(auvdx - paper) > tolerance * std::abs(paper);
}

std::string VerdictRules::describe() const {
  std::ostringstream os;
  os << "An index differs from the paper when |auvdx − paper| > " << fmt_pct(tolerance)
     << " of |paper|. The trajectory is lost with limits on when the limits-on run diverges, or "
        "when its RMS ‖e_L‖ exceeds "
     << lost_rms_factor
     << " × that of the limits-off run; it is lost at the divergence time, or at the first t "
        "where ‖e_L(t)‖ with limits on exceeds "
     << lost_error_factor << " × the largest ‖e_L‖ of the limits-off run.";
  return os.str();
}

std::vector<ComparisonRow> comparison_rows(const PaperTable& paper,
                                           const std::vector<CaseResult>& results) {
  std::vector<ComparisonRow> rows;
  for (const CaseResult& c : results) {
    const PaperCase* p = paper.find(c.id);
    if (!p) throw InputError(paper.file, "cases", "no paper values for case '" + c.id + "'");
    for (const auto* run : {&c.limits_on, &c.limits_off}) {
      const std::string lim = run == &c.limits_on ? "on" : "off";
      for (const std::string& k : table2_index_names()) {
        const double pv = p->values.at(k), av = index_of(*run, k);
        rows.push_back({c.id, lim, k, pv, av, ratio_of(av, pv)});
      }
    }
  }
  return rows;
}

namespace {

std::vector<Deviation> deviations(const PaperCase& p, const RunSummary& s, double tol) {
  std::vector<Deviation> out;
  for (const std::string& k : table2_index_names()) {
    const double pv = p.values.at(k), av = index_of(s, k);
    if (!std::isfinite(av) || differs(pv, av, tol)) out.push_back({k, pv, av, ratio_of(av, pv)});
  }
  return out;
}

/// The first t at which ‖e_L‖ with limits on exceeds factor × the peak with limits off.
std::optional<double> first_excess(const RunSummary& on, const RunSummary& off, double factor) {
  if (off.e_L_m.empty() || on.e_L_m.empty()) return std::nullopt;
  const double peak_off = *std::max_element(off.e_L_m.begin(), off.e_L_m.end());
  for (std::size_t k = 0; k < on.e_L_m.size(); ++k) {
    if (on.e_L_m[k] > factor * peak_off) return on.t_s[k];
  }
  return std::nullopt;
}

/// The lost-trajectory rule of VerdictRules, filling v.lost_*.
void judge_lost(const CaseResult& c, const VerdictRules& rules, CaseVerdict& v) {
  const double rms_on = index_of(c.limits_on, "RMS_e_L"),
               rms_off = index_of(c.limits_off, "RMS_e_L");
  if (c.limits_on.diverged) {
    v.lost_with_limits = true;
    v.lost_at_s = c.limits_on.diverged_at_s;
    v.lost_because = "the limits-on run diverged (" + c.limits_on.reason + ")";
  } else if (std::isfinite(rms_on) && std::isfinite(rms_off) &&
             rms_on > rules.lost_rms_factor * rms_off) {
    v.lost_with_limits = true;
    std::ostringstream os;
    os << "RMS ‖e_L‖ " << fmt_num(rms_on) << " m with limits on vs " << fmt_num(rms_off)
       << " m off (× " << fmt_ratio(rms_on / rms_off) << " > " << rules.lost_rms_factor << ")";
    v.lost_because = os.str();
    v.lost_at_s = first_excess(c.limits_on, c.limits_off, rules.lost_error_factor);
  }
}

/// The verdict paragraph, from the numbers of `v`.
std::string verdict_text(const CaseResult& c, const VerdictRules& rules, const CaseVerdict& v) {
  const double rms_on = index_of(c.limits_on, "RMS_e_L"),
               rms_off = index_of(c.limits_off, "RMS_e_L");
  std::ostringstream os;
  os << v.label << " — limits on: " << v.status_on << "; limits off: " << v.status_off << ". ";
  os << "Seconds saturated with limits on: τ_u " << fmt_num(v.saturated_on_s[0]) << ", τ_q "
     << fmt_num(v.saturated_on_s[1]) << ", τ_r " << fmt_num(v.saturated_on_s[2]) << ". ";
  if (v.lost_with_limits) {
    os << "The trajectory is LOST with limits on";
    if (v.lost_at_s) os << " at t = " << fmt_num(*v.lost_at_s) << " s";
    os << ": " << v.lost_because << ". ";
  } else if (std::isfinite(rms_on) && std::isfinite(rms_off) && rms_off > 0) {
    os << "The trajectory is kept with limits on (RMS ‖e_L‖ " << fmt_num(rms_on) << " m on vs "
       << fmt_num(rms_off) << " m off). ";
  }
  const int n = v.compared;
  os << (n - static_cast<int>(v.deviations_on.size())) << " of " << n << " indices within "
     << fmt_pct(rules.tolerance) << " of the paper with limits on, "
     << (n - static_cast<int>(v.deviations_off.size())) << " of " << n << " with limits off.";
  if (v.within_tolerance) {
    os << " Every index agrees with the paper within the tolerance.";
  } else if (!v.deviations_on.empty()) {
    std::vector<std::string> names;
    for (const Deviation& d : v.deviations_on)
      names.push_back(table2_index_label(d.index) + " × " + fmt_ratio(d.ratio));
    os << " Differing by more (limits on, auvdx/paper): " << join(names) << ".";
  }
  return os.str();
}

}  // namespace

CaseVerdict case_verdict(const PaperCase& paper, const CaseResult& c, const VerdictRules& rules) {
  CaseVerdict v;
  v.id = c.id;
  v.label = c.label.empty() ? paper.label : c.label;
  v.status_on = status_text(c.limits_on);
  v.status_off = status_text(c.limits_off);
  for (int i = 0; i < 3; ++i) {
    const std::string k = std::string("saturated_s_") + kTauNames[i];
    const double on = index_of(c.limits_on, k), off = index_of(c.limits_off, k);
    v.saturated_on_s[i] = std::isfinite(on) ? on : 0.0;
    v.saturated_off_s[i] = std::isfinite(off) ? off : 0.0;
  }
  judge_lost(c, rules, v);
  v.deviations_on = deviations(paper, c.limits_on, rules.tolerance);
  v.deviations_off = deviations(paper, c.limits_off, rules.tolerance);
  v.compared = static_cast<int>(table2_index_names().size());
  v.within_tolerance = v.deviations_on.empty() && !c.limits_on.diverged;
  v.text = verdict_text(c, rules, v);
  return v;
}

std::vector<Claim> paper_claims(const PaperTable& paper, const std::vector<CaseResult>& results) {
  auto find_result = [&](const std::string& id) -> const CaseResult* {
    for (const CaseResult& c : results) {
      if (c.id == id) return &c;
    }
    return nullptr;
  };
  struct Pair {
    const char *qv, *cl, *what;
  };
  const Pair pairs[] = {{"qv-linear", "cl-linear", "linear trajectory"},
                        {"qv-complex-1", "cl-complex-1", "complex trajectory (1)"}};
  std::vector<Claim> out;
  for (const Pair& pr : pairs) {
    const CaseResult* q = find_result(pr.qv);
    const CaseResult* c = find_result(pr.cl);
    const PaperCase* pq = paper.find(pr.qv);
    const PaperCase* pc = paper.find(pr.cl);
    if (!q || !c || !pq || !pc) continue;
    for (const char* e : {"y_e", "z_e"}) {
      const std::string idx = std::string("MIAE_") + e;
      for (const char* lim : {"on", "off"}) {
        const bool on = std::string(lim) == "on";
        Claim cl;
        cl.qv_id = pr.qv;
        cl.cl_id = pr.cl;
        cl.index = idx;
        cl.limits = lim;
        cl.qv = index_of(on ? q->limits_on : q->limits_off, idx);
        cl.cl = index_of(on ? c->limits_on : c->limits_off, idx);
        cl.holds = cl.qv < cl.cl;
        cl.holds_in_paper = pq->values.at(idx) < pc->values.at(idx);
        cl.text = std::string("QV's MIAE ") + e + " below CL's on the " + pr.what + " (limits " +
                  lim + ")";
        out.push_back(cl);
      }
    }
  }
  return out;
}

void evaluate(Reproduction& r) {
  r.rows = comparison_rows(r.paper, r.cases);
  r.verdicts.clear();
  for (const CaseResult& c : r.cases)
    r.verdicts.push_back(case_verdict(*r.paper.find(c.id), c, r.rules));
  r.claims = paper_claims(r.paper, r.cases);
}

}  // namespace auvdx::studies
