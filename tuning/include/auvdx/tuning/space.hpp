#pragma once
/// \file space.hpp
/// A search space for tuning: which parameters are free (any gain of kGainInfo, or the CG
/// offset x_g, z_g of the vehicle — CG co-design), their bounds and scale, and the cost
/// weights and aggregation over scenarios. Loaded from a YAML file (format in README.md):
///
///   free:
///     - {name: k_x, lo: 0.02, hi: 2.0, scale: log}
///     - {name: x_g, lo: -0.1, hi: 0.1}              # scale: linear by default
///   weights: {rms_e_L: 1, rms_e_A: 1, effort: 0.05, saturation: 0.5, divergence_penalty: 100}
///   aggregate: mean                                  # or worst (see below)
///
/// Robust tuning over sampled draws (all four keys together; see SampledDraws):
///
///   uncertainty: ../uncertainty/coefficients-20pct.yaml   # relative to this file, or absolute
///   draws: 16                                      # K, an integer in [2, 100000]
///   sampling: sobol                                # or random (default)
///   seed: 1                                        # of the unit points (default 1)
///   aggregate: cvar:0.9    # or mean, worst, quantile:Q, cvar:Q, mean+K*std (estimators.hpp)
///
/// Each evaluation then runs every case under each of the K draws (common random numbers: the
/// same K unit points, drawn once when the space is loaded, for every point and every case) and
/// aggregates the K × cases costs; the cost is a deterministic function of the point for a
/// seed. quantile:Q, cvar:Q and mean+K*std need draws.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/tuning/estimators.hpp"
#include "auvdx/tuning/sampling.hpp"
#include "auvdx/tuning/uncertainty.hpp"

namespace auvdx::tuning {

/// One free parameter: a gain name of kGainInfo ("k_x", …, "phi_r") or "x_g", "z_g" (m).
/// Bounds in the parameter's physical unit; `log` searches ln p (requires lo > 0).
struct ParamSpec {
  std::string name;
  double lo, hi;
  bool log;
};

/// Weights of the scalar cost of one run (all dimensionless multipliers):
///   J = rms_e_L·RMS‖e_L‖ [m] + rms_e_A·RMS‖e_A‖ [rad]
///     + effort·Σ_i MIAC(τ_i)/τ_i,max + saturation·Σ_i t_sat,i / T.
/// A run that diverges at t_div of a horizon T costs
///   J(samples so far) + divergence_penalty·(1 + (T − t_div)/T),
/// finite and larger the earlier it diverged, so a search can climb out of the region.
struct CostWeights {
  double rms_e_L = 1.0;
  double rms_e_A = 1.0;
  double effort = 0.05;
  double saturation = 0.5;
  double divergence_penalty = 100.0;
};

/// The K sampled draws of a robust space: an uncertainty file's parameters at K unit points,
/// drawn once (unit_samples(sampling, K, spec.dimension(), seed)).
struct SampledDraws {
  UncertaintySpec spec;  ///< spec.file: the uncertainty file as resolved
  std::size_t count = 0;
  SampleMethod sampling = SampleMethod::kRandom;
  std::uint64_t seed = 1;
  PointSet points;  ///< count × spec.dimension()
};

enum class Aggregate { kMean, kWorst };
/// The one name table of Aggregate: "mean", "worst".
inline constexpr EnumNames<Aggregate, 2> kAggregateNames{
    {{{Aggregate::kMean, "mean"}, {Aggregate::kWorst, "worst"}}}};

/// How the costs of one evaluation (the cases, times any draws) combine into one: the mean or
/// the worst of them, or a robust aggregate (quantile:Q, cvar:Q, mean+K*std; needs draws).
using CaseAggregate = std::variant<Aggregate, RobustAggregate>;
/// Parses "mean", "worst", "quantile:Q", "cvar:Q" or "mean+K*std"; InputError(source, key,
/// "'…' is not an aggregate; allowed: …") otherwise (a robust spelling with a bad Q or K:
/// parse_robust_aggregate's message).
CaseAggregate parse_case_aggregate(const std::string& text, const std::string& source,
                                   const std::string& key);
/// "mean", "worst" or the robust aggregate's spelling (e.g. "cvar:0.9").
std::string aggregate_spelling(const CaseAggregate& a);

/// A search space. Its identity — the file it came from, the free parameters and their
/// binding — is fixed when it is built by make_space, load_space or parse_space: `free` and
/// `binding` are set together from one list and are const, so they cannot get out of step
/// (the binding's i-th parameter is always free[i]). The cost weights and the aggregation
/// may be changed afterwards.
struct SearchSpace {
  const std::string file;
  const std::vector<ParamSpec> free;
  const Binding binding;  ///< the free parameters, resolved once (same order as `free`)
  CostWeights weights;
  /// Over the scenario cases (× draws); a robust one needs draws.
  CaseAggregate aggregate = Aggregate::kMean;
  /// The sampled draws (null: each case is run once, as given). Set by set_draws.
  std::shared_ptr<const SampledDraws> draws;

  /// "mean", "worst" or the robust aggregate's spelling (e.g. "cvar:0.9").
  std::string aggregate_spelling() const { return tuning::aggregate_spelling(aggregate); }
  /// The robust aggregate, or null for mean and worst.
  const RobustAggregate* robust() const { return std::get_if<RobustAggregate>(&aggregate); }
  /// The aggregate of the costs of one evaluation (one per run of sampled_cases): mean,
  /// worst (max) or the robust aggregate, in the order given (deterministic).
  double aggregate_costs(std::span<const double> costs) const;

 private:
  SearchSpace(std::string file, std::vector<ParamSpec> free, Binding binding);
  friend SearchSpace make_space(std::vector<ParamSpec> free, const std::string& source);
};

/// A space over `free`. Each name is bound (InputError naming `source` and "free[i].name" for
/// an unknown or repeated one); each parameter's bounds must be finite, lo < hi, inside the
/// range the parameter accepts (the binding's Parameter lo/hi, e.g. (0, 1e6] for a gain), and
/// a log scale needs lo > 0 with a finite ratio hi/lo — so every point of the space is a value
/// `simulate` accepts. Errors name "free[i].lo" or "free[i].hi".
SearchSpace make_space(std::vector<ParamSpec> free, const std::string& source = "code");

/// Gives `space` K = count draws of `spec` at the unit points unit_samples(sampling, count,
/// spec.dimension(), seed). InputError(space.file, key, …) for count outside [2, 100000]
/// ("draws"), a Sobol dimension above sobol_max_dimension() ("sampling"), or a parameter both
/// free and uncertain ("uncertainty").
void set_draws(SearchSpace& space, UncertaintySpec spec, std::size_t count, SampleMethod sampling,
               std::uint64_t seed);

/// The runs of one evaluation of the space on `cases`: the cases as given without draws; with
/// draws, run k·n + c is spec.draw(cases[c], points.row(k)) for draw k < K and case c < n (the
/// relative entries checked against each case first: InputError naming the uncertainty file).
/// tune() and cost() expand the cases this way once; case_costs() takes the runs as given.
std::vector<RunSpec> sampled_cases(const std::vector<RunSpec>& cases, const SearchSpace& space);

/// For least squares (--method ceres): InputError(space.file, "aggregate", …) unless the
/// aggregate is the mean (over the cases and any sampled draws).
void check_least_squares(const SearchSpace& space);

/// Names a space may free: the 15 gains of kGainInfo, then "x_g", "z_g".
std::vector<std::string> free_parameter_names();

/// Loads and validates a space file. Throws auvdx::InputError(file, key, "…; allowed: …") on
/// an unknown or repeated parameter, inverted or non-finite bounds, a log scale with a
/// non-positive bound, an unknown key, weight or aggregate, a robust aggregate without draws,
/// draws without an uncertainty file (or the reverse), or an unreadable uncertainty file.
SearchSpace load_space(const std::string& path);
/// As load_space, from text (`name` is used as the file name in messages).
SearchSpace parse_space(const std::string& yaml_text, const std::string& name);

/// Maps between physical parameters x and the unit box u ∈ [0, 1]^n used by the searches:
/// linear: x = lo + u (hi − lo); log: x = lo (hi/lo)^u. from_unit clamps to [lo, hi] (so
/// rounding never leaves the bounds).
double to_unit(const ParamSpec& p, double x);
double from_unit(const ParamSpec& p, double u);

}  // namespace auvdx::tuning
