// The statistics of a Monte Carlo study (all from tuning/estimators.hpp), samples.csv,
// summary.json and the plain-language verdict.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/montecarlo.hpp"
#include "auvdx/studies/output.hpp"
#include "internal.hpp"

namespace auvdx::studies {

using nlohmann::json;
using tuning::Estimate;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t index_pos(const std::string& name) {
  return index_position(resolve_index(name));
}

/// The rows of case c, in sample order.
std::vector<const RunOutcome*> case_rows(const MonteCarloResult& r, std::size_t c, std::size_t nc) {
  std::vector<const RunOutcome*> out;
  for (std::size_t s = 0; s < r.unit.rows(); ++s) {
    const auto& row = r.rows[montecarlo_point(s, c, nc)];
    AUVDX_ASSERT(row.has_value(), "a Monte Carlo summary needs every result");
    out.push_back(&*row);
  }
  return out;
}

IndexSummary summarize_index(const std::string& name, std::size_t pos,
                             const std::vector<const RunOutcome*>& rows,
                             const std::vector<std::vector<double>>& values,
                             const MonteCarloSettings& s) {
  IndexSummary out;
  out.name = name;
  std::vector<double> x;
  std::vector<std::size_t> ok;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k]->status != RunStatus::kOk) continue;
    x.push_back(rows[k]->indices[pos]);
    ok.push_back(k);
  }
  out.n = x.size();
  const std::size_t d = values.empty() ? 0 : values.front().size();
  if (out.n < 2) {
    out.mean = out.stddev = {kNaN, kNaN, kNaN};
    out.rank_correlation.assign(d, kNaN);
    return out;
  }
  const tuning::Bootstrap bs{s.level, s.resamples, s.seed};
  std::vector<Estimate> e = tuning::quantiles_stddev_ci(x, kMonteCarloQuantiles, bs);
  out.stddev = e.back();
  e.pop_back();
  out.quantiles = std::move(e);
  out.mean = tuning::mean_ci(x, s.level);
  for (std::size_t j = 0; j < d; ++j) {
    std::vector<double> p;
    for (std::size_t k : ok) p.push_back(values[k][j]);
    out.rank_correlation.push_back(tuning::spearman(p, x));
  }
  return out;
}

CaseSummary summarize_case(const MonteCarloInputs& in, const MonteCarloSettings& s,
                           const MonteCarloResult& r, std::size_t c) {
  const std::vector<const RunOutcome*> rows = case_rows(r, c, in.cases.size());
  CaseSummary out;
  out.label = in.cases[c].label;
  for (const RunOutcome* row : rows) {
    out.ok += row->status == RunStatus::kOk ? 1 : 0;
    out.diverged += row->status == RunStatus::kDiverged ? 1 : 0;
    out.infeasible += row->status == RunStatus::kInfeasible ? 1 : 0;
    const bool failed = fails(*row, s.requirements);
    out.failed += failed ? 1 : 0;
    out.exceeded += failed && row->status == RunStatus::kOk ? 1 : 0;
  }
  const std::size_t feasible = out.ok + out.diverged;
  out.p_failure =
      feasible > 0 ? tuning::wilson(out.failed, feasible, s.level) : Estimate{kNaN, kNaN, kNaN};
  const std::vector<std::vector<double>> values = montecarlo_detail::parameter_values(in, r, c);
  // The indices are independent (each bootstrap has its own seeded stream): in parallel,
  // every result in its own slot, so the numbers do not depend on the thread count.
  const std::vector<std::string> names = Indices::names();
  out.indices.resize(names.size());
  tbb::parallel_for(std::size_t{0}, names.size(), [&](std::size_t i) {
    out.indices[i] = summarize_index(names[i], i, rows, values, s);
  });
  return out;
}

PairedSummary summarize_pair(const MonteCarloInputs& in, const MonteCarloSettings& s,
                             const MonteCarloResult& r, std::size_t b) {
  const std::size_t nc = in.cases.size();
  const std::vector<const RunOutcome*> ra = case_rows(r, 0, nc), rb = case_rows(r, b, nc);
  PairedSummary out;
  out.a = in.cases[0].label;
  out.b = in.cases[b].label;
  std::vector<std::size_t> both;
  for (std::size_t k = 0; k < ra.size(); ++k) {
    if (ra[k]->status == RunStatus::kInfeasible || rb[k]->status == RunStatus::kInfeasible)
      continue;
    const bool fa = fails(*ra[k], s.requirements);
    const bool fb = fails(*rb[k], s.requirements);
    out.only_a_failed += fa && !fb ? 1 : 0;
    out.only_b_failed += fb && !fa ? 1 : 0;
    if (ra[k]->status == RunStatus::kOk && rb[k]->status == RunStatus::kOk) both.push_back(k);
  }
  if (both.size() < 2) return out;
  const std::size_t ni = kIndexCount;
  for (std::size_t i = 0; i < ni; ++i) {
    std::vector<double> a, bb;
    for (std::size_t k : both) {
      a.push_back(ra[k]->indices[i]);
      bb.push_back(rb[k]->indices[i]);
    }
    out.indices.push_back(tuning::compare_paired(a, bb, s.level));
  }
  return out;
}

/// The sample counts at which the settling of the estimates is shown: 2, 4, 8, …, and N.
std::vector<std::size_t> prefix_sizes(std::size_t n) {
  std::vector<std::size_t> out;
  for (std::size_t k = 2; k <= n; k *= 2) out.push_back(k);
  if (out.empty() || out.back() != n) out.push_back(n);
  return out;
}

std::vector<PrefixEstimate> settling(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                     const MonteCarloResult& r) {
  const std::size_t nc = in.cases.size();
  std::vector<std::size_t> key_pos;
  for (const std::string& k : montecarlo_key_indices()) key_pos.push_back(index_pos(k));
  std::vector<std::vector<const RunOutcome*>> rows;
  for (std::size_t c = 0; c < nc; ++c) rows.push_back(case_rows(r, c, nc));
  std::vector<PrefixEstimate> out;
  for (std::size_t n : prefix_sizes(r.unit.rows())) {
    PrefixEstimate p;
    p.n = n;
    for (std::size_t c = 0; c < nc; ++c) {
      std::size_t failed = 0, feasible = 0;
      std::vector<std::vector<double>> ok(key_pos.size());
      for (std::size_t k = 0; k < n; ++k) {
        const RunOutcome& row = *rows[c][k];
        if (row.status == RunStatus::kInfeasible) continue;
        ++feasible;
        failed += fails(row, s.requirements) ? 1 : 0;
        if (row.status != RunStatus::kOk) continue;
        for (std::size_t i = 0; i < key_pos.size(); ++i) ok[i].push_back(row.indices[key_pos[i]]);
      }
      p.p_failure.push_back(feasible > 0 ? tuning::wilson(failed, feasible, s.level)
                                         : Estimate{kNaN, kNaN, kNaN});
      std::vector<Estimate> means;
      for (const auto& x : ok)
        means.push_back(x.size() >= 2 ? tuning::mean_ci(x, s.level) : Estimate{kNaN, kNaN, kNaN});
      p.mean.push_back(std::move(means));
    }
    out.push_back(std::move(p));
  }
  return out;
}

json estimate_json(const Estimate& e) {
  return {{"value", finite_or_null(e.value)},
          {"lo", finite_or_null(e.lo)},
          {"hi", finite_or_null(e.hi)}};
}

std::string quantile_key(double q) {
  const int pct = static_cast<int>(std::lround(100 * q));
  return std::string(pct < 10 ? "q0" : "q") + std::to_string(pct);
}

json case_json(const MonteCarloCase& mc, const CaseSummary& c,
               const std::vector<std::string>& params) {
  const Vehicle& v = mc.nominal.vehicle();
  json j;
  j["controller"] = to_string(mc.nominal.controller().kind);
  j["scenario"] = mc.nominal.name();
  j["vehicle"] = v.name();
  j["actuator_limits_enforced"] = v.limits_enforced();
  j["runs"] = {{"ok", c.ok},
               {"diverged", c.diverged},
               {"infeasible", c.infeasible},
               {"broke_requirement", c.exceeded},
               {"failed", c.failed}};
  j["p_failure"] = estimate_json(c.p_failure);
  json ix = json::object();
  for (const IndexSummary& s : c.indices) {
    json e;
    e["n"] = s.n;
    e["mean"] = estimate_json(s.mean);
    e["std"] = estimate_json(s.stddev);
    json q = json::object();
    for (std::size_t k = 0; k < s.quantiles.size(); ++k)
      q[quantile_key(kMonteCarloQuantiles[k])] = estimate_json(s.quantiles[k]);
    e["quantiles"] = q;
    json rho = json::object();
    for (std::size_t p = 0; p < params.size(); ++p)
      rho[params[p]] = finite_or_null(s.rank_correlation[p]);
    e["rank_correlation"] = rho;
    ix[s.name] = e;
  }
  j["indices"] = ix;
  return j;
}

json paired_json(const PairedSummary& p) {
  json j;
  j["a"] = p.a;
  j["b"] = p.b;
  j["difference"] = p.a + " - " + p.b;
  j["only_a_failed"] = p.only_a_failed;
  j["only_b_failed"] = p.only_b_failed;
  json ix = json::object();
  const std::vector<std::string> names = Indices::names();
  for (std::size_t i = 0; i < p.indices.size(); ++i) {
    const tuning::PairedComparison& c = p.indices[i];
    ix[names[i]] = {{"n", c.n},
                    {"mean_difference", estimate_json(c.mean_difference)},
                    {"std_difference", finite_or_null(c.stddev_difference)},
                    {"fraction_a_lower", estimate_json(c.fraction_a_lower)},
                    {"fraction_equal", estimate_json(c.fraction_equal)}};
  }
  j["indices"] = ix;
  return j;
}

/// A share in percent; below 1e-9 % (rounding of an interval end at 0) it is 0.
std::string pct(double p) {
  return fmt_num(std::abs(p) < 1e-11 ? 0.0 : 100 * p, 3) + " %";
}

}  // namespace

const std::vector<std::string>& montecarlo_key_indices() {
  static const std::vector<std::string> k{"RMS_e_L", "RMS_e_A", "MIAC_tau_u", "MIAC_tau_q",
                                          "MIAC_tau_r"};
  return k;
}

namespace montecarlo_detail {

std::vector<std::vector<double>> parameter_values(const MonteCarloInputs& in,
                                                  const MonteCarloResult& r, std::size_t c) {
  std::vector<std::vector<double>> out;
  out.reserve(r.unit.rows());
  for (std::size_t s = 0; s < r.unit.rows(); ++s)
    out.push_back(in.uncertainty.values(in.cases[c].nominal, r.unit.row(s)));
  return out;
}

std::string failure_definition(const MonteCarloSettings& s) {
  std::string out = "diverges";
  for (const Requirement& q : s.requirements.all) out += " or has " + q.broken_text();
  return out;
}

}  // namespace montecarlo_detail

MonteCarloSummary summarize_montecarlo(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                       const MonteCarloResult& r) {
  AUVDX_ASSERT(r.rows.size() == r.unit.rows() * in.cases.size(), "one result per point");
  MonteCarloSummary out;
  out.parameters = in.uncertainty.binding.names();
  for (std::size_t c = 0; c < in.cases.size(); ++c)
    out.cases.push_back(summarize_case(in, s, r, c));
  for (std::size_t c = 1; c < in.cases.size(); ++c)
    out.paired.push_back(summarize_pair(in, s, r, c));
  out.settling = settling(in, s, r);
  return out;
}

std::string montecarlo_samples_csv(const MonteCarloInputs& in, const MonteCarloSettings& s,
                                   const MonteCarloResult& r) {
  const std::size_t nc = in.cases.size();
  std::string out = "sample,case";
  for (const std::string& p : in.uncertainty.binding.names()) (out += ',') += p;
  out += ",status,diverged_at_s,failed";
  for (const std::string& n : Indices::names()) (out += ',') += n;
  out += ",reason\n";
  const std::size_t ni = kIndexCount;
  std::vector<std::vector<std::vector<double>>> values;
  for (std::size_t c = 0; c < nc; ++c)
    values.push_back(montecarlo_detail::parameter_values(in, r, c));
  for (std::size_t smp = 0; smp < r.unit.rows(); ++smp) {
    for (std::size_t c = 0; c < nc; ++c) {
      const RunOutcome& row = *r.rows[montecarlo_point(smp, c, nc)];
      (((out += std::to_string(smp)) += ',') += in.cases[c].label);
      for (double v : values[c][smp]) (out += ',') += fmt_exact(v);
      ((out += ',') += to_string(row.status)) += ',';
      if (row.status == RunStatus::kDiverged) out += fmt_exact(row.diverged_at_s);
      out += fails(row, s.requirements) ? ",1" : ",0";
      for (std::size_t i = 0; i < ni; ++i) {
        out += ',';
        if (i < row.indices.size()) out += fmt_exact(row.indices[i]);
      }
      // The reason is free text: quoted, inner quotes doubled, line breaks as spaces.
      out += ",\"";
      for (char ch : row.reason)
        out += ch == '"' ? std::string("\"\"") : std::string(1, ch == '\n' ? ' ' : ch);
      out += "\"\n";
    }
  }
  return out;
}

json montecarlo_summary_json(const MonteCarloInputs& in, const MonteCarloSettings& s,
                             const MonteCarloSummary& sum) {
  json j;
  j["format"] = "auvdx-montecarlo-1";
  const tuning::UncertaintySpec& u = in.uncertainty;
  json params = json::array();
  for (std::size_t i = 0; i < u.dimension(); ++i)
    params.push_back({{"name", u.binding[i].name},
                      {"unit", u.binding[i].unit},
                      {"distribution", u.params[i].dist.describe()},
                      {"relative", u.params[i].relative}});
  j["uncertainty"] = {
      {"file", u.file}, {"name", u.name}, {"description", u.description}, {"parameters", params}};
  json req = json::array();
  for (const Requirement& q : s.requirements.all) req.push_back(q.text());
  j["settings"] = {{"samples", s.samples},
                   {"sampling", tuning::kSampleMethodNames.name(s.sampling)},
                   {"seed", s.seed},
                   {"level", s.level},
                   {"bootstrap_resamples", s.resamples},
                   {"requirements", req},
                   {"failure", montecarlo_detail::failure_definition(s)}};
  j["statistics"] =
      "P(failure) = failed / feasible draws (Wilson interval); index estimates over the runs "
      "with status ok (quantiles type 7 and std with percentile-bootstrap intervals, mean with "
      "Student t); rank_correlation: Spearman rho of the index with each parameter; paired: "
      "a - b on the draws where both are ok";
  json cases = json::object();
  for (std::size_t c = 0; c < in.cases.size(); ++c)
    cases[in.cases[c].label] = case_json(in.cases[c], sum.cases[c], sum.parameters);
  j["cases"] = cases;
  json paired = json::array();
  for (const PairedSummary& p : sum.paired) paired.push_back(paired_json(p));
  j["paired"] = paired;
  json settle = json::array();
  for (const PrefixEstimate& p : sum.settling) {
    json per = json::object();
    for (std::size_t c = 0; c < in.cases.size(); ++c) {
      json m = json::object();
      for (std::size_t i = 0; i < montecarlo_key_indices().size(); ++i)
        m[montecarlo_key_indices()[i]] = estimate_json(p.mean[c][i]);
      per[in.cases[c].label] = {{"p_failure", estimate_json(p.p_failure[c])}, {"mean", m}};
    }
    settle.push_back({{"n", p.n}, {"cases", per}});
  }
  j["settling"] = settle;
  return j;
}

namespace montecarlo_detail {

/// The parameters with the largest |ρ| for index `pos` of case c (at most `k`, ρ ≠ 0).
std::vector<std::size_t> most_influential(const CaseSummary& c, std::size_t pos, std::size_t k) {
  const std::vector<double>& rho = c.indices[pos].rank_correlation;
  std::vector<std::size_t> order;
  for (std::size_t j = 0; j < rho.size(); ++j)
    if (std::isfinite(rho[j]) && rho[j] != 0.0) order.push_back(j);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::abs(rho[a]) > std::abs(rho[b]);
  });
  if (order.size() > k) order.resize(k);
  return order;
}

}  // namespace montecarlo_detail

std::string montecarlo_verdict(const MonteCarloInputs& in, const MonteCarloSettings& s,
                               const MonteCarloSummary& sum) {
  const std::string failure = montecarlo_detail::failure_definition(s);
  const std::string lvl = fmt_num(100 * s.level, 3) + " %";
  const tuning::UncertaintySpec& u = in.uncertainty;
  std::string out = "Under " + (u.name.empty() ? u.file : u.name) + " (" +
                    std::to_string(u.dimension()) + " uncertain parameters), ";
  for (const CaseSummary& c : sum.cases) {
    const std::size_t feasible = c.ok + c.diverged;
    if (feasible == 0) {
      out += c.label + ": every draw was infeasible (no vehicle to run). ";
      continue;
    }
    const IndexSummary& rms = c.indices[index_pos("RMS_e_L")];
    out += c.label + " succeeds in " + pct(1 - c.p_failure.value) + " of " +
           std::to_string(feasible) + " draws (" + lvl + " interval " + pct(1 - c.p_failure.hi) +
           " to " + pct(1 - c.p_failure.lo) + "): " + std::to_string(c.failed) + " failed (" +
           std::to_string(c.diverged) + " diverged, " + std::to_string(c.exceeded) +
           " broke a requirement)";
    if (rms.quantiles.size() == 5)
      out += "; median RMS_e_L " + fmt_num(rms.quantiles[2].value) + " m (90 % of runs in " +
             fmt_num(rms.quantiles[0].value) + " to " + fmt_num(rms.quantiles[4].value) +
             " m) over the runs that did not diverge";
    out += ". ";
  }
  out += "A run fails when it " + failure + ". ";
  if (s.requirements.empty())
    out +=
        "Without a --require, success only means no divergence, not accurate tracking: "
        "read the RMS_e_L quantiles. ";
  if (sum.cases.size() >= 2) {
    const CaseSummary &a = sum.cases[0], &b = sum.cases[1];
    if (a.p_failure.hi < b.p_failure.lo)
      out += a.label + " is the more robust: its failure interval lies below " + b.label + "'s. ";
    else if (b.p_failure.hi < a.p_failure.lo)
      out += b.label + " is the more robust: its failure interval lies below " + a.label + "'s. ";
    else
      out += "The failure probabilities of " + a.label + " and " + b.label +
             " cannot be told apart at N = " + std::to_string(s.samples) + ". ";
    const PairedSummary& p = sum.paired.front();
    const std::size_t pos = index_pos("RMS_e_L");
    if (!p.indices.empty()) {
      const tuning::PairedComparison& c = p.indices[pos];
      out += "On the draws both survive (" + std::to_string(c.n) + "), " + p.a +
             " has the lower RMS_e_L in " + pct(c.fraction_a_lower.value) + " of them; mean " +
             p.a + " - " + p.b + " = " + fmt_num(c.mean_difference.value) + " m [" +
             fmt_num(c.mean_difference.lo) + ", " + fmt_num(c.mean_difference.hi) + "]. ";
    }
  }
  const std::size_t pos = index_pos("RMS_e_L");
  for (const CaseSummary& c : sum.cases) {
    const std::vector<std::size_t> top = montecarlo_detail::most_influential(c, pos, 3);
    if (top.empty()) continue;
    std::vector<std::string> parts;
    for (std::size_t j : top)
      parts.push_back(sum.parameters[j] +
                      " (rho = " + fmt_num(c.indices[pos].rank_correlation[j], 2) + ")");
    out += "RMS_e_L of " + c.label + " follows most " + join(parts) + ". ";
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

}  // namespace auvdx::studies
