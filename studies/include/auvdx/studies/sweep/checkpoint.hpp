#pragma once
/// \file sweep/checkpoint.hpp
/// What makes a sweep resumable and safe to resume (the store itself: store.hpp).
///
/// Fingerprint (the `fingerprint` entry of DIR/store.sqlite's metadata). The RESOLVED inputs
/// of the sweep, not the flags that named them: per controller its kind, the value of every
/// gain, the nominal-model settings and anti-windup; the vehicle (every parameter, CG,
/// actuator limits and whether they are enforced); the scenario (trajectory, disturbance,
/// initial state, duration, step, divergence bounds, open-loop table); every axis with its
/// values; the threshold; the retune settings and the resolved search space. A resume whose
/// fingerprint differs is refused, naming each differing entry (e.g.
/// "fingerprint.controllers.cl.gains.k_x (was 0.2, now 0.3)").
///
/// Row record (the `record` column of the store's runs table, and the bytes an MPI worker
/// sends for a row). A JSON object with the row, its result and "checksum": the FNV-1a
/// 64-bit hash (fnv1a64 of store.hpp, 16 hex digits) of the canonical JSON of the record
/// without the checksum (nlohmann::json::dump(), keys sorted, no spaces); the store binds the
/// record to its point and study with a checksum of its own. SQLite keeps committed transactions
/// whole, so torn writes cannot happen; the checksum catches a record edited by hand (sqlite3
/// UPDATE): such a record is dropped and its row computed again. (The names keep the word
/// "checkpoint" of earlier versions, whose DIR/checkpoint.jsonl held these records one per
/// line; auvdx no longer reads or writes that file.)
#include <cstdint>
#include <string>

#include "auvdx/studies/store.hpp"
#include "auvdx/studies/sweep.hpp"

namespace auvdx::studies {

/// One row record: the row and its result.
struct CheckpointRecord {
  std::size_t row = 0;
  RowResult result;
};

/// The row record (one line of JSON, no newline) with its checksum, as the store's `record`
/// column holds it.
std::string format_checkpoint_record(std::size_t row, const RowResult& r);

/// Parses one row record (a `record` column value). `n_indices` is the number of indices a
/// run that is not infeasible carries (kIndexCount). Throws InputError
/// ("store record", key, problem) on anything that is not a record this version wrote:
/// not JSON, a missing or ill-typed field, a wrong number of indices, a checksum mismatch.
/// Never crashes or hangs on any input (it reads through RecordReader).
CheckpointRecord parse_checkpoint_record(const std::string& line, std::size_t n_indices);

}  // namespace auvdx::studies
