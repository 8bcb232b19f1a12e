#pragma once
/// \file sampling.hpp
/// Points of the unit cube for uncertainty and sensitivity studies. Every design here is a set
/// of points u ∈ [0, 1)^d (Morris: [0, 1]^d); an UncertaintySpec maps each point to parameter
/// values by the inverse CDF of each distribution, so the same points drive pseudo-random and
/// Sobol sampling, and two controllers given the same points see the same draws (common
/// random numbers).
///
/// Everything is deterministic for a seed, on every platform: the pseudo-random stream is
/// std::mt19937_64 (its output is fixed by the C++ standard) with the mapping
/// u = (x >> 11)·2⁻⁵³ written here, never a library distribution whose output differs
/// between standard libraries.
#include <cstddef>
#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx::tuning {

enum class SampleMethod { kRandom, kSobol };
/// The one name table of SampleMethod: "random", "sobol".
inline constexpr EnumNames<SampleMethod, 2> kSampleMethodNames{
    {{{SampleMethod::kRandom, "random"}, {SampleMethod::kSobol, "sobol"}}}};

/// The largest dimension of a Sobol point set (Boost.Random's direction-number table).
std::size_t sobol_max_dimension();

/// The portable map of one 64-bit word to [0, 1): its top 53 bits times 2⁻⁵³.
inline double unit_from_bits(std::uint64_t x) {
  return static_cast<double>(x >> 11) * 0x1.0p-53;
}
/// The next uniform number in [0, 1) of `rng` (portable: see unit_from_bits).
inline double next_unit(std::mt19937_64& rng) {
  return unit_from_bits(rng());
}
/// A uniform index in [0, n) (n ≥ 1), portable: floor(u·n), clamped.
std::size_t next_index(std::mt19937_64& rng, std::size_t n);

/// A row-major matrix of points: rows() points of cols() coordinates.
class PointSet {
 public:
  PointSet() = default;
  PointSet(std::size_t rows, std::size_t cols) : rows_(rows), cols_(cols), data_(rows * cols) {}

  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return cols_; }
  std::span<const double> row(std::size_t i) const {
    AUVDX_ASSERT(i < rows_, "point index out of range");
    return {data_.data() + i * cols_, cols_};
  }
  std::span<double> row(std::size_t i) {
    AUVDX_ASSERT(i < rows_, "point index out of range");
    return {data_.data() + i * cols_, cols_};
  }
  double operator()(std::size_t i, std::size_t j) const { return row(i)[j]; }
  double& operator()(std::size_t i, std::size_t j) { return row(i)[j]; }
  const std::vector<double>& data() const { return data_; }

 private:
  std::size_t rows_ = 0, cols_ = 0;
  std::vector<double> data_;
};

/// n points of [0, 1)^d.
///  - random: independent uniforms from std::mt19937_64(seed), row by row.
///  - sobol: the Sobol sequence of Boost.Random (`boost::random::sobol`, Joe–Kuo direction
///    numbers), starting with its origin point 0 (Boost's engine starts at the second point
///    of the sequence; the origin is prepended so that the first 2^k points form the full
///    net), scrambled by a random digital shift: coordinate j of every point has its 64 bits
///    XOR-ed with one mask per dimension drawn from std::mt19937_64(seed). The shift keeps
///    every stratification property of the sequence (each 1-D projection of the first 2^k
///    points has exactly one point in each interval [m·2⁻ᵏ, (m+1)·2⁻ᵏ)) and makes the point
///    set an unbiased sample for every seed. Use n a power of two for the balance to hold.
/// InputError("code", "dimension", …) when d is 0 or, for sobol, above sobol_max_dimension().
PointSet unit_samples(SampleMethod method, std::size_t n, std::size_t d, std::uint64_t seed);

/// Saltelli's design for Sobol indices over d parameters with N base rows: base points of
/// dimension 2d (unit_samples(method, N, 2d, seed)); A = the first d coordinates, B = the last
/// d; A_B^(i) = A with column i taken from B; with second order also B_A^(i) = B with column i
/// from A. Points are grouped by base row j, in blocks of block_size() rows:
///   A_j, B_j, A_B^(1)_j, …, A_B^(d)_j [, B_A^(1)_j, …, B_A^(d)_j]
/// so the first N' blocks are the design of N' base rows (estimates can be followed as N
/// grows) and a bootstrap resamples whole blocks. N(d + 2) points, or N(2d + 2).
struct SaltelliDesign {
  std::size_t n = 0;  ///< base rows N
  std::size_t d = 0;  ///< parameters
  bool second_order = false;
  PointSet points;

  std::size_t block_size() const { return second_order ? 2 * d + 2 : d + 2; }
  std::size_t a_row(std::size_t j) const { return j * block_size(); }
  std::size_t b_row(std::size_t j) const { return j * block_size() + 1; }
  std::size_t ab_row(std::size_t j, std::size_t i) const { return j * block_size() + 2 + i; }
  std::size_t ba_row(std::size_t j, std::size_t i) const {
    AUVDX_ASSERT(second_order, "B_A rows exist only in a second-order design");
    return j * block_size() + 2 + d + i;
  }
};
SaltelliDesign saltelli_design(SampleMethod method, std::size_t n, std::size_t d,
                               std::uint64_t seed, bool second_order = false);

/// Morris's one-at-a-time design: r trajectories of d + 1 points on the p-level grid
/// {0, 1/(p−1), …, 1}^d (p even, ≥ 2), step Δ = p/(2(p−1)). Each trajectory starts at a
/// random grid point whose coordinates leave room for the step (x_i ≤ 1 − Δ, or x_i ≥ Δ for a
/// downward step), then changes the coordinates one at a time, in a random order, each by
/// +Δ or −Δ (random direction). Deterministic for a seed (std::mt19937_64).
/// Trajectory t occupies rows t(d + 1) … t(d + 1) + d; its step k (1 ≤ k ≤ d) goes from row
/// t(d+1)+k−1 to row t(d+1)+k, changing coordinate factor(t, k−1) by step(t, k−1).
/// The grid includes 0 and 1: map it through distributions bounded on both sides (uniform,
/// truncated normal, discrete), since an unbounded one's end quantiles are far in its tails.
struct MorrisDesign {
  std::size_t r = 0, d = 0;
  int levels = 0;
  double delta = 0;
  PointSet points;                   ///< r(d + 1) rows
  std::vector<std::size_t> factors;  ///< r·d: the coordinate each step changes
  std::vector<double> steps;         ///< r·d: +Δ or −Δ

  std::size_t factor(std::size_t t, std::size_t k) const { return factors[t * d + k]; }
  double step(std::size_t t, std::size_t k) const { return steps[t * d + k]; }
  std::size_t row(std::size_t t, std::size_t k) const { return t * (d + 1) + k; }
};
/// InputError("code", "levels", …) unless levels is even and ≥ 2; InputError("code",
/// "dimension", …) when d is 0.
MorrisDesign morris_design(std::size_t r, std::size_t d, int levels, std::uint64_t seed);

}  // namespace auvdx::tuning
