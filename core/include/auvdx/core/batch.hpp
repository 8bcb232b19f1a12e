#pragma once
/// \file batch.hpp
/// Many runs at once: closed loops that share their control flow advance in lockstep, one per
/// lane of a lane-parallel scalar (a GCC vector of 8 doubles; core/lanes, the build's internal
/// SIMD layer), through the same templated core as a single run (controller.hpp, simulate.hpp,
/// integrator.hpp).
///
/// What lanes may differ in (data): every vehicle coefficient except the actuator limits, the
/// CG, the gains, the nominal-model settings (W, sign, rule, seed, bound_W, cl_model), the
/// disturbance scale and the initial pose and velocity. What must be equal for two runs to
/// share a batch (structure): the controller kind (closed loop only; open-loop runs are run
/// alone), anti-windup, the actuator limits and whether they are enforced, the duration and
/// step, the trajectory, the disturbance signals and the divergence bounds. run_batch groups
/// its runs by structure; a group's last incomplete batch is padded (the pad lanes' results are
/// dropped) and a group of one is run alone.
///
/// The batches of one group in one call share their time-only inputs: the reference, the
/// disturbance signals and the desired motion at every stage time are computed once per call
/// (core/src/input_tape.hpp), so a call with several batches per group costs less per run than
/// one with a single batch; study_batch_size() says how many runs a study should hand over.
///
/// Each lane has its own status: a lane that diverges stops counting (its indices are those of
/// the samples before divergence, its status says when and why), the others go on.
///
/// Instruction sets: the batched simulation is compiled for SSE2 (2 doubles per register, any
/// x86-64), AVX2 (4) and AVX-512 (8) in every build, and run_batch picks at run time the widest
/// one the processor and the operating system support (BatchIsa::kBest), or the one asked for.
///
/// A lane computes exactly what `run()` computes for its run, bit for bit, on every instruction
/// set: the lanes' arithmetic is the same IEEE operations in the same order (nothing fused into
/// a multiply-add), sin, cos and tanh are libm's per lane, and no operation mixes lanes. So a
/// run's result does not depend on the batch it is in, nor on the thread or process count, nor
/// on the processor. (A vector math library would be faster, but its last bits differ from
/// libm's and from one instruction set to the next, so results would depend on the machine.)
#include <cstddef>
#include <span>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/core/run.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx {

/// Runs advanced together by one batched simulation (8, in every build).
int batch_lanes();

/// Batches of each structure a study hands to one run_batch call (4: the shared time-only
/// inputs then cost a quarter of a batch's own per run; more buys little and makes the unit of
/// work an interrupted study loses larger).
inline constexpr int kStudyBatchesPerCall = 4;
/// Points per run_batch call for a study whose consecutive points cycle through `structures`
/// run structures (e.g. its controllers or cases): kStudyBatchesPerCall full batches of each.
inline std::size_t study_batch_size(std::size_t structures) {
  return static_cast<std::size_t>(kStudyBatchesPerCall) * static_cast<std::size_t>(batch_lanes()) *
         structures;
}

/// The instruction set of a batch: kBest, the widest this processor has, or one of them.
enum class BatchIsa { kBest, kSse2, kAvx2, kAvx512 };
/// The one name table of BatchIsa: "best", "sse2", "avx2", "avx512".
inline constexpr EnumNames<BatchIsa, 4> kBatchIsaNames{{{{BatchIsa::kBest, "best"},
                                                         {BatchIsa::kSse2, "sse2"},
                                                         {BatchIsa::kAvx2, "avx2"},
                                                         {BatchIsa::kAvx512, "avx512"}}}};
const char* to_string(BatchIsa isa);
/// The widest instruction set this processor (and its operating system) runs batches with.
BatchIsa best_batch_isa();
/// Every instruction set run_batch can use here, narrowest first (always kSse2).
std::vector<BatchIsa> batch_isas();
/// Doubles per register of `isa` (kBest: of best_batch_isa()): 2, 4 or 8.
int batch_register_width(BatchIsa isa = BatchIsa::kBest);

/// Whether two runs have the same structure and can share a batch (see the file comment).
bool batch_compatible(const RunSpec& a, const RunSpec& b);

/// The results of `runs`, in order: for each run its status and indices (no time series),
/// exactly run(spec)'s. Throws std::invalid_argument when `isa` is an instruction set this
/// processor does not have (batch_isas()).
std::vector<RunResult> run_batch(std::span<const RunSpec> runs, BatchIsa isa = BatchIsa::kBest);

}  // namespace auvdx
