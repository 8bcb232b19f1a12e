// Unit-cube designs: seeded pseudo-random points, digitally shifted Sobol points (Boost.Random),
// Saltelli's A/B/A_B design and Morris trajectories.
#include "auvdx/tuning/sampling.hpp"

#include <algorithm>
#include <boost/random/sobol.hpp>
#include <numeric>
#include <string>

namespace auvdx::tuning {

namespace {

void check_dimension(SampleMethod method, std::size_t d) {
  if (d == 0) throw InputError("code", "dimension", "is 0; allowed: at least one coordinate");
  if (method == SampleMethod::kSobol && d > sobol_max_dimension()) {
    throw InputError("code", "dimension",
                     std::to_string(d) + " coordinates exceed the Sobol table; allowed: 1 to " +
                         std::to_string(sobol_max_dimension()));
  }
}

PointSet random_points(std::size_t n, std::size_t d, std::uint64_t seed) {
  PointSet p(n, d);
  std::mt19937_64 rng(seed);
  for (std::size_t i = 0; i < n; ++i) {
    for (double& u : p.row(i)) u = next_unit(rng);
  }
  return p;
}

PointSet sobol_points(std::size_t n, std::size_t d, std::uint64_t seed) {
  static_assert(boost::random::sobol::max() == ~std::uint64_t{0},
                "the Sobol engine must give full 64-bit words");
  PointSet p(n, d);
  std::mt19937_64 rng(seed);
  std::vector<std::uint64_t> mask(d);
  for (auto& m : mask) m = rng();
  boost::random::sobol engine(d);
  for (std::size_t i = 0; i < n; ++i) {
    std::span<double> row = p.row(i);
    for (std::size_t j = 0; j < d; ++j) {
      // Point 0 of the sequence is the origin; the engine yields points 1, 2, … .
      const std::uint64_t bits = i == 0 ? std::uint64_t{0} : static_cast<std::uint64_t>(engine());
      row[j] = unit_from_bits(bits ^ mask[j]);
    }
  }
  return p;
}

}  // namespace

std::size_t sobol_max_dimension() {
  return boost::random::default_sobol_table::max_dimension;
}

std::size_t next_index(std::mt19937_64& rng, std::size_t n) {
  AUVDX_ASSERT(n >= 1, "an index needs a non-empty range");
  const auto k = static_cast<std::size_t>(next_unit(rng) * static_cast<double>(n));
  return std::min(k, n - 1);
}

PointSet unit_samples(SampleMethod method, std::size_t n, std::size_t d, std::uint64_t seed) {
  check_dimension(method, d);
  return method == SampleMethod::kSobol ? sobol_points(n, d, seed) : random_points(n, d, seed);
}

SaltelliDesign saltelli_design(SampleMethod method, std::size_t n, std::size_t d,
                               std::uint64_t seed, bool second_order) {
  check_dimension(method, d);
  check_dimension(method, 2 * d);
  const PointSet base = unit_samples(method, n, 2 * d, seed);
  SaltelliDesign s;
  s.n = n;
  s.d = d;
  s.second_order = second_order;
  s.points = PointSet(n * s.block_size(), d);
  for (std::size_t j = 0; j < n; ++j) {
    const std::span<const double> a = base.row(j).first(d), b = base.row(j).last(d);
    std::copy(a.begin(), a.end(), s.points.row(s.a_row(j)).begin());
    std::copy(b.begin(), b.end(), s.points.row(s.b_row(j)).begin());
    for (std::size_t i = 0; i < d; ++i) {
      std::span<double> ab = s.points.row(s.ab_row(j, i));
      std::copy(a.begin(), a.end(), ab.begin());
      ab[i] = b[i];
      if (second_order) {
        std::span<double> ba = s.points.row(s.ba_row(j, i));
        std::copy(b.begin(), b.end(), ba.begin());
        ba[i] = a[i];
      }
    }
  }
  return s;
}

MorrisDesign morris_design(std::size_t r, std::size_t d, int levels, std::uint64_t seed) {
  if (levels < 2 || levels % 2 != 0) {
    throw InputError("code", "levels",
                     "Morris grid of " + std::to_string(levels) +
                         " levels; allowed: an even number of levels, at least 2");
  }
  check_dimension(SampleMethod::kRandom, d);
  MorrisDesign m;
  m.r = r;
  m.d = d;
  m.levels = levels;
  const int half = levels / 2;  // Δ in grid steps
  const double top = levels - 1;
  m.delta = half / top;
  m.points = PointSet(r * (d + 1), d);
  m.factors.resize(r * d);
  m.steps.resize(r * d);
  std::mt19937_64 rng(seed);
  std::vector<int> index(d);
  std::vector<int> up(d);
  std::vector<std::size_t> order(d);
  for (std::size_t t = 0; t < r; ++t) {
    for (std::size_t i = 0; i < d; ++i) {
      const int base = static_cast<int>(next_index(rng, static_cast<std::size_t>(half)));
      up[i] = next_unit(rng) < 0.5 ? 1 : 0;
      index[i] = up[i] ? base : base + half;
    }
    std::iota(order.begin(), order.end(), std::size_t{0});
    for (std::size_t k = d; k > 1; --k) std::swap(order[k - 1], order[next_index(rng, k)]);
    for (std::size_t i = 0; i < d; ++i) m.points(m.row(t, 0), i) = index[i] / top;
    for (std::size_t k = 0; k < d; ++k) {
      const std::size_t f = order[k];
      index[f] += up[f] ? half : -half;
      m.factors[t * d + k] = f;
      m.steps[t * d + k] = up[f] ? m.delta : -m.delta;
      for (std::size_t i = 0; i < d; ++i) m.points(m.row(t, k + 1), i) = index[i] / top;
    }
  }
  return m;
}

}  // namespace auvdx::tuning
