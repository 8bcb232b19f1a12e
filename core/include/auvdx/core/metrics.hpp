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

/// Every index of one run, in the one order of every list of indices (named(), names(),
/// summary.json, sweep.csv, samples.csv): MIAE, mean, std of the five errors; MIAC of the
/// three inputs; RMS‖e_L‖, RMS‖e_A‖, mean K; time saturated per input; peak of each error.
enum class IndexId : unsigned char {
  kMiaeX,
  kMiaeY,
  kMiaeZ,
  kMiaeTheta,
  kMiaePsi,
  kMeanX,
  kMeanY,
  kMeanZ,
  kMeanTheta,
  kMeanPsi,
  kStdX,
  kStdY,
  kStdZ,
  kStdTheta,
  kStdPsi,
  kMiacU,
  kMiacQ,
  kMiacR,
  kRmsEL,
  kRmsEA,
  kMeanK,
  kSaturatedU,
  kSaturatedQ,
  kSaturatedR,
  kPeakX,
  kPeakY,
  kPeakZ,
  kPeakTheta,
  kPeakPsi,
};
inline constexpr std::size_t kIndexCount = 29;

/// What the code knows about one index: its summary.json key name, its display label and unit,
/// whether it is smooth in the parameters (a sum over the samples of smooth functions of the
/// state: differentiable through the Jet path; peak errors, a maximum over the samples, and
/// saturated times, a count of intervals, are not) and whether it is a row of the paper's
/// Table 2 (§4.1; the rows in table order are the paper's row order).
struct IndexInfo {
  IndexId id;
  const char* name;   ///< e.g. "MIAE_theta_e"
  const char* label;  ///< e.g. "MIAE θ_e"
  const char* unit;   ///< e.g. "rad"
  bool smooth;
  bool table2;
};

/// The one table of the indices, in IndexId order (kIndexInfo[i].id is IndexId(i)).
inline constexpr std::array<IndexInfo, kIndexCount> kIndexInfo{{
    {IndexId::kMiaeX, "MIAE_x_e", "MIAE x_e", "m", true, true},
    {IndexId::kMiaeY, "MIAE_y_e", "MIAE y_e", "m", true, true},
    {IndexId::kMiaeZ, "MIAE_z_e", "MIAE z_e", "m", true, true},
    {IndexId::kMiaeTheta, "MIAE_theta_e", "MIAE θ_e", "rad", true, true},
    {IndexId::kMiaePsi, "MIAE_psi_e", "MIAE ψ_e", "rad", true, true},
    {IndexId::kMeanX, "mean_x_e", "mean x_e", "m", true, true},
    {IndexId::kMeanY, "mean_y_e", "mean y_e", "m", true, true},
    {IndexId::kMeanZ, "mean_z_e", "mean z_e", "m", true, true},
    {IndexId::kMeanTheta, "mean_theta_e", "mean θ_e", "rad", true, true},
    {IndexId::kMeanPsi, "mean_psi_e", "mean ψ_e", "rad", true, true},
    {IndexId::kStdX, "std_x_e", "std x_e", "m", true, true},
    {IndexId::kStdY, "std_y_e", "std y_e", "m", true, true},
    {IndexId::kStdZ, "std_z_e", "std z_e", "m", true, true},
    {IndexId::kStdTheta, "std_theta_e", "std θ_e", "rad", true, true},
    {IndexId::kStdPsi, "std_psi_e", "std ψ_e", "rad", true, true},
    {IndexId::kMiacU, "MIAC_tau_u", "MIAC τ_u", "N", true, true},
    {IndexId::kMiacQ, "MIAC_tau_q", "MIAC τ_q", "N·m", true, true},
    {IndexId::kMiacR, "MIAC_tau_r", "MIAC τ_r", "N·m", true, true},
    {IndexId::kRmsEL, "RMS_e_L", "RMS ‖e_L‖", "m", true, true},
    {IndexId::kRmsEA, "RMS_e_A", "RMS ‖e_A‖", "rad", true, true},
    {IndexId::kMeanK, "mean_K", "mean K", "J", true, true},
    {IndexId::kSaturatedU, "saturated_s_tau_u", "saturated τ_u", "s", false, false},
    {IndexId::kSaturatedQ, "saturated_s_tau_q", "saturated τ_q", "s", false, false},
    {IndexId::kSaturatedR, "saturated_s_tau_r", "saturated τ_r", "s", false, false},
    {IndexId::kPeakX, "peak_x_e", "peak x_e", "m", false, false},
    {IndexId::kPeakY, "peak_y_e", "peak y_e", "m", false, false},
    {IndexId::kPeakZ, "peak_z_e", "peak z_e", "m", false, false},
    {IndexId::kPeakTheta, "peak_theta_e", "peak θ_e", "rad", false, false},
    {IndexId::kPeakPsi, "peak_psi_e", "peak ψ_e", "rad", false, false},
}};

/// The position of `id` in kIndexInfo, named(), names() and values().
constexpr std::size_t index_position(IndexId id) {
  return static_cast<std::size_t>(id);
}
constexpr const IndexInfo& index_info(IndexId id) {
  return kIndexInfo[index_position(id)];
}
/// The index called `name`; InputError(source, name, "unknown index; allowed: …") listing
/// every name in table order otherwise. Resolve once, then address values by IndexId.
IndexId resolve_index(const std::string& name, const std::string& source = "code");
/// The smooth indices (IndexInfo::smooth), in table order.
const std::vector<IndexId>& smooth_indices();
/// The rows of the paper's Table 2 (IndexInfo::table2), in table order.
const std::vector<IndexId>& table2_indices();

struct Indices {
  std::array<double, 5> miae{}, mean{}, std{}, peak{};
  std::array<std::optional<double>, 5> settling_s{};  ///< empty: never settles
  std::array<double, 3> miac{}, saturated_s{};
  double rms_e_L = 0, rms_e_A = 0, mean_K = 0;
  long samples = 0;

  /// The value of one index.
  double at(IndexId id) const;
  /// Every index value in IndexId order (no names built).
  std::array<double, kIndexCount> values() const;
  /// The indices as (name, value) pairs in IndexId order, with the summary.json key names
  /// ("MIAE_x_e", "mean_x_e", "std_x_e", …, "MIAC_tau_u", …, "RMS_e_L", "RMS_e_A", "mean_K",
  /// "saturated_s_tau_u", …, "peak_x_e", …). Settling times are separate (they may be empty).
  std::vector<std::pair<std::string, double>> named() const;
  /// Value by key name as in named(); throws std::out_of_range on an unknown name. For names
  /// read once from input prefer resolve_index() and at().
  double get(const std::string& name) const;
  /// All index names in IndexId order.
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
