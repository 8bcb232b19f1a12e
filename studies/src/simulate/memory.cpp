// Memory estimates of runs and the limit they must stay under.
#include "auvdx/studies/simulate/memory.hpp"

#include <unistd.h>

#include <cmath>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/simulate.hpp"
#include "auvdx/studies/output.hpp"

namespace auvdx::studies {

MemoryEstimate estimate_run_memory(const RunSpec& r, bool keep_timeseries) {
  MemoryEstimate e;
  e.samples = r.scenario().sample_count();
  const auto n = static_cast<std::size_t>(e.samples);
  e.timeseries_bytes = keep_timeseries ? n * sizeof(Sample<double>) : 0;
  e.metrics_bytes = n * 6 * sizeof(double);
  return e;
}

std::size_t physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES);
  const long page = ::sysconf(_SC_PAGESIZE);
  if (pages <= 0 || page <= 0) return 0;
  return static_cast<std::size_t>(pages) * static_cast<std::size_t>(page);
}

std::size_t default_memory_limit_bytes() {
  const std::size_t phys = physical_memory_bytes();
  return phys > 0 ? phys / 4 : std::size_t{4} << 30;
}

std::size_t memory_limit_bytes(const std::optional<double>& max_mb, const std::string& flag) {
  if (!max_mb) return default_memory_limit_bytes();
  if (!std::isfinite(*max_mb) || !(*max_mb > 0) || *max_mb > 1e12) {
    throw InputError(flag, "max-memory-mb",
                     "value " + fmt_value(*max_mb) +
                         " is not a memory size; allowed: a finite "
                         "number of MiB in (0, 1e12]");
  }
  return static_cast<std::size_t>(*max_mb * 1048576.0);
}

void check_memory(std::size_t need, long samples, std::size_t limit, const std::string& flag) {
  if (need <= limit) return;
  const auto mib = [](std::size_t b) { return fmt_num(static_cast<double>(b) / 1048576.0); };
  throw InputError(flag, "max-memory-mb",
                   "the run needs about " + mib(need) + " MiB (" + std::to_string(samples) +
                       " samples × " + std::to_string(sizeof(Sample<double>)) +
                       " bytes of time series plus 48 bytes of metrics each), above the limit "
                       "of " +
                       mib(limit) +
                       " MiB (default: a quarter of physical memory); allowed: lower it with a "
                       "shorter --duration or a larger --dt, or raise the limit with " +
                       flag);
}

}  // namespace auvdx::studies
