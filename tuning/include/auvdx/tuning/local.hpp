#pragma once
/// \file local.hpp
/// Exact local sensitivities of one run: the closed loop is run once in ceres::Jet, seeded in
/// the chosen differentiable parameters (the gains, x_g, z_g: Parameter::differentiable()),
/// and the smooth indices are accumulated in Jet, so their gradients are exact (forward-mode
/// automatic differentiation through the integrator, the plant and the law; no differences).
///
/// Smooth indices (smooth_index_names()): MIAE_*, mean_*, std_*, MIAC_*, RMS_e_L, RMS_e_A,
/// mean_K. They are sums over the samples of smooth functions of the state (|·| in MIAE and
/// MIAC is smooth except where a sample is exactly 0). Not differentiable, and left out: the
/// settling times (a sample index where a band is last left: piecewise constant in the
/// parameters), peak_* (a maximum over samples: kinks where the maximising sample changes)
/// and saturated_s_* (a count of saturated intervals: piecewise constant). With the
/// actuator limits on, an index is only piecewise smooth where some sample saturates: the
/// derivative is then the exact one of the branch the run is on (a saturated channel's
/// applied τ does not move), which a difference across the switch would not reproduce;
/// LocalSensitivity::saturated says when that is the case.
///
/// Elasticity ∂ln(index)/∂ln(p) = (p/index)·∂index/∂p: dimensionless, the % change of the
/// index per % change of the parameter. It is undefined when p = 0 or index = 0; then only
/// the plain derivative is reported (elasticity() returns nullopt).
#include <optional>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/metrics.hpp"
#include "auvdx/core/run.hpp"

namespace auvdx::tuning {

/// The indices local_sensitivity differentiates, in Indices::named() order.
const std::vector<std::string>& smooth_index_names();
/// True for a name in smooth_index_names().
bool is_smooth_index(const std::string& name);
/// Why an index of Indices::names() is not differentiable ("" for a smooth one).
std::string non_smooth_reason(const std::string& name);

/// The largest number of parameters differentiated in one run (15 gains + x_g, z_g).
inline constexpr std::size_t kMaxLocalParameters = 17;

/// InputError(source, name, "… is not differentiable; allowed: the 15 gains, x_g, z_g") for the
/// first parameter of `b` that the Jet path cannot differentiate; also refuses an empty
/// binding and more than kMaxLocalParameters parameters.
void check_differentiable(const Binding& b, const std::string& source);

/// Value and gradient of every smooth index of one run.
struct LocalSensitivity {
  std::vector<std::string> params;   ///< the binding's names
  std::vector<double> point;         ///< parameter values at which the derivatives hold
  std::vector<std::string> indices;  ///< smooth_index_names()
  std::vector<double> value;         ///< one per index (equal to run()'s up to rounding)
  std::vector<double> gradient;      ///< indices × params, row-major: ∂index_i/∂p_j
  Indices all;                       ///< every index of the run (incl. the non-smooth ones)
  SimStatus status;                  ///< a diverged run's derivatives are of the partial run
  bool saturated = false;  ///< limits enforced and some sample saturated (piecewise smooth)

  double derivative(std::size_t index, std::size_t param) const {
    return gradient[index * params.size() + param];
  }
  /// (p/index)·∂index/∂p, or nullopt when p = 0 or index = 0.
  std::optional<double> elasticity(std::size_t index, std::size_t param) const;
  /// Position of an index name in `indices`; InputError("code", name, …) when not smooth.
  std::size_t index_position(const std::string& name) const;
};

/// Runs `run` once in Jet, seeded in the parameters of `params` at their values in `run`
/// (check_differentiable first; `source` names the binding in its errors).
LocalSensitivity local_sensitivity(const RunSpec& run, const Binding& params,
                                   const std::string& source = "code");

}  // namespace auvdx::tuning
