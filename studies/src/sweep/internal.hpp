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

/// summary.json of complete results.
nlohmann::json sweep_summary(const SweepConfig& cfg, const SweepInputs& in,
                             const std::vector<RunOutcome>& rows, const std::vector<Envelope>& env);

/// envelope-<controller>.csv of one envelope.
std::string envelope_csv(const SweepConfig& cfg, const Envelope& e);

/// Stages sweep.csv, summary.json and envelope-*.csv of complete results into `set` (the
/// caller commits).
void stage_sweep_outputs(OutputSet& set, const SweepConfig& cfg, const SweepInputs& in,
                         const std::vector<RunOutcome>& rows, const std::vector<Envelope>& env);

/// The JSON text of a value, invalid UTF-8 replaced (never throws on a name or path).
std::string safe_dump(const nlohmann::json& j, int indent = -1);

}  // namespace auvdx::studies::sweep_detail
