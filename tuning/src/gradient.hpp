#pragma once
// Private to tuning (and tests/test_gradient.cpp): the exact derivatives of the ceres
// objective — ½‖r‖² with its gradient Jᵀr (least_squares_cost) and the residuals with their
// Jacobian (the ceres method) — by forward mode through the whole closed loop. The default
// derivative scalar is VDual (vdual.hpp) in the kernels of gradient_kernels.cpp, compiled for
// SSE2, AVX2 and AVX-512 and picked at run time (the widest this processor has, as the batched
// runs pick theirs: batch.hpp best_batch_isa()); ceres::Jet is the reference the tests compare
// it with. Ceres-free, so a test can include it.
#include <functional>
#include <vector>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/tuning/space.hpp"
#include "auvdx/tuning/tuner.hpp"

namespace auvdx::tuning::detail {

/// Which forward-mode scalar runs the closed loop for derivatives: VDual on instruction set
/// `isa` (kBest: best_batch_isa()) where it covers the space (vdual_covers), else and with
/// `ceres_jet` ceres::Jet<double, N> (N = 4, 12 or 17; the reference of the tests).
struct DerivativeScalar {
  BatchIsa isa = BatchIsa::kBest;
  bool ceres_jet = false;
};

/// ½‖r‖² of all cases at x (physical units) and its gradient (one entry per free parameter):
/// each case sums its residuals sample by sample, the cases are added in order (the same
/// numbers for any thread count). Throws std::invalid_argument when the processor lacks
/// `with.isa`.
double cost_with_gradient(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                          const std::vector<double>& x, std::vector<double>& gradient,
                          DerivativeScalar with = {});

/// The residuals of all cases at the search variables v and their row-major Jacobian (one
/// column per entry of v), written into res and jac (total residual count rows); with
/// `log_vars` v holds ln p for log-scaled parameters. Fills `cc` (one per case).
void residuals_with_jacobian(const std::vector<RunSpec>& cases, const SearchSpace& sp,
                             const std::vector<double>& v, bool log_vars, double* res, double* jac,
                             std::vector<CaseCost>& cc, bool parallel, DerivativeScalar with = {});

/// Whether VDual runs the space's derivatives on `isa`: the CG fixed (both models in double)
/// and at most 12 free parameters (16 on an AVX-512 processor). Throws std::invalid_argument when
/// the processor lacks `isa`.
bool vdual_covers(const SearchSpace& sp, BatchIsa isa);

/// One case in VDual (gradient_kernels.cpp, within vdual_covers): the closed loop runs with
/// x_i = value[i] seeded with derivative slope[i] in slot i (1, or p for a log variable), and
/// `sink(k, r, dr, stride)` receives the residuals of sample k (run_case's, evaluate.hpp):
/// r[0 … 8) and the derivative of r[i] with respect to x_j at dr[i·stride + j] (j < n =
/// value.size() ≤ stride). Returns the case's cost.
struct SeededPoint {
  std::vector<double> value, slope;
};
using DerivativeSink =
    std::function<void(long k, const double* r, const double* dr, std::size_t stride)>;
CaseCost vdual_case(const RunSpec& s, const SearchSpace& sp, const SeededPoint& x, double scale,
                    BatchIsa isa, const DerivativeSink& sink);

}  // namespace auvdx::tuning::detail
