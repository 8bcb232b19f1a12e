// Fuzz target: the scenario file loader (auvdx::parse_scenario, file references resolved
// against the bundled data/scenarios/), then the run it describes (auvdx::make_run loads the
// referenced vehicle and gains files and applies the CG override and limits).
#include "auvdx/core/loader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    const auvdx::ScenarioFile f =
        auvdx::parse_scenario(t, "fuzz-scenario.yaml", AUVDX_DATA_DIR "/scenarios");
    if (!auvdx::valid_utf8(f.scenario.name) || !auvdx::valid_utf8(f.scenario.description) ||
        !auvdx::valid_utf8(f.vehicle_file) || !auvdx::valid_utf8(f.gains_file)) {
      auvdx::fuzz::finding("accepted a string that is not UTF-8");
    }
    if (f.vehicle_file.empty() || f.gains_file.empty()) return;
    const auvdx::RunSpec run = auvdx::make_run(f);
    (void)run;
  });
}
