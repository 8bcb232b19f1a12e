#pragma once
/// \file estimators.hpp
/// Statistics of uncertainty and sensitivity studies, as public functions of samples and
/// values (no simulation inside), so each can be checked on analytic functions.
///
/// Conventions:
///  - quantiles are type 7 of Hyndman & Fan (numpy's default): for sorted x₀ ≤ … ≤ x_{n−1},
///    h = (n − 1)q and Q(q) = x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋₊₁ − x_⌊h⌋);
///  - the standard deviation is the sample one (divisor n − 1);
///  - `level` is a two-sided confidence level in (0, 1), e.g. 0.95;
///  - bootstrap intervals are percentile intervals: the type-7 quantiles α/2 and 1 − α/2 of the
///    statistic over `resamples` resamples with replacement, drawn from std::mt19937_64(seed)
///    (deterministic for a seed on every platform);
///  - larger values are worse (costs, errors): CVaR and the failure side look at the upper tail.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "auvdx/tuning/sampling.hpp"

namespace auvdx::tuning {

/// A point estimate with its confidence interval [lo, hi].
struct Estimate {
  double value = 0;
  double lo = 0, hi = 0;
};

/// Bootstrap settings shared by every resampled interval.
struct Bootstrap {
  double level = 0.95;
  std::size_t resamples = 1000;
  std::uint64_t seed = 1;
};

/// Type-7 quantile of x (any order; n ≥ 1, 0 ≤ q ≤ 1).
double quantile(std::span<const double> x, double q);
/// The same for x already sorted ascending.
double quantile_sorted(std::span<const double> x, double q);
double mean(std::span<const double> x);
/// Sample standard deviation (n ≥ 2).
double stddev(std::span<const double> x);

/// Two-sided standard-normal quantile z with P(|Z| ≤ z) = level (1.959964 at 0.95).
double normal_z(double level);

/// The mean with its normal-theory interval: mean ± t_{n−1}·s/√n, t the Student quantile
/// (n ≥ 2). With zero spread the interval is the mean itself.
Estimate mean_ci(std::span<const double> x, double level = 0.95);
/// The sample standard deviation with a bootstrap interval (n ≥ 2).
Estimate stddev_ci(std::span<const double> x, const Bootstrap& bs = {});
/// The type-7 quantile q with a bootstrap interval (n ≥ 1).
Estimate quantile_ci(std::span<const double> x, double q, const Bootstrap& bs = {});

/// The percentile bootstrap interval of any statistic of n rows: `stat` receives the row
/// indices of one resample (n of them, drawn with replacement); `value` is the statistic of
/// the original rows (reported as Estimate::value).
Estimate bootstrap(std::size_t n, double value,
                   const std::function<double(std::span<const std::size_t>)>& stat,
                   const Bootstrap& bs);

/// A proportion k/n with its Wilson score interval (probability of failure): with
/// p̂ = k/n and z = normal_z(level),
///   centre = (p̂ + z²/2n)/(1 + z²/n), half-width = z/(1 + z²/n)·√(p̂(1 − p̂)/n + z²/4n²).
/// n ≥ 1, k ≤ n; the interval stays in [0, 1] and is not degenerate at k = 0 or k = n.
Estimate wilson(std::size_t k, std::size_t n, double level = 0.95);

/// Paired comparison of two systems on the same draws (common random numbers): d_i = a_i − b_i.
struct PairedComparison {
  std::size_t n = 0;
  Estimate mean_difference;  ///< mean of d with its normal-theory interval
  double stddev_difference = 0;
  Estimate fraction_a_lower;  ///< share of draws with a_i < b_i, Wilson interval
  Estimate fraction_equal;    ///< share of draws with a_i == b_i, Wilson interval
};
std::vector<double> paired_differences(std::span<const double> a, std::span<const double> b);
PairedComparison compare_paired(std::span<const double> a, std::span<const double> b,
                                double level = 0.95);

// ---- robust aggregates (larger is worse) -------------------------------------------------

/// Conditional value at risk: the mean of the worst (1 − q) share of the sample, 0 ≤ q ≤ 1.
/// Fractional-sample convention (the exact CVaR of the empirical distribution, continuous in
/// q): with the sample sorted descending y₁ ≥ y₂ ≥ … and tail mass m = (1 − q)·n, the first ⌊m⌋
/// values count fully and the next one with weight m − ⌊m⌋; the sum is divided by m. So
/// CVaR(0) is the mean, and as q → 1 (m < 1, including q = 1) it is the largest value.
double cvar(std::span<const double> x, double q);
/// mean + k·stddev (sample standard deviation; n ≥ 2, or n = 1 with stddev 0).
double mean_plus_k_std(std::span<const double> x, double k);

/// A robust aggregate of K sampled costs, spelled "quantile:Q", "cvar:Q" (0 ≤ Q ≤ 1) or
/// "mean+K*std" (K ≥ 0, e.g. "mean+2*std").
struct RobustAggregate {
  enum Kind { kQuantile, kCvar, kMeanPlusKStd } kind = kQuantile;
  double parameter = 0.5;
  double apply(std::span<const double> costs) const;
  std::string spelling() const;
};
/// Parses a spelling; InputError(source, key, "…; allowed: quantile:Q, cvar:Q with Q in
/// [0, 1], mean+K*std with K ≥ 0") otherwise.
RobustAggregate parse_robust_aggregate(const std::string& text, const std::string& source,
                                       const std::string& key);

// ---- variance-based sensitivity (Sobol indices) ------------------------------------------

/// Sobol indices from the outputs y of a SaltelliDesign (y[k] = f(design.points.row(k))),
/// with V the variance (divisor 2N) of the 2N outputs f(A), f(B):
///   first order (Saltelli 2010):  S_i  = (1/N)·Σ_j f(B)_j (f(A_B^(i))_j − f(A)_j) / V
///   total (Jansen 1999):          ST_i = (1/2N)·Σ_j (f(A)_j − f(A_B^(i))_j)² / V
///   second order (Saltelli 2002): S_ik = (1/N)·Σ_j (f(B_A^(i))_j f(A_B^(k))_j − f(A)_j f(B)_j)/V
///                                        − S_i − S_k           (second-order designs only)
/// Intervals: bootstrap over the N base rows (whole blocks). Constant outputs (V = 0) give
/// indices 0 with empty intervals.
struct SobolIndices {
  std::size_t n = 0, d = 0;
  double variance = 0;
  std::vector<Estimate> first, total;
  std::vector<Estimate> second;  ///< d×d row-major, i < k filled, empty without second order
  const Estimate& s2(std::size_t i, std::size_t k) const { return second[i * d + k]; }
};
SobolIndices sobol_indices(const SaltelliDesign& design, std::span<const double> y,
                           const Bootstrap& bs = {});

// ---- elementary effects (Morris screening) -----------------------------------------------

/// Elementary effects of a MorrisDesign's outputs y (y[k] = f(design.points.row(k))):
/// EE = (f(after) − f(before))/step per trajectory and factor; μ their mean, μ* the mean of
/// |EE|, σ their sample standard deviation (0 for a single trajectory); bootstrap intervals over
/// the r trajectories.
struct MorrisEffects {
  Estimate mu, mu_star, sigma;
  std::vector<double> effects;  ///< the r elementary effects, trajectory order
};
std::vector<MorrisEffects> morris_effects(const MorrisDesign& design, std::span<const double> y,
                                          const Bootstrap& bs = {});

// ---- rank correlation (screening the parameters of a Monte Carlo sample) -----------------

/// The ranks 1..n of x (ascending), ties sharing their average rank.
std::vector<double> ranks(std::span<const double> x);
/// Spearman's rank correlation ρ of the pairs (x_i, y_i): Pearson's correlation of their
/// ranks (ties averaged), in [−1, 1]; 0 when x or y is constant. x and y of one size n ≥ 2.
double spearman(std::span<const double> x, std::span<const double> y);

/// The type-7 quantiles `qs` of x and its sample standard deviation, each with its bootstrap
/// interval, from one set of resamples (one sort per resample instead of one per statistic).
/// Returns qs.size() + 1 estimates: the quantiles in the order of qs, then the standard
/// deviation; each equals quantile_ci(x, q, bs) and stddev_ci(x, bs) with the same bs (the same
/// resamples). n ≥ 2.
std::vector<Estimate> quantiles_stddev_ci(std::span<const double> x, std::span<const double> qs,
                                          const Bootstrap& bs = {});

}  // namespace auvdx::tuning
