#include "auvdx/core/exogenous.hpp"

#include <cmath>

#include "auvdx/core/errors.hpp"

namespace auvdx {

Exogenous::Exogenous(const Scenario& sc, double h) : h_(h), scale_(sc.disturbance.scale) {
  auto add = [&](int signal, const Signal& s) {
    AUVDX_ASSERT(s.polynomial.size() <= static_cast<std::size_t>(kMaxPolyTerms),
                 "polynomial longer than Scenario::validate allows");
    const auto d = s.derivative_coefficients();
    const int orders = signal < 3 ? 4 : 1;
    for (int k = 0; k < orders; ++k) {
      Poly& p = poly_[signal];
      p.n[k] = static_cast<int>(d[k].size());
      for (std::size_t j = 0; j < d[k].size(); ++j) p.c[k][j] = d[k][j];
    }
    for (const Sinusoid& sn : s.sinusoids) {
      Term t{signal, sn.amplitude, sn.omega_rad_s, sn.phase_rad, {}, {}, 0.0, 0.0};
      for (int k = 0; k < 3; ++k) {
        t.rot_c[k] = std::cos(sn.omega_rad_s * kStageOffset[k] * h);
        t.rot_s[k] = std::sin(sn.omega_rad_s * kStageOffset[k] * h);
      }
      t.step_c = std::cos(sn.omega_rad_s * h);
      t.step_s = std::sin(sn.omega_rad_s * h);
      terms_.push_back(t);
    }
  };
  for (int i = 0; i < 3; ++i) add(i, sc.trajectory.axis[i]);
  for (int i = 0; i < 5; ++i) add(3 + i, sc.disturbance.channel[i]);
  sin_.resize(terms_.size());
  cos_.resize(terms_.size());
  anchor(0.0);
}

void Exogenous::anchor(double t_k) {
  base_ = t_k;
  since_anchor_ = 0;
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const double a = terms_[j].omega * t_k + terms_[j].phase;
    sin_[j] = std::sin(a);
    cos_[j] = std::cos(a);
  }
}

void Exogenous::set_base(double t_k) {
  const bool next_step = std::abs(t_k - (base_ + h_)) < 1e-9 * h_;
  if (!next_step || ++since_anchor_ >= kAnchorSteps) {
    anchor(t_k);
    return;
  }
  base_ = t_k;
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const Term& tm = terms_[j];
    const double s = sin_[j] * tm.step_c + cos_[j] * tm.step_s;
    const double c = cos_[j] * tm.step_c - sin_[j] * tm.step_s;
    sin_[j] = s;
    cos_[j] = c;
  }
}

int Exogenous::stage_in_step(double t, double base, double h) {
  const double a = (t - base) / h;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(a - kStageOffset[k]) < 1e-9) return k;
  }
  return -1;
}

const TimeInputs& Exogenous::inputs(int stage) {
  ReferencePoint& ref = current_.ref;
  Vec5d& f = current_.f;
  const double t = base_ + kStageOffset[stage] * h_;
  for (int i = 0; i < 3; ++i) {
    const Poly& p = poly_[i];
    ref.p[i] = horner(p.c[0].data(), p.n[0], t);
    ref.dp[i] = horner(p.c[1].data(), p.n[1], t);
    ref.ddp[i] = horner(p.c[2].data(), p.n[2], t);
    ref.dddp[i] = horner(p.c[3].data(), p.n[3], t);
  }
  std::array<double, 5> dist;
  for (int i = 0; i < 5; ++i) dist[i] = horner(poly_[3 + i].c[0].data(), poly_[3 + i].n[0], t);
  for (std::size_t j = 0; j < terms_.size(); ++j) {
    const Term& tm = terms_[j];
    const double s = sin_[j] * tm.rot_c[stage] + cos_[j] * tm.rot_s[stage];
    if (tm.signal >= 3) {
      dist[tm.signal - 3] += tm.amplitude * s;
      continue;
    }
    const double c = cos_[j] * tm.rot_c[stage] - sin_[j] * tm.rot_s[stage];
    const int a = tm.signal;
    add_sinusoid(tm.amplitude, tm.omega, s, c, ref.p[a], ref.dp[a], ref.ddp[a], ref.dddp[a]);
  }
  for (int i = 0; i < 5; ++i) f[i] = scale_ * dist[i];
  current_.motion = reference_motion(ref);
  return current_;
}

}  // namespace auvdx
