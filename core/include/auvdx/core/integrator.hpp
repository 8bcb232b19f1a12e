#pragma once
/// \file integrator.hpp
/// Fixed-step Bogacki–Shampine (MATLAB's ode3), third order, three stages per step with the
/// first-same-as-last property: the stage at t_{n+1} is the next step's first stage.
///
///   k1 = f(t, y), k2 = f(t + h/2, y + h/2 k1), k3 = f(t + 3h/4, y + 3h/4 k2),
///   y⁺ = y + h (2/9 k1 + 1/3 k2 + 4/9 k3).
namespace auvdx {

/// One step from (t, y) with k1 = f(t, y) already known; returns y⁺. `f(t, y, k)` writes k.
template <class State, class Rhs>
State bs3_step(Rhs& f, double t, const State& y, const State& k1, double h) {
  State k2, k3;
  f(t + 0.5 * h, State(y + (0.5 * h) * k1), k2);
  f(t + 0.75 * h, State(y + (0.75 * h) * k2), k3);
  return y + h * ((2.0 / 9.0) * k1 + (1.0 / 3.0) * k2 + (4.0 / 9.0) * k3);
}

/// Integrates n steps of size h from (t0, y0); `f` is evaluated three times per step.
template <class State, class Rhs>
State bs3_integrate(Rhs& f, double t0, State y, double h, long n) {
  State k1;
  f(t0, y, k1);
  for (long i = 0; i < n; ++i) {
    const double t = t0 + static_cast<double>(i) * h;
    y = bs3_step(f, t, y, k1, h);
    f(t0 + static_cast<double>(i + 1) * h, y, k1);
  }
  return y;
}

}  // namespace auvdx
