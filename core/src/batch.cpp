#include "auvdx/core/batch.hpp"

#include <algorithm>
#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "auvdx/lanes/lanes.hpp"
#include "auvdx/lanes/registers.hpp"
#include "input_tape.hpp"
#include "lane_batch.hpp"

namespace auvdx {

namespace {

// ---- structure of a run (what lanes of one batch share) ----

bool same_signal(const Signal& a, const Signal& b) {
  if (a.polynomial != b.polynomial || a.sinusoids.size() != b.sinusoids.size()) return false;
  for (std::size_t i = 0; i < a.sinusoids.size(); ++i) {
    const Sinusoid &x = a.sinusoids[i], &y = b.sinusoids[i];
    if (x.amplitude != y.amplitude || x.omega_rad_s != y.omega_rad_s ||
        x.phase_rad != y.phase_rad) {
      return false;
    }
  }
  return true;
}

bool same_bounds(const DivergenceBounds& a, const DivergenceBounds& b) {
  return a.max_position_error_m == b.max_position_error_m && a.max_speed_m_s == b.max_speed_m_s &&
         a.max_rate_rad_s == b.max_rate_rad_s && a.max_pitch_rad == b.max_pitch_rad &&
         a.max_command_ratio == b.max_command_ratio;
}

bool closed_loop(const RunSpec& r) {
  return r.controller().kind != ControllerKind::kOpenLoop;
}

using namespace batch_detail;

/// The scenario of a group with its disturbance unscaled: the time-only inputs its batches
/// share (each lane scales its disturbance itself).
Scenario unscaled(const Scenario& s) {
  Scenario u = s;
  u.disturbance.scale = 1.0;
  return u;
}

/// One batch: runs[0..live) are real, the rest pad the batch (copies of a real run); `tape`
/// holds the time-only inputs of the batch's group.
template <class Lanes>
void simulate_lanes(const std::array<const RunSpec*, kLanes>& runs, int live, InputTape& tape,
                    std::unique_ptr<SeriesBuffer>& buffer, RunResult* out) {
  const RunSpec& r0 = *runs[0];
  const Scenario& s = r0.scenario();
  const double h = s.time_step_s;
  const long n = s.sample_count() - 1;

  std::array<Model<double>, kLanes> plants;
  std::array<NominalModel<double>, kLanes> nominals;
  std::array<Gains<double>, kLanes> gains;
  std::array<SimState<double>, kLanes> starts;
  alignas(64) std::array<double, kLanes> scale;
  for (int j = 0; j < kLanes; ++j) {
    const ClosedLoop<double> c = make_closed_loop<double>(*runs[j]);
    plants[j] = c.plant;
    nominals[j] = c.nominal;
    gains[j] = c.gains;
    starts[j] = initial_state<double>(runs[j]->scenario());
    scale[j] = runs[j]->scenario().disturbance.scale;
  }
  const ClosedLoop<Lanes> cl{r0, pack<Model<Lanes>>(plants), pack<NominalModel<Lanes>>(nominals),
                             pack<Gains<Lanes>>(gains), actuator_settings(r0)};
  const SimState<Lanes> y0 = pack<SimState<Lanes>>(starts);
  const Lanes dist_scale = Lanes::load(scale.data());

  InputCursor exo(tape);
  IsaRhs<Lanes> isa_rhs{{cl, exo}};
  auto& rhs = isa_rhs.f;
  rhs.disturbance_scale = &dist_scale;
  Sample<Lanes> sample;
  SimState<Lanes> y = y0, k1;
  std::array<SimStatus, kLanes> status;
  std::array<MetricsSums, kLanes> sums;
  std::array<long, kLanes> samples{};
  LaneSums<Lanes> lane_sums;
  // Each run's five error series (for the settling times) and the shared sample times.
  const std::size_t capacity = static_cast<std::size_t>(n + 1);
  if (!buffer || buffer->capacity() < capacity) buffer = std::make_unique<SeriesBuffer>(capacity);
  std::vector<double> times;
  times.reserve(n + 1);
  mask_t<Lanes> active(false);
  {
    alignas(64) std::array<double, kLanes> on{};
    for (int j = 0; j < live; ++j) on[j] = 1.0;
    active = Lanes::load(on.data()) > Lanes(0.0);
  }
  std::array<bool, kLanes> is_active{};
  for (int j = 0; j < live; ++j) is_active[j] = true;
  int n_active = live;

  // Sample k of every active lane: its sums (lane-parallel) and its error series.
  auto observe = [&](long k) {
    lane_sums.add(sample, active, k);
    alignas(64) std::array<std::array<double, kLanes>, 5> e;
    for (int i = 0; i < 5; ++i) sample.error[i].store(e[i].data());
    for (int j = 0; j < live; ++j) {
      if (!is_active[j]) continue;
      for (int i = 0; i < 5; ++i) buffer->series(j, i)[samples[j]] = e[i][j];
      ++samples[j];
    }
    times.push_back(sample.t);
  };

  rhs.sample = &sample;
  isa_rhs(0.0, y, k1);
  observe(0);
  Sample<double> lane_sample;
  std::array<std::array<double, kLanes>, 16> ys, ks;
  std::array<std::array<double, kLanes>, 3> fh, tc;
  for (long i = 0; i < n && n_active > 0; ++i) {
    const double t = static_cast<double>(i) * h;
    const double t_next = static_cast<double>(i + 1) * h;
    rhs.sample = nullptr;
    y = bs3_step(isa_rhs, t, y, k1, h);
    rhs.sample = &sample;
    exo.set_base(t_next);
    isa_rhs(t_next, y, k1);
    const mask_t<Lanes> suspect =
        active & may_have_diverged(s.divergence, cl.actuators.limit, y, k1, sample);
    if (suspect.any()) {
      // The checks of simulate(), lane by lane, in the same order and with the same messages.
      store_state(y, ys);
      store_state(k1, ks);
      for (int c = 0; c < 3; ++c) {
        sample.f_hat[c].store(fh[c].data());
        sample.tau_cmd[c].store(tc[c].data());
      }
      bool any_ended = false;
      for (int j = 0; j < live; ++j) {
        if (!suspect.lane(j)) continue;
        SimStatus& st = status[j];
        for (int c = 0; c < 3; ++c) {
          lane_sample.f_hat[c] = fh[c][j];
          lane_sample.tau_cmd[c] = tc[c][j];
        }
        const SimState<double> yj = lane_state(ys, j);
        if (detail::check_divergence(s.divergence, yj, sample.p_d, st.reason) ||
            detail::controller_state_absurd(s.divergence.max_command_ratio, cl.actuators.limit,
                                            lane_sample, st.reason) ||
            !detail::all_finite(lane_state(ks, j))) {
          if (st.reason.empty()) st.reason = "non-finite state derivative";
          st.diverged = true;
          st.diverged_at_s = t_next;
          st.steps = i;
          st.end_time_s = t;
          sums[j] = lane_sums.lane(j, samples[j]);
          is_active[j] = false;
          --n_active;
          any_ended = true;
        }
      }
      if (any_ended) {
        // A lane that ended restarts from its initial state at every step from now on (its
        // values are no longer used; this keeps them finite and cheap).
        alignas(64) std::array<double, kLanes> on{};
        for (int j = 0; j < live; ++j) on[j] = is_active[j] ? 1.0 : 0.0;
        active = Lanes::load(on.data()) > Lanes(0.0);
      }
    }
    observe(i + 1);
    if (n_active < live) {
      for (int c = 0; c < 16; ++c) {
        y[c] = select(active, y[c], y0[c]);
        k1[c] = select(active, k1[c], Lanes(0.0));
      }
    }
  }
  const SettlingRule rule;
  for (int j = 0; j < live; ++j) {
    if (is_active[j]) {
      status[j].steps = n;
      status[j].end_time_s = static_cast<double>(n) * h;
      sums[j] = lane_sums.lane(j, samples[j]);
    }
    out[j].status = std::move(status[j]);
    std::array<SeriesView, 5> v;
    for (int i = 0; i < 5; ++i) {
      v[i] = {buffer->series(j, i), static_cast<std::size_t>(samples[j])};
    }
    out[j].indices = finish_indices(sums[j], h, rule, v, times.data());
  }
}

/// A batch for one instruction set: simulate_lanes compiled for that set (everything but the
/// right-hand side, IsaRhs, inlined into it).
using BatchKernel = void (*)(const std::array<const RunSpec*, kLanes>&, int, InputTape&,
                             std::unique_ptr<SeriesBuffer>&, RunResult*);
#define AUVDX_BATCH_KERNEL(NAME, ISA, TARGET)                                              \
  TARGET AUVDX_FLATTEN void NAME(const std::array<const RunSpec*, kLanes>& runs, int live, \
                                 InputTape& tape, std::unique_ptr<SeriesBuffer>& buffer,   \
                                 RunResult* out) {                                         \
    simulate_lanes<LanesT<ISA>>(runs, live, tape, buffer, out);                            \
  }
AUVDX_BATCH_KERNEL(batch_sse2, LaneIsa::kSse2, )
AUVDX_BATCH_KERNEL(batch_avx2, LaneIsa::kAvx2, AUVDX_TARGET_AVX2)
AUVDX_BATCH_KERNEL(batch_avx512, LaneIsa::kAvx512, AUVDX_TARGET_AVX512)
#undef AUVDX_BATCH_KERNEL

BatchKernel kernel(BatchIsa isa) {
  switch (isa) {
    case BatchIsa::kAvx512:
      return batch_avx512;
    case BatchIsa::kAvx2:
      return batch_avx2;
    default:
      return batch_sse2;
  }
}

}  // namespace

int batch_lanes() {
  return kLanes;
}

BatchIsa best_batch_isa() {
  // libgcc's processor model: the instruction set and the operating system's support of its
  // registers (XSAVE state), so a set it reports can run.
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) {
    return BatchIsa::kAvx512;
  }
  if (__builtin_cpu_supports("avx2")) return BatchIsa::kAvx2;
  return BatchIsa::kSse2;
}

std::vector<BatchIsa> batch_isas() {
  std::vector<BatchIsa> v{BatchIsa::kSse2};
  const BatchIsa best = best_batch_isa();
  if (best == BatchIsa::kAvx2 || best == BatchIsa::kAvx512) v.push_back(BatchIsa::kAvx2);
  if (best == BatchIsa::kAvx512) v.push_back(BatchIsa::kAvx512);
  return v;
}

const char* to_string(BatchIsa isa) {
  return kBatchIsaNames.name(isa);
}

int batch_register_width(BatchIsa isa) {
  switch (isa == BatchIsa::kBest ? best_batch_isa() : isa) {
    case BatchIsa::kAvx512:
      return 8;
    case BatchIsa::kAvx2:
      return 4;
    default:
      return 2;
  }
}

bool batch_compatible(const RunSpec& a, const RunSpec& b) {
  const ControllerConfig &ca = a.controller(), &cb = b.controller();
  const Scenario &sa = a.scenario(), &sb = b.scenario();
  if (!closed_loop(a) || ca.kind != cb.kind || ca.anti_windup != cb.anti_windup) return false;
  if (a.vehicle().actuator_limits() != b.vehicle().actuator_limits() ||
      a.vehicle().limits_enforced() != b.vehicle().limits_enforced()) {
    return false;
  }
  if (sa.duration_s != sb.duration_s || sa.time_step_s != sb.time_step_s ||
      !same_bounds(sa.divergence, sb.divergence)) {
    return false;
  }
  for (int i = 0; i < 3; ++i) {
    if (!same_signal(sa.trajectory.axis[i], sb.trajectory.axis[i])) return false;
  }
  for (int i = 0; i < 5; ++i) {
    if (!same_signal(sa.disturbance.channel[i], sb.disturbance.channel[i])) return false;
  }
  return true;
}

std::vector<RunResult> run_batch(std::span<const RunSpec> runs, BatchIsa isa) {
  if (isa == BatchIsa::kBest) isa = best_batch_isa();
  const std::vector<BatchIsa> have = batch_isas();
  if (std::find(have.begin(), have.end(), isa) == have.end()) {
    throw std::invalid_argument(std::string("run_batch: this processor has no ") + to_string(isa));
  }
  const BatchKernel simulate = kernel(isa);
  std::vector<RunResult> out(runs.size());
  // Groups of runs with the same structure, in order of first appearance.
  std::vector<std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!closed_loop(runs[i])) {
      out[i] = run(runs[i]);
      continue;
    }
    auto g = std::find_if(groups.begin(), groups.end(), [&](const std::vector<std::size_t>& gr) {
      return batch_compatible(runs[gr.front()], runs[i]);
    });
    if (g == groups.end()) {
      groups.push_back({i});
    } else {
      g->push_back(i);
    }
  }
  std::array<RunResult, kLanes> lane_out;
  std::unique_ptr<SeriesBuffer> buffer;
  for (const auto& gr : groups) {
    const Scenario& sc = runs[gr.front()].scenario();
    InputTape tape(unscaled(sc), sc.sample_count());
    for (std::size_t b = 0; b < gr.size(); b += kLanes) {
      const int live = static_cast<int>(std::min<std::size_t>(kLanes, gr.size() - b));
      if (live == 1) {  // the same bits, without the padding
        out[gr[b]] = run(runs[gr[b]]);
        continue;
      }
      std::array<const RunSpec*, kLanes> lane_runs;
      for (int j = 0; j < kLanes; ++j) lane_runs[j] = &runs[gr[b + std::min(j, live - 1)]];
      simulate(lane_runs, live, tape, buffer, lane_out.data());
      for (int j = 0; j < live; ++j) out[gr[b + j]] = std::move(lane_out[j]);
    }
  }
  return out;
}

}  // namespace auvdx
