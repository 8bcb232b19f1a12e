// One case of the ceres objective in VDual (vdual.hpp), compiled per instruction set: the
// AVX2 and AVX-512 kernels are functions with a target attribute that inline everything below
// them (flatten), so the whole closed loop's derivative arithmetic runs in the kernel's
// registers; vdual_case picks the kernel for the number of free parameters and the
// instruction set.
#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

#include "evaluate.hpp"
#include "gradient.hpp"
#include "vdual.hpp"

namespace auvdx::tuning::detail {

namespace {

/// run_case (evaluate.hpp) in VDual<N, I> with both models in double, its residuals passed on
/// in double.
template <int N, LaneIsa I>
CaseCost vdual_run(const RunSpec& s, const SearchSpace& sp, const SeededPoint& x, double scale,
                   const DerivativeSink& sink) {
  using D = VDual<N, I>;
  const std::size_t n = x.value.size();
  AUVDX_ASSERT(n <= static_cast<std::size_t>(N), "more parameters than derivative slots");
  std::vector<D> xd(n);
  for (std::size_t i = 0; i < n; ++i) {
    xd[i] = D(x.value[i]);
    xd[i].set_d(static_cast<int>(i), x.slope[i]);
  }
  // Every register of every residual stored as it is (rows of D::kSlots ≥ n doubles).
  double r[kResidualsPerSample];
  double dr[kResidualsPerSample * D::kSlots];
  auto receive = [&](long k, const SampleResiduals<D>& res) {
    for (int i = 0; i < kResidualsPerSample; ++i) {
      r[i] = res[i].a;
      std::memcpy(dr + i * D::kSlots, res[i].v, sizeof res[i].v);
    }
    sink(k, r, dr, D::kSlots);
  };
  return run_case_models_in_double<D>(s, sp, xd, scale, receive);
}

using Kernel = CaseCost (*)(const RunSpec&, const SearchSpace&, const SeededPoint&, double,
                            const DerivativeSink&);

/// The kernel of N derivative slots for instruction set I: vdual_run compiled for I with
/// everything below it inlined (flatten). The SSE2 kernels need no target; the one of 4 slots
/// is an ordinary instantiation (measured: faster so than flattened, 9.1 against 17 ms for a
/// 300-s run's gradient), the one of 12 is flattened (38 against 45 ms). A template, so that
/// the instruction set appears in its name: tests/isa_confinement.sh allows AVX only in
/// functions of LaneIsa 1 and 2.
template <int N, LaneIsa I>
CaseCost vdual_kernel(const RunSpec& s, const SearchSpace& sp, const SeededPoint& x, double scale,
                      const DerivativeSink& sink);
#define AUVDX_VDUAL_KERNEL(N, ISA, ATTRIBUTES)                                      \
  template <>                                                                       \
  ATTRIBUTES CaseCost vdual_kernel<N, ISA>(const RunSpec& s, const SearchSpace& sp, \
                                           const SeededPoint& x, double scale,      \
                                           const DerivativeSink& sink) {            \
    return vdual_run<N, ISA>(s, sp, x, scale, sink);                                \
  }
AUVDX_VDUAL_KERNEL(4, LaneIsa::kSse2, )
AUVDX_VDUAL_KERNEL(12, LaneIsa::kSse2, AUVDX_FLATTEN)
AUVDX_VDUAL_KERNEL(4, LaneIsa::kAvx2, AUVDX_TARGET_AVX2 AUVDX_FLATTEN)
AUVDX_VDUAL_KERNEL(12, LaneIsa::kAvx2, AUVDX_TARGET_AVX2 AUVDX_FLATTEN)
AUVDX_VDUAL_KERNEL(16, LaneIsa::kAvx512, AUVDX_TARGET_AVX512 AUVDX_FLATTEN)
#undef AUVDX_VDUAL_KERNEL

/// The kernel for n free parameters on `isa` (not kBest), or nullptr beyond its largest size.
/// Sizes by measurement (300-s QV complex run, README): 4 and 12 derivatives in 2- or 4-double
/// registers; on an AVX-512 processor up to 12 derivatives run faster in 4-double registers
/// (three ymm) than in two zmm (16 slots: a third more memory per number and no faster
/// arithmetic), so its own kernel, 16 slots, takes 13 … 16 parameters only.
Kernel kernel_for(std::size_t n, BatchIsa isa) {
  if (isa == BatchIsa::kAvx512 && n > 12 && n <= 16) return vdual_kernel<16, LaneIsa::kAvx512>;
  if (isa == BatchIsa::kAvx512 || isa == BatchIsa::kAvx2) {
    if (n <= 4) return vdual_kernel<4, LaneIsa::kAvx2>;
    if (n <= 12) return vdual_kernel<12, LaneIsa::kAvx2>;
    return nullptr;
  }
  if (n <= 4) return vdual_kernel<4, LaneIsa::kSse2>;
  if (n <= 12) return vdual_kernel<12, LaneIsa::kSse2>;
  return nullptr;
}

BatchIsa resolved(BatchIsa isa) {
  if (isa == BatchIsa::kBest) return best_batch_isa();
  const std::vector<BatchIsa> have = batch_isas();
  if (std::find(have.begin(), have.end(), isa) == have.end()) {
    throw std::invalid_argument(std::string("exact gradient: this processor has no ") +
                                to_string(isa));
  }
  return isa;
}

}  // namespace

bool vdual_covers(const SearchSpace& sp, BatchIsa isa) {
  return !binds_cg(sp.binding) && kernel_for(sp.free.size(), resolved(isa)) != nullptr;
}

CaseCost vdual_case(const RunSpec& s, const SearchSpace& sp, const SeededPoint& x, double scale,
                    BatchIsa isa, const DerivativeSink& sink) {
  const Kernel k = kernel_for(x.value.size(), resolved(isa));
  AUVDX_ASSERT(k != nullptr && !binds_cg(sp.binding), "vdual_case outside vdual_covers()");
  return k(s, sp, x, scale, sink);
}

}  // namespace auvdx::tuning::detail
