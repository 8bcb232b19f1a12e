#include "auvdx/core/metrics.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx {

MetricsAccumulator::MetricsAccumulator(double dt, long expected_samples, SettlingRule rule)
    : dt_(dt), rule_(rule) {
  if (expected_samples > 0) {
    t_.reserve(expected_samples);
    for (auto& s : series_) s.reserve(expected_samples);
  }
}

void MetricsAccumulator::add(double t, const std::array<double, 5>& e,
                             const std::array<double, 3>& tau, const std::array<bool, 3>& sat,
                             double kinetic_energy) {
  ++s_.n;
  for (int i = 0; i < 5; ++i) {
    const double a = std::abs(e[i]);
    s_.sum_abs[i] += a;
    s_.sum[i] += e[i];
    s_.sum_sq[i] += e[i] * e[i];
    s_.peak[i] = std::max(s_.peak[i], a);
    s_.max[i] = std::max(s_.max[i], e[i]);
    s_.min[i] = std::min(s_.min[i], e[i]);
    series_[i].push_back(e[i]);
  }
  t_.push_back(t);
  // Reading R24 (core/MODEL.md): saturation time counts intervals.
  // Saturation time: the interval [t_{k−1}, t_k) counts when sample k−1 was saturated, so
  // a run of N steps saturated throughout reports NΔt = T (not (N + 1)Δt).
  for (int i = 0; i < 3; ++i) {
    s_.sum_abs_tau[i] += std::abs(tau[i]);
    if (s_.n > 1 && last_sat_[i]) ++s_.sat_count[i];
    last_sat_[i] = sat[i];
  }
  s_.sum_eL2 += e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
  s_.sum_eA2 += e[3] * e[3] + e[4] * e[4];
  s_.sum_K += kinetic_energy;
}

Indices MetricsAccumulator::finish() const {
  std::array<SeriesView, 5> v;
  for (int i = 0; i < 5; ++i) v[i] = series_[i];
  return finish_indices(s_, dt_, rule_, v, t_.data());
}

namespace {

/// The last k with |s_k − c| > band, or −1: blocks of four tested whole from the end, the
/// block that holds one searched sample by sample.
long last_outside(SeriesView s, double c, double band) {
  auto out = [&](std::size_t k) { return std::abs(s[k] - c) > band; };
  std::size_t end = s.size();
  while (end >= 4 && !(out(end - 1) | out(end - 2) | out(end - 3) | out(end - 4))) end -= 4;
  for (std::size_t k = end; k-- > 0;) {
    if (out(k)) return static_cast<long>(k);
  }
  return -1;
}

}  // namespace

Indices finish_indices(const MetricsSums& sums, double dt, const SettlingRule& rule,
                       const std::array<SeriesView, 5>& series, const double* t) {
  Indices ix;
  ix.samples = sums.n;
  if (sums.n == 0) return ix;
  // Reading R23 (core/MODEL.md): the integrals of §4.1 are means over the N + 1 samples.
  const double n = static_cast<double>(sums.n);
  for (int i = 0; i < 5; ++i) {
    ix.miae[i] = sums.sum_abs[i] / n;
    ix.mean[i] = sums.sum[i] / n;
    ix.std[i] = std::sqrt(std::max(0.0, sums.sum_sq[i] / n - ix.mean[i] * ix.mean[i]));
    ix.peak[i] = sums.peak[i];
    // Reading R25 (core/MODEL.md): settling time against the final value (mean of the last
    // 10 % of samples).
    const SeriesView& s = series[i];
    const std::size_t tail = std::max<std::size_t>(1, s.size() / 10);
    double ef = 0;
    for (std::size_t k = s.size() - tail; k < s.size(); ++k) ef += s[k];
    ef /= static_cast<double>(tail);
    const double floor = i < 3 ? rule.floor_m : rule.floor_rad;
    // max_k |s_k − e_f| from the series' extremes: rounding is monotonic and symmetric, so
    // max_k fl(s_k − e_f) = fl(max_k s_k − e_f) and likewise below: the same bits as the
    // sample-by-sample maximum, without a pass over the series.
    const double dev_peak = std::max(std::max(0.0, sums.max[i] - ef), ef - sums.min[i]);
    const double band = std::max(rule.fraction * dev_peak, floor);
    const long last_out = last_outside(s, ef, band);
    // Settled only if it stays inside the band for at least the final 10 % of the run.
    if (last_out < 0) {
      ix.settling_s[i] = t[0];
    } else if (static_cast<std::size_t>(last_out + 1) < s.size() - tail) {
      ix.settling_s[i] = t[last_out + 1];
    }
  }
  for (int i = 0; i < 3; ++i) {
    ix.miac[i] = sums.sum_abs_tau[i] / n;
    ix.saturated_s[i] = static_cast<double>(sums.sat_count[i]) * dt;
  }
  ix.rms_e_L = std::sqrt(sums.sum_eL2 / n);
  ix.rms_e_A = std::sqrt(sums.sum_eA2 / n);
  ix.mean_K = sums.sum_K / n;
  return ix;
}

namespace {

/// kIndexInfo lists the indices in IndexId order (so index_info(id) is a plain lookup).
constexpr bool table_in_id_order() {
  for (std::size_t i = 0; i < kIndexCount; ++i) {
    if (index_position(kIndexInfo[i].id) != i) return false;
  }
  return true;
}
static_assert(table_in_id_order(), "kIndexInfo is in IndexId order");

}  // namespace

IndexId resolve_index(const std::string& name, const std::string& source) {
  for (const IndexInfo& i : kIndexInfo) {
    if (name == i.name) return i.id;
  }
  throw InputError(source, name, "unknown index; allowed: " + join(Indices::names()));
}

namespace {

std::vector<IndexId> indices_where(bool IndexInfo::*flag) {
  std::vector<IndexId> v;
  for (const IndexInfo& i : kIndexInfo) {
    if (i.*flag) v.push_back(i.id);
  }
  return v;
}

}  // namespace

const std::vector<IndexId>& smooth_indices() {
  static const std::vector<IndexId> ids = indices_where(&IndexInfo::smooth);
  return ids;
}

const std::vector<IndexId>& table2_indices() {
  static const std::vector<IndexId> ids = indices_where(&IndexInfo::table2);
  return ids;
}

double Indices::at(IndexId id) const {
  // The blocks of IndexId, each in the order of its field's array.
  const std::size_t k = index_position(id);
  if (id <= IndexId::kMiaePsi) return miae[k - index_position(IndexId::kMiaeX)];
  if (id <= IndexId::kMeanPsi) return mean[k - index_position(IndexId::kMeanX)];
  if (id <= IndexId::kStdPsi) return std[k - index_position(IndexId::kStdX)];
  if (id <= IndexId::kMiacR) return miac[k - index_position(IndexId::kMiacU)];
  if (id == IndexId::kRmsEL) return rms_e_L;
  if (id == IndexId::kRmsEA) return rms_e_A;
  if (id == IndexId::kMeanK) return mean_K;
  if (id <= IndexId::kSaturatedR) return saturated_s[k - index_position(IndexId::kSaturatedU)];
  return peak[k - index_position(IndexId::kPeakX)];
}

std::array<double, kIndexCount> Indices::values() const {
  std::array<double, kIndexCount> v;
  for (std::size_t k = 0; k < kIndexCount; ++k) v[k] = at(static_cast<IndexId>(k));
  return v;
}

std::vector<std::pair<std::string, double>> Indices::named() const {
  std::vector<std::pair<std::string, double>> v;
  v.reserve(kIndexCount);
  for (const IndexInfo& i : kIndexInfo) v.emplace_back(i.name, at(i.id));
  return v;
}

double Indices::get(const std::string& name) const {
  for (const IndexInfo& i : kIndexInfo) {
    if (name == i.name) return at(i.id);
  }
  throw std::out_of_range("unknown index '" + name + "'");
}

std::vector<std::string> Indices::names() {
  std::vector<std::string> out;
  out.reserve(kIndexCount);
  for (const IndexInfo& i : kIndexInfo) out.emplace_back(i.name);
  return out;
}

RunResult run(const RunSpec& r, bool keep_timeseries) {
  const ClosedLoop<double> cl = make_closed_loop<double>(r);
  const double dt = r.scenario().time_step_s;
  const long n = r.scenario().sample_count();
  MetricsAccumulator acc(dt, n);
  RunResult res;
  if (keep_timeseries) res.timeseries.reserve(n);
  res.status = simulate(cl, [&](const Sample<double>& s) {
    acc(s);
    if (keep_timeseries) res.timeseries.push_back(s);
  });
  res.indices = acc.finish();
  return res;
}

}  // namespace auvdx
