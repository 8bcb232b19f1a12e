#pragma once
/// \file vdual.hpp
/// Private to tuning (gradient_kernels.cpp): `VDual<N, I>`, a forward-mode dual number for
/// the exact gradients of the tuner, the scalar the closed loop runs in instead of
/// ceres::Jet<double, N>. The value `a` is one double; the N derivatives sit in
/// ceil(N / width(I)) registers of instruction set I (auvdx/lanes/registers.hpp's Reg<I>: a
/// GCC vector of 2, 4 or 8 doubles that the compiler keeps in xmm, ymm or zmm registers inside a
/// function compiled for I). ceres::Jet keeps its derivatives in an Eigen vector whose packets
/// Eigen fixes when the file is compiled, SSE2 in the default build; here the derivative arithmetic
/// is as wide as the kernel that runs it (gradient_kernels.cpp compiles one per instruction set
/// and picks one at run time). Derivative slots N … (registers × width − 1) stay zero.
///
/// The derivative formulas are Ceres' (ceres/jet.h). The value part is the double arithmetic
/// of the double run, operation for operation, so a run's values are bit for bit those of the
/// double run on every instruction set (gradient_kernels.cpp is compiled with
/// -ffp-contract=off: no multiply-add): where Ceres forms a value differently (f / g as
/// f·(1/g)), the value here is the double quotient f / g.
///
/// Only the operations the closed loop applies to its scalar are defined (+ − × with a VDual
/// or a double, ÷ of two VDuals, unary −, += with a VDual or a double, |·|, sin, cos, tanh;
/// its comparisons and branches are on value_of(), scalar.hpp), so each of them is checked by
/// the gradient tests (tests/test_gradient.cpp) through the closed loop.
#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <limits>

#include "auvdx/core/simulate.hpp"
#include "auvdx/lanes/registers.hpp"

namespace auvdx {

namespace vdual_detail {
/// The alignment of a VDual: its register's size (16, 32 or 64 bytes), at most 32 in
/// AddressSanitizer builds, as registers.hpp aligns the AVX-512 register there. Said
/// explicitly: GCC lays a 32- or 64-byte vector out on its size but reports alignof 16 outside a
/// function compiled for AVX, so std::allocator would hand out 16-byte aligned storage for it.
template <LaneIsa I>
constexpr std::size_t alignment() {
#if defined(__SANITIZE_ADDRESS__)
  return sizeof(lanes_detail::Reg<I>) < 32 ? sizeof(lanes_detail::Reg<I>) : 32;
#else
  return sizeof(lanes_detail::Reg<I>);
#endif
}
}  // namespace vdual_detail

template <int N, LaneIsa I>
struct alignas(vdual_detail::alignment<I>()) VDual {
  static_assert(N > 0, "at least one derivative");
  static constexpr int kWidth = lanes_detail::width(I);
  /// Registers holding the derivatives.
  static constexpr int kRegs = (N + kWidth - 1) / kWidth;
  /// Derivative slots: N and the zero ones that fill the last register.
  static constexpr int kSlots = kRegs * kWidth;
  using Reg = lanes_detail::Reg<I>;

  double a;      ///< value
  Reg v[kRegs];  ///< derivatives, slot j = v[j / kWidth][j % kWidth]

  /// Zero, as a default ceres::Jet.
  VDual() : a(0.0) {
    for (Reg& r : v) r = Reg{};
  }
  /// A constant: zero derivatives.
  explicit VDual(double x) : a(x) {
    for (Reg& r : v) r = Reg{};
  }
  /// The value x with the derivatives left for the caller to set (the operations below, which
  /// write every register: no zeroing that is then overwritten).
  struct Unset {};
  VDual(double x, Unset) : a(x) {}
  /// Derivative j (0 ≤ j < N).
  double d(int j) const { return v[j / kWidth][j % kWidth]; }
  void set_d(int j, double x) { v[j / kWidth][j % kWidth] = x; }
  VDual& operator+=(const VDual& b) {
    a += b.a;
    for (int k = 0; k < kRegs; ++k) v[k] += b.v[k];
    return *this;
  }
  VDual& operator+=(double s) {
    a += s;
    return *this;
  }
};

template <int N, LaneIsa I>
VDual<N, I> operator-(const VDual<N, I>& f) {
  VDual<N, I> x(-f.a, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = -f.v[k];
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator+(const VDual<N, I>& f, const VDual<N, I>& g) {
  VDual<N, I> x(f.a + g.a, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = f.v[k] + g.v[k];
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator-(const VDual<N, I>& f, const VDual<N, I>& g) {
  VDual<N, I> x(f.a - g.a, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = f.v[k] - g.v[k];
  return x;
}
/// (f g)' = f g' + f' g.
template <int N, LaneIsa I>
VDual<N, I> operator*(const VDual<N, I>& f, const VDual<N, I>& g) {
  VDual<N, I> x(f.a * g.a, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = f.a * g.v[k] + f.v[k] * g.a;
  return x;
}
/// (f / g)' = (f' − (f/g) g') / g; the value is the double quotient.
template <int N, LaneIsa I>
VDual<N, I> operator/(const VDual<N, I>& f, const VDual<N, I>& g) {
  const double q = f.a / g.a;
  const double inv = 1.0 / g.a;
  VDual<N, I> x(q, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = (f.v[k] - q * g.v[k]) * inv;
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator+(const VDual<N, I>& f, double s) {
  VDual<N, I> x = f;
  x.a = f.a + s;
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator+(double s, const VDual<N, I>& f) {
  VDual<N, I> x = f;
  x.a = s + f.a;
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator-(const VDual<N, I>& f, double s) {
  VDual<N, I> x = f;
  x.a = f.a - s;
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator-(double s, const VDual<N, I>& f) {
  VDual<N, I> x(s - f.a, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = -f.v[k];
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator*(const VDual<N, I>& f, double s) {
  VDual<N, I> x(f.a * s, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = f.v[k] * s;
  return x;
}
template <int N, LaneIsa I>
VDual<N, I> operator*(double s, const VDual<N, I>& f) {
  VDual<N, I> x(s * f.a, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = s * f.v[k];
  return x;
}

/// |f|' = sgn(f) f' (copysign(1, f), as Ceres: at f = ±0 the sign of the zero).
template <int N, LaneIsa I>
VDual<N, I> abs(const VDual<N, I>& f) {
  const double s = std::copysign(1.0, f.a);
  VDual<N, I> x(std::abs(f.a), typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = s * f.v[k];
  return x;
}
/// sin(f)' = cos(f) f'.
template <int N, LaneIsa I>
VDual<N, I> sin(const VDual<N, I>& f) {
  const double c = std::cos(f.a);
  VDual<N, I> x(std::sin(f.a), typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = c * f.v[k];
  return x;
}
/// cos(f)' = −sin(f) f'.
template <int N, LaneIsa I>
VDual<N, I> cos(const VDual<N, I>& f) {
  const double s = -std::sin(f.a);
  VDual<N, I> x(std::cos(f.a), typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = s * f.v[k];
  return x;
}
/// tanh(f)' = (1 − tanh²f) f'.
template <int N, LaneIsa I>
VDual<N, I> tanh(const VDual<N, I>& f) {
  const double t = std::tanh(f.a);
  const double c = 1.0 - t * t;
  VDual<N, I> x(t, typename VDual<N, I>::Unset{});
  for (int k = 0; k < VDual<N, I>::kRegs; ++k) x.v[k] = c * f.v[k];
  return x;
}

/// ν̇ = M⁻¹(F + τ + f) with the model in double (the gains-only run): the value parts through
/// vehicle.hpp's double product itself (the same summation order, so the same bits as the
/// double run in any build), the derivatives register by register with the same matrix.
template <int N, LaneIsa I>
Vec5<VDual<N, I>> plant_acceleration(const Model<double>& md, const Vec5<VDual<N, I>>& g) {
  using D = VDual<N, I>;
  Vec5d gv;
  for (int i = 0; i < 5; ++i) gv[i] = g[i].a;
  const Vec5d av = plant_acceleration(md, gv);
  Vec5<D> nu_dot;
  for (int i = 0; i < 5; ++i) nu_dot[i].a = av[i];
  // Rows of M⁻¹ restricted to (u, w, q) and (v, r), in the order of ν.
  const D* a[3] = {&g[0], &g[2], &g[3]};
  const D* b[2] = {&g[1], &g[4]};
  const int row_a[3] = {0, 2, 3}, row_b[2] = {1, 4};
  const auto& m = md.inv_uwq;
  const auto& n = md.inv_vr;
  for (int k = 0; k < D::kRegs; ++k) {
    for (int r = 0; r < 3; ++r) {
      nu_dot[row_a[r]].v[k] = m(r, 0) * a[0]->v[k] + m(r, 1) * a[1]->v[k] + m(r, 2) * a[2]->v[k];
    }
    for (int r = 0; r < 2; ++r) {
      nu_dot[row_b[r]].v[k] = n(r, 0) * b[0]->v[k] + n(r, 1) * b[1]->v[k];
    }
  }
  return nu_dot;
}

}  // namespace auvdx

namespace Eigen {
template <int N, auvdx::LaneIsa I>
struct NumTraits<auvdx::VDual<N, I>> : GenericNumTraits<double> {
  using Real = auvdx::VDual<N, I>;
  using NonInteger = auvdx::VDual<N, I>;
  using Nested = auvdx::VDual<N, I>;
  using Literal = auvdx::VDual<N, I>;
  static Real dummy_precision() { return Real(1e-12); }
  static Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static Real highest() { return Real(std::numeric_limits<double>::max()); }
  static Real lowest() { return Real(-std::numeric_limits<double>::max()); }
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 3
  };
};
template <int N, auvdx::LaneIsa I, typename BinaryOp>
struct ScalarBinaryOpTraits<auvdx::VDual<N, I>, double, BinaryOp> {
  using ReturnType = auvdx::VDual<N, I>;
};
template <int N, auvdx::LaneIsa I, typename BinaryOp>
struct ScalarBinaryOpTraits<double, auvdx::VDual<N, I>, BinaryOp> {
  using ReturnType = auvdx::VDual<N, I>;
};
}  // namespace Eigen
