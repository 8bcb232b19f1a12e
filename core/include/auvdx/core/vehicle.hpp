#pragma once
/// \file vehicle.hpp
/// The 5-DOF vehicle of Herman (2024), §2.1 and Appendix A.
///
/// Symbols (defined once here):
///  - η = [x, y, z, θ, ψ] earth-frame pose (z down), metres and radians, eq. (1).
///  - ν = [u, v, w, q, r] body-frame velocity, m/s and rad/s.
///  - τ = [τ_u, 0, 0, τ_q, τ_r] input, N and N·m.
///  - M ν̇ = F(ν, η) + τ + f(t), F = −(C°(ν) + D°(ν) + g(η)), eqs. (2)–(5).
///  - M: m11 = m − X_u̇, m22 = m − Y_v̇, m33 = m − Z_ẇ, m44 = J_y − M_q̇, m55 = J_z − N_ṙ,
///    m14 = m z_g, m25 = m x_g, m34 = −m x_g, eq. (A1).
///  - C°: eq. (A4), skew-symmetric in the sense νᵀC°(ν) = 0 (kinetic energy is conserved).
///  - D°: eqs. (A3), (A5). g: g4 = W (z_g sinθ + x_g cosθ), W = B = m g (neutral buoyancy).
/// How the paper is read here (readings R1–R5) is in core/MODEL.md.
#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace auvdx {

template <class T>
using Vec5 = Eigen::Matrix<T, 5, 1>;
using Vec5d = Vec5<double>;

/// Role of a vehicle parameter; the nominal-model error rule scales the inertial and damping
/// parameters, never geometry, the CG position, gravity or the actuator limits.
enum class ParamRole { kGeometry, kInertial, kDamping, kCg, kEnvironment, kLimit, kNotModelled };

/// Vehicle parameters as written in a vehicle file (SI units, the unit is in each name).
struct VehicleParams {
  std::string name;
  std::string source;
  double length_m = 0, width_m = 0, height_m = 0;
  double mass_kg = 0;
  double J_x_kg_m2 = 0, J_y_kg_m2 = 0, J_z_kg_m2 = 0;
  double X_udot_kg = 0, Y_vdot_kg = 0, Z_wdot_kg = 0;
  double K_pdot_kg_m2 = 0, M_qdot_kg_m2 = 0, N_rdot_kg_m2 = 0;
  double x_g_m = 0, z_g_m = 0;
  // Linear damping, d_ij = linear + quadratic·|·| as in (A3).
  double X_u = 0, Y_v = 0, Z_w = 0, K_p = 0, M_q = 0, N_r = 0;
  double X_q = 0, Y_r = 0, Z_q = 0, M_u = 0, M_w = 0, N_v = 0;
  // Quadratic damping.
  double X_uu = 0, Y_vv = 0, Z_ww = 0, K_pp = 0, M_qq = 0, N_rr = 0;
  double X_qq = 0, Y_rr = 0, Z_qq = 0, M_uu = 0, M_ww = 0, N_vv = 0;
  double gravity_m_s2 = 9.81;
  double tau_u_limit_N = 0, tau_q_limit_N_m = 0, tau_r_limit_N_m = 0;
};

/// One vehicle-file field: where it lives in the file, its unit-carrying key, its member, its
/// allowed range and whether it must be given.
struct ParamInfo {
  const char* section;  ///< YAML mapping it lives in ("" for top level)
  const char* key;      ///< key with unit suffix
  double VehicleParams::*member;
  double lo, hi;  ///< inclusive allowed range
  bool required;
  ParamRole role;
  const char* meaning;
};

/// Number of numeric fields of a vehicle file (entries of vehicle_param_table()).
inline constexpr std::size_t kVehicleParamCount = 43;

/// Every numeric field of a vehicle file, in file order.
std::span<const ParamInfo> vehicle_param_table();

/// "section.key" of a field (the bare key for top-level fields).
std::string field_key(const ParamInfo& f);

/// Finds a field by "section.key" or by its bare key; nullptr if unknown.
const ParamInfo* find_vehicle_param(std::string_view name);

/// Inertia matrix M (5×5) of (3)/(A1), in double.
Eigen::Matrix<double, 5, 5> mass_matrix(const VehicleParams& p);

/// Dynamic model of one vehicle in scalar T: the plant's true model or a controller's
/// nominal model. Built once per run by make_model(); immutable during a run.
template <class T>
struct Model {
  T m, m11, m22, m33, m44, m55, m14, m25, m34;
  T m_zg;  ///< m z_g of the Coriolis couplings (0 in a diagonal-inertia model)
  T x_g, z_g;
  T weight;  ///< W = B = m g, N
  T X_u, Y_v, Z_w, M_q, N_r, X_q, Y_r, Z_q, M_u, M_w, N_v;
  T X_uu, Y_vv, Z_ww, M_qq, N_rr, X_qq, Y_rr, Z_qq, M_uu, M_ww, N_vv;
  Eigen::Matrix<T, 3, 3> inv_uwq;  ///< inverse of M restricted to (u, w, q)
  Eigen::Matrix<T, 2, 2> inv_vr;   ///< inverse of M restricted to (v, r)
};

/// Per-parameter multiplicative factors of a nominal model (1 + error), indexed like
/// vehicle_param_table(); factors of 1 give the true model.
using ParamFactors = std::array<double, kVehicleParamCount>;
inline ParamFactors unit_factors() {
  ParamFactors f;
  f.fill(1.0);
  return f;
}

template <class T>
Model<T> make_model(const VehicleParams& p, const T& x_g, const T& z_g,
                    const ParamFactors& factor = unit_factors()) {
  const auto table = vehicle_param_table();
  auto val = [&](double VehicleParams::*member) {
    for (std::size_t i = 0; i < table.size(); ++i) {
      if (table[i].member == member) return T(p.*member * factor[i]);
    }
    return T(p.*member);
  };
  Model<T> md;
  md.m = val(&VehicleParams::mass_kg);
  md.x_g = x_g;
  md.z_g = z_g;
  md.m11 = md.m - val(&VehicleParams::X_udot_kg);
  md.m22 = md.m - val(&VehicleParams::Y_vdot_kg);
  md.m33 = md.m - val(&VehicleParams::Z_wdot_kg);
  md.m44 = val(&VehicleParams::J_y_kg_m2) - val(&VehicleParams::M_qdot_kg_m2);
  md.m55 = val(&VehicleParams::J_z_kg_m2) - val(&VehicleParams::N_rdot_kg_m2);
  md.m14 = md.m * z_g;
  md.m25 = md.m * x_g;
  md.m34 = -md.m * x_g;
  md.m_zg = md.m * z_g;
  md.weight = md.m * T(p.gravity_m_s2);
  md.X_u = val(&VehicleParams::X_u);
  md.Y_v = val(&VehicleParams::Y_v);
  md.Z_w = val(&VehicleParams::Z_w);
  md.M_q = val(&VehicleParams::M_q);
  md.N_r = val(&VehicleParams::N_r);
  md.X_q = val(&VehicleParams::X_q);
  md.Y_r = val(&VehicleParams::Y_r);
  md.Z_q = val(&VehicleParams::Z_q);
  md.M_u = val(&VehicleParams::M_u);
  md.M_w = val(&VehicleParams::M_w);
  md.N_v = val(&VehicleParams::N_v);
  md.X_uu = val(&VehicleParams::X_uu);
  md.Y_vv = val(&VehicleParams::Y_vv);
  md.Z_ww = val(&VehicleParams::Z_ww);
  md.M_qq = val(&VehicleParams::M_qq);
  md.N_rr = val(&VehicleParams::N_rr);
  md.X_qq = val(&VehicleParams::X_qq);
  md.Y_rr = val(&VehicleParams::Y_rr);
  md.Z_qq = val(&VehicleParams::Z_qq);
  md.M_uu = val(&VehicleParams::M_uu);
  md.M_ww = val(&VehicleParams::M_ww);
  md.N_vv = val(&VehicleParams::N_vv);
  Eigen::Matrix<T, 3, 3> a;
  a << md.m11, T(0.0), md.m14, T(0.0), md.m33, md.m34, md.m14, md.m34, md.m44;
  md.inv_uwq = a.inverse();
  Eigen::Matrix<T, 2, 2> b;
  b << md.m22, md.m25, md.m25, md.m55;
  md.inv_vr = b.inverse();
  return md;
}

template <class T>
Model<T> make_model(const VehicleParams& p) {
  return make_model<T>(p, T(p.x_g_m), T(p.z_g_m));
}

/// Damping coefficients d_ij of (A3) at velocity ν.
template <class T>
struct DampingCoeffs {
  T d11, d14, d22, d25, d33, d34, d41, d43, d44, d52, d55;
};

/// Reading R3 (core/MODEL.md): positive magnitudes, Table 1's "Z_v" is Z_w, cross terms 0
/// unless a vehicle file gives them.
///
/// The model's scalar P may differ from the state's T: a Jet run whose parameters do not enter
/// the model (gains only, the CG fixed) keeps the model in double (P = double, T = Jet), so
/// each coefficient × state product is a double × Jet product. With P = T the operations are
/// exactly those of a single-scalar model.
template <class P, class T>
DampingCoeffs<T> damping_coeffs(const Model<P>& md, const Vec5<T>& nu) {
  using std::abs;
  const T au = abs(nu[0]), av = abs(nu[1]), aw = abs(nu[2]), aq = abs(nu[3]), ar = abs(nu[4]);
  return {md.X_u + md.X_uu * au, md.X_q + md.X_qq * aq, md.Y_v + md.Y_vv * av,
          md.Y_r + md.Y_rr * ar, md.Z_w + md.Z_ww * aw, md.Z_q + md.Z_qq * aq,
          md.M_u + md.M_uu * au, md.M_w + md.M_ww * aw, md.M_q + md.M_qq * aq,
          md.N_v + md.N_vv * av, md.N_r + md.N_rr * ar};
}

/// Restoring pitch moment g4 = W (z_g sinθ + x_g cosθ), N·m.
/// Reading R4 (core/MODEL.md): neutrally buoyant, W = B = m g.
template <class P, class T>
T restoring_pitch(const Model<P>& md, const T& s_theta, const T& c_theta) {
  return md.weight * (md.z_g * s_theta + md.x_g * c_theta);
}

/// The five generalised forces F_1, F_2, F_3, F_41, F_51 of §2.1 (F = −(C° + D° + g)),
/// evaluated with the parameters of `md`. F_41 includes −g4.
/// Reading R2 (core/MODEL.md): the F_i printed after (13) (v, w where (A2)/(A4) print v̇, ẇ).
/// `d` = damping_coeffs(md, nu), for a caller that needs them too (the control law).
template <class P, class T>
Vec5<T> generalised_forces(const Model<P>& md, const Vec5<T>& nu, const DampingCoeffs<T>& d,
                           const T& s_theta, const T& c_theta) {
  const T &u = nu[0], &v = nu[1], &w = nu[2], &q = nu[3], &r = nu[4];
  const P& mzg = md.m_zg;
  Vec5<T> F;
  F[0] = -md.m33 * w * q - md.m34 * q * q + md.m25 * r * r + md.m22 * v * r - d.d11 * u - d.d14 * q;
  F[1] = -mzg * q * r - md.m11 * u * r - d.d22 * v - d.d25 * r;
  F[2] = md.m14 * q * q + md.m11 * u * q - d.d33 * w - d.d34 * q;
  F[3] = md.m34 * u * q + (md.m33 - md.m11) * u * w + mzg * v * r - md.m14 * w * q - d.d41 * u -
         d.d43 * w - d.d44 * q - restoring_pitch(md, s_theta, c_theta);
  F[4] = -md.m25 * u * r + (md.m11 - md.m22) * u * v - d.d52 * v - d.d55 * r;
  return F;
}

template <class P, class T>
Vec5<T> generalised_forces(const Model<P>& md, const Vec5<T>& nu, const T& s_theta,
                           const T& c_theta) {
  return generalised_forces(md, nu, damping_coeffs(md, nu), s_theta, c_theta);
}

/// ν̇ = M⁻¹ (F(ν, η) + τ + f), eq. (5); `generalised` is the right-hand side before M⁻¹.
/// (A double model times a Jet vector is Eigen's mixed product: ceres/jet.h declares the
/// ScalarBinaryOpTraits of Jet and double.)
template <class P, class T>
Vec5<T> plant_acceleration(const Model<P>& md, const Vec5<T>& generalised) {
  Eigen::Matrix<T, 3, 1> a(generalised[0], generalised[2], generalised[3]);
  Eigen::Matrix<T, 2, 1> b(generalised[1], generalised[4]);
  const Eigen::Matrix<T, 3, 1> xa = md.inv_uwq * a;
  const Eigen::Matrix<T, 2, 1> xb = md.inv_vr * b;
  Vec5<T> nu_dot;
  nu_dot << xa[0], xb[0], xa[1], xa[2], xb[1];
  return nu_dot;
}

/// η̇ = J(η) ν, eq. (1).
template <class T>
Vec5<T> kinematics(const Vec5<T>& nu, const T& s_theta, const T& c_theta, const T& s_psi,
                   const T& c_psi) {
  const T &u = nu[0], &v = nu[1], &w = nu[2], &q = nu[3], &r = nu[4];
  Vec5<T> eta_dot;
  eta_dot[0] = c_theta * c_psi * u - s_psi * v + s_theta * c_psi * w;
  eta_dot[1] = c_theta * s_psi * u + c_psi * v + s_theta * s_psi * w;
  eta_dot[2] = -s_theta * u + c_theta * w;
  eta_dot[3] = q;
  eta_dot[4] = r / c_theta;
  return eta_dot;
}

/// Kinetic energy K = ½ νᵀ M ν with the model's own M, J.
template <class P, class T>
T kinetic_energy(const Model<P>& md, const Vec5<T>& nu) {
  const T &u = nu[0], &v = nu[1], &w = nu[2], &q = nu[3], &r = nu[4];
  return T(0.5) *
             (md.m11 * u * u + md.m22 * v * v + md.m33 * w * w + md.m44 * q * q + md.m55 * r * r) +
         md.m14 * u * q + md.m25 * v * r + md.m34 * w * q;
}

/// Checks a vehicle's physics: M symmetric positive definite, CG inside the hull. Throws
/// InputError naming `file` and the offending quantity otherwise.
void check_vehicle_physics(const VehicleParams& p, const std::string& file);

/// A validated, immutable vehicle: its parameters (which include its CG and its actuator
/// limits) and whether those limits are enforced on what reaches the plant. Every field is
/// checked against vehicle_param_table()'s range, M must be positive definite and the CG
/// inside the hull — the same checks and messages as a vehicle file. `origin` names where the
/// values came from (a file path, a flag such as "--xg", or "code") and appears in errors.
class Vehicle {
 public:
  explicit Vehicle(VehicleParams p, std::string origin = "code", bool limits_enforced = true);

  const VehicleParams& params() const { return p_; }
  const std::string& name() const { return p_.name; }
  const std::string& origin() const { return origin_; }
  double x_g_m() const { return p_.x_g_m; }
  double z_g_m() const { return p_.z_g_m; }
  /// |τ_u| N, |τ_q| N·m, |τ_r| N·m.
  std::array<double, 3> actuator_limits() const {
    return {p_.tau_u_limit_N, p_.tau_q_limit_N_m, p_.tau_r_limit_N_m};
  }
  bool limits_enforced() const { return limits_enforced_; }

  /// The same vehicle with another CG (validated; errors name `origin`).
  Vehicle with_cg(double x_g_m, double z_g_m, const std::string& origin) const;
  /// The same vehicle with one field of vehicle_param_table() changed (validated).
  Vehicle with_field(const ParamInfo& field, double value, const std::string& origin) const;
  /// The same vehicle with its limits enforced or only monitored (saturation time is still
  /// reported when they are not enforced).
  Vehicle with_limits_enforced(bool on) const;

 private:
  VehicleParams p_;
  std::string origin_;
  bool limits_enforced_ = true;
};

}  // namespace auvdx
