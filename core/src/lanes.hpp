#pragma once
/// \file lanes.hpp
/// The lane-parallel scalar of the batched runs (private to auvdx_core): `LanesT` holds
/// kLanes doubles, one per closed loop, as xsimd registers of the build's instruction set
/// (SSE2: 2 doubles per register; AUVDX_SIMD=avx2: 4; avx512: 8). Every arithmetic operation
/// is the same IEEE operation per lane as in `double` (+ − × ÷ √ |·|; the build fuses no
/// multiply-add), and with LaneMath::kLibm sin, cos and tanh are libm's, called per lane, so
/// a lane computes exactly the bits the scalar path computes for the same run. Branches of the
/// law are masked selects (`select`, scalar.hpp); `LaneMask` is the per-lane truth value.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <xsimd/xsimd.hpp>

#include "auvdx/core/scalar.hpp"
#include "auvdx/core/vehicle.hpp"

namespace auvdx {

namespace lanes_detail {
using Reg = xsimd::batch<double>;
using RegMask = xsimd::batch_bool<double>;
inline constexpr int kWidth = static_cast<int>(Reg::size);
}  // namespace lanes_detail

/// Runs advanced together by one batched simulation.
inline constexpr int kLanes = 8;

struct LaneMask {
  static constexpr int kRegs = kLanes / lanes_detail::kWidth;
  std::array<lanes_detail::RegMask, kRegs> r;
  LaneMask() = default;
  explicit LaneMask(bool b) {
    for (auto& x : r) x = lanes_detail::RegMask(b);
  }
  bool lane(int i) const { return r[i / lanes_detail::kWidth].get(i % lanes_detail::kWidth); }
  bool any() const {
    for (const auto& x : r) {
      if (xsimd::any(x)) return true;
    }
    return false;
  }
};

inline LaneMask operator|(const LaneMask& a, const LaneMask& b) {
  LaneMask m;
  for (int k = 0; k < LaneMask::kRegs; ++k) m.r[k] = a.r[k] || b.r[k];
  return m;
}
inline LaneMask operator!(const LaneMask& a) {
  LaneMask m;
  for (int k = 0; k < LaneMask::kRegs; ++k) m.r[k] = !a.r[k];
  return m;
}
inline LaneMask operator&(const LaneMask& a, const LaneMask& b) {
  LaneMask m;
  for (int k = 0; k < LaneMask::kRegs; ++k) m.r[k] = a.r[k] && b.r[k];
  return m;
}
/// A scalar condition applied to every lane.
inline LaneMask operator&&(bool a, const LaneMask& b) {
  return a ? b : LaneMask(false);
}

/// Where sin, cos and tanh come from: libm lane by lane (kLibm: the scalar path's bits) or
/// xsimd's vectorised versions (kVector: faster, different in the last bits).
enum class LaneMath { kLibm, kVector };

template <LaneMath M>
struct LanesT {
  static constexpr LaneMath kMath = M;
  static constexpr int kWidth = lanes_detail::kWidth;
  static constexpr int kRegs = kLanes / kWidth;
  static_assert(kLanes % lanes_detail::kWidth == 0, "kLanes must be a multiple of the width");
  std::array<lanes_detail::Reg, kRegs> r;

  LanesT() = default;
  /// The same value in every lane.
  explicit LanesT(double x) {
    for (auto& v : r) v = lanes_detail::Reg(x);
  }
  /// Lane i of the batch.
  double lane(int i) const { return r[i / kWidth].get(i % kWidth); }
  void set_lane(int i, double x) {
    alignas(64) std::array<double, kLanes> a;
    store(a.data());
    a[i] = x;
    *this = load(a.data());
  }
  void store(double* out) const {
    for (int k = 0; k < kRegs; ++k) r[k].store_unaligned(out + k * kWidth);
  }
  static LanesT load(const double* in) {
    LanesT x;
    for (int k = 0; k < kRegs; ++k) x.r[k] = lanes_detail::Reg::load_unaligned(in + k * kWidth);
    return x;
  }
  LanesT& operator+=(const LanesT& b) {
    for (int k = 0; k < kRegs; ++k) r[k] += b.r[k];
    return *this;
  }
  LanesT& operator-=(const LanesT& b) {
    for (int k = 0; k < kRegs; ++k) r[k] -= b.r[k];
    return *this;
  }
  LanesT& operator*=(const LanesT& b) {
    for (int k = 0; k < kRegs; ++k) r[k] *= b.r[k];
    return *this;
  }
  LanesT& operator/=(const LanesT& b) {
    for (int k = 0; k < kRegs; ++k) r[k] /= b.r[k];
    return *this;
  }
};

template <LaneMath M>
struct ScalarTraits<LanesT<M>> {
  using Mask = LaneMask;
  static constexpr int lanes = kLanes;
};

namespace lanes_detail {
template <LaneMath M, class F>
LanesT<M> zip(const LanesT<M>& a, const LanesT<M>& b, F f) {
  LanesT<M> x;
  for (int k = 0; k < LanesT<M>::kRegs; ++k) x.r[k] = f(a.r[k], b.r[k]);
  return x;
}
template <LaneMath M, class F>
LanesT<M> map(const LanesT<M>& a, F f) {
  LanesT<M> x;
  for (int k = 0; k < LanesT<M>::kRegs; ++k) x.r[k] = f(a.r[k]);
  return x;
}
template <LaneMath M, class F>
LaneMask compare(const LanesT<M>& a, const LanesT<M>& b, F f) {
  LaneMask m;
  for (int k = 0; k < LanesT<M>::kRegs; ++k) m.r[k] = f(a.r[k], b.r[k]);
  return m;
}
/// A libm function applied lane by lane (the same bits as the scalar path).
template <LaneMath M, class F>
LanesT<M> per_lane(const LanesT<M>& a, F f) {
  alignas(64) std::array<double, kLanes> v;
  a.store(v.data());
  for (double& x : v) x = f(x);
  return LanesT<M>::load(v.data());
}
}  // namespace lanes_detail

template <LaneMath M>
LanesT<M> operator+(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::zip(a, b, [](const auto& x, const auto& y) { return x + y; });
}
template <LaneMath M>
LanesT<M> operator-(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::zip(a, b, [](const auto& x, const auto& y) { return x - y; });
}
template <LaneMath M>
LanesT<M> operator*(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::zip(a, b, [](const auto& x, const auto& y) { return x * y; });
}
template <LaneMath M>
LanesT<M> operator/(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::zip(a, b, [](const auto& x, const auto& y) { return x / y; });
}
template <LaneMath M>
LanesT<M> operator-(const LanesT<M>& a) {
  return lanes_detail::map(a, [](const auto& x) { return -x; });
}
template <LaneMath M>
LanesT<M> operator+(const LanesT<M>& a) {
  return a;
}
template <LaneMath M>
LanesT<M> operator*(double s, const LanesT<M>& a) {
  return LanesT<M>(s) * a;
}
template <LaneMath M>
LanesT<M> operator*(const LanesT<M>& a, double s) {
  return a * LanesT<M>(s);
}
template <LaneMath M>
LanesT<M> operator+(double s, const LanesT<M>& a) {
  return LanesT<M>(s) + a;
}
template <LaneMath M>
LanesT<M> operator+(const LanesT<M>& a, double s) {
  return a + LanesT<M>(s);
}
template <LaneMath M>
LanesT<M> operator-(double s, const LanesT<M>& a) {
  return LanesT<M>(s) - a;
}
template <LaneMath M>
LanesT<M> operator-(const LanesT<M>& a, double s) {
  return a - LanesT<M>(s);
}
template <LaneMath M>
LanesT<M> operator/(const LanesT<M>& a, double s) {
  return a / LanesT<M>(s);
}
template <LaneMath M>
LaneMask operator>(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::compare(a, b, [](const auto& x, const auto& y) { return x > y; });
}
template <LaneMath M>
LaneMask operator<(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::compare(a, b, [](const auto& x, const auto& y) { return x < y; });
}
template <LaneMath M>
LaneMask operator<=(const LanesT<M>& a, const LanesT<M>& b) {
  return lanes_detail::compare(a, b, [](const auto& x, const auto& y) { return x <= y; });
}
template <LaneMath M>
LanesT<M> abs(const LanesT<M>& a) {
  return lanes_detail::map(a, [](const auto& x) { return xsimd::abs(x); });
}
template <LaneMath M>
LanesT<M> sqrt(const LanesT<M>& a) {
  return lanes_detail::map(a, [](const auto& x) { return xsimd::sqrt(x); });
}
template <LaneMath M>
LanesT<M> sin(const LanesT<M>& a) {
  if constexpr (M == LaneMath::kLibm) {
    return lanes_detail::per_lane(a, [](double x) { return std::sin(x); });
  } else {
    return lanes_detail::map(a, [](const auto& x) { return xsimd::sin(x); });
  }
}
template <LaneMath M>
LanesT<M> cos(const LanesT<M>& a) {
  if constexpr (M == LaneMath::kLibm) {
    return lanes_detail::per_lane(a, [](double x) { return std::cos(x); });
  } else {
    return lanes_detail::map(a, [](const auto& x) { return xsimd::cos(x); });
  }
}
template <LaneMath M>
LanesT<M> tanh(const LanesT<M>& a) {
  if constexpr (M == LaneMath::kLibm) {
    return lanes_detail::per_lane(a, [](double x) { return std::tanh(x); });
  } else {
    return lanes_detail::map(a, [](const auto& x) { return xsimd::tanh(x); });
  }
}
/// Both sin and cos of every lane.
template <LaneMath M>
void sincos(const LanesT<M>& a, LanesT<M>& s, LanesT<M>& c) {
  if constexpr (M == LaneMath::kLibm) {
    alignas(64) std::array<double, kLanes> v, sv, cv;
    a.store(v.data());
    for (int i = 0; i < kLanes; ++i) {
      sv[i] = std::sin(v[i]);
      cv[i] = std::cos(v[i]);
    }
    s = LanesT<M>::load(sv.data());
    c = LanesT<M>::load(cv.data());
  } else {
    for (int k = 0; k < LanesT<M>::kRegs; ++k) {
      const auto sc = xsimd::sincos(a.r[k]);
      s.r[k] = sc.first;
      c.r[k] = sc.second;
    }
  }
}
/// a where the mask is set, b elsewhere.
template <LaneMath M>
LanesT<M> select(const LaneMask& m, const LanesT<M>& a, const LanesT<M>& b) {
  LanesT<M> x;
  for (int k = 0; k < LanesT<M>::kRegs; ++k) x.r[k] = xsimd::select(m.r[k], a.r[k], b.r[k]);
  return x;
}
/// `f(double) -> double` applied to each lane's value (per-lane bookkeeping such as angle
/// wrapping that the scalar path does on value_of()).
template <LaneMath M, class F>
LanesT<M> map_value(const LanesT<M>& x, F&& f) {
  return lanes_detail::per_lane(x, f);
}

/// Actuator saturation per lane (the scalar saturate() of controller.hpp, lane by lane).
template <LaneMath M>
LanesT<M> saturate(const LanesT<M>& x, double lim, bool apply, LaneMask& flag) {
  const LanesT<M> l(lim), ml(-lim);
  flag = (x > l) | (x < ml);
  if (!apply) return x;
  return select(flag, select(x > LanesT<M>(0.0), l, ml), x);
}

}  // namespace auvdx

namespace Eigen {
template <auvdx::LaneMath M>
struct NumTraits<auvdx::LanesT<M>> : GenericNumTraits<double> {
  using Real = auvdx::LanesT<M>;
  using NonInteger = auvdx::LanesT<M>;
  using Nested = auvdx::LanesT<M>;
  using Literal = auvdx::LanesT<M>;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 1
  };
};
template <auvdx::LaneMath M, typename BinaryOp>
struct ScalarBinaryOpTraits<auvdx::LanesT<M>, double, BinaryOp> {
  using ReturnType = auvdx::LanesT<M>;
};
template <auvdx::LaneMath M, typename BinaryOp>
struct ScalarBinaryOpTraits<double, auvdx::LanesT<M>, BinaryOp> {
  using ReturnType = auvdx::LanesT<M>;
};
}  // namespace Eigen

namespace auvdx {

/// ν̇ = M⁻¹(F + τ + f) of vehicle.hpp's plant_acceleration, rounded in each lane exactly as
/// the scalar path rounds it. The scalar path's 3×3 product is Eigen's, whose summation order
/// depends on the build: with 2- or 4-double packets and no FMA (SSE2, AVX2) rows 0 and 1 are
/// one packet, (p0 + p1) + p2, and row 2 its scalar tail, p0 + (p1 + p2), which the lanes
/// repeat; otherwise (AVX-512, which Eigen builds with FMA) each lane calls the double product
/// itself. test_batch checks the outcome bit for bit in each build.
template <LaneMath M>
Vec5<LanesT<M>> plant_acceleration(const Model<LanesT<M>>& md, const Vec5<LanesT<M>>& g) {
  using L = LanesT<M>;
  Vec5<L> nu_dot;
#if defined(__FMA__) || defined(__AVX512F__)
  alignas(64) std::array<std::array<double, kLanes>, 13> inv;
  alignas(64) std::array<std::array<double, kLanes>, 5> gen, out;
  for (int k = 0; k < 9; ++k) md.inv_uwq.data()[k].store(inv[k].data());
  for (int k = 0; k < 4; ++k) md.inv_vr.data()[k].store(inv[9 + k].data());
  for (int k = 0; k < 5; ++k) g[k].store(gen[k].data());
  Model<double> lane;
  for (int j = 0; j < kLanes; ++j) {
    for (int k = 0; k < 9; ++k) lane.inv_uwq.data()[k] = inv[k][j];
    for (int k = 0; k < 4; ++k) lane.inv_vr.data()[k] = inv[9 + k][j];
    Vec5d gj;
    for (int k = 0; k < 5; ++k) gj[k] = gen[k][j];
    const Vec5d a = plant_acceleration(lane, gj);
    for (int k = 0; k < 5; ++k) out[k][j] = a[k];
  }
  for (int k = 0; k < 5; ++k) nu_dot[k] = L::load(out[k].data());
#else
  const L a[3] = {g[0], g[2], g[3]};
  const auto& m = md.inv_uwq;
  const auto& v = md.inv_vr;
  nu_dot[0] = (m(0, 0) * a[0] + m(0, 1) * a[1]) + m(0, 2) * a[2];
  nu_dot[1] = v(0, 0) * g[1] + v(0, 1) * g[4];
  nu_dot[2] = (m(1, 0) * a[0] + m(1, 1) * a[1]) + m(1, 2) * a[2];
  nu_dot[3] = m(2, 0) * a[0] + (m(2, 1) * a[1] + m(2, 2) * a[2]);
  nu_dot[4] = v(1, 0) * g[1] + v(1, 1) * g[4];
#endif
  return nu_dot;
}

}  // namespace auvdx
