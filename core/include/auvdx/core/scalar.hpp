#pragma once
/// \file scalar.hpp
/// Scalar-generic helpers. Every model and controller in auvdx is templated on the scalar T so
/// that a whole closed-loop run can be evaluated in `double` or in `ceres::Jet` (exact
/// Jacobians for the tuner). Core does not include Ceres: Jets are recognised by their `.a`
/// member (the real part).
#include <cmath>
#include <type_traits>

namespace auvdx {

template <class T>
concept HasRealPart = requires(const T& x) {
  x.a;
};

/// Real (value) part of a scalar: the double itself, or the `.a` of a Jet, recursively.
inline double value_of(double x) {
  return x;
}
template <HasRealPart T>
double value_of(const T& x) {
  return value_of(x.a);
}

template <class T>
bool is_finite_value(const T& x) {
  return std::isfinite(value_of(x));
}

/// How many closed loops a scalar carries and what its truth values are: one loop and `bool`
/// for double and Jets; a lane-parallel scalar (the batched runs, core/src/lane_batch.hpp)
/// specialises this with its lane count and a per-lane mask.
template <class T>
struct ScalarTraits {
  using Mask = bool;
  static constexpr int lanes = 1;
};
template <class T>
using mask_t = typename ScalarTraits<T>::Mask;
template <class T>
inline constexpr int lanes_of = ScalarTraits<T>::lanes;

/// a if c, else b: the branch of a law written so that a lane-parallel scalar can take it as
/// a masked select (its own overload); for double and Jets exactly the ternary.
template <class T>
T select(bool c, const T& a, const T& b) {
  return c ? a : b;
}

/// `f(double) -> double` applied to the value of x, as a T: per-lane bookkeeping done on
/// value_of() (e.g. wrapping an angle). A lane-parallel scalar applies it lane by lane.
template <class T, class F>
T map_value(const T& x, F&& f) {
  return T(f(value_of(x)));
}

/// Forward-mode dual number over any scalar T: v + d·ε with ε² = 0. Used for exact time
/// derivatives along the motion (μ̇ = ∂μ/∂t + ∂μ/∂η·J(η)ν); because T may itself be a Jet,
/// the exact μ̇ is also differentiable with respect to the tuned parameters.
template <class T>
struct Dual {
  T v{};  ///< value
  T d{};  ///< time derivative
  Dual() = default;
  Dual(const T& value, const T& deriv) : v(value), d(deriv) {}
  explicit Dual(const T& value) : v(value), d(T(0.0)) {}
};

/// Two duals an operation may combine: of the same scalar, or one of them of double (a
/// time-only constant in a Jet run, whose zero parameter derivatives it need not carry: the
/// same values and derivatives as after lifting it, at the cost of double × Jet products).
template <class A, class B>
concept DualOperands =
    std::is_same_v<A, B> || std::is_same_v<A, double> || std::is_same_v<B, double>;
/// The scalar of the result: the one that is not double.
template <class A, class B>
using DualResult = std::conditional_t<std::is_same_v<A, double>, B, A>;

template <class A, class B>
requires DualOperands<A, B> Dual<DualResult<A, B>>
operator+(const Dual<A>& a, const Dual<B>& b) {
  return {a.v + b.v, a.d + b.d};
}
template <class A, class B>
requires DualOperands<A, B> Dual<DualResult<A, B>>
operator-(const Dual<A>& a, const Dual<B>& b) {
  return {a.v - b.v, a.d - b.d};
}
template <class T>
Dual<T> operator-(const Dual<T>& a) {
  return {-a.v, -a.d};
}
template <class A, class B>
requires DualOperands<A, B> Dual<DualResult<A, B>>
operator*(const Dual<A>& a, const Dual<B>& b) {
  return {a.v * b.v, a.d * b.v + a.v * b.d};
}
template <class T>
Dual<T> operator/(const Dual<T>& a, const Dual<T>& b) {
  const T inv = T(1.0) / b.v;
  const T q = a.v * inv;
  return {q, (a.d - q * b.d) * inv};
}
template <class T>
Dual<T> operator*(const Dual<T>& a, const T& s) {
  return {a.v * s, a.d * s};
}
template <class T>
Dual<T> operator*(const T& s, const Dual<T>& a) {
  return {a.v * s, a.d * s};
}
template <class T>
Dual<T> operator+(const Dual<T>& a, const T& s) {
  return {a.v + s, a.d};
}
template <class T>
Dual<T> operator-(const Dual<T>& a, const T& s) {
  return {a.v - s, a.d};
}
template <class T>
Dual<T> operator-(const T& s, const Dual<T>& a) {
  return {s - a.v, -a.d};
}
template <class T>
Dual<T> sqrt(const Dual<T>& a) {
  using std::sqrt;
  const T r = sqrt(a.v);
  return {r, a.d / (T(2.0) * r)};
}

}  // namespace auvdx
