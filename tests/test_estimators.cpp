// Estimators and designs of uncertainty and sensitivity studies, checked on hand-computed
// values and analytic functions (Ishigami for Sobol indices, linear functions for Morris).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "auvdx/core/constants.hpp"
#include "auvdx/core/errors.hpp"
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/sampling.hpp"

using namespace auvdx;
using namespace auvdx::tuning;

namespace {

// ---- quantiles, moments, intervals ---------------------------------------------------------

TEST(Estimators, QuantileType7MatchesHandValues) {
  const std::vector<double> x = {4, 2, 1, 3};  // sorted 1 2 3 4
  EXPECT_DOUBLE_EQ(quantile(x, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(quantile(x, 0.25), 1.75);  // h = 0.75
  EXPECT_DOUBLE_EQ(quantile(x, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile(x, 0.9), 3.7);  // h = 2.7
  EXPECT_DOUBLE_EQ(quantile(x, 1.0), 4.0);
  const std::vector<double> y = {3, 1, 4, 1, 5};  // sorted 1 1 3 4 5
  EXPECT_DOUBLE_EQ(quantile(y, 0.9), 4.6);        // h = 3.6
  EXPECT_DOUBLE_EQ(quantile(y, 0.3), 1.4);        // h = 1.2
  const std::vector<double> one = {7};
  EXPECT_DOUBLE_EQ(quantile(one, 0.3), 7.0);
  EXPECT_THROW(quantile(x, 1.5), InputError);
}

TEST(Estimators, MeanStddevAndStudentInterval) {
  const std::vector<double> x = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(mean(x), 5.0);
  EXPECT_NEAR(stddev(x), std::sqrt(32.0 / 7.0), 1e-14);  // divisor n − 1
  // x = 1..5: mean 3, s = √2.5, t_{4, 0.975} = 2.7764451051977987.
  const std::vector<double> z = {5, 1, 4, 2, 3};
  const Estimate m = mean_ci(z, 0.95);
  EXPECT_DOUBLE_EQ(m.value, 3.0);
  EXPECT_NEAR(m.lo, 1.0367568385224393, 1e-12);
  EXPECT_NEAR(m.hi, 4.9632431614775605, 1e-12);
  EXPECT_NEAR(normal_z(0.95), 1.959963984540054, 1e-14);
  EXPECT_THROW(mean_ci(z, 1.0), InputError);
}

TEST(Estimators, WilsonIntervalOnKnownCounts) {
  const Estimate a = wilson(0, 10), b = wilson(5, 10), c = wilson(10, 10), d = wilson(1, 20);
  EXPECT_DOUBLE_EQ(a.value, 0.0);
  EXPECT_NEAR(a.lo, 0.0, 1e-12);
  EXPECT_NEAR(a.hi, 0.277532800, 1e-9);
  EXPECT_DOUBLE_EQ(b.value, 0.5);
  EXPECT_NEAR(b.lo, 0.236593091, 1e-9);
  EXPECT_NEAR(b.hi, 0.763406909, 1e-9);
  EXPECT_NEAR(c.lo, 0.722467200, 1e-9);
  EXPECT_NEAR(c.hi, 1.0, 1e-12);
  EXPECT_NEAR(d.lo, 0.008881449, 1e-9);
  EXPECT_NEAR(d.hi, 0.236131193, 1e-9);
  // A wider level gives a wider interval.
  EXPECT_LT(wilson(5, 10, 0.99).lo, b.lo);
}

TEST(Estimators, CvarAndMeanPlusKStdOnHandValues) {
  std::vector<double> x = {7, 1, 10, 4, 2, 9, 3, 8, 6, 5};  // 1..10, shuffled
  EXPECT_DOUBLE_EQ(cvar(x, 0.0), 5.5);                      // the mean
  EXPECT_DOUBLE_EQ(cvar(x, 0.5), 8.0);                      // (10+9+8+7+6)/5
  EXPECT_DOUBLE_EQ(cvar(x, 0.75), 9.2);                     // m = 2.5: (10+9+0.5·8)/2.5
  EXPECT_NEAR(cvar(x, 0.85), 14.5 / 1.5, 1e-12);            // m = 1.5: (10+0.5·9)/1.5
  EXPECT_DOUBLE_EQ(cvar(x, 0.9), 10.0);                     // m = 1
  EXPECT_DOUBLE_EQ(cvar(x, 0.95), 10.0);                    // m < 1: the largest
  EXPECT_DOUBLE_EQ(cvar(x, 1.0), 10.0);
  const std::vector<double> y = {1, 2, 3, 4, 5};
  EXPECT_NEAR(mean_plus_k_std(y, 2.0), 6.16227766016838, 1e-12);
  EXPECT_DOUBLE_EQ(mean_plus_k_std(y, 0.0), 3.0);

  EXPECT_DOUBLE_EQ(parse_robust_aggregate("cvar:0.75", "f", "aggregate").apply(x), 9.2);
  EXPECT_DOUBLE_EQ(parse_robust_aggregate("quantile:0.25", "f", "aggregate").apply(y), 2.0);
  const RobustAggregate m = parse_robust_aggregate("mean+2*std", "f", "aggregate");
  EXPECT_EQ(m.kind, RobustAggregate::kMeanPlusKStd);
  EXPECT_NEAR(m.apply(y), 6.16227766016838, 1e-12);
  EXPECT_EQ(parse_robust_aggregate(m.spelling(), "f", "a").parameter, 2.0);
  for (const char* bad : {"cvar:1.5", "quantile:", "mean+*std", "mean+-1*std", "median", "cvar"}) {
    try {
      parse_robust_aggregate(bad, "space.yaml", "aggregate");
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "space.yaml");
      EXPECT_EQ(e.key(), "aggregate");
    }
  }
}

TEST(Estimators, BootstrapIntervalsAreSeededAndSizedLikeTheory) {
  // 2000 uniforms: the bootstrap interval of s has about the width of the delta method,
  // 2·z·SE(s) with SE(s) = √((m₄ − s⁴)/n) / (2s), m₄ the fourth central moment.
  const PointSet u = unit_samples(SampleMethod::kRandom, 2000, 1, 11);
  const std::vector<double>& x = u.data();
  const double s = stddev(x), m = mean(x);
  double m4 = 0;
  for (double v : x) m4 += std::pow(v - m, 4) / static_cast<double>(x.size());
  const double theory =
      2 * 1.959964 * std::sqrt((m4 - std::pow(s, 4)) / static_cast<double>(x.size())) / (2 * s);
  const Estimate a = stddev_ci(x, {0.95, 1000, 5}), b = stddev_ci(x, {0.95, 1000, 5});
  const Estimate c = stddev_ci(x, {0.95, 1000, 6});
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  EXPECT_NE(a.lo, c.lo);
  EXPECT_DOUBLE_EQ(a.value, s);
  EXPECT_LT(a.lo, s);
  EXPECT_GT(a.hi, s);
  EXPECT_GT(a.hi - a.lo, theory / 1.3);
  EXPECT_LT(a.hi - a.lo, theory * 1.3);
  const Estimate q = quantile_ci(x, 0.5, {0.95, 500, 3});
  EXPECT_DOUBLE_EQ(q.value, quantile(x, 0.5));
  EXPECT_LT(q.lo, q.value);
  EXPECT_GT(q.hi, q.value);
  EXPECT_LT(q.hi - q.lo, 0.1);  // the median of U(0, 1) is known to about ±0.02 here
}

TEST(Estimators, PairedComparisonOfCommonDraws) {
  const std::vector<double> b = {1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  std::vector<double> a = b;
  for (double& v : a) v += 0.5;
  a[5] = b[5];  // one tie
  const PairedComparison c = compare_paired(a, b);
  EXPECT_EQ(c.n, 6u);
  EXPECT_NEAR(c.mean_difference.value, 2.5 / 6, 1e-14);
  EXPECT_LT(c.mean_difference.lo, c.mean_difference.value);
  EXPECT_DOUBLE_EQ(c.fraction_a_lower.value, 0.0);
  EXPECT_NEAR(c.fraction_equal.value, 1.0 / 6, 1e-14);
  EXPECT_EQ(paired_differences(a, b)[0], 0.5);
}

// ---- designs -------------------------------------------------------------------------------

/// True when each 1-D projection of the first 2^k points has one point per interval of width
/// 2^−k, for every k up to log2(rows).
bool stratified(const PointSet& p) {
  for (std::size_t n = 1; n <= p.rows(); n *= 2) {
    for (std::size_t j = 0; j < p.cols(); ++j) {
      std::set<std::size_t> cells;
      for (std::size_t i = 0; i < n; ++i) {
        cells.insert(static_cast<std::size_t>(std::floor(p(i, j) * static_cast<double>(n))));
      }
      if (cells.size() != n) return false;
    }
  }
  return true;
}

TEST(Sampling, SobolPointsAreSeededScrambledAndStratified) {
  const PointSet a = unit_samples(SampleMethod::kSobol, 1024, 12, 7);
  const PointSet b = unit_samples(SampleMethod::kSobol, 1024, 12, 7);
  const PointSet c = unit_samples(SampleMethod::kSobol, 1024, 12, 8);
  EXPECT_EQ(a.data(), b.data());
  EXPECT_NE(a.data(), c.data());
  for (double u : a.data()) {
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
  EXPECT_TRUE(stratified(a));
  EXPECT_TRUE(stratified(c));
  // The scrambling moves the origin: the first point is not at 0 and differs per dimension.
  EXPECT_NE(a(0, 0), 0.0);
  EXPECT_NE(a(0, 0), a(0, 1));
  // Pseudo-random points are seeded too, and (almost surely) not stratified.
  const PointSet r = unit_samples(SampleMethod::kRandom, 1024, 12, 7);
  EXPECT_EQ(r.data(), unit_samples(SampleMethod::kRandom, 1024, 12, 7).data());
  EXPECT_NE(r.data(), unit_samples(SampleMethod::kRandom, 1024, 12, 8).data());
  EXPECT_FALSE(stratified(r));
  EXPECT_THROW(unit_samples(SampleMethod::kSobol, 4, sobol_max_dimension() + 1, 1), InputError);
  EXPECT_THROW(unit_samples(SampleMethod::kRandom, 4, 0, 1), InputError);
}

TEST(Sampling, SaltelliBlocksShareTheirBaseRows) {
  const SaltelliDesign s = saltelli_design(SampleMethod::kSobol, 8, 3, 4, true);
  ASSERT_EQ(s.points.rows(), 8u * (2 * 3 + 2));
  for (std::size_t j = 0; j < s.n; ++j) {
    for (std::size_t i = 0; i < s.d; ++i) {
      for (std::size_t k = 0; k < s.d; ++k) {
        const double a = s.points(s.a_row(j), k), b = s.points(s.b_row(j), k);
        EXPECT_EQ(s.points(s.ab_row(j, i), k), k == i ? b : a);
        EXPECT_EQ(s.points(s.ba_row(j, i), k), k == i ? a : b);
      }
    }
  }
  // A and B are the two halves of one 2d-dimensional Sobol set.
  const PointSet base = unit_samples(SampleMethod::kSobol, 8, 6, 4);
  EXPECT_EQ(s.points(s.b_row(5), 2), base(5, 5));
}

TEST(Sampling, MorrisTrajectoriesStepOneFactorByDelta) {
  const MorrisDesign m = morris_design(30, 5, 4, 9);
  EXPECT_DOUBLE_EQ(m.delta, 4.0 / 6.0);
  std::set<double> starts;
  for (std::size_t t = 0; t < m.r; ++t) {
    std::set<std::size_t> seen;
    starts.insert(m.points(m.row(t, 0), 0));
    for (std::size_t k = 0; k < m.d; ++k) {
      const std::size_t f = m.factor(t, k);
      seen.insert(f);
      for (std::size_t i = 0; i < m.d; ++i) {
        const double before = m.points(m.row(t, k), i), after = m.points(m.row(t, k + 1), i);
        const double level = after * 3.0;  // p − 1 = 3
        EXPECT_NEAR(level, std::round(level), 1e-12);
        EXPECT_GE(after, 0.0);
        EXPECT_LE(after, 1.0);
        EXPECT_NEAR(after - before, i == f ? m.step(t, k) : 0.0, 1e-12);
      }
    }
    EXPECT_EQ(seen.size(), m.d);  // every factor once per trajectory
  }
  EXPECT_GT(starts.size(), 2u);  // random starts reach all four levels
  EXPECT_NE(morris_design(30, 5, 4, 10).points.data(), m.points.data());
  EXPECT_EQ(morris_design(30, 5, 4, 9).points.data(), m.points.data());
  EXPECT_THROW(morris_design(3, 5, 5, 1), InputError);
}

// ---- Sobol indices of the Ishigami function ------------------------------------------------

struct Ishigami {
  double a = 7, b = 0.1;
  double f(std::span<const double> u) const {
    const double x1 = -kPi + 2 * kPi * u[0], x2 = -kPi + 2 * kPi * u[1];
    const double x3 = -kPi + 2 * kPi * u[2];
    return std::sin(x1) + a * std::sin(x2) * std::sin(x2) + b * std::pow(x3, 4) * std::sin(x1);
  }
  // Closed form: V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V13 = 8b²π⁸/225, V3 = V12 = V23 = 0.
  double v1() const { return 0.5 * std::pow(1 + b * std::pow(kPi, 4) / 5, 2); }
  double v2() const { return a * a / 8; }
  double v13() const { return 8 * b * b * std::pow(kPi, 8) / 225; }
  double v() const { return v1() + v2() + v13(); }
  std::vector<double> first() const { return {v1() / v(), v2() / v(), 0.0}; }
  std::vector<double> total() const { return {(v1() + v13()) / v(), v2() / v(), v13() / v()}; }
};

SobolIndices ishigami_indices(std::size_t n, bool second_order) {
  const Ishigami g;
  const SaltelliDesign s = saltelli_design(SampleMethod::kSobol, n, 3, 2024, second_order);
  std::vector<double> y(s.points.rows());
  for (std::size_t k = 0; k < y.size(); ++k) y[k] = g.f(s.points.row(k));
  return sobol_indices(s, y, {0.95, 1000, 17});
}

void expect_inside(const Estimate& e, double truth, const char* what, std::size_t i) {
  EXPECT_LE(e.lo, truth) << what << i;
  EXPECT_GE(e.hi, truth) << what << i;
  EXPECT_LE(e.lo, e.value) << what << i;
  EXPECT_GE(e.hi, e.value) << what << i;
}

TEST(Sobol, IshigamiIndicesLieInTheirIntervalsWhichShrinkWithN) {
  const Ishigami g;
  const std::vector<double> s1 = g.first(), st = g.total();
  EXPECT_NEAR(s1[0], 0.3139, 1e-4);  // the rounded literature values, as a check of the form
  EXPECT_NEAR(st[2], 0.2437, 1e-4);
  const SobolIndices small = ishigami_indices(1024, false);
  const SobolIndices large = ishigami_indices(8192, false);
  EXPECT_NEAR(large.variance, g.v(), 0.05 * g.v());
  for (std::size_t i = 0; i < 3; ++i) {
    for (const SobolIndices* r : {&small, &large}) {
      expect_inside(r->first[i], s1[i], "S", i);
      expect_inside(r->total[i], st[i], "ST", i);
    }
    const double w1s = small.first[i].hi - small.first[i].lo;
    const double w1l = large.first[i].hi - large.first[i].lo;
    const double wts = small.total[i].hi - small.total[i].lo;
    const double wtl = large.total[i].hi - large.total[i].lo;
    // 8× the rows: about √8 ≈ 2.8× narrower.
    EXPECT_GT(w1s / w1l, 2.0) << i;
    EXPECT_GT(wts / wtl, 2.0) << i;
    EXPECT_LT(w1l, 0.08) << i;
    EXPECT_LT(wtl, 0.08) << i;
    EXPECT_NEAR(large.first[i].value, s1[i], 0.03) << i;
    EXPECT_NEAR(large.total[i].value, st[i], 0.03) << i;
  }
  for (const SobolIndices* r : {&small, &large}) {
    for (std::size_t i = 0; i < 3; ++i) {
      std::printf(
          "N = %zu  S%zu = %.4f [%.4f, %.4f] (exact %.4f)  ST%zu = %.4f [%.4f, %.4f] "
          "(exact %.4f)\n",
          r->n, i + 1, r->first[i].value, r->first[i].lo, r->first[i].hi, s1[i], i + 1,
          r->total[i].value, r->total[i].lo, r->total[i].hi, st[i]);
    }
  }
}

TEST(Sobol, IshigamiSecondOrderIndexOfX1X3) {
  const Ishigami g;
  const SobolIndices r = ishigami_indices(8192, true);
  ASSERT_EQ(r.second.size(), 9u);
  expect_inside(r.s2(0, 2), g.v13() / g.v(), "S13", 0);
  expect_inside(r.s2(0, 1), 0.0, "S12", 0);
  expect_inside(r.s2(1, 2), 0.0, "S23", 0);
  EXPECT_GT(r.s2(0, 2).lo, 0.1);  // the interaction is found, not only allowed
}

TEST(Sobol, ConstantOutputGivesZeroIndices) {
  const SaltelliDesign s = saltelli_design(SampleMethod::kRandom, 16, 2, 1);
  const std::vector<double> y(s.points.rows(), 3.0);
  const SobolIndices r = sobol_indices(s, y, {0.95, 50, 1});
  EXPECT_EQ(r.variance, 0.0);
  EXPECT_EQ(r.first[0].value, 0.0);
  EXPECT_EQ(r.total[1].hi, 0.0);
}

// ---- Morris elementary effects -------------------------------------------------------------

TEST(Morris, LinearEffectsAreTheCoefficientsAndAnInactiveFactorIsZero) {
  const std::vector<double> c = {3.0, -2.0, 0.5, 0.0};  // x4 does not enter f
  const MorrisDesign m = morris_design(20, 4, 4, 3);
  std::vector<double> y;
  for (std::size_t k = 0; k < m.points.rows(); ++k) {
    const auto x = m.points.row(k);
    y.push_back(c[0] * x[0] + c[1] * x[1] + c[2] * x[2]);
  }
  const std::vector<MorrisEffects> e = morris_effects(m, y, {0.95, 200, 1});
  ASSERT_EQ(e.size(), 4u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_NEAR(e[i].mu_star.value, std::abs(c[i]), 1e-12) << i;
    EXPECT_NEAR(e[i].mu.value, c[i], 1e-12) << i;
    EXPECT_NEAR(e[i].sigma.value, 0.0, 1e-12) << i;
    EXPECT_NEAR(e[i].mu_star.lo, std::abs(c[i]), 1e-12) << i;
    EXPECT_NEAR(e[i].mu_star.hi, std::abs(c[i]), 1e-12) << i;
    std::printf("factor %zu: mu = %.15g  mu* = %.15g  sigma = %.3g\n", i + 1, e[i].mu.value,
                e[i].mu_star.value, e[i].sigma.value);
  }
  EXPECT_EQ(e[3].mu_star.value, 0.0);
  EXPECT_EQ(e[3].mu_star.hi, 0.0);
  EXPECT_EQ(e[3].sigma.value, 0.0);
  EXPECT_EQ(e[3].effects.size(), 20u);
}

TEST(Morris, InteractionShowsAsSpread) {
  // f = x1·x2 + x3: the effect of x1 is x2 (varies: σ > 0), of x3 is 1 (σ = 0).
  const MorrisDesign m = morris_design(40, 3, 6, 5);
  std::vector<double> y;
  for (std::size_t k = 0; k < m.points.rows(); ++k) {
    const auto x = m.points.row(k);
    y.push_back(x[0] * x[1] + x[2]);
  }
  const std::vector<MorrisEffects> e = morris_effects(m, y, {0.95, 200, 2});
  EXPECT_GT(e[0].sigma.value, 0.1);
  EXPECT_GT(e[0].sigma.lo, 0.0);
  EXPECT_NEAR(e[2].mu_star.value, 1.0, 1e-12);
  EXPECT_NEAR(e[2].sigma.value, 0.0, 1e-12);
  // Each effect of x1 is the value x2 held at that step: within [0, 1].
  for (double v : e[0].effects) {
    EXPECT_GE(v, -1e-12);
    EXPECT_LE(v, 1.0 + 1e-12);
  }
}

// ---- rank correlation ----------------------------------------------------------------------

TEST(RankCorrelation, RanksAverageTies) {
  const std::vector<double> x = {10, 20, 20, 5, 20};
  // sorted: 5 (1), 10 (2), 20 20 20 (3, 4, 5 → 4 each)
  EXPECT_EQ(ranks(x), (std::vector<double>{2, 4, 4, 1, 4}));
}

TEST(RankCorrelation, SpearmanOfMonotoneAndHandValues) {
  std::vector<double> x, up, down;
  for (int i = 0; i < 50; ++i) {
    x.push_back(0.1 * i - 2.0);
    up.push_back(std::exp(x.back()));                 // monotone increasing, not linear
    down.push_back(-x.back() * x.back() * x.back());  // monotone decreasing
  }
  EXPECT_DOUBLE_EQ(spearman(x, up), 1.0);
  EXPECT_DOUBLE_EQ(spearman(x, down), -1.0);
  // Hand value without ties: ρ = 1 − 6Σd²/(n(n²−1)); ranks of b: 2 1 4 3 5, Σd² = 4, n = 5.
  const std::vector<double> a = {1, 2, 3, 4, 5}, b = {0.2, 0.1, 0.4, 0.3, 0.5};
  EXPECT_NEAR(spearman(a, b), 1.0 - 6.0 * 4.0 / (5.0 * 24.0), 1e-15);
  const std::vector<double> c = {3, 3, 3, 3, 3};
  EXPECT_EQ(spearman(a, c), 0.0);
}

TEST(RankCorrelation, IndependentSamplesGiveSmallRho) {
  const PointSet u = unit_samples(SampleMethod::kRandom, 4000, 2, 7);
  std::vector<double> x, y;
  for (std::size_t i = 0; i < u.rows(); ++i) {
    x.push_back(u(i, 0));
    y.push_back(u(i, 1));
  }
  // Under independence ρ has standard deviation 1/√(n − 1) ≈ 0.016.
  EXPECT_LT(std::abs(spearman(x, y)), 0.06);
}

TEST(Estimators, QuantilesAndStddevFromOneResampleSetMatchSeparateCalls) {
  const PointSet u = unit_samples(SampleMethod::kRandom, 300, 1, 11);
  std::vector<double> x;
  for (std::size_t i = 0; i < u.rows(); ++i) x.push_back(std::exp(3.0 * u(i, 0)));
  const Bootstrap bs{0.9, 300, 4};
  const std::vector<double> qs = {0.05, 0.5, 0.95};
  const std::vector<Estimate> e = quantiles_stddev_ci(x, qs, bs);
  ASSERT_EQ(e.size(), 4u);
  for (std::size_t k = 0; k < qs.size(); ++k) {
    const Estimate one = quantile_ci(x, qs[k], bs);
    EXPECT_EQ(e[k].value, one.value);
    EXPECT_EQ(e[k].lo, one.lo);
    EXPECT_EQ(e[k].hi, one.hi);
    EXPECT_LT(e[k].lo, e[k].hi);
  }
  const Estimate sd = stddev_ci(x, bs);
  EXPECT_EQ(e[3].value, sd.value);
  EXPECT_EQ(e[3].lo, sd.lo);
  EXPECT_EQ(e[3].hi, sd.hi);
}

}  // namespace
