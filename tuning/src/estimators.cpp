// Estimators of uncertainty and sensitivity studies: quantiles, moments and their intervals,
// Wilson intervals, paired differences, robust aggregates, Sobol indices and Morris effects.
#include "auvdx/tuning/estimators.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <boost/math/special_functions/erf.hpp>
#include <charconv>
#include <cmath>

namespace auvdx::tuning {

namespace {

void check_level(double level) {
  if (!(level > 0.0 && level < 1.0)) {
    throw InputError("code", "level",
                     "confidence level " + fmt_value(level) + " is out of range; allowed: (0, 1)");
  }
}

void check_q(double q) {
  check_range("code", "q", q, 0.0, 1.0);
}

/// Percentile intervals of m statistics over bootstrap resamples of n rows.
std::vector<Estimate> bootstrap_many(
    std::size_t n, const std::vector<double>& values,
    const std::function<std::vector<double>(std::span<const std::size_t>)>& stats,
    const Bootstrap& bs) {
  check_level(bs.level);
  AUVDX_ASSERT(n >= 1 && bs.resamples >= 1, "a bootstrap needs rows and resamples");
  const std::size_t m = values.size();
  std::vector<std::vector<double>> draws(m, std::vector<double>(bs.resamples));
  std::mt19937_64 rng(bs.seed);
  std::vector<std::size_t> idx(n);
  for (std::size_t b = 0; b < bs.resamples; ++b) {
    for (auto& i : idx) i = next_index(rng, n);
    const std::vector<double> s = stats(idx);
    AUVDX_ASSERT(s.size() == m, "a bootstrap statistic changed its size");
    for (std::size_t k = 0; k < m; ++k) draws[k][b] = s[k];
  }
  std::vector<Estimate> out(m);
  const double alpha = 1.0 - bs.level;
  for (std::size_t k = 0; k < m; ++k) {
    std::sort(draws[k].begin(), draws[k].end());
    out[k] = {values[k], quantile_sorted(draws[k], alpha / 2),
              quantile_sorted(draws[k], 1.0 - alpha / 2)};
  }
  return out;
}

std::vector<double> gather(std::span<const double> x, std::span<const std::size_t> idx) {
  std::vector<double> v(idx.size());
  for (std::size_t i = 0; i < idx.size(); ++i) v[i] = x[idx[i]];
  return v;
}

}  // namespace

double quantile_sorted(std::span<const double> x, double q) {
  AUVDX_ASSERT(!x.empty(), "a quantile of no values");
  check_q(q);
  const double h = static_cast<double>(x.size() - 1) * q;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= x.size()) return x.back();
  return x[lo] + (h - static_cast<double>(lo)) * (x[lo + 1] - x[lo]);
}

double quantile(std::span<const double> x, double q) {
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end());
  return quantile_sorted(s, q);
}

double mean(std::span<const double> x) {
  AUVDX_ASSERT(!x.empty(), "a mean of no values");
  double s = 0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

double stddev(std::span<const double> x) {
  AUVDX_ASSERT(x.size() >= 2, "a sample standard deviation needs two values");
  const double m = mean(x);
  double s = 0;
  for (double v : x) s += (v - m) * (v - m);
  return std::sqrt(s / static_cast<double>(x.size() - 1));
}

double normal_z(double level) {
  check_level(level);
  // Φ⁻¹(1 − α/2) = √2·erfc⁻¹(α).
  return std::sqrt(2.0) * boost::math::erfc_inv(1.0 - level);
}

Estimate mean_ci(std::span<const double> x, double level) {
  check_level(level);
  AUVDX_ASSERT(x.size() >= 2, "a mean interval needs two values");
  const double m = mean(x), s = stddev(x);
  const boost::math::students_t t(static_cast<double>(x.size() - 1));
  const double half =
      boost::math::quantile(t, 0.5 + level / 2) * s / std::sqrt(static_cast<double>(x.size()));
  return {m, m - half, m + half};
}

Estimate bootstrap(std::size_t n, double value,
                   const std::function<double(std::span<const std::size_t>)>& stat,
                   const Bootstrap& bs) {
  return bootstrap_many(
      n, {value}, [&](std::span<const std::size_t> idx) { return std::vector<double>{stat(idx)}; },
      bs)[0];
}

Estimate stddev_ci(std::span<const double> x, const Bootstrap& bs) {
  return bootstrap(
      x.size(), stddev(x), [&](std::span<const std::size_t> idx) { return stddev(gather(x, idx)); },
      bs);
}

Estimate quantile_ci(std::span<const double> x, double q, const Bootstrap& bs) {
  return bootstrap(
      x.size(), quantile(x, q),
      [&](std::span<const std::size_t> idx) { return quantile(gather(x, idx), q); }, bs);
}

Estimate wilson(std::size_t k, std::size_t n, double level) {
  AUVDX_ASSERT(n >= 1 && k <= n, "a proportion needs 0 <= k <= n, n >= 1");
  const double z = normal_z(level), nn = static_cast<double>(n);
  const double p = static_cast<double>(k) / nn;
  const double denom = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / nn + z * z / (4 * nn * nn));
  return {p, std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::vector<double> paired_differences(std::span<const double> a, std::span<const double> b) {
  AUVDX_ASSERT(a.size() == b.size(), "paired samples of different sizes");
  std::vector<double> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

PairedComparison compare_paired(std::span<const double> a, std::span<const double> b,
                                double level) {
  const std::vector<double> d = paired_differences(a, b);
  PairedComparison c;
  c.n = d.size();
  c.mean_difference = mean_ci(d, level);
  c.stddev_difference = stddev(d);
  std::size_t lower = 0, equal = 0;
  for (double v : d) {
    lower += v < 0 ? 1 : 0;
    equal += v == 0 ? 1 : 0;
  }
  c.fraction_a_lower = wilson(lower, c.n, level);
  c.fraction_equal = wilson(equal, c.n, level);
  return c;
}

double cvar(std::span<const double> x, double q) {
  AUVDX_ASSERT(!x.empty(), "a CVaR of no values");
  check_q(q);
  std::vector<double> s(x.begin(), x.end());
  std::sort(s.begin(), s.end(), std::greater<>());
  const double m = (1.0 - q) * static_cast<double>(s.size());
  if (m < 1.0) return s.front();
  const auto whole = static_cast<std::size_t>(std::floor(m));
  double sum = 0;
  for (std::size_t i = 0; i < whole; ++i) sum += s[i];
  const double frac = m - static_cast<double>(whole);
  if (frac > 0 && whole < s.size()) sum += frac * s[whole];
  return sum / m;
}

double mean_plus_k_std(std::span<const double> x, double k) {
  if (x.size() == 1) return x[0];
  return mean(x) + k * stddev(x);
}

double RobustAggregate::apply(std::span<const double> costs) const {
  switch (kind) {
    case kQuantile:
      return quantile(costs, parameter);
    case kCvar:
      return cvar(costs, parameter);
    case kMeanPlusKStd:
      return mean_plus_k_std(costs, parameter);
  }
  AUVDX_ASSERT(false, "unknown robust aggregate");
}

std::string RobustAggregate::spelling() const {
  switch (kind) {
    case kQuantile:
      return "quantile:" + fmt_value(parameter);
    case kCvar:
      return "cvar:" + fmt_value(parameter);
    case kMeanPlusKStd:
      return "mean+" + fmt_value(parameter) + "*std";
  }
  AUVDX_ASSERT(false, "unknown robust aggregate");
}

RobustAggregate parse_robust_aggregate(const std::string& text, const std::string& source,
                                       const std::string& key) {
  const std::string allowed =
      "; allowed: quantile:Q or cvar:Q with Q in [0, 1], mean+K*std with K >= 0 (e.g. "
      "mean+2*std)";
  auto number = [&](std::string_view s, double lo, double hi) {
    double v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || end != s.data() + s.size() || !(v >= lo && v <= hi)) {
      throw InputError(source, key, "'" + text + "' is not a robust aggregate" + allowed);
    }
    return v;
  };
  const std::string_view t(text);
  RobustAggregate a;
  if (t.starts_with("quantile:")) {
    a.kind = RobustAggregate::kQuantile;
    a.parameter = number(t.substr(9), 0.0, 1.0);
  } else if (t.starts_with("cvar:")) {
    a.kind = RobustAggregate::kCvar;
    a.parameter = number(t.substr(5), 0.0, 1.0);
  } else if (t.starts_with("mean+") && t.ends_with("*std") && t.size() > 9) {
    a.kind = RobustAggregate::kMeanPlusKStd;
    a.parameter = number(t.substr(5, t.size() - 9), 0.0, 1e6);
  } else {
    throw InputError(source, key, "'" + text + "' is not a robust aggregate" + allowed);
  }
  return a;
}

namespace {

/// S_i, ST_i (and S_ik, i < k) over the base rows `rows` of a Saltelli design.
std::vector<double> sobol_stats(const SaltelliDesign& s, std::span<const double> y,
                                std::span<const std::size_t> rows) {
  const std::size_t d = s.d, n = rows.size();
  const double nn = static_cast<double>(n);
  double mean_ab = 0;
  for (std::size_t j : rows) mean_ab += y[s.a_row(j)] + y[s.b_row(j)];
  mean_ab /= 2 * nn;
  double var = 0;
  for (std::size_t j : rows) {
    var += (y[s.a_row(j)] - mean_ab) * (y[s.a_row(j)] - mean_ab) +
           (y[s.b_row(j)] - mean_ab) * (y[s.b_row(j)] - mean_ab);
  }
  var /= 2 * nn;
  const std::size_t m = 2 * d + (s.second_order ? d * d : 0);
  std::vector<double> out(m + 1, 0.0);
  out[m] = var;
  if (!(var > 0)) return out;
  for (std::size_t i = 0; i < d; ++i) {
    double first = 0, total = 0;
    for (std::size_t j : rows) {
      const double fa = y[s.a_row(j)], fb = y[s.b_row(j)], fab = y[s.ab_row(j, i)];
      first += fb * (fab - fa);
      total += (fa - fab) * (fa - fab);
    }
    out[i] = first / nn / var;
    out[d + i] = total / (2 * nn) / var;
  }
  if (!s.second_order) return out;
  for (std::size_t i = 0; i < d; ++i) {
    for (std::size_t k = i + 1; k < d; ++k) {
      double v = 0;
      for (std::size_t j : rows) {
        v += y[s.ba_row(j, i)] * y[s.ab_row(j, k)] - y[s.a_row(j)] * y[s.b_row(j)];
      }
      out[2 * d + i * d + k] = v / nn / var - out[i] - out[k];
    }
  }
  return out;
}

}  // namespace

SobolIndices sobol_indices(const SaltelliDesign& design, std::span<const double> y,
                           const Bootstrap& bs) {
  AUVDX_ASSERT(y.size() == design.points.rows(), "one output per design point");
  AUVDX_ASSERT(design.n >= 2, "Sobol indices need at least two base rows");
  std::vector<std::size_t> all(design.n);
  for (std::size_t j = 0; j < design.n; ++j) all[j] = j;
  std::vector<double> point = sobol_stats(design, y, all);
  const double variance = point.back();
  point.pop_back();
  auto stats = [&](std::span<const std::size_t> rows) {
    std::vector<double> v = sobol_stats(design, y, rows);
    v.pop_back();
    return v;
  };
  const std::vector<Estimate> e = bootstrap_many(design.n, point, stats, bs);
  SobolIndices r;
  r.n = design.n;
  r.d = design.d;
  r.variance = variance;
  r.first.assign(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(design.d));
  r.total.assign(e.begin() + static_cast<std::ptrdiff_t>(design.d),
                 e.begin() + static_cast<std::ptrdiff_t>(2 * design.d));
  if (design.second_order) {
    r.second.assign(e.begin() + static_cast<std::ptrdiff_t>(2 * design.d), e.end());
  }
  return r;
}

namespace {

/// μ, μ*, σ of every factor over the trajectories `rows` of the effect matrix ee (r×d).
std::vector<double> morris_stats(const std::vector<double>& ee, std::size_t d,
                                 std::span<const std::size_t> rows) {
  std::vector<double> out(3 * d, 0.0);
  const double nn = static_cast<double>(rows.size());
  for (std::size_t i = 0; i < d; ++i) {
    double mu = 0, mu_star = 0;
    for (std::size_t t : rows) {
      mu += ee[t * d + i];
      mu_star += std::abs(ee[t * d + i]);
    }
    mu /= nn;
    double ss = 0;
    for (std::size_t t : rows) ss += (ee[t * d + i] - mu) * (ee[t * d + i] - mu);
    out[3 * i] = mu;
    out[3 * i + 1] = mu_star / nn;
    out[3 * i + 2] = rows.size() > 1 ? std::sqrt(ss / (nn - 1)) : 0.0;
  }
  return out;
}

}  // namespace

std::vector<MorrisEffects> morris_effects(const MorrisDesign& design, std::span<const double> y,
                                          const Bootstrap& bs) {
  AUVDX_ASSERT(y.size() == design.points.rows(), "one output per design point");
  AUVDX_ASSERT(design.r >= 1, "Morris effects need a trajectory");
  const std::size_t d = design.d, r = design.r;
  std::vector<double> ee(r * d);
  for (std::size_t t = 0; t < r; ++t) {
    for (std::size_t k = 0; k < d; ++k) {
      const double dy = y[design.row(t, k + 1)] - y[design.row(t, k)];
      ee[t * d + design.factor(t, k)] = dy / design.step(t, k);
    }
  }
  std::vector<std::size_t> all(r);
  for (std::size_t t = 0; t < r; ++t) all[t] = t;
  const std::vector<double> point = morris_stats(ee, d, all);
  const std::vector<Estimate> e = bootstrap_many(
      r, point, [&](std::span<const std::size_t> rows) { return morris_stats(ee, d, rows); }, bs);
  std::vector<MorrisEffects> out(d);
  for (std::size_t i = 0; i < d; ++i) {
    out[i].mu = e[3 * i];
    out[i].mu_star = e[3 * i + 1];
    out[i].sigma = e[3 * i + 2];
    for (std::size_t t = 0; t < r; ++t) out[i].effects.push_back(ee[t * d + i]);
  }
  return out;
}

std::vector<double> ranks(std::span<const double> x) {
  const std::size_t n = x.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> r(n);
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && x[order[j]] == x[order[i]]) ++j;
    // Positions i..j−1 (0-based) hold equal values: each gets the mean rank (i + 1 + j)/2.
    const double avg = 0.5 * static_cast<double>(i + 1 + j);
    for (std::size_t k = i; k < j; ++k) r[order[k]] = avg;
    i = j;
  }
  return r;
}

double spearman(std::span<const double> x, std::span<const double> y) {
  AUVDX_ASSERT(x.size() == y.size() && x.size() >= 2, "spearman needs two samples of one size");
  const std::vector<double> rx = ranks(x), ry = ranks(y);
  const double mx = mean(rx), my = mean(ry);
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  if (sxx == 0.0 || syy == 0.0) return 0.0;
  return std::clamp(sxy / std::sqrt(sxx * syy), -1.0, 1.0);
}

std::vector<Estimate> quantiles_stddev_ci(std::span<const double> x, std::span<const double> qs,
                                          const Bootstrap& bs) {
  AUVDX_ASSERT(x.size() >= 2, "a standard-deviation interval needs two values");
  for (double q : qs) check_q(q);
  const std::size_t n = x.size();
  // x in ascending order once; a resample, sorted, is then each x[order[j]] repeated as often
  // as its index was drawn (a counting sort, O(n)): the same values as sorting the resample.
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  const auto quantiles = [&](const std::vector<double>& sorted) {
    std::vector<double> out;
    for (double q : qs) out.push_back(quantile_sorted(sorted, q));
    return out;
  };
  std::vector<double> sorted(n);
  for (std::size_t j = 0; j < n; ++j) sorted[j] = x[order[j]];
  std::vector<double> point = quantiles(sorted);
  point.push_back(stddev(x));
  std::vector<std::size_t> count(n);
  return bootstrap_many(
      n, point,
      [&](std::span<const std::size_t> idx) {
        std::fill(count.begin(), count.end(), 0);
        for (std::size_t i : idx) ++count[i];
        std::size_t k = 0;
        for (std::size_t j = 0; j < n; ++j)
          for (std::size_t c = 0; c < count[order[j]]; ++c) sorted[k++] = x[order[j]];
        std::vector<double> out = quantiles(sorted);
        out.push_back(stddev(gather(x, idx)));  // in drawn order, as stddev_ci sums it
        return out;
      },
      bs);
}

}  // namespace auvdx::tuning
