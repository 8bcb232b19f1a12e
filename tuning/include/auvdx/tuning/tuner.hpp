#pragma once
/// \file tuner.hpp
/// Auto-tuning of the controller gains and the CG offset (x_g, z_g): the closed loop of
/// core/simulate.hpp wrapped as a cost over the free parameters of a SearchSpace, evaluated
/// over one or several scenario cases and searched by
///  - NLopt ("nlopt:ALG" or "nlopt:ALG+LOCAL", derivative-free, in the unit box of the space),
///  - Ceres ("ceres": Levenberg–Marquardt on the error time series, exact Jacobians by running
///    the whole simulation in ceres::Jet; log-scaled parameters are searched in ln p),
///  - the role-ranked heuristic ("heuristic": groups k → λ → Γ → β → φ → CG, each parameter
///    tuned by a 1-D log-grid search with the others fixed, passes until no improvement).
/// Every method returns the best point it evaluated by the same scalar cost (space.hpp).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/tuning/space.hpp"

namespace auvdx::tuning {

enum class TuneMethodKind { kNlopt, kCeres, kHeuristic };
/// The one name table of TuneMethodKind; NLopt is spelled "nlopt:ALG[+LOCAL]".
inline constexpr EnumNames<TuneMethodKind, 3> kTuneMethodNames{
    {{{TuneMethodKind::kNlopt, "nlopt"},
      {TuneMethodKind::kCeres, "ceres"},
      {TuneMethodKind::kHeuristic, "heuristic"}}}};

/// A search method, parsed once from its spelling.
struct TuneMethod {
  TuneMethodKind kind = TuneMethodKind::kNlopt;
  std::string algorithm = "LN_BOBYQA";  ///< nlopt: one of nlopt_algorithm_names()
  std::string local;                    ///< nlopt: the local optimiser after '+', or empty
  /// "nlopt:ALG[+LOCAL]", "ceres" or "heuristic" (what parse_tune_method reads back).
  std::string spelling() const;
};

/// Parses "nlopt:ALG[+LOCAL]", "ceres" or "heuristic". InputError("--method", "method",
/// "…; allowed: …") on another method, an unknown NLopt algorithm (listing the derivative-free
/// ones), a global algorithm (MLSL, AUGLAG) without a local optimiser, or a local optimiser
/// given to any other algorithm.
TuneMethod parse_tune_method(const std::string& text);

/// Why a search start ended early, as its termination text starts: the stop token, the
/// wall-time limit or the evaluation budget.
enum class StopReason { kInterrupted, kWallTime, kBudget };
/// The one name table of StopReason (the text of TuneResult::termination).
inline constexpr EnumNames<StopReason, 3> kStopReasonNames{
    {{{StopReason::kInterrupted, "interrupted"},
      {StopReason::kWallTime, "wall-time budget reached"},
      {StopReason::kBudget, "evaluation budget reached"}}}};

/// Cost evaluations kept from an earlier run of the same tuning (a resumed `auvdx tune`): the
/// searches are deterministic for a seed, so a rerun asks for the same points in the same
/// order, and a cost already computed at a point is taken from here instead of simulated.
/// Points are compared by the exact bits of their values. Both calls may come from several
/// threads at once (the starts, the points of a batch).
class EvaluationMemo {
 public:
  virtual ~EvaluationMemo() = default;
  /// The cost computed before at x, if any.
  virtual std::optional<double> find(const std::vector<double>& x) const = 0;
  /// A cost just computed at x (keep it for the next run).
  virtual void add(const std::vector<double>& x, double cost) = 0;
};

struct TuneOptions {
  TuneMethod method;  ///< nlopt:LN_BOBYQA by default
  long budget = 200;  ///< max cost evaluations (all starts together)
  std::uint64_t seed = 1;
  int jobs = 0;           ///< threads; 0 = all cores; 1 = strictly serial (no TBB)
  double max_wall_s = 0;  ///< per start; 0 = none (a wall limit makes results time-dependent)
  int starts = 1;  ///< multi-start: start 0 is the given point, the others uniform in the box
  bool show_progress = true;
  /// Called after each evaluation with (evaluations so far in this start, best cost so far)
  /// when show_progress is set; may be called from several threads at once.
  std::function<void(long, double)> on_evaluation;
  /// When a stop is requested (from another thread or a signal handler), every start ends at
  /// its next evaluation as if its budget were spent; tune() returns the best point evaluated
  /// so far with termination "interrupted".
  StopToken stop;
  /// The study backend of the multi-start (null: threads in this process).
  Backend* backend = nullptr;
  /// Costs of an earlier run to take instead of simulating, and where new ones go (null:
  /// every cost is simulated). ceres only adds to it: its evaluations need the residuals and
  /// their Jacobian, not the cost alone.
  EvaluationMemo* memo = nullptr;
};

struct TuneResult {
  GainSet gains;
  double x_g_m, z_g_m;
  std::optional<RunSpec> tuned;  ///< cases[0] with the best point applied
  double start_cost, final_cost;
  long evaluations;
  /// Of those, the evaluations simulated in this process (the others came from
  /// TuneOptions::memo, or were simulated by another process of the backend).
  long computed = 0;
  double wall_s;
  std::string termination;
  std::vector<double> history_cost;                 ///< every evaluation, starts in order
  std::vector<std::vector<double>> history_params;  ///< physical units, ordered as space.free
  // Extensions.
  TuneMethod method;
  int best_start = 0;
  std::vector<double> start_params, final_params;     ///< physical units, ordered as space.free
  long jacobian_evaluations = 0;                      ///< ceres only
  double ceres_start_cost = 0, ceres_final_cost = 0;  ///< ½‖r‖² (ceres only)
};

/// Tunes the free parameters of `space` starting from each case's gains/CG (cases[0] gives the
/// start point). Throws InputError on a method parse_tune_method refuses, a point of
/// the space outside what the vehicle allows (|x_g| ≤ L/2, |z_g| ≤ h/2), or an aggregate other
/// than mean with ceres (least squares). Safe to call concurrently (no global mutable state;
/// NLopt's RNG is thread-local and seeded per start); with jobs = 1 it runs serially in the calling
/// thread.
TuneResult tune(const std::vector<RunSpec>& cases, const SearchSpace& space,
                const TuneOptions& opt);

/// The cost at a point (x in physical units, ordered as space.free): the space's aggregate over
/// the runs of sampled_cases(cases, space) (the cases, times the space's draws if it has any).
double cost(const std::vector<RunSpec>& cases, const SearchSpace& space,
            const std::vector<double>& x);

/// Cost and outcome of one case at one point.
struct CaseCost {
  double cost = 0;
  bool diverged = false;
  double diverged_at_s = 0;
  Indices indices;
};
/// Per-run costs at a point, of the runs as given (pass sampled_cases(cases, space) to get the
/// costs cost() aggregates).
std::vector<CaseCost> case_costs(const std::vector<RunSpec>& cases, const SearchSpace& space,
                                 const std::vector<double>& x, bool parallel = true);

/// The start point of the space: each free parameter's value in cases[0] (clamped to bounds).
std::vector<double> start_point(const std::vector<RunSpec>& cases, const SearchSpace& space);

/// The cases with the point applied (through the space's binding), e.g. to re-run them.
std::vector<RunSpec> apply_point(const std::vector<RunSpec>& cases, const SearchSpace& space,
                                 const std::vector<double>& x);

/// Ceres' objective ½‖r‖² at x and its exact gradient Jᵀr with respect to x (physical units,
/// through the Jet simulation), for checking the Jacobian, over the runs as given. Residuals per
/// sample t_k of each case c (of n_c cases, N_c + 1 samples):
///   √(2w_L/((N_c+1) n_c))·(x_e, y_e, z_e), √(2w_A/((N_c+1) n_c))·(θ_e, ψ_e),
///   √(2w_u/((N_c+1) n_c))·τ_i/τ_i,max,
/// so ½‖r‖² = mean over cases of w_L·MS‖e_L‖ + w_A·MS‖e_A‖ + w_u·Σ_i MS(τ_i/τ_i,max) — the
/// mean-square counterpart of the RMS cost. After a divergence at t_div the remaining samples
/// carry a constant residual with ½Σr² = P·(1 + (T − t_div)/T).
double least_squares_cost(const std::vector<RunSpec>& cases, const SearchSpace& space,
                          const std::vector<double>& x, std::vector<double>* gradient);

/// Names of the NLopt algorithms usable here (derivative-free: GN_*, LN_*, G_MLSL*, AUGLAG…).
std::vector<std::string> nlopt_algorithm_names();

}  // namespace auvdx::tuning
