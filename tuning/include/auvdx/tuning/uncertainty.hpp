#pragma once
/// \file uncertainty.hpp
/// What is uncertain about a run: a list of bindable parameters (see binding.hpp — gains,
/// x_g, z_g, vehicle fields by key or section.key, W, disturbance_scale, disturbance_phase_rad,
/// initial-pose offsets, duration_s, actuator limits tau_u_N …), each with a distribution. A point
/// u of the unit cube [0, 1)^d (one coordinate per parameter, in file order) becomes parameter
/// values by each distribution's inverse CDF, so the same unit points drive pseudo-random and Sobol
/// sampling, and every controller given the same points sees the same draws.
///
/// File format (YAML, read by the one strict YamlReader):
///
///   name: ±20 % on the added masses        # optional
///   description: …                         # optional
///   parameters:
///     - {name: added_mass.X_udot_kg, relative: true, uniform: {lo: 0.8, hi: 1.2}}
///     - {name: x_g, normal: {mean: 0.0, std: 0.002}}
///     - {name: disturbance_scale, lognormal: {median: 1.0, sigma: 0.3}}   # or {mu, sigma}
///     - {name: W, truncated_normal: {mean: 0.1, std: 0.05, lo: 0.0, hi: 0.3}}
///     - {name: initial_psi_rad, discrete: {values: [-0.1, 0, 0.1], weights: [1, 2, 1]}}
///     - {name: duration_s, fixed: 60}
///
/// Each entry has `name`, exactly one distribution, and optionally `relative` (default false):
/// relative: true means the drawn value multiplies the nominal value of the parameter (uniform
/// 0.8..1.2 is ±20 %); it is refused for the offsets (initial pose, disturbance phase), whose
/// nominal is 0. Distributions: uniform {lo < hi}; normal {mean, std > 0}; lognormal {median > 0 or
/// mu, sigma > 0} (value e^(mu + sigma·z)); truncated_normal {mean, std > 0, lo < hi}; discrete
/// {values (≥ 2, distinct), weights (> 0, optional: equal)}; fixed: v (zero variance — the
/// only way to write one; uniform lo = hi and std 0 are refused).
///
/// Sampled range: the inverse CDFs of normal and lognormal are evaluated at u clamped into
/// [2⁻⁵³, 1 − 2⁻⁵³] (those of the bounded distributions at u clamped into [0, 1]), so every
/// value lies in the distribution's sampled range — its support for bounded distributions,
/// the quantiles 2⁻⁵³ and 1 − 2⁻⁵³ (about ±8.2 standard deviations) for normal and lognormal.
/// That range, times the nominal when relative, must lie inside the parameter's allowed range
/// (Parameter::lo..hi): checked when the file is read for absolute distributions, and by
/// check_nominal (once the nominal run is known) for relative ones.
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx::tuning {

enum class DistKind { kFixed, kUniform, kNormal, kLognormal, kTruncatedNormal, kDiscrete };
/// The one name table of DistKind (the distribution keys of the file).
inline constexpr EnumNames<DistKind, 6> kDistNames{
    {{{DistKind::kFixed, "fixed"},
      {DistKind::kUniform, "uniform"},
      {DistKind::kNormal, "normal"},
      {DistKind::kLognormal, "lognormal"},
      {DistKind::kTruncatedNormal, "truncated_normal"},
      {DistKind::kDiscrete, "discrete"}}}};

/// The lowest unit coordinate an inverse CDF is evaluated at (2⁻⁵³); the highest is 1 − 2⁻⁵³.
inline constexpr double kUnitClamp = 0x1.0p-53;

/// One univariate distribution. Built by the factories, which check their arguments and
/// throw InputError(source, key, …) naming the offending field as key + "." + field.
class Distribution {
 public:
  static Distribution fixed(double v, const std::string& source = "code",
                            const std::string& key = "fixed");
  static Distribution uniform(double lo, double hi, const std::string& source = "code",
                              const std::string& key = "uniform");
  static Distribution normal(double mean, double std, const std::string& source = "code",
                             const std::string& key = "normal");
  /// ln X ~ N(mu, sigma²); the median is e^mu.
  static Distribution lognormal(double mu, double sigma, const std::string& source = "code",
                                const std::string& key = "lognormal");
  /// N(mean, std²) conditioned on [lo, hi].
  static Distribution truncated_normal(double mean, double std, double lo, double hi,
                                       const std::string& source = "code",
                                       const std::string& key = "truncated_normal");
  /// values[k] with probability weights[k]/Σweights (weights empty: equal).
  static Distribution discrete(std::vector<double> values, std::vector<double> weights,
                               const std::string& source = "code",
                               const std::string& key = "discrete");

  DistKind kind() const { return kind_; }
  /// The inverse CDF at u (normal, lognormal: u clamped into [kUnitClamp, 1 − kUnitClamp];
  /// the others: into [0, 1]); discrete: the first value, in ascending order, whose
  /// cumulative probability exceeds u (the largest at u = 1).
  double quantile(double u) const;
  /// [lowest, highest] value quantile() can return (see the file comment).
  std::pair<double, double> sampled_range() const;
  /// The parameters as written: fixed {v}; uniform {lo, hi}; normal {mean, std}; lognormal
  /// {mu, sigma}; truncated_normal {mean, std, lo, hi}; discrete: the values, ascending.
  const std::vector<double>& parameters() const { return params_; }
  /// discrete only: the normalised weights, in the order of parameters() (values ascending).
  const std::vector<double>& probabilities() const { return probs_; }
  std::string describe() const;

 private:
  Distribution(DistKind k, std::vector<double> params) : kind_(k), params_(std::move(params)) {}
  DistKind kind_ = DistKind::kFixed;
  std::vector<double> params_;
  std::vector<double> probs_, cumulative_;
};

/// One uncertain parameter's distribution and whether it is relative to the nominal.
struct UncertainParam {
  std::string name;
  Distribution dist;
  bool relative = false;
  std::string key;  ///< where it was written, for messages (e.g. "parameters[2]")
};

/// The uncertain parameters of a study, bound once.
struct UncertaintySpec {
  std::string file;  ///< source in messages
  std::string name, description;
  /// The entries in order; each one's key is where it was written (its name when given none).
  std::vector<UncertainParam> params;
  Binding binding;  ///< the entries' parameters resolved once: binding[i] is params[i]

  std::size_t dimension() const { return params.size(); }
  /// Checks every relative entry against the nominal run: the nominal times the sampled range
  /// must lie in the parameter's allowed range, and a non-fixed relative entry needs a
  /// non-zero nominal. InputError(file, params[i].key, …).
  void check_nominal(const RunSpec& nominal) const;
  /// The parameter values at one unit point (dimension() coordinates in [0, 1)): absolute
  /// entries give the distribution's quantile, relative ones the nominal times it. Each value
  /// is checked against its parameter's range (InputError(file, name) when a relative entry
  /// was not checked by check_nominal and leaves it).
  std::vector<double> values(const RunSpec& nominal, std::span<const double> unit_point) const;
  /// The nominal run with values(nominal, unit_point) applied through the binding.
  RunSpec draw(const RunSpec& nominal, std::span<const double> unit_point) const;
};

/// A spec over `params`: each name is bound (unknown or repeated names are InputErrors naming
/// `source` and the entry's key), each absolute entry's sampled range is checked against its
/// parameter's range, and relative entries on the offsets (initial pose, disturbance phase) are
/// refused.
UncertaintySpec make_uncertainty(std::vector<UncertainParam> params,
                                 const std::string& source = "code");
/// Reads an uncertainty file (format above). Every error is an InputError naming the file and
/// the key path (e.g. "parameters[1].normal.std").
UncertaintySpec load_uncertainty(const std::string& path);
/// As load_uncertainty, from text; `name` stands for the file in messages.
UncertaintySpec parse_uncertainty(const std::string& text, const std::string& name);

}  // namespace auvdx::tuning
