// The study shape (study.hpp): the one result record and its codec, the point evaluator shared
// by every study of closed-loop runs, and the runner's engine options and progress.
#include "auvdx/studies/study.hpp"

#include <algorithm>

#include "auvdx/core/batch.hpp"
#include "auvdx/core/gains.hpp"
#include "auvdx/core/metrics.hpp"

namespace auvdx::studies {

RunStatus parse_run_status(const std::string& s, const std::string& file) {
  return kRunStatusNames.parse(s, file, "status");
}

RunOutcome outcome_of(const RunResult& r) {
  RunOutcome o;
  o.status = r.status.diverged ? RunStatus::kDiverged : RunStatus::kOk;
  o.diverged_at_s = r.status.diverged ? r.status.diverged_at_s : 0.0;
  o.reason = r.status.diverged ? r.status.reason : "";
  const auto values = r.indices.values();
  o.indices.assign(values.begin(), values.end());
  return o;
}

bool meets(const RunOutcome& r, const Requirements& req) {
  return r.status == RunStatus::kOk && req.hold(r.indices);
}

bool fails(const RunOutcome& r, const Requirements& req) {
  return r.status == RunStatus::kDiverged || (r.status == RunStatus::kOk && !req.hold(r.indices));
}

std::vector<IndexId> saturated_over_half(const RunOutcome& r, double duration_s) {
  std::vector<IndexId> out;
  if (r.status != RunStatus::kOk) return out;
  for (const IndexId id : {IndexId::kSaturatedU, IndexId::kSaturatedQ, IndexId::kSaturatedR}) {
    const std::size_t p = index_position(id);
    if (p < r.indices.size() && r.indices[p] > 0.5 * duration_s) out.push_back(id);
  }
  return out;
}

std::string saturation_warning(const RunOutcome& r, double duration_s, bool limits_enforced) {
  std::string out;
  for (const IndexId id : saturated_over_half(r, duration_s)) {
    // "saturated τ_q" is the index's label; the input is its last word.
    const std::string label = index_info(id).label;
    (out += out.empty() ? "" : ", ") +=
        label.substr(label.rfind(' ') + 1) + " beyond its limit for " +
        fmt_value(r.indices[index_position(id)]) + " of " + fmt_value(duration_s) + " s";
  }
  if (out.empty()) return out;
  return out + " (more than half the run): the indices are those of " +
         (limits_enforced ? "an actuator held at its limit" : "commands no actuator could follow");
}

RunOutcome infeasible_outcome(const InputError& e) {
  RunOutcome o;
  o.status = RunStatus::kInfeasible;
  o.reason = e.key() + ": " + e.problem();
  return o;
}

std::string encode_outcome(const RunOutcome& r) {
  RecordWriter w;
  w.text("status", to_string(r.status))
      .number("diverged_at_s", r.diverged_at_s)
      .text("reason", r.reason)
      .numbers("indices", r.indices);
  if (r.retune) {
    w.numbers("tuned_gains", r.retune->gains)
        .number("tune_start_cost", r.retune->start_cost)
        .number("tune_final_cost", r.retune->final_cost)
        .integer("tune_evaluations", r.retune->evaluations)
        .text("tune_termination", r.retune->termination);
  }
  return w.str();
}

RunOutcome decode_outcome(const std::string& text) {
  const RecordReader j(text);
  RunOutcome r;
  r.status = parse_run_status(j.text("status"), "store record");
  r.diverged_at_s = j.number("diverged_at_s");
  r.reason = j.text("reason");
  r.indices = j.numbers("indices", r.status == RunStatus::kInfeasible ? 0 : kIndexCount);
  if (j.has("tuned_gains")) {
    RetuneOutcome t;
    t.gains = j.numbers("tuned_gains", kGainInfo.size());
    t.start_cost = j.number("tune_start_cost");
    t.final_cost = j.number("tune_final_cost");
    t.evaluations = static_cast<long>(j.integer("tune_evaluations"));
    t.termination = j.text("tune_termination");
    r.retune = std::move(t);
  }
  return r;
}

Study<RunOutcome> point_study(std::size_t size, PointSetup setup) {
  Study<RunOutcome> st;
  st.size = size;
  st.evaluate = [setup](std::size_t p) {
    std::optional<RunSpec> s;
    try {
      s = setup(p);
    } catch (const InputError& e) {
      return infeasible_outcome(e);
    }
    return outcome_of(run(*s, false));
  };
  // The feasible points of a batch advance together (run_batch: each result is bit for bit its
  // run(), so batching changes no number).
  st.evaluate_batch = [setup](std::span<const std::size_t> points, std::span<RunOutcome> out) {
    std::vector<RunSpec> specs;
    std::vector<std::size_t> slot;
    for (std::size_t k = 0; k < points.size(); ++k) {
      try {
        specs.push_back(setup(points[k]));
        slot.push_back(k);
      } catch (const InputError& e) {
        out[k] = infeasible_outcome(e);
      }
    }
    const std::vector<RunResult> rr = run_batch(specs);
    for (std::size_t j = 0; j < slot.size(); ++j) out[slot[j]] = outcome_of(rr[j]);
  };
  st.encode = encode_outcome;
  st.decode = decode_outcome;
  return st;
}

namespace study_detail {

EngineOptions engine_options(const ExecutionOptions& opt, std::size_t plan_batch) {
  EngineOptions eo;
  eo.jobs = opt.jobs;
  eo.stop = opt.stop;
  eo.max_points = opt.max_points;
  eo.backend = opt.backend;
  eo.batch = opt.max_points >= 0 ? 1
             : opt.batch > 0     ? opt.batch
                                 : std::max<std::size_t>(plan_batch, 1);
  return eo;
}

}  // namespace study_detail

}  // namespace auvdx::studies
