#include "auvdx/core/vehicle.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <limits>
#include <sstream>

#include "auvdx/core/errors.hpp"

namespace auvdx {

namespace {
using P = VehicleParams;
using R = ParamRole;

// clang-format off
constexpr ParamInfo kTable[] = {
  {"geometry", "length_m", &P::length_m, 0.05, 100.0, true, R::kGeometry, "overall length L"},
  {"geometry", "width_m", &P::width_m, 0.05, 100.0, true, R::kGeometry, "overall width b"},
  {"geometry", "height_m", &P::height_m, 0.05, 100.0, true, R::kGeometry, "overall height h"},
  {"", "mass_kg", &P::mass_kg, 0.1, 1e7, true, R::kInertial, "mass m (W = B = m g)"},
  {"inertia", "J_x_kg_m2", &P::J_x_kg_m2, 0.0, 1e8, false, R::kNotModelled, "roll inertia (roll not modelled)"},
  {"inertia", "J_y_kg_m2", &P::J_y_kg_m2, 1e-6, 1e8, true, R::kInertial, "pitch inertia J_y"},
  {"inertia", "J_z_kg_m2", &P::J_z_kg_m2, 1e-6, 1e8, true, R::kInertial, "yaw inertia J_z"},
  {"added_mass", "X_udot_kg", &P::X_udot_kg, -1e7, 0.0, true, R::kInertial, "surge added mass X_u̇ (≤ 0)"},
  {"added_mass", "Y_vdot_kg", &P::Y_vdot_kg, -1e7, 0.0, true, R::kInertial, "sway added mass Y_v̇ (≤ 0)"},
  {"added_mass", "Z_wdot_kg", &P::Z_wdot_kg, -1e7, 0.0, true, R::kInertial, "heave added mass Z_ẇ (≤ 0)"},
  {"added_mass", "K_pdot_kg_m2", &P::K_pdot_kg_m2, -1e8, 0.0, false, R::kNotModelled, "roll added inertia (not modelled)"},
  {"added_mass", "M_qdot_kg_m2", &P::M_qdot_kg_m2, -1e8, 0.0, true, R::kInertial, "pitch added inertia M_q̇ (≤ 0)"},
  {"added_mass", "N_rdot_kg_m2", &P::N_rdot_kg_m2, -1e8, 0.0, true, R::kInertial, "yaw added inertia N_ṙ (≤ 0)"},
  {"centre_of_gravity", "x_g_m", &P::x_g_m, -50.0, 50.0, true, R::kCg, "CG x offset (|x_g| ≤ L/2)"},
  {"centre_of_gravity", "z_g_m", &P::z_g_m, -50.0, 50.0, true, R::kCg, "CG z offset, down (|z_g| ≤ h/2)"},
  {"damping_linear", "X_u_Ns_per_m", &P::X_u, 0.0, 1e7, true, R::kDamping, "d11 linear"},
  {"damping_linear", "Y_v_Ns_per_m", &P::Y_v, 0.0, 1e7, true, R::kDamping, "d22 linear"},
  // Reading R3 (core/MODEL.md): Table 1's "Z_v" is Z_w; cross terms default to 0; roll
  // fields are kept but not modelled.
  {"damping_linear", "Z_w_Ns_per_m", &P::Z_w, 0.0, 1e7, true, R::kDamping, "d33 linear"},
  {"damping_linear", "K_p_Nms", &P::K_p, 0.0, 1e8, false, R::kNotModelled, "roll damping (not modelled)"},
  {"damping_linear", "M_q_Nms", &P::M_q, 0.0, 1e8, true, R::kDamping, "d44 linear"},
  {"damping_linear", "N_r_Nms", &P::N_r, 0.0, 1e8, true, R::kDamping, "d55 linear"},
  {"damping_linear", "X_q_Ns", &P::X_q, -1e7, 1e7, false, R::kDamping, "d14 linear (cross)"},
  {"damping_linear", "Y_r_Ns", &P::Y_r, -1e7, 1e7, false, R::kDamping, "d25 linear (cross)"},
  {"damping_linear", "Z_q_Ns", &P::Z_q, -1e7, 1e7, false, R::kDamping, "d34 linear (cross)"},
  {"damping_linear", "M_u_Ns", &P::M_u, -1e7, 1e7, false, R::kDamping, "d41 linear (cross)"},
  {"damping_linear", "M_w_Ns", &P::M_w, -1e7, 1e7, false, R::kDamping, "d43 linear (cross)"},
  {"damping_linear", "N_v_Ns", &P::N_v, -1e7, 1e7, false, R::kDamping, "d52 linear (cross)"},
  {"damping_quadratic", "X_uu_Ns2_per_m2", &P::X_uu, 0.0, 1e7, true, R::kDamping, "d11 quadratic"},
  {"damping_quadratic", "Y_vv_Ns2_per_m2", &P::Y_vv, 0.0, 1e7, true, R::kDamping, "d22 quadratic"},
  {"damping_quadratic", "Z_ww_Ns2_per_m2", &P::Z_ww, 0.0, 1e7, true, R::kDamping, "d33 quadratic"},
  {"damping_quadratic", "K_pp_Nms2", &P::K_pp, 0.0, 1e8, false, R::kNotModelled, "roll quadratic (not modelled)"},
  {"damping_quadratic", "M_qq_Nms2", &P::M_qq, 0.0, 1e8, true, R::kDamping, "d44 quadratic"},
  {"damping_quadratic", "N_rr_Nms2", &P::N_rr, 0.0, 1e8, true, R::kDamping, "d55 quadratic"},
  {"damping_quadratic", "X_qq_Ns2", &P::X_qq, -1e7, 1e7, false, R::kDamping, "d14 quadratic (cross)"},
  {"damping_quadratic", "Y_rr_Ns2", &P::Y_rr, -1e7, 1e7, false, R::kDamping, "d25 quadratic (cross)"},
  {"damping_quadratic", "Z_qq_Ns2", &P::Z_qq, -1e7, 1e7, false, R::kDamping, "d34 quadratic (cross)"},
  {"damping_quadratic", "M_uu_Ns2_per_m", &P::M_uu, -1e7, 1e7, false, R::kDamping, "d41 quadratic (cross)"},
  {"damping_quadratic", "M_ww_Ns2_per_m", &P::M_ww, -1e7, 1e7, false, R::kDamping, "d43 quadratic (cross)"},
  {"damping_quadratic", "N_vv_Ns2_per_m", &P::N_vv, -1e7, 1e7, false, R::kDamping, "d52 quadratic (cross)"},
  {"", "gravity_m_s2", &P::gravity_m_s2, 0.1, 30.0, false, R::kEnvironment, "gravity g (default 9.81)"},
  {"actuator_limits", "tau_u_N", &P::tau_u_limit_N, 1e-6, 1e8, true, R::kLimit, "|τ_u| limit"},
  {"actuator_limits", "tau_q_N_m", &P::tau_q_limit_N_m, 1e-6, 1e8, true, R::kLimit, "|τ_q| limit"},
  {"actuator_limits", "tau_r_N_m", &P::tau_r_limit_N_m, 1e-6, 1e8, true, R::kLimit, "|τ_r| limit"},
};
// clang-format on
static_assert(std::size(kTable) == kVehicleParamCount);
}  // namespace

std::span<const ParamInfo> vehicle_param_table() {
  return {kTable, std::size(kTable)};
}

const ParamInfo* find_vehicle_param(std::string_view name) {
  for (const ParamInfo& p : kTable) {
    const std::string full = std::string(p.section) + (p.section[0] ? "." : "") + p.key;
    if (name == p.key || name == full) return &p;
  }
  return nullptr;
}

Eigen::Matrix<double, 5, 5> mass_matrix(const VehicleParams& p) {
  const Model<double> md = make_model<double>(p);
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  M(0, 0) = md.m11;
  M(1, 1) = md.m22;
  M(2, 2) = md.m33;
  M(3, 3) = md.m44;
  M(4, 4) = md.m55;
  M(0, 3) = M(3, 0) = md.m14;
  M(1, 4) = M(4, 1) = md.m25;
  M(2, 3) = M(3, 2) = md.m34;
  return M;
}

void check_vehicle_physics(const VehicleParams& p, const std::string& file) {
  const Eigen::Matrix<double, 5, 5> M = mass_matrix(p);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 5, 5>> es(M);
  const double lmin = es.eigenvalues().minCoeff();
  if (!(lmin > 0.0)) {
    std::ostringstream os;
    os << "the inertia matrix M (with added mass and CG couplings m14 = m z_g = " << M(0, 3)
       << ", m25 = m x_g = " << M(1, 4) << ") is not positive definite: smallest eigenvalue "
       << lmin << "; the pitch/yaw inertias (J_y − M_q̇ = " << M(3, 3) << ", J_z − N_ṙ = " << M(4, 4)
       << ") must exceed the coupling terms; allowed: M symmetric positive definite";
    throw InputError(file, "inertia", os.str());
  }
  if (std::abs(p.x_g_m) > 0.5 * p.length_m) {
    std::ostringstream os;
    os << "x_g = " << p.x_g_m
       << " m lies outside the hull; allowed: |x_g| ≤ length_m/2 = " << 0.5 * p.length_m << " m";
    throw InputError(file, "centre_of_gravity.x_g_m", os.str());
  }
  if (std::abs(p.z_g_m) > 0.5 * p.height_m) {
    std::ostringstream os;
    os << "z_g = " << p.z_g_m
       << " m lies outside the hull; allowed: |z_g| ≤ height_m/2 = " << 0.5 * p.height_m << " m";
    throw InputError(file, "centre_of_gravity.z_g_m", os.str());
  }
}

std::string field_key(const ParamInfo& f) {
  return f.section[0] ? std::string(f.section) + "." + f.key : std::string(f.key);
}

Vehicle::Vehicle(VehicleParams p, std::string origin, bool limits_enforced)
    : p_(std::move(p)), origin_(std::move(origin)), limits_enforced_(limits_enforced) {
  for (const ParamInfo& f : kTable) check_range(origin_, field_key(f), p_.*f.member, f.lo, f.hi);
  check_vehicle_physics(p_, origin_);
}

Vehicle Vehicle::with_cg(double x_g_m, double z_g_m, const std::string& origin) const {
  VehicleParams p = p_;
  p.x_g_m = x_g_m;
  p.z_g_m = z_g_m;
  return Vehicle(std::move(p), origin, limits_enforced_);
}

Vehicle Vehicle::with_field(const ParamInfo& field, double value, const std::string& origin) const {
  VehicleParams p = p_;
  p.*field.member = value;
  return Vehicle(std::move(p), origin, limits_enforced_);
}

Vehicle Vehicle::with_limits_enforced(bool on) const {
  Vehicle v = *this;
  v.limits_enforced_ = on;
  return v;
}

}  // namespace auvdx
