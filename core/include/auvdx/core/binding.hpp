#pragma once
/// \file binding.hpp
/// Parameter binding: names resolved once into typed accessors of a RunSpec. Every study —
/// tune, sweep, and every later one — sets parameters through a Binding: the names are
/// looked up when the binding is made (an unknown name fails then, with the list of allowed
/// names), never during an evaluation.
///
/// Bindable names:
///  - the 15 gains by their kGainInfo names (k_x, …, phi_r);
///  - x_g, z_g: the CG offset of the vehicle, m;
///  - any modelled vehicle field by key or section.key (e.g. mass_kg,
///    damping_linear.N_r_Nms, tau_r_N_m), in the vehicle file's unit;
///  - W (relative nominal-model error), disturbance_scale, disturbance_phase_rad (an offset
///    added to the phase of every sinusoid of f(t)), duration_s in (0, 1e6] s and
///    time_step_s in (0, 10] s (ScenarioLimits), and the offsets initial_x_m, initial_y_m,
///    initial_z_m, initial_theta_rad, initial_psi_rad added to the scenario's initial pose;
///  - limits_enforced: 1 when the actuator limits (the vehicle fields
///    actuator_limits.tau_u_N, tau_q_N_m, tau_r_N_m) are applied, 0 when they are not; a
///    switch, so only 0 or 1 (it can be set or swept, not drawn or searched);
///  - nominal_error.<field> for every inertial or damping vehicle field (by key or
///    section.key, e.g. nominal_error.added_mass.X_udot_kg, nominal_error.mass_kg): the
///    relative error e of that one parameter of the controller's nominal model, p̂ = (1 + e)p,
///    overriding what W and the nominal rule give it; range (−1, 1). Its value in a run
///    without an override is the rule's error (sign·W, or W s_i). The bounds p̃ = W_b|p̂| of
///    the robust gains stay those of W (or nominal_model.bound_W).
#include <span>
#include <string>
#include <vector>

#include "auvdx/core/gains.hpp"
#include "auvdx/core/run.hpp"

namespace auvdx {

enum class ParamKind {
  kGain,               ///< a controller gain (index into kGainInfo)
  kCgX,                ///< vehicle x_g, m
  kCgZ,                ///< vehicle z_g, m (positive down)
  kVehicleField,       ///< a field of vehicle_param_table()
  kErrorW,             ///< controller nominal-model error W
  kDisturbanceScale,   ///< factor on every channel of f(t)
  kDisturbancePhase,   ///< offset added to the phase of every sinusoid of f(t), rad
  kInitialPoseOffset,  ///< offset added to one component of η(0) (index 0..4)
  kDuration,           ///< scenario duration, s
  kTimeStep,           ///< integration step Δt, s
  kLimitsEnforced,     ///< whether the actuator limits are applied (1) or not (0)
  kNominalError,       ///< relative error of one nominal-model parameter (field)
};

/// One resolved parameter.
struct Parameter {
  std::string name;  ///< as the user wrote it
  ParamKind kind = ParamKind::kGain;
  int index = 0;                     ///< gain index, or pose component
  const ParamInfo* field = nullptr;  ///< kVehicleField, kNominalError
  double lo = 0, hi = 0;             ///< inclusive allowed range
  bool lo_exclusive = false;         ///< (lo, hi] (gains that must be > 0)
  bool hi_exclusive = false;         ///< [lo, hi) or (lo, hi) (nominal-model errors)
  std::string unit;
  std::string meaning;
  /// True for a switch, whose only values are 0 (off) and 1 (on).
  bool is_switch() const { return kind == ParamKind::kLimitsEnforced; }
  /// The values allowed, as messages write them: "[lo, hi] unit", "(lo, hi] unit", …, or
  /// "0 (off) or 1 (on)" for a switch.
  std::string allowed_values() const;
  /// True for parameters the Jet path can differentiate (gains and the CG).
  bool differentiable() const {
    return kind == ParamKind::kGain || kind == ParamKind::kCgX || kind == ParamKind::kCgZ;
  }
};

/// Resolves one name; InputError(source, name, "unknown parameter; allowed: …") listing every
/// bindable name, or naming why a known vehicle field cannot be bound (roll, not modelled).
Parameter resolve_parameter(const std::string& name, const std::string& source);
/// Every bindable name (gains, CG, scenario parameters, vehicle fields as section.key, then
/// nominal_error.<section.key> of every inertial and damping field).
std::vector<std::string> bindable_names();

class Binding {
 public:
  Binding() = default;
  /// Resolves each name once; a name given twice is refused.
  Binding(const std::vector<std::string>& names, const std::string& source);
  explicit Binding(std::vector<Parameter> params);

  std::size_t size() const { return params_.size(); }
  const Parameter& operator[](std::size_t i) const {
    AUVDX_ASSERT(i < params_.size(), "parameter index out of range");
    return params_[i];
  }
  const std::vector<Parameter>& parameters() const { return params_; }
  std::vector<std::string> names() const;

  /// Checks one value against its parameter's range: InputError(source, name, "value X is
  /// outside the allowed range [lo, hi] unit"); a switch takes 0 or 1 only.
  void check_value(std::size_t i, double value, const std::string& source) const;

  /// The run with every bound parameter set to `values` (one per parameter, in order). Each
  /// changed part is rebuilt and validated once; errors (an infeasible CG, a non-positive-
  /// definite M) name `source`.
  RunSpec apply(const RunSpec& base, std::span<const double> values,
                const std::string& source = "code") const;
  /// The current value of every parameter in `r` (0 for the initial-pose offsets; for a
  /// nominal-model error without an override, the error the nominal rule gives it).
  std::vector<double> values(const RunSpec& r) const;

  /// The differentiable parameters (gains, CG) set in scalar T, for the Jet path; asserts
  /// that the binding has no other kind.
  template <class T>
  void apply_scalars(std::span<const T> values, Gains<T>& g, T& x_g, T& z_g) const {
    AUVDX_ASSERT(values.size() == params_.size(), "one value per bound parameter");
    for (std::size_t i = 0; i < params_.size(); ++i) {
      const Parameter& p = params_[i];
      switch (p.kind) {
        case ParamKind::kGain:
          gain_ref(g, p.index) = values[i];
          break;
        case ParamKind::kCgX:
          x_g = values[i];
          break;
        case ParamKind::kCgZ:
          z_g = values[i];
          break;
        default:
          AUVDX_ASSERT(false, "apply_scalars on a parameter that is not differentiable");
      }
    }
  }

 private:
  std::vector<Parameter> params_;
};

}  // namespace auvdx
