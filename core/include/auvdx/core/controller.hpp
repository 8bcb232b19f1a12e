#pragma once
/// \file controller.hpp
/// The tracking law of Herman (2024), Appendix B, as read in core/MODEL.md: one law, two
/// internal models. QV runs it on the nominal model with its CG offset (inertial quasi-velocities
/// ζ = Ŷ⁻¹ν, eqs. (6)–(13)); CL runs it on a nominal model with x_g = z_g = 0 (Ŷ = I, ζ = ν).
///
/// Kinematic loop: virtual commands μ_du, μ_dq, μ_dr of (A9)–(A11), differentiated exactly
/// along the motion with a forward-mode dual number (μ̇ = ∂μ/∂t + ∂μ/∂η·J(η)ν).
/// Dynamic loop: ζ_1d = μ_du − Ŷ14 μ_dq, ζ_4d = μ_dq, ζ_5d = μ_dr; integral sliding surfaces
/// S_i = ζ_ie + λ_i∫ζ_ie; τ_u (A36), τ_ζ4 (A45), τ_r (A56), τ_q = τ_ζ4 − Ŷ14 τ_u; robust term
/// (Π_i + Γ_i) tanh(S_i/φ_i) with Π_i of (A40), (A51), (A61); adaptive laws f̂̇_i = S_i/β_i.
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
#include <type_traits>

#include "auvdx/core/gains.hpp"
#include "auvdx/core/scalar.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/core/trajectory.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

enum class ControllerKind { kQV, kCL, kOpenLoop };
/// The one name table of ControllerKind: "qv", "cl", "open-loop".
inline constexpr EnumNames<ControllerKind, 3> kControllerNames{
    {{{ControllerKind::kQV, "qv"},
      {ControllerKind::kCL, "cl"},
      {ControllerKind::kOpenLoop, "open-loop"}}}};
inline const char* to_string(ControllerKind k) {
  return kControllerNames.name(k);
}

/// How the controller's nominal parameters p̂ differ from the true ones (§4.1, "W = 0.2").
struct NominalSettings {
  enum class Rule { kScale, kRandom };
  double error_W = 0.2;  ///< relative parameter error W, 0 ≤ W < 1
  Rule rule = Rule::kScale;
  double sign = 1.0;       ///< kScale: p̂ = (1 + sign·W) p for every inertial/damping parameter
  std::uint64_t seed = 1;  ///< kRandom: p̂ = (1 + W s_i) p, s_i uniform in [−1, 1], per parameter
  /// Bound used for p̃ = W_b|p̂| in the robust gains Π_i; unset: W_b = error_W. Lets the
  /// robust term be studied apart from the model error it is meant to cover.
  std::optional<double> bound_W;
  /// How CL's internal model leaves out the CG (Reading R21, core/MODEL.md):
  ///  - kNoCg: x_g = z_g = 0 everywhere in CL's model (the default, the paper's CL);
  ///  - kDiagonalInertia: only the inertial couplings m14, m25, m34 (and the m z_g Coriolis
  ///    terms they bring) are dropped; the restoring moment keeps the true CG, in the
  ///    feedforward and in the bounds. Separates the inertial-coupling effect of the CG from
  ///    the restoring one. QV ignores it.
  enum class ClModel { kNoCg, kDiagonalInertia };
  ClModel cl_model = ClModel::kNoCg;
  /// Per-parameter relative errors e_i, indexed like vehicle_param_table(): where set,
  /// p̂_i = (1 + e_i) p_i for that one inertial or damping parameter, overriding what the rule
  /// gives it (Reading R18, core/MODEL.md); −1 < e_i < 1. Bound by name as
  /// nominal_error.<vehicle field> (binding.hpp) or read from nominal_model.errors. The
  /// bounds p̃ = W_b|p̂| of the robust gains stay those of bound_W / error_W.
  std::array<std::optional<double>, kVehicleParamCount> param_error{};
  /// InputError(source, key, …) unless −1 < e < 1 (the range of every param_error).
  static void check_error(const std::string& source, const std::string& key, double e);
};

/// The one name table of NominalSettings::ClModel: "no_cg", "diagonal_inertia".
inline constexpr EnumNames<NominalSettings::ClModel, 2> kClModelNames{
    {{{NominalSettings::ClModel::kNoCg, "no_cg"},
      {NominalSettings::ClModel::kDiagonalInertia, "diagonal_inertia"}}}};

/// The one name table of NominalSettings::Rule: "scale", "random".
inline constexpr EnumNames<NominalSettings::Rule, 2> kNominalRuleNames{
    {{{NominalSettings::Rule::kScale, "scale"}, {NominalSettings::Rule::kRandom, "random"}}}};

/// Per-parameter factors for the nominal model (deterministic for a seed).
ParamFactors nominal_factors(const NominalSettings& s);

/// The controller of one run: which law (QV, CL or none), its gains (with the boundary
/// layers φ), how its internal model errs, and whether a saturated channel freezes its
/// integral and adaptive states (anti-windup).
struct ControllerConfig {
  ControllerKind kind = ControllerKind::kQV;
  GainSet gains;
  NominalSettings nominal;
  bool anti_windup = false;

  /// Checks every gain and nominal-model setting with the messages of the file loaders
  /// (keys as in a gains file and a scenario's nominal_model); InputError naming `source`.
  void validate(const std::string& source) const;
};

/// The controller's internal model: parameters p̂, the IQV transform Ŷ, N̂ and the
/// perturbation bounds p̃ = W |p̂| of Assumption 2 used in Π_i.
template <class T>
struct NominalModel {
  Model<T> md;
  T Y14, Y25, Y34;  ///< Ŷ14 = −m̂14/m̂11, Ŷ25 = −m̂25/m̂22, Ŷ34 = −m̂34/m̂33
  T N1, N4, N5;  ///< N̂1 = m̂11, N̂4 = m̂44 − m̂14²/m̂11 − m̂34²/m̂33, N̂5 = m̂55 − m̂25²/m̂22
  T W;  ///< relative error bound
  T t_m, t_m11, t_m22, t_m33, t_m14, t_m25, t_m34, t_N1, t_N4, t_N5, t_weight;
  T t_mzg;  ///< p̃ of the m z_g Coriolis coefficient: W|m̂| |z_g| (0 without inertial couplings)
};

template <class T>
NominalModel<T> make_nominal(const VehicleParams& p, const T& x_g, const T& z_g,
                             ControllerKind kind, const NominalSettings& s) {
  using std::abs;
  NominalModel<T> n;
  // Reading R21 (core/MODEL.md): CL is the same law on the nominal model with x_g = z_g = 0.
  // Reading R18 (core/MODEL.md): p̂ = factor·p for inertial and damping parameters only.
  const bool coupled = kind == ControllerKind::kQV;
  const bool diagonal = !coupled && s.cl_model == NominalSettings::ClModel::kDiagonalInertia;
  const bool keep_cg = coupled || diagonal;
  n.md = make_model<T>(p, keep_cg ? x_g : T(0.0), keep_cg ? z_g : T(0.0), nominal_factors(s));
  if (diagonal) {
    // The inertial couplings dropped, the CG kept for the restoring moment g4.
    Model<T>& d = n.md;
    d.m14 = d.m25 = d.m34 = d.m_zg = T(0.0);
    Eigen::Matrix<T, 3, 3> a = Eigen::Matrix<T, 3, 3>::Zero();
    a(0, 0) = d.m11;
    a(1, 1) = d.m33;
    a(2, 2) = d.m44;
    d.inv_uwq = a.inverse();
    Eigen::Matrix<T, 2, 2> b = Eigen::Matrix<T, 2, 2>::Zero();
    b(0, 0) = d.m22;
    b(1, 1) = d.m55;
    d.inv_vr = b.inverse();
  }
  const Model<T>& m = n.md;
  n.Y14 = -m.m14 / m.m11;
  n.Y25 = -m.m25 / m.m22;
  n.Y34 = -m.m34 / m.m33;
  n.N1 = m.m11;
  n.N4 = m.m44 - m.m14 * m.m14 / m.m11 - m.m34 * m.m34 / m.m33;
  n.N5 = m.m55 - m.m25 * m.m25 / m.m22;
  // Reading R12 (core/MODEL.md): p̃ = W_b|p̂|, W_b = nominal_model.bound_W or else error_W.
  n.W = T(s.bound_W.value_or(s.error_W));
  n.t_m = n.W * abs(m.m);
  n.t_m11 = n.W * abs(m.m11);
  n.t_m22 = n.W * abs(m.m22);
  n.t_m33 = n.W * abs(m.m33);
  n.t_m14 = n.W * abs(m.m14);
  n.t_m25 = n.W * abs(m.m25);
  n.t_m34 = n.W * abs(m.m34);
  n.t_N1 = n.W * abs(n.N1);
  n.t_N4 = n.W * abs(n.N4);
  n.t_N5 = n.W * abs(n.N5);
  n.t_weight = n.W * abs(m.weight);
  n.t_mzg = diagonal ? T(0.0) : n.t_m * abs(m.z_g);
  return n;
}

/// Actuator limits and their use in the law (τ_u saturated first, then τ_q from it; see
/// control()). There are no default limits: they always come from the vehicle (see
/// actuator_settings() in simulate.hpp), so every field must be given.
struct ActuatorSettings {
  ActuatorSettings(const std::array<double, 3>& limit_, bool limits_on_, bool anti_windup_)
      : limit(limit_), limits_on(limits_on_), anti_windup(anti_windup_) {}
  std::array<double, 3> limit;  ///< |τ_u| N, |τ_q| N·m, |τ_r| N·m
  bool limits_on;               ///< enforced on what reaches the plant (else only monitored)
  bool anti_windup;             ///< freeze ∫ζ_e and f̂ of a saturated channel
};

/// Everything the law needs at one instant. `eta_dot` is J(η)ν.
template <class T>
struct ControlInput {
  const Vec5<T>* eta;
  const Vec5<T>* nu;
  const Vec5<T>* eta_dot;
  T s_theta, c_theta, s_psi, c_psi;
  const ReferencePoint* ref;
  /// reference_motion(*ref) (trajectory.hpp), from the time-only inputs of the instant.
  const DesiredMotion<Dual<double>>* motion;
  const T* int_e;  ///< ∫ζ_1e, ∫ζ_4e, ∫ζ_5e
  const T* f_hat;  ///< f̂_u, f̂_ζ4, f̂_ζ5
};

template <class T>
struct ControlOutput {
  std::array<T, 3> tau_cmd;  ///< τ_u, τ_q, τ_r as commanded by the law (τ_q from sat τ_u)
  std::array<T, 3> tau;      ///< as applied to the plant
  /// Beyond the limit (per lane for a lane-parallel T, scalar.hpp).
  std::array<mask_t<T>, 3> saturated{};
  std::array<T, 3> d_int;       ///< time derivative of ∫ζ_e
  std::array<T, 3> d_fhat;      ///< f̂̇ = S/β
  std::array<T, 3> mu;          ///< μ_du, μ_dq, μ_dr
  std::array<T, 3> mu_dot;      ///< exact time derivatives
  std::array<T, 3> S;           ///< sliding surfaces S_D1..3
  std::array<T, 3> zeta_e;      ///< ζ_1e, ζ_4e, ζ_5e
  std::array<T, 3> body_error;  ///< x_e, y_e, z_e of (15)–(17)
};

/// Body-frame position errors (15)–(17) from the earth-frame errors (x − x_d, y − y_d,
/// z − z_d) and the vehicle's own attitude; S may be a scalar or a Dual.
template <class S>
std::array<S, 3> body_frame_errors(const S& st, const S& ct, const S& sp, const S& cp, const S& ex,
                                   const S& ey, const S& ez) {
  return {cp * ct * ex + sp * ct * ey - st * ez, -sp * ex + cp * ey,
          cp * st * ex + sp * st * ey + ct * ez};
}

/// Actuator saturation |x| ≤ lim. `flag` records a command beyond the limit whether or not the
/// limit is applied, so a run with limits off still tells how long a channel would saturate.
template <class T>
T saturate(const T& x, double lim, bool apply, bool& flag) {
  const double xv = value_of(x);
  flag = xv > lim || xv < -lim;
  if (!apply || !flag) return x;
  return T(xv > 0 ? lim : -lim);
}

/// Virtual commands μ = (μ_du, μ_dq, μ_dr) of (A9)–(A11) as dual numbers (value, exact time
/// derivative), plus the body-frame errors (15)–(17).
template <class T>
struct VirtualCommands {
  Dual<T> mu_u, mu_q, mu_r;
  T x_e, y_e, z_e;
};

/// Dual numbers of a constant (time-only) quantity in a run of scalar T: Dual<double> when T is
/// a Jet (the quantity has no parameter derivative, so its products with the motion's duals are
/// double × Jet products, with the same values and derivatives as after lifting it to a Jet
/// with zero derivative parts; scalar.hpp's dual operators mix the two), Dual<T> otherwise
/// (double, or a lane-parallel T that shares the value across its lanes).
template <class T>
using ConstantDual = std::conditional_t<HasRealPart<T>, Dual<double>, Dual<T>>;

template <class T>
VirtualCommands<T> virtual_commands(const Gains<T>& g, const ControlInput<T>& in) {
  using D = Dual<T>;
  using DC = ConstantDual<T>;
  const Vec5<T>& eta = *in.eta;
  const Vec5<T>& eta_dot = *in.eta_dot;
  const Vec5<T>& nu = *in.nu;
  const ReferencePoint& ref = *in.ref;
  const D st(in.s_theta, in.c_theta * nu[3]);
  const D ct(in.c_theta, -in.s_theta * nu[3]);
  const D sp(in.s_psi, in.c_psi * eta_dot[4]);
  const D cp(in.c_psi, -in.s_psi * eta_dot[4]);
  const D ex(eta[0] - ref.p[0], eta_dot[0] - ref.dp[0]);
  const D ey(eta[1] - ref.p[1], eta_dot[1] - ref.dp[1]);
  const D ez(eta[2] - ref.p[2], eta_dot[2] - ref.dp[2]);
  // Reading R13 (core/MODEL.md): every quantity carries its exact time derivative along the
  // motion (η̇ = J(η)ν, ṗ_d, p̈_d, p⃛_d), so μ̇ is exact.
  // (14) and §2.2: θ_d, ψ_d, u_d, q_d, r_d with their time derivatives (from p̈_d, p⃛_d).
  // They depend on time only, so they come in double with the instant's other time-only
  // inputs (in.motion) and are kept as constant duals (ConstantDual: double for a Jet run,
  // lifted to T otherwise; a lane-parallel T shares them across its lanes).
  using D0 = Dual<double>;
  const DesiredMotion<D0>& dm = *in.motion;
  auto lift = [](const D0& x) {
    if constexpr (std::is_same_v<DC, D0>) {
      return x;
    } else {
      return DC(T(x.v), T(x.d));
    }
  };
  const DC ud = lift(dm.ud), ctd = lift(dm.c_theta_d), std_ = lift(dm.s_theta_d),
           cpd = lift(dm.c_psi_d), spd = lift(dm.s_psi_d), qd = lift(dm.q_d),
           rd_over_ctd = lift(dm.r_d / dm.c_theta_d);
  // (15)–(17). Reading R7 (core/MODEL.md): rotated with the vehicle's own θ, ψ.
  const auto [xe, ye, ze] = body_frame_errors(st, ct, sp, cp, ex, ey, ez);
  const D s_te = st * ctd - ct * std_;  // sin(θ − θ_d)
  const D c_pe = cp * cpd + sp * spd;   // cos(ψ − ψ_d)
  const D s_pe = sp * cpd - cp * spd;   // sin(ψ − ψ_d)
  VirtualCommands<T> vc;
  vc.mu_u = ud * (c_pe * ct * ctd + st * std_) - g.k_x * xe;      // (A9)
  vc.mu_q = qd + ud * ze * c_pe - g.k_theta * s_te;               // (A10)
  vc.mu_r = (rd_over_ctd - ud * ye * ctd - g.k_psi * s_pe) * ct;  // (A11)
  vc.x_e = xe.v;
  vc.y_e = ye.v;
  vc.z_e = ze.v;
  return vc;
}

/// One evaluation of the law: τ and the controller-state derivatives. The nominal model's
/// scalar P is T, or double in a Jet run whose parameters do not enter it (vehicle.hpp,
/// damping_coeffs); the operations are the same either way.
template <class P, class T>
ControlOutput<T> control(const NominalModel<P>& n, const Gains<T>& g, const ActuatorSettings& act,
                         const ControlInput<T>& in) {
  using std::abs;
  using std::tanh;
  const Vec5<T>& nu = *in.nu;
  const T &u = nu[0], &v = nu[1], &w = nu[2], &q = nu[3], &r = nu[4];
  const VirtualCommands<T> vc = virtual_commands(g, in);

  ControlOutput<T> out;
  out.mu = {vc.mu_u.v, vc.mu_q.v, vc.mu_r.v};
  out.mu_dot = {vc.mu_u.d, vc.mu_q.d, vc.mu_r.d};
  out.body_error = {vc.x_e, vc.y_e, vc.z_e};

  // Reading R11 (core/MODEL.md): the velocity references are μ, not u_d, q_d, r_d:
  // ζ_1d = μ_du − Ŷ14 μ_dq, ζ_4d = μ_dq, ζ_5d = μ_dr; IQV errors (A33).
  // Reading R14 (core/MODEL.md): the second surface is built on ζ_4e ((A44)'s ζ_3e).
  const T zeta1 = u - n.Y14 * q;
  const T zeta1d = vc.mu_u.v - n.Y14 * vc.mu_q.v;
  const T zeta1d_dot = vc.mu_u.d - n.Y14 * vc.mu_q.d;
  out.zeta_e = {zeta1 - zeta1d, q - vc.mu_q.v, r - vc.mu_r.v};
  const std::array<T, 3> zd_dot{zeta1d_dot, vc.mu_q.d, vc.mu_r.d};
  for (int i = 0; i < 3; ++i) out.S[i] = out.zeta_e[i] + g.lambda[i] * in.int_e[i];

  // Nominal generalised forces F̂ (§2.1 with p̂, at the measured ν); the damping coefficients
  // are those of the robust gains below.
  const DampingCoeffs<T> d = damping_coeffs(n.md, nu);
  const Vec5<T> F = generalised_forces(n.md, nu, d, in.s_theta, in.c_theta);
  const T F1 = F[0];
  const T F4 = n.Y14 * F[0] + n.Y34 * F[2] + F[3];
  const T F5 = n.Y25 * F[1] + F[4];

  // Robust gains Π_i, (A40), (A51), (A61), with p̃ = W|p̂| (Reading R12).
  const P W = n.W;
  const T B1 = n.t_m22 * abs(v * r) + n.t_m33 * abs(w * q) + n.t_m34 * q * q + n.t_m25 * r * r +
               W * abs(d.d11) * abs(u) + W * abs(d.d14) * abs(q);
  const T B2 =
      n.t_m11 * abs(u * q) + n.t_m14 * q * q + W * abs(d.d33) * abs(w) + W * abs(d.d34) * abs(q);
  // Reading R17 (core/MODEL.md): (m̃33 − m̃11)|uw| of B3 and (m̃11 − m̃22)|uv| of B5 are
  // negative as printed; taken in absolute value.
  const T B3 = n.t_mzg * abs(v * r) + abs(n.t_m33 - n.t_m11) * abs(u * w) + n.t_m34 * abs(u * q) +
               n.t_m14 * abs(w * q) + W * abs(d.d41) * abs(u) + W * abs(d.d43) * abs(w) +
               W * abs(d.d44) * abs(q) +
               n.t_weight * abs(n.md.z_g * in.s_theta + n.md.x_g * in.c_theta);
  const T B4 = n.t_mzg * abs(q * r) + n.t_m11 * abs(u * r) + W * abs(d.d22) * abs(v) +
               W * abs(d.d25) * abs(r);
  const T B5 = n.t_m25 * abs(u * r) + abs(n.t_m11 - n.t_m22) * abs(u * v) +
               W * abs(d.d52) * abs(v) + W * abs(d.d55) * abs(r);
  // Reading R15 (core/MODEL.md): (A51)'s λ3 is λ2 and (A61)'s λ4 is λ3 (g.lambda[1], [2]).
  // Reading R16 (core/MODEL.md): (A61)'s |ζ_5d| is |ζ̇_5d| (zd_dot[2]), as in (A40), (A51).
  const std::array<T, 3> Pi{
      B1 + n.t_N1 * abs(zd_dot[0]) + g.lambda[0] * n.t_N1 * abs(out.zeta_e[0]),
      B1 * abs(n.Y14) + B2 * abs(n.Y34) + B3 + n.t_N4 * abs(zd_dot[1]) +
          g.lambda[1] * n.t_N4 * abs(out.zeta_e[1]),
      B4 * abs(n.Y25) + B5 + n.t_N5 * abs(zd_dot[2]) + g.lambda[2] * n.t_N5 * abs(out.zeta_e[2])};
  const std::array<P, 3> Nh{n.N1, n.N4, n.N5};
  const std::array<T, 3> Fh{F1, F4, F5};
  // Reading R10 (core/MODEL.md): the switching gain is Π_i + Γ_i (Γ_i is the margin ρ_i) and
  // sgn(S_i) is tanh(S_i/φ_i) with one boundary layer per channel.
  std::array<T, 3> law;
  for (int i = 0; i < 3; ++i) {
    law[i] = -Fh[i] + Nh[i] * zd_dot[i] - Nh[i] * g.lambda[i] * out.zeta_e[i] - in.f_hat[i] -
             (Pi[i] + g.Gamma[i]) * tanh(out.S[i] / g.phi[i]);
  }
  // law = (τ_u, τ_ζ4, τ_r). Reading R19 (core/MODEL.md): saturate τ_u first, then
  // τ_q = τ_ζ4 − Ŷ14 sat(τ_u); limits from the vehicle, monitored even when not enforced.
  auto sat = [&](const T& x, int i, mask_t<T>& flag) {
    return saturate(x, act.limit[i], act.limits_on, flag);
  };
  out.tau_cmd[0] = law[0];
  out.tau[0] = sat(law[0], 0, out.saturated[0]);
  out.tau_cmd[1] = law[1] - n.Y14 * out.tau[0];
  out.tau[1] = sat(out.tau_cmd[1], 1, out.saturated[1]);
  out.tau_cmd[2] = law[2];
  out.tau[2] = sat(law[2], 2, out.saturated[2]);
  // Reading R20 (core/MODEL.md): optional anti-windup, ∫ζ_e and f̂ of a saturated channel
  // are not integrated (only when the limits are enforced).
  for (int i = 0; i < 3; ++i) {
    const mask_t<T> frozen = act.anti_windup && act.limits_on && out.saturated[i];
    out.d_int[i] = select(frozen, T(0.0), out.zeta_e[i]);
    out.d_fhat[i] = select(frozen, T(0.0), out.S[i] / g.beta[i]);
  }
  return out;
}

}  // namespace auvdx
