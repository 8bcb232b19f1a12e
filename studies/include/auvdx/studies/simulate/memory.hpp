#pragma once
/// \file memory.hpp
/// The memory a run needs, estimated before it starts, and the limit it must stay under: a
/// run that would exceed it is refused with the estimate and how to lower it (a shorter
/// duration, a larger step) or raise the limit.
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

}  // namespace auvdx::studies
