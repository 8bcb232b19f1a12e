#pragma once
/// \file exogenous.hpp
/// The time-only inputs of a run — reference trajectory p_d(t) with three derivatives and the
/// disturbance f(t) — evaluated at the integrator's stage times t_k + {0, ½, ¾}Δt.
///
/// Every sinusoid is evaluated exactly (sincos) once per step at t_k; its values at the other
/// two stages follow by the angle-addition formula with rotations precomputed per run. This
/// is exact to rounding (re-anchored every step, no recurrence drift) and replaces three
/// libm calls per sinusoid and step by one.
#include <array>
#include <vector>

#include "auvdx/core/scenario.hpp"

namespace auvdx {

class Exogenous {
 public:
  static constexpr std::array<double, 3> kStageOffset{0.0, 0.5, 0.75};

  Exogenous(const Scenario& sc, double h);

  /// Anchors the step at t_k (one sincos per sinusoid).
  void set_base(double t_k);
  double base() const { return base_; }
  /// Stage index of time t within the current step (0, 1 or 2); −1 if t is not a stage time.
  int stage_of(double t) const;
  /// p_d and its derivatives, and f, at stage `stage` of the current step.
  void eval(int stage, ReferencePoint& ref, Vec5d& f) const;

 private:
  struct Term {
    int signal;  ///< 0..2 trajectory axes x, y, z; 3..7 disturbance channels u..r
    double amplitude, omega;
    std::array<double, 3> rot_c, rot_s;  ///< cos/sin of ω·offset·h per stage
  };
  std::vector<Term> terms_;
  std::vector<double> phase0_;  ///< phase of each term
  std::vector<double> sin_, cos_;
  /// Polynomial coefficients per signal and derivative order: poly_[signal][order][k] is the
  /// coefficient of t^k in the order-th derivative (orders 1–3 only for trajectory axes).
  std::array<std::array<std::vector<double>, 4>, 8> poly_;
  double h_, base_ = 0.0, scale_ = 1.0;
};

}  // namespace auvdx
