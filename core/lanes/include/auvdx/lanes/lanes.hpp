#pragma once
/// \file lanes.hpp
/// The lane-parallel scalar of the batched runs (internal to auvdx: core's batch.cpp, and its
/// lane_batch.hpp, which adapts it to the closed loop): `LanesT` holds kLanes doubles, one per
/// closed loop, as one GCC vector (`vector_size`, a generic SIMD type that the compiler lowers
/// to the instruction set of the function it is compiled in). batch.cpp
/// compiles the whole batched simulation three times — for SSE2 (2 doubles per register, any
/// x86-64), AVX2 (4) and AVX-512 (8), as functions with a `target` attribute that inline
/// everything below them — and picks at run time the widest the processor has; a call that is
/// not inlined runs the default (SSE2) code, which is correct everywhere.
///
/// Every arithmetic operation is the same IEEE operation per lane as in `double`
/// (+ − × ÷ √ |·|; batch.cpp is compiled with -ffp-contract=off, so nothing is fused into a
/// multiply-add), whatever the instruction set, and sin, cos and tanh are libm's, called per
/// lane, so a lane computes exactly the bits the scalar path computes for the same run.
/// Branches of the law are masked selects (`select`, scalar.hpp); `LaneMaskT` is the per-lane
/// truth value.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>

#include "auvdx/lanes/registers.hpp"

namespace auvdx {

/// The per-lane truth value of a lane-parallel comparison.
template <LaneIsa I>
struct LaneMaskT {
  static constexpr int kRegs = lanes_detail::kRegs<I>;
  static constexpr int kWidth = lanes_detail::width(I);
  std::array<lanes_detail::RegMask<I>, kRegs> r;
  LaneMaskT() = default;
  explicit LaneMaskT(bool b) {
    for (auto& x : r) x = lanes_detail::RegMask<I>{} + (b ? -1 : 0);
  }
  bool lane(int i) const { return r[i / kWidth][i % kWidth] != 0; }
  bool any() const {
    auto a = r[0];
    for (int k = 1; k < kRegs; ++k) a |= r[k];
    for (int i = 0; i < kWidth; ++i) {
      if (a[i] != 0) return true;
    }
    return false;
  }
};

template <LaneIsa I>
LaneMaskT<I> operator|(const LaneMaskT<I>& a, const LaneMaskT<I>& b) {
  LaneMaskT<I> m;
  for (int k = 0; k < LaneMaskT<I>::kRegs; ++k) m.r[k] = a.r[k] | b.r[k];
  return m;
}
template <LaneIsa I>
LaneMaskT<I> operator&(const LaneMaskT<I>& a, const LaneMaskT<I>& b) {
  LaneMaskT<I> m;
  for (int k = 0; k < LaneMaskT<I>::kRegs; ++k) m.r[k] = a.r[k] & b.r[k];
  return m;
}
template <LaneIsa I>
LaneMaskT<I> operator!(const LaneMaskT<I>& a) {
  LaneMaskT<I> m;
  for (int k = 0; k < LaneMaskT<I>::kRegs; ++k) m.r[k] = ~a.r[k];
  return m;
}
/// AVX-512's own mask: one bit per lane, as its compare and blend instructions use it. (A
/// generic vector mask would do, but GCC 12 turns the comparisons that fill one into scalar
/// compares when the comparison sits in a function inlined into an AVX-512 one.)
template <>
struct LaneMaskT<LaneIsa::kAvx512> {
  unsigned char bits;
  LaneMaskT() = default;
  explicit LaneMaskT(bool b) : bits(b ? 0xff : 0) {}
  bool lane(int i) const { return ((bits >> i) & 1) != 0; }
  bool any() const { return bits != 0; }
};
inline LaneMaskT<LaneIsa::kAvx512> operator|(const LaneMaskT<LaneIsa::kAvx512>& a,
                                             const LaneMaskT<LaneIsa::kAvx512>& b) {
  LaneMaskT<LaneIsa::kAvx512> m;
  m.bits = static_cast<unsigned char>(a.bits | b.bits);
  return m;
}
inline LaneMaskT<LaneIsa::kAvx512> operator&(const LaneMaskT<LaneIsa::kAvx512>& a,
                                             const LaneMaskT<LaneIsa::kAvx512>& b) {
  LaneMaskT<LaneIsa::kAvx512> m;
  m.bits = static_cast<unsigned char>(a.bits & b.bits);
  return m;
}
inline LaneMaskT<LaneIsa::kAvx512> operator!(const LaneMaskT<LaneIsa::kAvx512>& a) {
  LaneMaskT<LaneIsa::kAvx512> m;
  m.bits = static_cast<unsigned char>(~a.bits);
  return m;
}

/// A scalar condition applied to every lane.
template <LaneIsa I>
LaneMaskT<I> operator&&(bool a, const LaneMaskT<I>& b) {
  return a ? b : LaneMaskT<I>(false);
}

template <LaneIsa I>
struct LanesT {
  static constexpr LaneIsa kIsa = I;
  static constexpr int kWidth = lanes_detail::width(I);
  static constexpr int kRegs = lanes_detail::kRegs<I>;
  using Reg = lanes_detail::Reg<I>;
  Reg r[kRegs];

  LanesT() = default;
  /// The same value in every lane.
  explicit LanesT(double x) {
    for (auto& v : r) v = Reg{} + x;
  }
  /// Lane i of the batch.
  double lane(int i) const { return r[i / kWidth][i % kWidth]; }
  void set_lane(int i, double x) { r[i / kWidth][i % kWidth] = x; }
  void store(double* out) const { std::memcpy(out, r, sizeof r); }
  static LanesT load(const double* in) {
    LanesT x;
    std::memcpy(x.r, in, sizeof x.r);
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

namespace lanes_detail {
/// A libm function applied lane by lane (the same bits as the scalar path).
template <LaneIsa I, class F>
LanesT<I> per_lane(const LanesT<I>& a, F f) {
  alignas(64) double v[kLanes];
  a.store(v);
  for (double& x : v) x = f(x);
  return LanesT<I>::load(v);
}
}  // namespace lanes_detail

template <LaneIsa I>
LanesT<I> operator+(const LanesT<I>& a, const LanesT<I>& b) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) x.r[k] = a.r[k] + b.r[k];
  return x;
}
template <LaneIsa I>
LanesT<I> operator-(const LanesT<I>& a, const LanesT<I>& b) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) x.r[k] = a.r[k] - b.r[k];
  return x;
}
template <LaneIsa I>
LanesT<I> operator*(const LanesT<I>& a, const LanesT<I>& b) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) x.r[k] = a.r[k] * b.r[k];
  return x;
}
template <LaneIsa I>
LanesT<I> operator/(const LanesT<I>& a, const LanesT<I>& b) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) x.r[k] = a.r[k] / b.r[k];
  return x;
}
template <LaneIsa I>
LanesT<I> operator-(const LanesT<I>& a) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) x.r[k] = -a.r[k];
  return x;
}
template <LaneIsa I>
LanesT<I> operator+(const LanesT<I>& a) {
  return a;
}
template <LaneIsa I>
LanesT<I> operator*(double s, const LanesT<I>& a) {
  return LanesT<I>(s) * a;
}
template <LaneIsa I>
LanesT<I> operator*(const LanesT<I>& a, double s) {
  return a * LanesT<I>(s);
}
template <LaneIsa I>
LanesT<I> operator+(double s, const LanesT<I>& a) {
  return LanesT<I>(s) + a;
}
template <LaneIsa I>
LanesT<I> operator+(const LanesT<I>& a, double s) {
  return a + LanesT<I>(s);
}
template <LaneIsa I>
LanesT<I> operator-(double s, const LanesT<I>& a) {
  return LanesT<I>(s) - a;
}
template <LaneIsa I>
LanesT<I> operator-(const LanesT<I>& a, double s) {
  return a - LanesT<I>(s);
}
template <LaneIsa I>
LanesT<I> operator/(const LanesT<I>& a, double s) {
  return a / LanesT<I>(s);
}
template <LaneIsa I>
LaneMaskT<I> operator>(const LanesT<I>& a, const LanesT<I>& b) {
  LaneMaskT<I> m;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) m.r[k] = a.r[k] > b.r[k];
  return m;
}
template <LaneIsa I>
LaneMaskT<I> operator<(const LanesT<I>& a, const LanesT<I>& b) {
  LaneMaskT<I> m;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) m.r[k] = a.r[k] < b.r[k];
  return m;
}
template <LaneIsa I>
LaneMaskT<I> operator<=(const LanesT<I>& a, const LanesT<I>& b) {
  LaneMaskT<I> m;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) m.r[k] = a.r[k] <= b.r[k];
  return m;
}
/// |x|: the sign bit cleared (what std::abs does to a double).
template <LaneIsa I>
LanesT<I> abs(const LanesT<I>& a) {
  using Bits = lanes_detail::RegMask<I>;
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) {
    x.r[k] = (typename LanesT<I>::Reg)((Bits)a.r[k] & (Bits{} + 0x7fffffffffffffff));
  }
  return x;
}
/// √x per lane (correctly rounded, as std::sqrt; the compiler emits the register's sqrt).
template <LaneIsa I>
LanesT<I> sqrt(const LanesT<I>& a) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) {
    for (int i = 0; i < lanes_detail::width(I); ++i) x.r[k][i] = __builtin_sqrt(a.r[k][i]);
  }
  return x;
}
/// sin, cos and tanh: libm's, lane by lane (the scalar path's bits).
template <LaneIsa I>
LanesT<I> sin(const LanesT<I>& a) {
  return lanes_detail::per_lane(a, [](double x) { return std::sin(x); });
}
template <LaneIsa I>
LanesT<I> cos(const LanesT<I>& a) {
  return lanes_detail::per_lane(a, [](double x) { return std::cos(x); });
}
template <LaneIsa I>
LanesT<I> tanh(const LanesT<I>& a) {
  return lanes_detail::per_lane(a, [](double x) { return std::tanh(x); });
}
/// Both sin and cos of every lane.
template <LaneIsa I>
void sincos(const LanesT<I>& a, LanesT<I>& s, LanesT<I>& c) {
  alignas(64) double v[kLanes], sv[kLanes], cv[kLanes];
  a.store(v);
  for (int i = 0; i < kLanes; ++i) {
    sv[i] = std::sin(v[i]);
    cv[i] = std::cos(v[i]);
  }
  s = LanesT<I>::load(sv);
  c = LanesT<I>::load(cv);
}
/// a where the mask is set, b elsewhere.
template <LaneIsa I>
LanesT<I> select(const LaneMaskT<I>& m, const LanesT<I>& a, const LanesT<I>& b) {
  LanesT<I> x;
  for (int k = 0; k < lanes_detail::kRegs<I>; ++k) x.r[k] = m.r[k] ? a.r[k] : b.r[k];
  return x;
}
/// The AVX-512 comparisons and select, on its bit masks (registers.hpp's helpers).
#define AUVDX_AVX512_OPERATOR(OP, NAME)                                               \
  inline LaneMaskT<LaneIsa::kAvx512> operator OP(const LanesT<LaneIsa::kAvx512>& a,   \
                                                 const LanesT<LaneIsa::kAvx512>& b) { \
    LaneMaskT<LaneIsa::kAvx512> m;                                                    \
    m.bits = lanes_detail::NAME(a.r, b.r);                                            \
    return m;                                                                         \
  }
AUVDX_AVX512_OPERATOR(<, avx512_lt)
AUVDX_AVX512_OPERATOR(<=, avx512_le)
AUVDX_AVX512_OPERATOR(>, avx512_gt)
#undef AUVDX_AVX512_OPERATOR
inline LanesT<LaneIsa::kAvx512> select(const LaneMaskT<LaneIsa::kAvx512>& m,
                                       const LanesT<LaneIsa::kAvx512>& a,
                                       const LanesT<LaneIsa::kAvx512>& b) {
  LanesT<LaneIsa::kAvx512> x;
  lanes_detail::avx512_blend(m.bits, a.r, b.r, x.r);
  return x;
}

/// `f(double) -> double` applied to each lane's value (per-lane bookkeeping such as angle
/// wrapping that the scalar path does on value_of()).
template <LaneIsa I, class F>
LanesT<I> map_value(const LanesT<I>& x, F&& f) {
  return lanes_detail::per_lane(x, f);
}

/// ⌈a⌉ per lane. Rounding is exact, so the AVX2/AVX-512 rounding instructions give std::ceil's
/// bits (SSE2 has none: lane by lane there).
template <LaneIsa I>
LanesT<I> ceil(const LanesT<I>& a) {
  if constexpr (I == LaneIsa::kSse2) {
    return lanes_detail::per_lane(a, [](double x) { return std::ceil(x); });
  } else {
    LanesT<I> x;
    if constexpr (I == LaneIsa::kAvx2) {
      lanes_detail::avx2_ceil(a.r, x.r);
    } else {
      lanes_detail::avx512_ceil(a.r, x.r);
    }
    return x;
  }
}
}  // namespace auvdx

namespace Eigen {
template <auvdx::LaneIsa I>
struct NumTraits<auvdx::LanesT<I>> : GenericNumTraits<double> {
  using Real = auvdx::LanesT<I>;
  using NonInteger = auvdx::LanesT<I>;
  using Nested = auvdx::LanesT<I>;
  using Literal = auvdx::LanesT<I>;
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
template <auvdx::LaneIsa I, typename BinaryOp>
struct ScalarBinaryOpTraits<auvdx::LanesT<I>, double, BinaryOp> {
  using ReturnType = auvdx::LanesT<I>;
};
template <auvdx::LaneIsa I, typename BinaryOp>
struct ScalarBinaryOpTraits<double, auvdx::LanesT<I>, BinaryOp> {
  using ReturnType = auvdx::LanesT<I>;
};
}  // namespace Eigen
