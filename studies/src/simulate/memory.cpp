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

namespace {

std::string mib(double bytes) {
  return fmt_num(bytes / 1048576.0);
}

std::string limit_text(std::size_t limit) {
  return mib(static_cast<double>(limit)) + " MiB (default: a quarter of physical memory)";
}

std::string count_text(double n) {
  return n < 1e15 && n == std::floor(n) ? std::to_string(static_cast<long long>(n)) : fmt_num(n);
}

}  // namespace

void check_memory(std::size_t need, long samples, std::size_t limit, const std::string& flag) {
  if (need <= limit) return;
  throw InputError(flag, "max-memory-mb",
                   "the run needs about " + mib(static_cast<double>(need)) + " MiB (" +
                       std::to_string(samples) + " samples × " +
                       std::to_string(sizeof(Sample<double>)) +
                       " bytes of time series plus 48 bytes of metrics each), above the limit "
                       "of " +
                       limit_text(limit) +
                       "; allowed: lower it with a shorter --duration or a larger --dt, or raise "
                       "the limit with " +
                       flag);
}

void check_study_size(const StudySize& s, std::size_t limit) {
  const double per_unit = s.records_per_unit * static_cast<double>(s.bytes_per_record);
  if (s.bytes() <= static_cast<double>(limit)) return;
  const double most = std::floor(static_cast<double>(limit) / per_unit);
  const std::string allowed = most >= s.min
                                  ? count_text(s.min) + " to " + count_text(most) + " " + s.unit +
                                        " under this limit, or raise the limit with --max-memory-mb"
                                  : "raise the limit with --max-memory-mb";
  throw InputError(s.flag, s.key,
                   count_text(s.value) + " " + s.unit + " need about " + mib(s.bytes()) +
                       " MiB of memory (" + count_text(s.value) + " × " +
                       count_text(s.records_per_unit) + " × " + std::to_string(s.bytes_per_record) +
                       " bytes: " + s.record + "), above the limit of " + limit_text(limit) +
                       "; allowed: " + allowed);
}

}  // namespace auvdx::studies
