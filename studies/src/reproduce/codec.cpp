// A reproduce run's result as one store record (RecordWriter / RecordReader, store.hpp): the
// store's records and the text MPI ranks send are the same, and decode(encode(r)) is r bit
// for bit, the time series included.
//
// Why the series are RecordWriter::doubles (base64 bit patterns) and not numbers(): a run of
// the bundled cases has 6001 samples of 45 numbers, 2.9 MB as bit patterns. As JSON numbers
// the store grew from 25 MB to 45 MB, a record was beyond any sensible bound, and writing
// and reading took 3 and 2.3 times as long as with bit patterns, which already take longer
// than the run (storing 22 MB of series costs more than the ten runs; the figures, rendered
// by gnuplot, still take most of the command's time). The old binary codec would have been a
// second codec for untrusted store data, outside the checksummed, bounded reader; storing
// only the columns the figures draw would decode a run that is not the run.
#include <algorithm>
#include <cmath>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/reproduce.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

namespace {

constexpr const char* kSource = "store record";

/// Every number of a sample, by key and width, in one order for the writer and the reader.
template <class S, class F>
void for_each_field(S& s, F&& f) {
  f("t", &s.t, 1);
  f("eta", s.eta.data(), 5);
  f("nu", s.nu.data(), 5);
  f("zeta", s.zeta.data(), 5);
  f("error", s.error.data(), 5);
  f("mu", s.mu.data(), 3);
  f("tau_cmd", s.tau_cmd.data(), 3);
  f("tau", s.tau.data(), 3);
  f("S", s.S.data(), 3);
  f("f_hat", s.f_hat.data(), 3);
  f("int_e", s.int_e.data(), 3);
  f("kinetic_energy", &s.kinetic_energy, 1);
  f("p_d", s.p_d.data(), 3);
  f("theta_d", &s.theta_d, 1);
  f("psi_d", &s.psi_d, 1);
}

/// Every number of the indices but the settling times (which may be absent), likewise.
template <class X, class F>
void for_each_index(X& x, F&& f) {
  f("miae", x.miae.data(), 5);
  f("mean", x.mean.data(), 5);
  f("std", x.std.data(), 5);
  f("peak", x.peak.data(), 5);
  f("miac", x.miac.data(), 3);
  f("saturated_s", x.saturated_s.data(), 3);
  f("rms_e_L", &x.rms_e_L, 1);
  f("rms_e_A", &x.rms_e_A, 1);
  f("mean_K", &x.mean_K, 1);
}

/// "0"/"1" per flag.
std::string flags_text(const std::vector<bool>& f) {
  std::string s;
  for (bool b : f) s += b ? '1' : '0';
  return s;
}

std::vector<bool> flags_of(const RecordReader& j, const char* key, std::size_t count) {
  const std::string s = j.text(key);
  if (s.size() != count || s.find_first_not_of("01") != std::string::npos)
    throw InputError(kSource, key,
                     std::to_string(s.size()) + " characters; allowed: " + std::to_string(count) +
                         " flags, each 0 or 1");
  std::vector<bool> f;
  for (char c : s) f.push_back(c == '1');
  return f;
}

}  // namespace

std::string encode_run_result(const RunResult& r) {
  RecordWriter w;
  const Indices& x = r.indices;
  std::vector<bool> settles;
  std::vector<double> settling;
  for (const std::optional<double>& s : x.settling_s) {
    settles.push_back(s.has_value());
    settling.push_back(s.value_or(0.0));
  }
  w.text("diverged", flags_text({r.status.diverged}))
      .number("diverged_at_s", r.status.diverged_at_s)
      .text("reason", r.status.reason)
      .integer("steps", r.status.steps)
      .number("end_time_s", r.status.end_time_s)
      .text("settles", flags_text(settles))
      .numbers("settling_s", settling)
      .integer("samples", x.samples)
      .integer("series", static_cast<long long>(r.timeseries.size()));
  for_each_index(x, [&](const char* key, const double* p, int width) {
    w.numbers(key, std::vector<double>(p, p + width));
  });
  std::vector<std::pair<const char*, std::vector<double>>> columns;
  Sample<double> probe{};
  for_each_field(probe, [&](const char* key, double*, int) { columns.push_back({key, {}}); });
  std::vector<bool> saturated;
  for (const Sample<double>& s : r.timeseries) {
    auto column = columns.begin();
    for_each_field(s, [&](const char*, const double* p, int width) {
      column->second.insert(column->second.end(), p, p + width);
      ++column;
    });
    saturated.insert(saturated.end(), s.saturated.begin(), s.saturated.end());
  }
  for (const auto& [key, values] : columns) w.doubles(key, values);
  w.text("saturated", flags_text(saturated));
  return w.str();
}

RunResult decode_run_result(const std::string& text, std::size_t max_bytes) {
  const RecordReader j(text, max_bytes);
  RunResult r;
  r.status.diverged = flags_of(j, "diverged", 1)[0];
  r.status.diverged_at_s = j.number("diverged_at_s");
  r.status.reason = j.text("reason");
  r.status.steps = static_cast<long>(j.integer("steps"));
  r.status.end_time_s = j.number("end_time_s");
  Indices& x = r.indices;
  for_each_index(x, [&](const char* key, double* p, int width) {
    const std::vector<double> v = j.numbers(key, static_cast<std::size_t>(width));
    std::copy(v.begin(), v.end(), p);
  });
  const std::vector<bool> settles = flags_of(j, "settles", 5);
  const std::vector<double> settling = j.numbers("settling_s", 5);
  for (std::size_t i = 0; i < 5; ++i)
    if (settles[i]) x.settling_s[i] = settling[i];
  x.samples = static_cast<long>(j.integer("samples"));
  const long long n = j.integer("series");
  // Each sample takes more than one byte of the record: a count beyond its size is refused
  // before anything is allocated.
  if (n < 0 || static_cast<unsigned long long>(n) > text.size())
    throw InputError(kSource, "series",
                     std::to_string(n) + " samples; allowed: at most one per byte of the record");
  const auto count = static_cast<std::size_t>(n);
  r.timeseries.resize(count);
  std::vector<std::vector<double>> columns;
  Sample<double> probe{};
  for_each_field(probe, [&](const char* key, double*, int width) {
    columns.push_back(j.doubles(key, count * static_cast<std::size_t>(width)));
  });
  for (std::size_t k = 0; k < count; ++k) {
    auto column = columns.begin();
    for_each_field(r.timeseries[k], [&](const char*, double* p, int width) {
      std::copy_n(column->begin() + static_cast<std::ptrdiff_t>(k * width), width, p);
      ++column;
    });
  }
  const std::vector<bool> saturated = flags_of(j, "saturated", 3 * count);
  for (std::size_t k = 0; k < count; ++k)
    for (std::size_t i = 0; i < 3; ++i) r.timeseries[k].saturated[i] = saturated[3 * k + i];
  return r;
}

std::size_t run_record_bytes(const RunSpec& spec) {
  // A sample holds 45 numbers (11 bytes each in base64, RecordWriter::doubles) and 3 flags;
  // the indices, the reason and the keys fit in the fixed part.
  constexpr std::size_t kFixed = 1 << 16, kPerSample = 45 * 11 + 3;
  return kFixed +
         kPerSample * static_cast<std::size_t>(std::max(0L, spec.scenario().sample_count()));
}

}  // namespace auvdx::studies
