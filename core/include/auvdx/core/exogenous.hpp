#pragma once
/// \file exogenous.hpp
/// The time-only inputs of a run — reference trajectory p_d(t) with three derivatives and the
/// disturbance f(t) — evaluated at the integrator's stage times t_k + {0, ½, ¾}Δt.
///
/// Every sinusoid's (sin, cos) at t_k is advanced from t_{k−1} by a rotation through ωΔt and
/// re-anchored exactly (sincos) every kAnchorSteps steps; its values at the other two stages
/// follow by the angle-addition formula with rotations precomputed per run. The drift between
/// anchors is a few ulps (≈1e-14 relative), and no libm call is made on most steps.
#include <array>
#include <vector>

#include "auvdx/core/scenario.hpp"
#include "auvdx/core/trajectory.hpp"

namespace auvdx {

/// Everything one right-hand side call takes from time alone.
struct TimeInputs {
  ReferencePoint ref;                  ///< p_d and its first three derivatives
  Vec5d f;                             ///< the disturbance, scaled by the scenario's scale
  DesiredMotion<Dual<double>> motion;  ///< reference_motion(ref), for the law
};

class Exogenous {
 public:
  static constexpr std::array<double, 3> kStageOffset{0.0, 0.5, 0.75};
  static constexpr int kAnchorSteps = 64;
  static constexpr int kMaxPolyTerms = Signal::kMaxPolynomialTerms;

  Exogenous(const Scenario& sc, double h);

  /// Starts the step at t_k: a rotation from the previous step when t_k is the next grid
  /// point, an exact evaluation otherwise (and every kAnchorSteps steps).
  void set_base(double t_k);
  double base() const { return base_; }
  /// Stage index of time t within the current step (0, 1 or 2); −1 if t is not a stage time.
  int stage_of(double t) const { return stage_in_step(t, base_, h_); }
  /// Stage index of t within the step of length h that starts at `base`; −1 if none.
  static int stage_in_step(double t, double base, double h);
  /// The time-only inputs at stage `stage` of the current step (valid until the next call).
  const TimeInputs& inputs(int stage);
  /// The desired attitude of (14) at the instant of `in` (attitude_reference, trajectory.hpp).
  AttitudeReference attitude(const TimeInputs& in) const { return attitude_reference(in.ref); }

 private:
  struct Term {
    int signal;  ///< 0..2 trajectory axes x, y, z; 3..7 disturbance channels u..r
    double amplitude, omega, phase;
    std::array<double, 3> rot_c, rot_s;  ///< cos/sin of ω·offset·h per stage
    double step_c, step_s;               ///< cos/sin of ω·h
  };
  /// c[order][k]: coefficient of t^k in the order-th derivative; n[order] terms.
  struct Poly {
    std::array<std::array<double, kMaxPolyTerms>, 4> c{};
    std::array<int, 4> n{};
  };
  void anchor(double t_k);
  std::vector<Term> terms_;
  std::vector<double> sin_, cos_;
  std::array<Poly, 8> poly_;
  TimeInputs current_;
  int since_anchor_ = 0;
  double h_, base_ = 0.0, scale_ = 1.0;
};

}  // namespace auvdx
