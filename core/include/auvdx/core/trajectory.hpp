#pragma once
/// \file trajectory.hpp
/// Reference trajectories p_d(t) with exact derivatives up to third order (§2.2).
///
/// Every kind is one representation: per axis, a polynomial Σ c_k t^k plus a sum of sinusoids
/// A sin(ω t + φ). The paper's linear (23) and complex (24) trajectories are instances; a
/// scenario file can describe any other one without new code.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "auvdx/core/scalar.hpp"

namespace auvdx {

struct Sinusoid {
  double amplitude = 0;  ///< unit of the axis (m for positions, N or N·m for disturbances)
  double omega_rad_s = 0;
  double phase_rad = 0;
};

/// One scalar signal: polynomial + sinusoids, with exact derivatives.
struct Signal {
  /// Most polynomial coefficients a signal may have (degree 7), in files and in code.
  static constexpr int kMaxPolynomialTerms = 8;
  std::vector<double> polynomial;  ///< c_0, c_1, ... (c_k in unit/s^k)
  std::vector<Sinusoid> sinusoids;

  /// Value and derivatives d^k/dt^k for k = 0..3.
  std::array<double, 4> eval(double t) const;
  /// Value only (disturbances need no derivatives).
  double value(double t) const;
  /// Coefficients of the polynomial part's derivatives of order 0..3 (order k has
  /// max(n − k, 0) coefficients): the one source of the polynomial's derivatives.
  std::array<std::vector<double>, 4> derivative_coefficients() const;
};

/// Σ c_k t^k by Horner's rule over n coefficients.
inline double horner(const double* c, int n, double t) {
  double v = 0.0;
  for (int k = n - 1; k >= 0; --k) v = v * t + c[k];
  return v;
}

/// Adds one sinusoid A sin(φ) (φ = ωt + phase, given as sin φ, cos φ) and its first three
/// derivatives to v, d1, d2, d3: the one implementation of a sinusoid's derivatives.
inline void add_sinusoid(double A, double w, double s, double c, double& v, double& d1, double& d2,
                         double& d3) {
  v += A * s;
  d1 += A * w * c;
  d2 -= A * w * w * s;
  d3 -= A * w * w * w * c;
}
/// The desired position and its first three time derivatives at one instant.
struct ReferencePoint {
  Eigen::Vector3d p, dp, ddp, dddp;
};

struct Trajectory {
  std::string kind;  ///< "linear", "complex" or "terms" (for reports)
  std::array<Signal, 3> axis;

  ReferencePoint eval(double t) const;

  /// (23): p = start + velocity·t.
  static Trajectory linear(const Eigen::Vector3d& start_m, const Eigen::Vector3d& velocity_m_s);
  /// (24): x = a t + R sin(ωt), y = −R cos(ωt), z = c t.
  static Trajectory complex(double forward_speed_m_s, double radius_m, double omega_rad_s,
                            double heave_rate_m_s);
};

/// The one implementation of (14) and §2.2: from ṗ_d and p̈_d, the horizontal speed h, the
/// speed u_d = |ṗ_d|, cos/sin of θ_d and ψ_d without atan2 (cos θ_d = h/u_d,
/// sin θ_d = −ż_d/u_d, cos ψ_d = ẋ_d/h, sin ψ_d = ẏ_d/h) and the rates q_d = θ̇_d,
/// r_d = ψ̇_d, exact from p̈_d. S is double, or a Dual (then the derivative parts are the
/// time derivatives of each quantity, from p⃛_d). Needs h > 0 (checked by
/// Scenario::validate over the whole run).
template <class S>
struct DesiredMotion {
  S h2, h, ud2, ud, c_theta_d, s_theta_d, c_psi_d, s_psi_d, q_d, r_d;
};
template <class S>
DesiredMotion<S> desired_motion(const S& xd1, const S& yd1, const S& zd1, const S& xd2,
                                const S& yd2, const S& zd2) {
  using std::sqrt;
  DesiredMotion<S> m;
  m.h2 = xd1 * xd1 + yd1 * yd1;
  m.h = sqrt(m.h2);
  m.ud2 = m.h2 + zd1 * zd1;
  m.ud = sqrt(m.ud2);
  m.c_theta_d = m.h / m.ud;
  m.s_theta_d = -zd1 / m.ud;
  m.c_psi_d = xd1 / m.h;
  m.s_psi_d = yd1 / m.h;
  const S hdot = (xd1 * xd2 + yd1 * yd2) / m.h;
  m.q_d = -(zd2 * m.h - zd1 * hdot) / m.ud2;
  m.r_d = (xd1 * yd2 - yd1 * xd2) / m.h2;
  return m;
}

/// desired_motion at one reference point with every quantity's exact time derivative (its
/// Dual part, from p̈_d and p⃛_d): what the law takes from time alone (reading R13,
/// core/MODEL.md). Computed once per right-hand side call by the time-only inputs
/// (exogenous.hpp), not by the law.
inline DesiredMotion<Dual<double>> reference_motion(const ReferencePoint& ref) {
  using D0 = Dual<double>;
  const D0 xd1(ref.dp[0], ref.ddp[0]), yd1(ref.dp[1], ref.ddp[1]), zd1(ref.dp[2], ref.ddp[2]);
  const D0 xd2(ref.ddp[0], ref.dddp[0]), yd2(ref.ddp[1], ref.dddp[1]), zd2(ref.ddp[2], ref.dddp[2]);
  return desired_motion(xd1, yd1, zd1, xd2, yd2, zd2);
}

/// Reading R6 (core/MODEL.md): (14) with a two-argument atan2, θ_d = −atan2(ż_d, √(ẋ_d²+ẏ_d²)),
/// ψ_d = atan2(ẏ_d, ẋ_d); u_d = |ṗ_d|.
/// Desired attitude and speed of (14) and §2.2 at one instant: θ_d, ψ_d (by atan2), u_d,
/// q_d = θ̇_d, r_d = ψ̇_d (from desired_motion).
struct AttitudeReference {
  double theta_d, psi_d, u_d, q_d, r_d;
};
AttitudeReference attitude_reference(const ReferencePoint& ref);

}  // namespace auvdx
