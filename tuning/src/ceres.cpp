// The ceres method: Levenberg–Marquardt on the sampled error/effort residuals of every case,
// with exact Jacobians from running the closed loop in a forward-mode scalar (gradient.hpp:
// VDual with gains only, ceres::Jet with the CG free; no numeric differences).
#include <algorithm>
#include <cmath>
#include <functional>

#include "ceres_jet.hpp"
#include "evaluate.hpp"
#include "gradient.hpp"

namespace auvdx::tuning {

namespace detail {
namespace {

/// Offsets of each case's residuals in the stacked vector of all cases (one entry more).
std::vector<long> residual_offsets(const std::vector<RunSpec>& cases) {
  std::vector<long> offset(cases.size() + 1, 0);
  for (std::size_t c = 0; c < cases.size(); ++c)
    offset[c + 1] = offset[c] + residual_count(cases[c]);
  return offset;
}

/// One case in ceres::Jet<double, N> with the interface of vdual_case (gradient.hpp): x_i =
/// value[i] with derivative slope[i] in slot i, the residuals and their derivatives passed on
/// in double (rows of N).
template <int N>
CaseCost jet_case(const RunSpec& s, const SearchSpace& sp, const SeededPoint& x, double scale,
                  const DerivativeSink& sink) {
  using J = ceres::Jet<double, N>;
  const std::size_t n = x.value.size();
  AUVDX_ASSERT(n <= static_cast<std::size_t>(N), "more parameters than derivative slots");
  std::vector<J> xj(n);
  for (std::size_t i = 0; i < n; ++i) {
    xj[i] = J(x.value[i]);
    xj[i].v[static_cast<int>(i)] = x.slope[i];
  }
  double r[kResidualsPerSample];
  double dr[kResidualsPerSample * N];
  auto receive = [&](long k, const SampleResiduals<J>& res) {
    for (int i = 0; i < kResidualsPerSample; ++i) {
      r[i] = res[i].a;
      for (int j = 0; j < N; ++j) dr[i * N + j] = res[i].v[j];
    }
    sink(k, r, dr, N);
  };
  return run_case<J>(s, sp, xj, scale, receive);
}

/// One case of the derivative runs (vdual_case or jet_case).
using CaseEvaluator = std::function<CaseCost(const RunSpec&, const SearchSpace&, const SeededPoint&,
                                             double, const DerivativeSink&)>;

/// The case evaluator of `with` for the space: VDual where it covers the space, else Jet sizes
/// 4, 12 (the twelve k/λ/Γ/β gains) and 17 (≤ 17 free parameters: 15 gains and x_g, z_g).
CaseEvaluator case_evaluator(const SearchSpace& sp, DerivativeScalar with) {
  if (!with.ceres_jet && vdual_covers(sp, with.isa)) {
    return [isa = with.isa](const RunSpec& s, const SearchSpace& space, const SeededPoint& x,
                            double scale, const DerivativeSink& sink) {
      return vdual_case(s, space, x, scale, isa, sink);
    };
  }
  const std::size_t n = sp.free.size();
  if (n <= 4) return jet_case<4>;
  if (n <= 12) return jet_case<12>;
  return jet_case<17>;
}

/// The point of the derivative runs: x_i = v_i seeded with slope 1; with `log_vars`, v holds
/// ln p for log-scaled parameters (the change of variables of the ceres search) and x_i = e^{v_i}
/// with slope e^{v_i}.
SeededPoint seeded_point(const SearchSpace& sp, const std::vector<double>& v, bool log_vars) {
  SeededPoint p{v, std::vector<double>(v.size(), 1.0)};
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (log_vars && sp.free[i].log) p.value[i] = p.slope[i] = std::exp(v[i]);
  }
  return p;
}

}  // namespace

void residuals_with_jacobian(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                             const std::vector<double>& v, bool log_vars, double* res, double* jac,
                             std::vector<CaseCost>& cc, bool parallel, DerivativeScalar with) {
  const CaseEvaluator run = case_evaluator(sp, with);
  const SeededPoint p = seeded_point(sp, v, log_vars);
  const std::size_t n = v.size();
  const std::vector<long> offset = residual_offsets(cases);
  const double scale = 1.0 / std::sqrt(static_cast<double>(cases.size()));
  cc.resize(cases.size());
  for_each_index(cases.size(), parallel, [&](std::size_t c) {
    auto store = [&](long k, const double* r, const double* dr, std::size_t stride) {
      const long row0 = offset[c] + kResidualsPerSample * k;
      std::copy(r, r + kResidualsPerSample, res + row0);
      for (int i = 0; i < kResidualsPerSample; ++i) {
        std::copy(dr + i * stride, dr + i * stride + n, jac + (row0 + i) * n);
      }
    };
    cc[c] = run(cases[c], sp, p, scale, store);
  });
}

double cost_with_gradient(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                          const std::vector<double>& x, std::vector<double>& gradient,
                          DerivativeScalar with) {
  const CaseEvaluator run = case_evaluator(sp, with);
  const SeededPoint p = seeded_point(sp, x, false);
  const std::size_t n = x.size();
  const double scale = 1.0 / std::sqrt(static_cast<double>(cases.size()));
  std::vector<double> half_sq(cases.size(), 0.0);
  std::vector<std::vector<double>> grad(cases.size(), std::vector<double>(n, 0.0));
  for_each_index(cases.size(), true, [&](std::size_t c) {
    double ss = 0;
    std::vector<double>& g = grad[c];
    auto accumulate = [&](long, const double* r, const double* dr, std::size_t stride) {
      for (int i = 0; i < kResidualsPerSample; ++i) {
        ss += r[i] * r[i];
        for (std::size_t j = 0; j < n; ++j) g[j] += r[i] * dr[i * stride + j];
      }
    };
    run(cases[c], sp, p, scale, accumulate);
    half_sq[c] = 0.5 * ss;
  });
  double f = 0;
  gradient.assign(n, 0.0);
  for (std::size_t c = 0; c < cases.size(); ++c) {
    f += half_sq[c];
    for (std::size_t j = 0; j < n; ++j) gradient[j] += grad[c][j];
  }
  return f;
}

namespace {

void residuals_double(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                      const std::vector<double>& x, double* res, std::vector<CaseCost>& cc,
                      bool parallel) {
  const std::vector<long> offset = residual_offsets(cases);
  const double scale = 1.0 / std::sqrt(static_cast<double>(cases.size()));
  cc.resize(cases.size());
  for_each_index(cases.size(), parallel, [&](std::size_t c) {
    cc[c] = run_case<double>(cases[c], sp, x, scale, StoreResiduals<double>{res + offset[c]});
  });
}

/// ½‖r‖² of all cases at x in double, summed as cost_with_gradient sums it.
double cost_double(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                   const std::vector<double>& x) {
  const double scale = 1.0 / std::sqrt(static_cast<double>(cases.size()));
  std::vector<double> half_sq(cases.size(), 0.0);
  for_each_index(cases.size(), true, [&](std::size_t c) {
    double ss = 0;
    auto accumulate = [&](long, const SampleResiduals<double>& r) {
      for (double ri : r) ss += ri * ri;
    };
    run_case<double>(cases[c], sp, x, scale, accumulate);
    half_sq[c] = 0.5 * ss;
  });
  double f = 0;
  for (double h : half_sq) f += h;
  return f;
}

long total_residuals(const std::vector<RunSpec>& cases) {
  long t = 0;
  for (const auto& s : cases) t += residual_count(s);
  return t;
}

/// ½‖r‖² over the search variables y (ln p for log-scaled parameters, p otherwise).
class RunCost : public ceres::CostFunction {
 public:
  RunCost(Objective& obj, long* jacobians) : obj_(obj), jacobians_(jacobians) {
    set_num_residuals(static_cast<int>(total_residuals(obj.cases())));
    mutable_parameter_block_sizes()->push_back(static_cast<int>(obj.space().free.size()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const auto& sp = obj_.space().free;
    const std::size_t n = sp.size();
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    if (obj_.exhausted()) {
      // Past the budget: a trial step fails (Ceres rejects it and the callback ends the solve);
      // the Jacobian at the point just evaluated is answered from that evaluation with zero
      // derivatives, so no further simulation runs (a bounded LM iteration may evaluate several
      // times: its projected line search evaluates gradients too).
      const bool same = want_jacobian && last_y_.size() == n &&
                        std::equal(last_y_.begin(), last_y_.end(), parameters[0]);
      if (!same) return false;
      std::copy(last_r_.begin(), last_r_.end(), residuals);
      std::fill(jacobians[0], jacobians[0] + last_r_.size() * n, 0.0);
      return true;
    }
    std::vector<double> y(parameters[0], parameters[0] + n), x(n);
    for (std::size_t i = 0; i < n; ++i) {
      x[i] = std::clamp(sp[i].log ? std::exp(y[i]) : y[i], sp[i].lo, sp[i].hi);
    }
    std::vector<CaseCost> cc;
    if (want_jacobian) {
      residuals_with_jacobian(obj_.cases(), obj_.space(), y, true, residuals, jacobians[0], cc,
                              obj_.parallel());
      ++*jacobians_;
    } else {
      residuals_double(obj_.cases(), obj_.space(), x, residuals, cc, obj_.parallel());
    }
    const double c = aggregate(obj_.space(), cc);
    obj_.simulated(x, c);
    obj_.record(x, c);
    last_y_ = y;
    last_r_.assign(residuals, residuals + num_residuals());
    return true;
  }

 private:
  Objective& obj_;
  long* jacobians_;
  // The last evaluation (Ceres evaluates serially: num_threads = 1).
  mutable std::vector<double> last_y_, last_r_;
};

class BudgetCallback : public ceres::IterationCallback {
 public:
  explicit BudgetCallback(const Objective& obj) : obj_(obj) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return obj_.exhausted() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Objective& obj_;
};

}  // namespace

StartResult ceres_search(Objective& obj, const std::vector<double>& x0) {
  const auto& sp = obj.space().free;
  const std::size_t n = sp.size();
  std::vector<double> y(n);
  for (std::size_t i = 0; i < n; ++i) y[i] = sp[i].log ? std::log(x0[i]) : x0[i];
  StartResult out;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  problem.AddResidualBlock(new RunCost(obj, &out.jacobian_evaluations), nullptr, y.data());
  for (std::size_t i = 0; i < n; ++i) {
    const int j = static_cast<int>(i);
    problem.SetParameterLowerBound(y.data(), j, sp[i].log ? std::log(sp[i].lo) : sp[i].lo);
    problem.SetParameterUpperBound(y.data(), j, sp[i].log ? std::log(sp[i].hi) : sp[i].hi);
  }
  BudgetCallback cb(obj);
  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = static_cast<int>(std::min<long>(obj.remaining(), 1L << 30));
  o.function_tolerance = 1e-8;
  o.gradient_tolerance = 1e-10;
  o.parameter_tolerance = 1e-8;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.callbacks.push_back(&cb);
  o.update_state_every_iteration = false;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  out.ceres_start_cost = summary.initial_cost;
  out.ceres_final_cost = summary.final_cost;
  if (summary.termination_type == ceres::USER_SUCCESS || obj.exhausted()) {
    out.termination = std::string(kStopReasonNames.name(obj.stop_reason())) + " (ceres, " +
                      std::to_string(summary.iterations.size()) + " iterations)";
  } else {
    out.termination = std::string("ceres ") +
                      ceres::TerminationTypeToString(summary.termination_type) + ": " +
                      summary.message;
  }
  return out;
}

}  // namespace detail

double least_squares_cost(const std::vector<RunSpec>& cases, const SearchSpace& space,
                          const std::vector<double>& x, std::vector<double>* gradient) {
  if (gradient == nullptr) return detail::cost_double(cases, space, x);
  return detail::cost_with_gradient(cases, space, x, *gradient);
}

}  // namespace auvdx::tuning
