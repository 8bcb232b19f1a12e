#include "auvdx/core/exogenous.hpp"

#include <cmath>

namespace auvdx {

Exogenous::Exogenous(const Scenario& sc, double h) : h_(h), scale_(sc.disturbance.scale) {
  auto add = [&](int signal, const Signal& s) {
    std::vector<double> c = s.polynomial;
    const int orders = signal < 3 ? 4 : 1;
    for (int d = 0; d < orders; ++d) {
      poly_[signal][d] = c;
      // Differentiate: c'_k = (k + 1) c_{k+1}.
      std::vector<double> next;
      for (std::size_t k = 1; k < c.size(); ++k) next.push_back(static_cast<double>(k) * c[k]);
      c = next;
    }
    for (const Sinusoid& sn : s.sinusoids) {
      Term t{signal, sn.amplitude, sn.omega_rad_s, {}, {}};
      for (int k = 0; k < 3; ++k) {
        t.rot_c[k] = std::cos(sn.omega_rad_s * kStageOffset[k] * h);
        t.rot_s[k] = std::sin(sn.omega_rad_s * kStageOffset[k] * h);
      }
      terms_.push_back(t);
      phase0_.push_back(sn.phase_rad);
    }
  };
  for (int i = 0; i < 3; ++i) add(i, sc.trajectory.axis[i]);
  for (int i = 0; i < 5; ++i) add(3 + i, sc.disturbance.channel[i]);
  sin_.resize(terms_.size());
  cos_.resize(terms_.size());
  set_base(0.0);
}

void Exogenous::set_base(double t_k) {
  base_ = t_k;
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const double a = terms_[j].omega * t_k + phase0_[j];
    sin_[j] = std::sin(a);
    cos_[j] = std::cos(a);
  }
}

int Exogenous::stage_of(double t) const {
  const double a = (t - base_) / h_;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(a - kStageOffset[k]) < 1e-9) return k;
  }
  return -1;
}

void Exogenous::eval(int stage, ReferencePoint& ref, Vec5d& f) const {
  const double t = base_ + kStageOffset[stage] * h_;
  std::array<std::array<double, 4>, 3> axis{};
  std::array<double, 5> dist{};
  // Polynomial parts by Horner's scheme (value and, for the trajectory, three derivatives).
  auto horner = [t](const std::vector<double>& c) {
    double v = 0.0;
    for (auto it = c.rbegin(); it != c.rend(); ++it) v = v * t + *it;
    return v;
  };
  for (int i = 0; i < 3; ++i) {
    for (int d = 0; d < 4; ++d) axis[i][d] = horner(poly_[i][d]);
  }
  for (int i = 0; i < 5; ++i) dist[i] = horner(poly_[3 + i][0]);
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const Term& tm = terms_[j];
    const double s = sin_[j] * tm.rot_c[stage] + cos_[j] * tm.rot_s[stage];
    if (tm.signal >= 3) {
      dist[tm.signal - 3] += tm.amplitude * s;
      continue;
    }
    const double c = cos_[j] * tm.rot_c[stage] - sin_[j] * tm.rot_s[stage];
    const double w = tm.omega, A = tm.amplitude;
    std::array<double, 4>& o = axis[tm.signal];
    o[0] += A * s;
    o[1] += A * w * c;
    o[2] -= A * w * w * s;
    o[3] -= A * w * w * w * c;
  }
  for (int i = 0; i < 3; ++i) {
    ref.p[i] = axis[i][0];
    ref.dp[i] = axis[i][1];
    ref.ddp[i] = axis[i][2];
    ref.dddp[i] = axis[i][3];
  }
  for (int i = 0; i < 5; ++i) f[i] = scale_ * dist[i];
}

}  // namespace auvdx
