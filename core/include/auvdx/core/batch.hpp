#pragma once
/// \file batch.hpp
/// Many runs at once: closed loops that share their control flow advance in lockstep, one per
/// lane of a lane-parallel scalar (xsimd registers; core/src/lanes.hpp), through the same
/// templated core as a single run (controller.hpp, simulate.hpp, integrator.hpp).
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
/// Each lane has its own status: a lane that diverges stops counting (its indices are those of
/// the samples before divergence, its status says when and why), the others go on. A lane
/// computes exactly what `run()` computes for its run, bit for bit: the lanes' arithmetic is
/// the same IEEE operations in the same order, sin, cos and tanh are libm's per lane, and no
/// operation mixes lanes. So a run's result does not depend on the batch it is in, nor on the
/// thread or process count.
#include <span>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/core/run.hpp"

namespace auvdx {

/// Runs advanced together by one batched simulation (8, in every build).
int batch_lanes();

/// Doubles per SIMD register in this build: 2 (SSE2, the default, any x86-64), 4 (built with
/// -DAUVDX_SIMD=avx2) or 8 (-DAUVDX_SIMD=avx512).
int batch_register_width();

/// Whether two runs have the same structure and can share a batch (see the file comment).
bool batch_compatible(const RunSpec& a, const RunSpec& b);

/// Where a batch's sin, cos and tanh come from.
///  - kExact: libm's, lane by lane. Every lane is bit for bit the run() of its spec.
///  - kVector: xsimd's vectorised functions (Cephes-style polynomials, within a few ulps of
///    libm). A lane still depends only on its own inputs (the same numbers in any batch, for
///    any thread count), but it differs from run() in the last bits, which the closed loop
///    carries on: on 300-s QV complex runs off the limits the indices differ by ≈ 2e-14
///    relative (test_batch asserts < 1e-12). Runs that saturate can differ more (a command at
///    the limit switches one step earlier or later).
enum class BatchMath { kExact, kVector };

/// The results of `runs`, in order: for each run its status and indices (no time series);
/// with BatchMath::kExact exactly run(spec)'s.
std::vector<RunResult> run_batch(std::span<const RunSpec> runs, BatchMath math = BatchMath::kExact);

}  // namespace auvdx
