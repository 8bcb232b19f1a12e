#include "auvdx/core/trajectory.hpp"

#include <cmath>

#include "auvdx/core/constants.hpp"

namespace auvdx {

std::array<std::vector<double>, 4> Signal::derivative_coefficients() const {
  std::array<std::vector<double>, 4> d;
  d[0] = polynomial;
  for (int order = 1; order < 4; ++order) {
    // c'_k = (k + 1) c_{k+1}.
    for (std::size_t k = 1; k < d[order - 1].size(); ++k) {
      d[order].push_back(static_cast<double>(k) * d[order - 1][k]);
    }
  }
  return d;
}

std::array<double, 4> Signal::eval(double t) const {
  std::array<double, 4> out{0, 0, 0, 0};
  const auto d = derivative_coefficients();
  for (int k = 0; k < 4; ++k) out[k] = horner(d[k].data(), static_cast<int>(d[k].size()), t);
  for (const Sinusoid& s : sinusoids) {
    const double a = s.omega_rad_s * t + s.phase_rad;
    add_sinusoid(s.amplitude, s.omega_rad_s, std::sin(a), std::cos(a), out[0], out[1], out[2],
                 out[3]);
  }
  return out;
}

double Signal::value(double t) const {
  return eval(t)[0];
}

ReferencePoint Trajectory::eval(double t) const {
  ReferencePoint r;
  for (int i = 0; i < 3; ++i) {
    const auto v = axis[i].eval(t);
    r.p[i] = v[0];
    r.dp[i] = v[1];
    r.ddp[i] = v[2];
    r.dddp[i] = v[3];
  }
  return r;
}

Trajectory Trajectory::linear(const Eigen::Vector3d& start_m, const Eigen::Vector3d& velocity_m_s) {
  Trajectory tr;
  tr.kind = "linear";
  for (int i = 0; i < 3; ++i) tr.axis[i].polynomial = {start_m[i], velocity_m_s[i]};
  return tr;
}

Trajectory Trajectory::complex(double forward_speed_m_s, double radius_m, double omega_rad_s,
                               double heave_rate_m_s) {
  Trajectory tr;
  tr.kind = "complex";
  tr.axis[0].polynomial = {0.0, forward_speed_m_s};
  tr.axis[0].sinusoids = {{radius_m, omega_rad_s, 0.0}};
  // −R cos(ωt) = R sin(ωt − π/2)
  tr.axis[1].sinusoids = {{radius_m, omega_rad_s, -kHalfPi}};
  tr.axis[2].polynomial = {0.0, heave_rate_m_s};
  return tr;
}

AttitudeReference attitude_reference(const ReferencePoint& ref) {
  const double xd = ref.dp[0], yd = ref.dp[1], zd = ref.dp[2];
  const double h2 = xd * xd + yd * yd;
  AttitudeReference a;
  a.theta_d = -std::atan2(zd, std::sqrt(h2));
  a.psi_d = std::atan2(yd, xd);
  a.u_d = std::sqrt(h2 + zd * zd);
  a.q_d = a.r_d = 0.0;
  if (h2 > 0) {
    const DesiredMotion<double> m = desired_motion(xd, yd, zd, ref.ddp[0], ref.ddp[1], ref.ddp[2]);
    a.q_d = m.q_d;
    a.r_d = m.r_d;
  }
  return a;
}

}  // namespace auvdx
