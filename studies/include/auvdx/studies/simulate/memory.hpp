#pragma once
/// \file memory.hpp
/// The memory a run or a study needs, estimated before anything is created, and the limit it
/// must stay under: a run that would exceed it is refused with the estimate and how to lower
/// it (a shorter duration, a larger step) or raise the limit; a study (draws, trajectories,
/// design rows, bootstrap resamples, grid points) with the estimate and the largest value the
/// limit allows.
#include <cstddef>
#include <optional>
#include <string>

#include "auvdx/core/run.hpp"

namespace auvdx::studies {

struct MemoryEstimate {
  long samples = 0;                  ///< N + 1 samples t_k = kΔt
  std::size_t timeseries_bytes = 0;  ///< samples × sizeof(Sample<double>) (kept time series)
  std::size_t metrics_bytes = 0;     ///< samples × 6 × 8 (t and the five error series)
  std::size_t total() const { return timeseries_bytes + metrics_bytes; }
};

/// The estimate for one run of `r`; `keep_timeseries` adds the stored samples.
MemoryEstimate estimate_run_memory(const RunSpec& r, bool keep_timeseries);

/// Physical memory (sysconf), 0 when unknown.
std::size_t physical_memory_bytes();
/// The default limit: a quarter of physical memory (4 GiB when it is unknown).
std::size_t default_memory_limit_bytes();

/// The limit from a --max-memory-mb value (InputError(flag, …) unless finite and > 0), or
/// the default.
std::size_t memory_limit_bytes(const std::optional<double>& max_mb, const std::string& flag);

/// InputError(flag, "max-memory-mb", "the run needs about X MiB (N samples …), above the
/// limit of Y MiB …; lower it with a shorter --duration or a larger --dt, or raise the
/// limit with FLAG") when `need` > `limit`.
void check_memory(std::size_t need, long samples, std::size_t limit, const std::string& flag);

/// The size of a study as one flag sets it: `value` units (draws, trajectories, grid
/// points, …), each holding `records_per_unit` records of about `bytes_per_record` bytes.
struct StudySize {
  std::string flag;             ///< the flag that sets the size, e.g. "--samples"
  std::string key;              ///< its key in messages
  double value = 0;             ///< the size the flags ask for, in `unit`
  double min = 1;               ///< the smallest value the flag allows
  std::string unit;             ///< e.g. "draws", "grid points"
  double records_per_unit = 1;  ///< e.g. the number of controllers
  std::size_t bytes_per_record = 0;
  std::string record;  ///< what one record holds, e.g. "run result and CSV row"
  double bytes() const { return value * records_per_unit * static_cast<double>(bytes_per_record); }
};

/// InputError(size.flag, size.key, "V UNIT need about X MiB (V × R × B bytes: RECORD), above
/// the memory limit of Y MiB …; allowed: MIN to MAX UNIT under this limit, or raise it with
/// --max-memory-mb") when the estimate exceeds `limit`.
void check_study_size(const StudySize& size, std::size_t limit);

}  // namespace auvdx::studies
