// Fuzz target: a study's record as the results store's `record` column holds it, read the
// way every decoder reads it (auvdx::studies::RecordReader, store.hpp): every accessor with
// the counts the decoders ask for (the CG-grid points: s, t, r and v of three values per
// index; the local derivatives: arrays of d and d·ni values) and the result record of every
// other study (decode_outcome) and of reproduce's runs (decode_run_result, time series as
// RecordWriter::doubles). The first input byte picks d and the number of indices; the
// rest is the record. Only InputError may leave a reader, and what a reader accepts has the
// sizes it asked for.
#include <cstdint>
#include <string>
#include <vector>

#include "auvdx/core/metrics.hpp"
#include "auvdx/studies/reproduce.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/studies/study.hpp"
#include "fuzz_support.hpp"

namespace {

namespace st = auvdx::studies;

void expect_size(const std::vector<double>& v, std::size_t n, const char* what) {
  if (v.size() != n) auvdx::fuzz::finding(std::string(what) + ": accepted with another size");
}

// Every accessor on every key a decoder reads, with the counts the decoders ask for.
void read_as_decoders_do(const std::string& record, std::size_t d, std::size_t ni) {
  const st::RecordReader j(record);
  (void)j.text("s");
  (void)j.number("t");
  (void)j.text("r");
  if (j.has("f")) {
    expect_size(j.numbers("f", d), d, "f");
    const std::vector<double> f = j.numbers("f", {0, d});
    if (f.size() != 0 && f.size() != d) auvdx::fuzz::finding("f: accepted with another size");
  }
  expect_size(j.numbers("v", ni), ni, "v");
  expect_size(j.numbers("v", 3 * ni), 3 * ni, "v (grid)");
  expect_size(j.doubles("w", ni), ni, "w");
  (void)j.integer("row");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::size_t d = data[0] & 7u, ni = (data[0] >> 3) & 7u;
  const std::string record = auvdx::fuzz::text(data + 1, size - 1);
  static const std::size_t n_indices = auvdx::Indices::names().size();
  auvdx::fuzz::run(data, size, [&](const std::string&) { read_as_decoders_do(record, d, ni); });
  auvdx::fuzz::run(data, size, [&](const std::string&) {
    const st::RunOutcome r = st::decode_outcome(record);
    if (r.status != st::RunStatus::kInfeasible) expect_size(r.indices, n_indices, "indices");
  });
  auvdx::fuzz::run(data, size, [&](const std::string&) {
    const auvdx::RunResult r = st::decode_run_result(record, st::RecordReader::kMaxBytes);
    if (r.timeseries.size() > record.size()) auvdx::fuzz::finding("series: more than the record");
  });
  return 0;
}
