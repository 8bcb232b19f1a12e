// Fuzz target: the sweep.csv reader of `auvdx report` (auvdx::studies::parse_sweep_csv). An
// accepted table has rows as wide as its header, unique column names, and point,
// controller and status columns.
#include <set>

#include "auvdx/studies/sweep_report.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    const auvdx::studies::SweepCsv csv = auvdx::studies::parse_sweep_csv(t, "fuzz-sweep.csv");
    const std::set<std::string> names(csv.columns.begin(), csv.columns.end());
    if (names.size() != csv.columns.size()) auvdx::fuzz::finding("accepted a repeated column");
    for (const auto& row : csv.rows) {
      if (row.size() != csv.columns.size()) auvdx::fuzz::finding("accepted a row of another width");
    }
    for (const char* c : {"point", "controller", "status"}) csv.column(c, "fuzz-sweep.csv");
  });
}
