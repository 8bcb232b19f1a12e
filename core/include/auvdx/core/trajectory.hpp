#pragma once
/// \file trajectory.hpp
/// Reference trajectories p_d(t) with exact derivatives up to third order (§2.2).
///
/// Every kind is one representation: per axis, a polynomial Σ c_k t^k plus a sum of sinusoids
/// A sin(ω t + φ). The paper's linear (23) and complex (24) trajectories are instances; a
/// scenario file can describe any other one without new code.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace auvdx {

struct Sinusoid {
  double amplitude = 0;  ///< unit of the axis (m for positions, N or N·m for disturbances)
  double omega_rad_s = 0;
  double phase_rad = 0;
};

/// One scalar signal: polynomial + sinusoids, with exact derivatives.
struct Signal {
  std::vector<double> polynomial;  ///< c_0, c_1, ... (c_k in unit/s^k)
  std::vector<Sinusoid> sinusoids;

  /// Value and derivatives d^k/dt^k for k = 0..3.
  std::array<double, 4> eval(double t) const;
  /// Value only (disturbances need no derivatives).
  double value(double t) const;
};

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

/// Desired attitude and speed of (14) and §2.2 from ṗ_d, p̈_d: θ_d, ψ_d, u_d, q_d = θ̇_d,
/// r_d = ψ̇_d (exact, from p̈_d).
struct AttitudeReference {
  double theta_d, psi_d, u_d, q_d, r_d;
};
AttitudeReference attitude_reference(const ReferencePoint& ref);

}  // namespace auvdx
