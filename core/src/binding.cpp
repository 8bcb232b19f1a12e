// Parameter binding: resolution of names, and application of values to a RunSpec.
#include "auvdx/core/binding.hpp"

#include <set>

// GCC 12 reports a false -Wrestrict inside std::string assignment here (GCC bug 105329).
#if defined(__GNUC__) && !defined(__clang__) && __GNUC__ == 12
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include "auvdx/core/constants.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx {

namespace {

struct ScenarioParam {
  const char* name;
  ParamKind kind;
  int component;
  double lo, hi;
  const char* unit;
  const char* meaning;
};
constexpr ScenarioParam kScenarioParams[] = {
    {"W", ParamKind::kErrorW, 0, 0.0, 0.95, "", "relative nominal-model error W"},
    {"disturbance_scale", ParamKind::kDisturbanceScale, 0, 0.0, 1000.0, "",
     "factor on every channel of f(t)"},
    {"disturbance_phase_rad", ParamKind::kDisturbancePhase, 0, -kPi, kPi, "rad",
     "offset added to the phase of every sinusoid of f(t)"},
    {"initial_x_m", ParamKind::kInitialPoseOffset, 0, -1000.0, 1000.0, "m",
     "offset added to the initial x"},
    {"initial_y_m", ParamKind::kInitialPoseOffset, 1, -1000.0, 1000.0, "m",
     "offset added to the initial y"},
    {"initial_z_m", ParamKind::kInitialPoseOffset, 2, -1000.0, 1000.0, "m",
     "offset added to the initial z"},
    {"initial_theta_rad", ParamKind::kInitialPoseOffset, 3, -1.0, 1.0, "rad",
     "offset added to the initial θ"},
    {"initial_psi_rad", ParamKind::kInitialPoseOffset, 4, -kPi, kPi, "rad",
     "offset added to the initial ψ"},
    {"duration_s", ParamKind::kDuration, 0, 0.0, ScenarioLimits::kMaxDuration_s, "s",
     "run duration"},
    {"time_step_s", ParamKind::kTimeStep, 0, 0.0, ScenarioLimits::kMaxTimeStep_s, "s",
     "integration step"},
    {"limits_enforced", ParamKind::kLimitsEnforced, 0, 0.0, 1.0, "",
     "1: the actuator limits are applied, 0: they are not"},
};

std::vector<std::string> scenario_names() {
  std::vector<std::string> out;
  for (const auto& p : kScenarioParams) out.push_back(p.name);
  return out;
}

std::vector<std::string> vehicle_names() {
  std::vector<std::string> out;
  for (const ParamInfo& p : vehicle_param_table()) {
    if (p.role == ParamRole::kCg || p.role == ParamRole::kNotModelled) continue;
    out.push_back(field_key(p));
  }
  return out;
}

bool is_model_error_role(ParamRole r) {
  return r == ParamRole::kInertial || r == ParamRole::kDamping;
}

constexpr std::string_view kNominalErrorPrefix = "nominal_error.";

std::vector<std::string> nominal_error_names() {
  std::vector<std::string> out;
  for (const ParamInfo& p : vehicle_param_table()) {
    if (!is_model_error_role(p.role)) continue;
    out.push_back(std::string(kNominalErrorPrefix) + field_key(p));
  }
  return out;
}

Parameter resolve_nominal_error(const std::string& name, const std::string& source) {
  const std::string field = name.substr(kNominalErrorPrefix.size());
  const ParamInfo* info = find_vehicle_param(field);
  if (info == nullptr || !is_model_error_role(info->role)) {
    throw InputError(source, name,
                     std::string(info == nullptr ? "unknown vehicle field '"
                                                 : "not an inertial or damping parameter: '") +
                         field +
                         "'; allowed: nominal-model errors of the inertial and damping fields " +
                         join(nominal_error_names()));
  }
  Parameter p;
  p.name = name;
  p.kind = ParamKind::kNominalError;
  p.field = info;
  p.lo = -1.0;
  p.hi = 1.0;
  p.lo_exclusive = true;
  p.hi_exclusive = true;
  p.meaning = std::string("relative error of the nominal ") + info->meaning;
  return p;
}

std::size_t field_index(const ParamInfo* f) {
  const auto table = vehicle_param_table();
  AUVDX_ASSERT(f >= table.data() && f < table.data() + table.size(), "not a vehicle field");
  return static_cast<std::size_t>(f - table.data());
}

std::vector<std::string> gain_names() {
  std::vector<std::string> out;
  for (const GainInfo& g : kGainInfo) out.push_back(g.name);
  return out;
}

}  // namespace

std::vector<std::string> bindable_names() {
  std::vector<std::string> out = gain_names();
  out.push_back("x_g");
  out.push_back("z_g");
  for (const auto& n : scenario_names()) out.push_back(n);
  for (const auto& n : vehicle_names()) out.push_back(n);
  for (const auto& n : nominal_error_names()) out.push_back(n);
  return out;
}

Parameter resolve_parameter(const std::string& name, const std::string& source) {
  Parameter p;
  p.name = name;
  const int gi = gain_index(name);
  if (gi >= 0) {
    const GainInfo& g = kGainInfo[gi];
    p.kind = ParamKind::kGain;
    p.index = gi;
    p.lo = g.min;
    p.hi = kGainMax;
    p.lo_exclusive = !g.zero_allowed && g.min == 0.0;
    p.unit = g.unit;
    p.meaning = std::string_view("gain ");
    p.meaning += g.name;
    return p;
  }
  if (name == "x_g" || name == "z_g") {
    p.kind = name == "x_g" ? ParamKind::kCgX : ParamKind::kCgZ;
    p.lo = -50.0;
    p.hi = 50.0;
    p.unit = std::string_view("m");
    p.meaning = std::string_view(name == "x_g" ? "CG x offset" : "CG z offset (down)");
    return p;
  }
  for (const auto& sp : kScenarioParams) {
    if (name == sp.name) {
      p.kind = sp.kind;
      p.index = sp.component;
      p.lo = sp.lo;
      p.hi = sp.hi;
      p.unit = sp.unit;
      p.meaning = sp.meaning;
      // A duration and a step are positive (Scenario::validate refuses 0).
      p.lo_exclusive = sp.kind == ParamKind::kDuration || sp.kind == ParamKind::kTimeStep;
      return p;
    }
  }
  if (name.rfind(kNominalErrorPrefix, 0) == 0) return resolve_nominal_error(name, source);
  if (const ParamInfo* info = find_vehicle_param(name)) {
    if (info->role == ParamRole::kNotModelled) {
      throw InputError(source, name,
                       std::string("'") + info->key +
                           "' is not used by the 5-DOF model (roll is not modelled); setting it "
                           "would change nothing");
    }
    if (info->role == ParamRole::kCg) {
      p.kind = info->member == &VehicleParams::x_g_m ? ParamKind::kCgX : ParamKind::kCgZ;
    } else {
      p.kind = ParamKind::kVehicleField;
      p.field = info;
    }
    p.lo = info->lo;
    p.hi = info->hi;
    p.meaning = info->meaning;
    return p;
  }
  throw InputError(source, name,
                   "unknown parameter; allowed: gains " + join(gain_names()) +
                       "; the CG x_g, z_g; scenario parameters " + join(scenario_names()) +
                       "; vehicle fields (by key or section.key) " + join(vehicle_names()) +
                       "; nominal-model errors nominal_error.<inertial or damping field> " +
                       join(nominal_error_names()));
}

Binding::Binding(const std::vector<std::string>& names, const std::string& source) {
  std::set<std::string> seen;
  for (const std::string& n : names) {
    Parameter p = resolve_parameter(n, source);
    if (!seen.insert(p.name).second) {
      throw InputError(source, n, "parameter '" + n + "' given twice; allowed: each name once");
    }
    params_.push_back(std::move(p));
  }
}

Binding::Binding(std::vector<Parameter> params) : params_(std::move(params)) {}

std::vector<std::string> Binding::names() const {
  std::vector<std::string> out;
  for (const Parameter& p : params_) out.push_back(p.name);
  return out;
}

std::string Parameter::allowed_values() const {
  if (is_switch()) return fmt_value(lo) + " (off) or " + fmt_value(hi) + " (on)";
  return (lo_exclusive ? "(" : "[") + fmt_value(lo) + ", " + fmt_value(hi) +
         (hi_exclusive ? ")" : "]") + (unit.empty() ? "" : " " + unit);
}

void Binding::check_value(std::size_t i, double value, const std::string& source) const {
  const Parameter& p = (*this)[i];
  if (p.is_switch() && value != p.lo && value != p.hi) {
    throw InputError(
        source, p.name,
        "value " + fmt_value(value) + " is not a switch value; allowed: " + p.allowed_values());
  }
  const bool below = p.lo_exclusive ? !(value > p.lo) : !(value >= p.lo);
  const bool above = p.hi_exclusive ? !(value < p.hi) : !(value <= p.hi);
  if (!std::isfinite(value) || below || above) {
    throw InputError(
        source, p.name,
        "value " + fmt_value(value) + " is outside the allowed range " + p.allowed_values());
  }
}

RunSpec Binding::apply(const RunSpec& base, std::span<const double> values,
                       const std::string& source) const {
  AUVDX_ASSERT(values.size() == params_.size(), "one value per bound parameter");
  bool vehicle_changed = false, controller_changed = false, scenario_changed = false;
  VehicleParams vp = base.vehicle().params();
  ControllerConfig cc = base.controller();
  Scenario sc = base.scenario();
  bool limits = base.vehicle().limits_enforced();
  for (std::size_t i = 0; i < params_.size(); ++i) {
    const Parameter& p = params_[i];
    const double v = values[i];
    switch (p.kind) {
      case ParamKind::kGain:
        gain_ref(cc.gains.gains, p.index) = v;
        controller_changed = true;
        break;
      case ParamKind::kCgX:
        vp.x_g_m = v;
        vehicle_changed = true;
        break;
      case ParamKind::kCgZ:
        vp.z_g_m = v;
        vehicle_changed = true;
        break;
      case ParamKind::kVehicleField:
        vp.*(p.field->member) = v;
        vehicle_changed = true;
        break;
      case ParamKind::kErrorW:
        cc.nominal.error_W = v;
        controller_changed = true;
        break;
      case ParamKind::kDisturbanceScale:
        sc.disturbance.scale = v;
        scenario_changed = true;
        break;
      case ParamKind::kDisturbancePhase:
        for (Signal& ch : sc.disturbance.channel)
          for (Sinusoid& x : ch.sinusoids) x.phase_rad += v;
        scenario_changed = true;
        break;
      case ParamKind::kInitialPoseOffset:
        sc.initial_pose[p.index] += v;
        scenario_changed = true;
        break;
      case ParamKind::kDuration:
        sc.duration_s = v;
        scenario_changed = true;
        break;
      case ParamKind::kTimeStep:
        sc.time_step_s = v;
        scenario_changed = true;
        break;
      case ParamKind::kLimitsEnforced:
        limits = v != 0.0;
        break;
      case ParamKind::kNominalError:
        cc.nominal.param_error[field_index(p.field)] = v;
        controller_changed = true;
        break;
    }
  }
  RunSpec r = base;
  if (vehicle_changed) {
    r = r.with_vehicle(Vehicle(std::move(vp), source, limits));
  } else if (limits != base.vehicle().limits_enforced()) {
    r = r.with_vehicle(base.vehicle().with_limits_enforced(limits));
  }
  if (controller_changed) r = r.with_controller(std::move(cc), source);
  if (scenario_changed) r = r.with_scenario(std::move(sc), source);
  return r;
}

std::vector<double> Binding::values(const RunSpec& r) const {
  std::vector<double> out;
  for (const Parameter& p : params_) {
    switch (p.kind) {
      case ParamKind::kGain:
        out.push_back(gain_ref(r.controller().gains.gains, p.index));
        break;
      case ParamKind::kCgX:
        out.push_back(r.vehicle().x_g_m());
        break;
      case ParamKind::kCgZ:
        out.push_back(r.vehicle().z_g_m());
        break;
      case ParamKind::kVehicleField:
        out.push_back(r.vehicle().params().*(p.field->member));
        break;
      case ParamKind::kErrorW:
        out.push_back(r.controller().nominal.error_W);
        break;
      case ParamKind::kDisturbanceScale:
        out.push_back(r.scenario().disturbance.scale);
        break;
      case ParamKind::kDisturbancePhase:
      case ParamKind::kInitialPoseOffset:
        out.push_back(0.0);
        break;
      case ParamKind::kDuration:
        out.push_back(r.scenario().duration_s);
        break;
      case ParamKind::kTimeStep:
        out.push_back(r.scenario().time_step_s);
        break;
      case ParamKind::kLimitsEnforced:
        out.push_back(r.vehicle().limits_enforced() ? 1.0 : 0.0);
        break;
      case ParamKind::kNominalError:
        out.push_back(nominal_factors(r.controller().nominal)[field_index(p.field)] - 1.0);
        break;
    }
  }
  return out;
}

}  // namespace auvdx
