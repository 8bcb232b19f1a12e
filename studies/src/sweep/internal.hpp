#pragma once
// Functions shared by the sweep's source files (not part of the public API).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "auvdx/studies/output_set.hpp"
#include "auvdx/studies/sweep.hpp"

namespace auvdx::studies::sweep_detail {

/// The per-controller envelopes of complete results (rows in grid order).
std::vector<Envelope> sweep_envelopes(const SweepConfig& cfg, const std::vector<RunOutcome>& rows);

/// The fingerprint of the resolved inputs (sweep_fingerprint_json, sweep.hpp).
nlohmann::json fingerprint(const SweepConfig& cfg, const SweepInputs& in);

/// The envelope intervals along x_g of every controller and grid line, their ends bisected
/// (EnvelopeInterval, sweep.hpp): rounds of midpoint runs through the runner without a store.
/// Collective under MPI. A stop leaves the brackets reached (their widths say so).
std::vector<EnvelopeInterval> envelope_intervals(const SweepConfig& cfg, const SweepInputs& in,
                                                 const std::vector<Envelope>& env,
                                                 const ExecutionOptions& exec);
/// The nominal CG's margin per controller; empty unless only x_g and z_g vary (and x_g does).
std::vector<NominalMargin> nominal_margins(const SweepConfig& cfg, const SweepInputs& in,
                                           const std::vector<EnvelopeInterval>& intervals);
/// SweepResult::warnings of complete rows.
std::vector<std::string> sweep_warnings(const SweepConfig& cfg, const SweepInputs& in,
                                        const std::vector<RunOutcome>& rows);
/// envelope-intervals.csv of complete results.
std::string intervals_csv(const SweepConfig& cfg, const std::vector<EnvelopeInterval>& iv);

/// summary.json of complete results.
nlohmann::json sweep_summary(const SweepConfig& cfg, const SweepInputs& in, const SweepResult& r);

/// envelope-<controller>.csv of one envelope.
std::string envelope_csv(const SweepConfig& cfg, const Envelope& e);

/// Stages sweep.csv, summary.json, envelope-*.csv and envelope-intervals.csv of complete
/// results into `set` (the caller commits).
void stage_sweep_outputs(OutputSet& set, const SweepConfig& cfg, const SweepInputs& in,
                         const SweepResult& r);

/// The JSON text of a value, invalid UTF-8 replaced (never throws on a name or path).
std::string safe_dump(const nlohmann::json& j, int indent = -1);

}  // namespace auvdx::studies::sweep_detail
