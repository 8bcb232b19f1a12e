#pragma once
/// \file registers.hpp
/// The instruction sets of the per-set kernels (internal to auvdx: the batched runs of lanes.hpp
/// and core's batch.cpp, the gradient kernels of tuning/src/vdual.hpp): their `target`
/// attributes, one register of each as a GCC vector type, and the few intrinsics GCC's generic
/// vectors do not reach. A kernel compiled for a set inlines everything below it; code that is
/// not inlined runs the default (SSE2) instructions, correct everywhere.
#include <immintrin.h>

/// The instruction sets of the kernels. AVX-512 with DQ: its mask-to-vector
/// moves turn a lane comparison into a select mask in one instruction (every AVX-512
/// processor but the Xeon Phi has it; best_batch_isa() asks for both).
#define AUVDX_TARGET_AVX2 [[gnu::target("avx2")]]
#define AUVDX_TARGET_AVX512 [[gnu::target("avx512f,avx512dq")]]

namespace auvdx {

/// Runs advanced together by one batched simulation.
inline constexpr int kLanes = 8;

/// The instruction set a batched simulation is compiled for (batch.hpp's BatchIsa without
/// "best").
enum class LaneIsa { kSse2, kAvx2, kAvx512 };

namespace lanes_detail {
/// Doubles per register of an instruction set.
constexpr int width(LaneIsa i) {
  return i == LaneIsa::kAvx512 ? 8 : i == LaneIsa::kAvx2 ? 4 : 2;
}
/// One register of instruction set I: a GCC vector of width(I) doubles, which the compiler
/// keeps in one xmm, ymm or zmm register inside a function compiled for I.
template <LaneIsa I>
struct RegOf;
template <>
struct RegOf<LaneIsa::kSse2> {
  using type = double __attribute__((vector_size(2 * sizeof(double))));
};
template <>
struct RegOf<LaneIsa::kAvx2> {
  using type = double __attribute__((vector_size(4 * sizeof(double))));
};
// GCC's AddressSanitizer places stack objects on at most 32-byte boundaries, so in sanitizer
// builds the AVX-512 register type asks for no more (its loads and stores are then unaligned
// ones; the Release build keeps the natural 64).
#if defined(__SANITIZE_ADDRESS__)
#define AUVDX_AVX512_ALIGN 32
#else
#define AUVDX_AVX512_ALIGN 64
#endif
template <>
struct RegOf<LaneIsa::kAvx512> {
  using type = double __attribute__((vector_size(8 * sizeof(double)), aligned(AUVDX_AVX512_ALIGN)));
};
#undef AUVDX_AVX512_ALIGN
template <LaneIsa I>
using Reg = typename RegOf<I>::type;
/// The per-lane truth values of a comparison of two Reg: −1 (all bits set) or 0 per lane.
template <LaneIsa I>
using RegMask = decltype(Reg<I>{} < Reg<I>{});
template <LaneIsa I>
inline constexpr int kRegs = kLanes / width(I);
/// ⌈x⌉ of kLanes doubles. Rounding is exact, so the rounding instructions give std::ceil's
/// bits.
AUVDX_TARGET_AVX2 inline void avx2_ceil(const void* in, void* out) {
  for (int k = 0; k < kLanes; k += 4) {
    _mm256_storeu_pd(static_cast<double*>(out) + k,
                     _mm256_round_pd(_mm256_loadu_pd(static_cast<const double*>(in) + k),
                                     _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC));
  }
}
AUVDX_TARGET_AVX512 inline void avx512_ceil(const void* in, void* out) {
  // The masked form with every lane set (the unmasked one starts from an undefined register,
  // which GCC 12 reports as possibly uninitialised).
  const __m512d x = _mm512_loadu_pd(in);
  _mm512_storeu_pd(
      out, _mm512_mask_roundscale_pd(x, 0xFF, x, _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC));
}
/// The AVX-512 comparisons and select, on its bit masks. The intrinsics need functions compiled
/// for AVX-512; these take their operands by address and return a byte, so a call is the same
/// whatever the caller is compiled for (a LanesT returned by value would travel in a zmm
/// register from an AVX-512 function but in memory from a plain one). Inlined into the AVX-512
/// kernels of batch.cpp, the only code that calls them. Ordered, quiet predicates: a NaN lane
/// compares false, as with the C operators.
#define AUVDX_AVX512_COMPARE(NAME, PREDICATE)                                     \
  AUVDX_TARGET_AVX512 inline unsigned char NAME(const void* a, const void* b) {   \
    return _mm512_cmp_pd_mask(_mm512_loadu_pd(a), _mm512_loadu_pd(b), PREDICATE); \
  }
AUVDX_AVX512_COMPARE(avx512_lt, _CMP_LT_OQ)
AUVDX_AVX512_COMPARE(avx512_le, _CMP_LE_OQ)
AUVDX_AVX512_COMPARE(avx512_gt, _CMP_GT_OQ)
#undef AUVDX_AVX512_COMPARE
/// out = a where m is set, b elsewhere.
AUVDX_TARGET_AVX512 inline void avx512_blend(unsigned char m, const void* a, const void* b,
                                             void* out) {
  _mm512_storeu_pd(out, _mm512_mask_blend_pd(m, _mm512_loadu_pd(b), _mm512_loadu_pd(a)));
}
}  // namespace lanes_detail
}  // namespace auvdx
