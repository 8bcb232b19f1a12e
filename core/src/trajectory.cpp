#include "auvdx/core/trajectory.hpp"

#include <cmath>

#include "auvdx/core/constants.hpp"

namespace auvdx {

std::array<double, 4> Signal::eval(double t) const {
  std::array<double, 4> out{0, 0, 0, 0};
  // Σ c_k t^k and its derivatives; tp[j] = t^j.
  const int n = static_cast<int>(polynomial.size());
  double tp = 1.0, tp1 = 0.0, tp2 = 0.0, tp3 = 0.0;  // t^k, t^(k-1), t^(k-2), t^(k-3)
  for (int k = 0; k < n; ++k) {
    const double c = polynomial[k];
    out[0] += c * tp;
    out[1] += c * k * tp1;
    out[2] += c * k * (k - 1) * tp2;
    out[3] += c * k * (k - 1) * (k - 2) * tp3;
    tp3 = tp2;
    tp2 = tp1;
    tp1 = tp;
    tp *= t;
  }
  for (const Sinusoid& s : sinusoids) {
    const double a = s.omega_rad_s * t + s.phase_rad;
    const double sa = std::sin(a), ca = std::cos(a);
    const double w = s.omega_rad_s;
    out[0] += s.amplitude * sa;
    out[1] += s.amplitude * w * ca;
    out[2] -= s.amplitude * w * w * sa;
    out[3] -= s.amplitude * w * w * w * ca;
  }
  return out;
}

double Signal::value(double t) const {
  double v = 0.0;
  for (auto it = polynomial.rbegin(); it != polynomial.rend(); ++it) v = v * t + *it;
  for (const Sinusoid& s : sinusoids) v += s.amplitude * std::sin(s.omega_rad_s * t + s.phase_rad);
  return v;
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
    const DesiredMotion<double> m =
        desired_motion(xd, yd, zd, ref.ddp[0], ref.ddp[1], ref.ddp[2]);
    a.q_d = m.q_d;
    a.r_d = m.r_d;
  }
  return a;
}

}  // namespace auvdx
