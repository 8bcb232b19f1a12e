#pragma once
/// \file metrics.hpp
/// Performance indices of §4.1 sampled at t_k = kΔt, k = 0..N: MIAE = mean|e|, mean, std
/// (population) of x_e, y_e, z_e, θ_e, ψ_e; MIAC = mean|τ| (applied) of τ_u, τ_q, τ_r;
/// RMS‖e_L‖, RMS‖e_A‖; mean K (K = ½νᵀMν, true M). Also: time saturated per channel (the
/// intervals [t_k, t_{k+1}) whose starting sample commands beyond the limit), peak errors and
/// settling times. Readings R23–R25 (core/MODEL.md).
#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "auvdx/core/simulate.hpp"

namespace auvdx {

inline constexpr std::array<const char*, 5> kErrorNames{"x_e", "y_e", "z_e", "theta_e", "psi_e"};
inline constexpr std::array<const char*, 3> kTauNames{"tau_u", "tau_q", "tau_r"};

struct Indices {
  std::array<double, 5> miae{}, mean{}, std{}, peak{};
  std::array<std::optional<double>, 5> settling_s{};  ///< empty: never settles
  std::array<double, 3> miac{}, saturated_s{};
  double rms_e_L = 0, rms_e_A = 0, mean_K = 0;
  long samples = 0;

  /// The indices as (name, value) pairs in a fixed order, with the summary.json key names
  /// ("MIAE_x_e", "mean_x_e", "std_x_e", …, "MIAC_tau_u", …, "RMS_e_L", "RMS_e_A", "mean_K",
  /// "saturated_s_tau_u", …, "peak_x_e", …). Settling times are separate (they may be empty).
  std::vector<std::pair<std::string, double>> named() const;
  /// Value by key name as in named(); throws std::out_of_range on an unknown name.
  double get(const std::string& name) const;
  /// All index names in named() order.
  static std::vector<std::string> names();
};

/// Settling rule: e has settled at t_s when for all t ≥ t_s, |e − e_f| ≤ max(fraction·peak,
/// floor), where e_f is the mean over the final 10 % of the run and peak = max |e − e_f|.
struct SettlingRule {
  double fraction = 0.05;
  double floor_m = 0.02;
  double floor_rad = 0.005;
};

/// The running sums behind the indices (MetricsAccumulator's state; the batched runs keep the
/// same sums lane by lane, core/src/batch.cpp).
struct MetricsSums {
  static constexpr double kNoMax = -std::numeric_limits<double>::infinity();
  static constexpr double kNoMin = std::numeric_limits<double>::infinity();
  long n = 0;  ///< samples added
  std::array<double, 5> sum_abs{}, sum{}, sum_sq{}, peak{};
  /// Largest and smallest sample of each error series (a NaN sample passed over, as std::max
  /// and std::min pass over it): the settling band's peak deviation from any final value.
  std::array<double, 5> max{kNoMax, kNoMax, kNoMax, kNoMax, kNoMax};
  std::array<double, 5> min{kNoMin, kNoMin, kNoMin, kNoMin, kNoMin};
  std::array<double, 3> sum_abs_tau{};
  std::array<long, 3> sat_count{};
  double sum_eL2 = 0, sum_eA2 = 0, sum_K = 0;
};

/// One error series, sample by sample.
using SeriesView = std::span<const double>;

/// The indices from the sums, the five error series and the sample times `t` (t[k] of sample
/// k; at least sums.n of them): the one place the means, RMS values and settling times are
/// formed.
Indices finish_indices(const MetricsSums& sums, double dt, const SettlingRule& rule,
                       const std::array<SeriesView, 5>& series, const double* t);

/// Streaming accumulator of the indices; an observer for simulate(). Keeps the five error
/// series (reserved once) for the settling times.
class MetricsAccumulator {
 public:
  explicit MetricsAccumulator(double dt, long expected_samples = 0, SettlingRule rule = {});

  template <class T>
  void operator()(const Sample<T>& s) {
    std::array<double, 5> e;
    for (int i = 0; i < 5; ++i) e[i] = value_of(s.error[i]);
    std::array<double, 3> tau;
    std::array<bool, 3> sat = s.saturated;
    for (int i = 0; i < 3; ++i) tau[i] = value_of(s.tau[i]);
    add(s.t, e, tau, sat, value_of(s.kinetic_energy));
  }
  void add(double t, const std::array<double, 5>& e, const std::array<double, 3>& tau,
           const std::array<bool, 3>& saturated, double kinetic_energy);
  Indices finish() const;

 private:
  double dt_;
  SettlingRule rule_;
  MetricsSums s_;
  std::array<bool, 3> last_sat_{};
  std::vector<double> t_;
  std::array<std::vector<double>, 5> series_;
};

/// Keeps every sample in double (for timeseries.csv and figures).
struct TimeseriesRecorder {
  std::vector<Sample<double>> samples;
  void operator()(const Sample<double>& s) { samples.push_back(s); }
};

/// A double run with its indices (and optionally its time series).
struct RunResult {
  SimStatus status;
  Indices indices;
  std::vector<Sample<double>> timeseries;  ///< empty unless requested
};

RunResult run(const RunSpec& r, bool keep_timeseries = false);

}  // namespace auvdx
