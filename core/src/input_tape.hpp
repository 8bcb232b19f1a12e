#pragma once
/// \file input_tape.hpp
/// The time-only inputs shared by the batches of one run_batch call (private to batch.cpp).
///
/// Every batch of a group (runs with the same trajectory, disturbance signals, step and
/// horizon: batch_compatible) visits the same stage times in the same order, so the reference,
/// the unscaled disturbance and the desired motion at each of them are the same for all its
/// batches. `InputTape` computes them once, in the order a batch would (the same Exogenous
/// calls, so the same bits), the first time a batch reaches a step; the batches after it read
/// them back through their own `InputCursor`. The tape keeps at most kMaxBytes of inputs; a
/// batch that goes beyond continues from a copy of the tape's evaluator as it stood at the
/// tape's last step, the state its own evaluator would have had there.
#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/exogenous.hpp"

namespace auvdx::batch_detail {

class InputTape {
 public:
  /// Largest size of one tape: 32 MiB, about 36 000 steps (30 minutes at Δt = 0.05 s).
  static constexpr long kMaxBytes = 32L << 20;

  /// `unscaled`: the group's scenario with disturbance scale 1 (each lane scales its own);
  /// `steps`: the grid points a run visits (sample_count).
  InputTape(const Scenario& unscaled, long steps)
      : gen_(unscaled, unscaled.time_step_s),
        h_(unscaled.time_step_s),
        capacity_(std::clamp(kMaxBytes / kBytesPerStep, 1L, std::max(steps, 1L))) {
    // Reserved whole: one allocation, no copies while the first batch extends it.
    inputs_.reserve(static_cast<std::size_t>(3 * capacity_));
    attitude_.reserve(static_cast<std::size_t>(capacity_));
  }

  double time_step() const { return h_; }
  /// Steps the tape holds (steps 0 … capacity() − 1).
  long capacity() const { return capacity_; }
  /// The inputs at stage `stage` of step `step` (< capacity()).
  const TimeInputs& at(long step, int stage) {
    while (generated_ <= step) extend();
    return inputs_[static_cast<std::size_t>(3 * step + stage)];
  }
  /// The desired attitude at the start of step `step` (< capacity()).
  const AttitudeReference& attitude(long step) {
    at(step, 0);
    return attitude_[static_cast<std::size_t>(step)];
  }
  /// The evaluator after the tape's last step, for a batch that goes beyond it.
  const Exogenous& evaluator_at_end() {
    at(capacity_ - 1, 0);
    return gen_;
  }

 private:
  static constexpr long kBytesPerStep = 3 * sizeof(TimeInputs) + sizeof(AttitudeReference);

  /// The next step: its base set as the batch loop sets it (t_k = k·Δt), its three stages.
  void extend() {
    AUVDX_ASSERT(generated_ < capacity_, "input tape read beyond its capacity");
    if (generated_ > 0) gen_.set_base(static_cast<double>(generated_) * h_);
    for (int s = 0; s < 3; ++s) inputs_.push_back(gen_.inputs(s));
    attitude_.push_back(gen_.attitude(inputs_[static_cast<std::size_t>(3 * generated_)]));
    ++generated_;
  }

  Exogenous gen_;
  double h_;
  long capacity_;
  long generated_ = 0;
  std::vector<TimeInputs> inputs_;
  std::vector<AttitudeReference> attitude_;
};

/// One batch's view of a tape, with Exogenous's interface for detail::Rhs (simulate.hpp).
class InputCursor {
 public:
  explicit InputCursor(InputTape& tape) : tape_(tape), h_(tape.time_step()) {}

  void set_base(double t_k) {
    base_ = t_k;
    step_ = std::lround(t_k / h_);
    AUVDX_ASSERT(std::abs(t_k - static_cast<double>(step_) * h_) <= 1e-9 * h_,
                 "a batch's steps start on the time grid");
    if (step_ >= tape_.capacity()) {
      if (!own_) own_.emplace(tape_.evaluator_at_end());
      own_->set_base(t_k);
    }
  }
  int stage_of(double t) const { return Exogenous::stage_in_step(t, base_, h_); }
  const TimeInputs& inputs(int stage) {
    return step_ < tape_.capacity() ? tape_.at(step_, stage) : own_->inputs(stage);
  }
  AttitudeReference attitude(const TimeInputs& in) const {
    return step_ < tape_.capacity() ? tape_.attitude(step_) : own_->attitude(in);
  }

 private:
  InputTape& tape_;
  double h_;
  double base_ = 0.0;
  long step_ = 0;
  std::optional<Exogenous> own_;
};

}  // namespace auvdx::batch_detail
