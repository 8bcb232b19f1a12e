#pragma once
// Private to tuning: one case evaluated at one point in any scalar T (double or ceres::Jet),
// the scalar cost of space.hpp and the least-squares residuals of tuner.hpp, plus the
// per-start objective that counts evaluations and keeps the history and the best point.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <span>
#include <type_traits>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/core/simulate.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace auvdx::tuning::detail {

/// Residuals per sample: x_e, y_e, z_e, θ_e, ψ_e, τ_u, τ_q, τ_r.
inline constexpr int kResidualsPerSample = 8;

inline long residual_count(const RunSpec& s) {
  return kResidualsPerSample * s.scenario().sample_count();
}

/// Scalar cost of one run from its indices (space.hpp, CostWeights).
inline double run_cost(const RunSpec& s, const CostWeights& w, const Indices& ix,
                       const SimStatus& st) {
  const double horizon = s.scenario().duration_s;
  const std::array<double, 3> limits = s.vehicle().actuator_limits();
  double j = w.rms_e_L * ix.rms_e_L + w.rms_e_A * ix.rms_e_A;
  for (int i = 0; i < 3; ++i) {
    const double lim = limits[i] > 0 ? limits[i] : 1.0;
    j += w.effort * ix.miac[i] / lim + w.saturation * ix.saturated_s[i] / horizon;
  }
  if (st.diverged) {
    j += w.divergence_penalty * (1.0 + (horizon - st.diverged_at_s) / horizon);
  }
  return std::isfinite(j) ? j : w.divergence_penalty * 2.0 + 1e6;
}

/// True when the binding sets the CG (x_g or z_g): the models then depend on the parameters.
inline bool binds_cg(const Binding& b) {
  for (const Parameter& p : b.parameters()) {
    if (p.kind == ParamKind::kCgX || p.kind == ParamKind::kCgZ) return true;
  }
  return false;
}

/// The gains and the CG of run `s` with the differentiable parameters `x` (ordered as `b`)
/// applied in scalar T.
template <class T>
struct ScalarParameters {
  Gains<T> gains;
  T x_g, z_g;
};
template <class T>
ScalarParameters<T> scalar_parameters(const RunSpec& s, const Binding& b, std::span<const T> x) {
  ScalarParameters<T> p{s.controller().gains.gains.template cast<T>(), T(s.vehicle().x_g_m()),
                        T(s.vehicle().z_g_m())};
  b.apply_scalars(x, p.gains, p.x_g, p.z_g);
  return p;
}

/// Calls f(closed loop) with the run `s` and the differentiable parameters `x` (ordered as
/// `b`) applied in scalar T. A Jet run that leaves the CG fixed keeps the plant and the
/// controller's model in double (ClosedLoop<T, double>, simulate.hpp): its value parts are
/// the same operations, its derivatives cost double × Jet products where a coefficient meets
/// the state. Otherwise both models are in T.
template <class T, class F>
decltype(auto) with_closed_loop(const RunSpec& s, const Binding& b, std::span<const T> x, F&& f) {
  const ScalarParameters<T> p = scalar_parameters(s, b, x);
  if constexpr (HasRealPart<T>) {
    if (!binds_cg(b)) return f(make_closed_loop<T>(s, p.gains));
  }
  return f(make_closed_loop<T>(s, p.gains, p.x_g, p.z_g));
}

/// The residuals of one sample (tuner.hpp): x_e, y_e, z_e, θ_e, ψ_e, τ_u, τ_q, τ_r, scaled.
template <class T>
using SampleResiduals = std::array<T, kResidualsPerSample>;

/// A residual sink that takes nothing: run_case then forms no residual.
struct NoResiduals {
  template <class T>
  void operator()(long, const SampleResiduals<T>&) const {}
};

/// Writes the residuals of one case into `out` (residual_count(s) values, sample-major).
template <class T>
struct StoreResiduals {
  T* out;
  void operator()(long k, const SampleResiduals<T>& r) const {
    std::copy(r.begin(), r.end(), out + kResidualsPerSample * k);
  }
};

/// run_case's body (below) for the assembled closed loop.
template <class T, class P, class Sink>
CaseCost run_loop(const RunSpec& s, const SearchSpace& sp, const ClosedLoop<T, P>& cl, double scale,
                  Sink& sink) {
  constexpr bool kWantResiduals = !std::is_same_v<std::decay_t<Sink>, NoResiduals>;
  const long n_samples = s.scenario().sample_count();
  MetricsAccumulator acc(s.scenario().time_step_s, n_samples);
  const CostWeights& w = sp.weights;
  const double nrm = 2.0 / static_cast<double>(n_samples);
  const double c_l = std::sqrt(nrm * w.rms_e_L) * scale;
  const double c_a = std::sqrt(nrm * w.rms_e_A) * scale;
  const double c_u = std::sqrt(nrm * w.effort) * scale;
  std::array<double, 3> inv_lim;
  const std::array<double, 3> limits = s.vehicle().actuator_limits();
  for (int i = 0; i < 3; ++i) inv_lim[i] = 1.0 / (limits[i] > 0 ? limits[i] : 1.0);
  long k = 0;
  const SimStatus st = simulate(cl, [&](const Sample<T>& sm) {
    acc(sm);
    if constexpr (kWantResiduals) {
      if (k < n_samples) {
        SampleResiduals<T> r;
        for (int i = 0; i < 3; ++i) r[i] = c_l * sm.error[i];
        for (int i = 3; i < 5; ++i) r[i] = c_a * sm.error[i];
        for (int i = 0; i < 3; ++i) r[5 + i] = (c_u * inv_lim[i]) * sm.tau[i];
        sink(k, r);
      }
    }
    ++k;
  });
  CaseCost out;
  out.indices = acc.finish();
  out.diverged = st.diverged;
  out.diverged_at_s = st.diverged_at_s;
  out.cost = run_cost(s, w, out.indices, st);
  if constexpr (kWantResiduals) {
    if (k < n_samples) {
      // After a divergence: ½Σr² over the remaining samples = P·(1 + (T − t_div)/T)·scale².
      const double horizon = s.scenario().duration_s;
      const double pen = w.divergence_penalty * (1.0 + (horizon - st.diverged_at_s) / horizon);
      const double each = std::sqrt(2.0 * pen / static_cast<double>(n_samples - k)) * scale;
      SampleResiduals<T> r;
      for (int i = 0; i < kResidualsPerSample; ++i) r[i] = T(0.0);
      r[0] = T(each);
      for (long j = k; j < n_samples; ++j) sink(j, r);
    }
  }
  return out;
}

/// Runs case `s` with the free parameters `x` (physical units, ordered as sp.free) in scalar
/// T. Unless `sink` is NoResiduals it receives, sample by sample in order (k = 0 …
/// sample_count − 1), the residuals of tuner.hpp, each multiplied by `scale` (1/√n_cases):
/// `sink(k, residuals)`; after a divergence the remaining samples carry the constant penalty
/// residuals. The one definition of the residuals, whatever is done with them (stored,
/// stored with their Jacobian, or summed into ½‖r‖² and Jᵀr). Returns the scalar cost from
/// the value parts.
template <class T, class Sink>
CaseCost run_case(const RunSpec& s, const SearchSpace& sp, const std::vector<T>& x, double scale,
                  Sink&& sink) {
  return with_closed_loop<T>(s, sp.binding, std::span<const T>(x),
                             [&](const auto& cl) { return run_loop(s, sp, cl, scale, sink); });
}

/// run_case for a binding that leaves the CG fixed, in the closed loop with_closed_loop builds
/// for it (both models in double), instantiating only that one (gradient_kernels.cpp).
template <class T, class Sink>
CaseCost run_case_models_in_double(const RunSpec& s, const SearchSpace& sp, const std::vector<T>& x,
                                   double scale, Sink&& sink) {
  AUVDX_ASSERT(!binds_cg(sp.binding), "the models depend on the parameters when the CG is free");
  const ScalarParameters<T> p = scalar_parameters(s, sp.binding, std::span<const T>(x));
  return run_loop(s, sp, make_closed_loop<T>(s, p.gains), scale, sink);
}

/// Aggregates per-run costs (cases × draws): SearchSpace::aggregate_costs.
inline double aggregate(const SearchSpace& sp, const std::vector<CaseCost>& c) {
  std::vector<double> costs(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) costs[i] = c[i].cost;
  return sp.aggregate_costs(costs);
}

/// Runs `n` independent jobs f(i): in parallel (TBB, isolated so a waiting thread never picks
/// up an unrelated outer task) or serially. Results must be written by index.
void for_each_index(std::size_t n, bool parallel, const std::function<void(std::size_t)>& f);

/// The objective of one start: evaluates points (x physical), counts evaluations, records the
/// history and keeps the best point. Not shared between starts.
class Objective {
 public:
  Objective(const std::vector<RunSpec>& cases, const SearchSpace& space, bool parallel, long budget,
            double max_wall_s, const TuneOptions& opt)
      : cases_(cases),
        space_(space),
        parallel_(parallel),
        budget_(budget),
        max_wall_s_(max_wall_s),
        opt_(opt),
        t0_(std::chrono::steady_clock::now()) {}

  /// Cost at x (one evaluation): from the memo when it holds x, else simulated.
  double operator()(const std::vector<double>& x);
  /// Costs at several points, those the memo does not hold simulated in parallel, recorded in
  /// order. Truncated to the remaining budget.
  std::vector<double> batch(const std::vector<std::vector<double>>& xs);
  /// Counts a cost just simulated at x and hands it to the memo (ceres simulates itself).
  void simulated(const std::vector<double>& x, double c);
  /// Records an evaluation (simulated, from the memo, or made elsewhere: ceres, another
  /// process).
  void record(const std::vector<double>& x, double c);

  bool exhausted() const { return evaluations_ >= budget_ || out_of_time() || stopped(); }
  bool out_of_time() const { return max_wall_s_ > 0 && elapsed_s() >= max_wall_s_; }
  bool stopped() const { return opt_.stop.stop_requested(); }
  /// Why an exhausted start ended (a stop request first, then the wall time, else the budget).
  StopReason stop_reason() const {
    if (stopped()) return StopReason::kInterrupted;
    return out_of_time() ? StopReason::kWallTime : StopReason::kBudget;
  }
  double elapsed_s() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  long remaining() const { return budget_ - evaluations_; }
  long evaluations() const { return evaluations_; }
  /// Evaluations simulated by this objective (the others came from the memo).
  long computed() const { return computed_; }
  double best_cost() const { return best_cost_; }
  const std::vector<double>& best_x() const { return best_x_; }
  bool parallel() const { return parallel_; }
  const std::vector<RunSpec>& cases() const { return cases_; }
  const SearchSpace& space() const { return space_; }

  std::vector<double> history_cost;
  std::vector<std::vector<double>> history_params;

 private:
  const std::vector<RunSpec>& cases_;
  const SearchSpace& space_;
  bool parallel_;
  long budget_;
  double max_wall_s_;
  const TuneOptions& opt_;
  std::chrono::steady_clock::time_point t0_;
  long evaluations_ = 0;
  long computed_ = 0;
  double best_cost_ = std::numeric_limits<double>::infinity();
  std::vector<double> best_x_;
};

/// Outcome of one start of one method.
struct StartResult {
  std::string termination;
  long jacobian_evaluations = 0;
  double ceres_start_cost = 0, ceres_final_cost = 0;
};

/// Ceres Levenberg–Marquardt from x0 (physical), on `obj`.
StartResult ceres_search(Objective& obj, const std::vector<double>& x0);

}  // namespace auvdx::tuning::detail
