// Fuzz target: the paper's Table 2 loader of `auvdx reproduce`
// (auvdx::studies::parse_paper_table; scenario paths resolved against data/paper/).
#include "auvdx/studies/reproduce.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    const auvdx::studies::PaperTable table =
        auvdx::studies::parse_paper_table(t, "fuzz-table2.yaml", AUVDX_DATA_DIR "/paper");
    if (!auvdx::valid_utf8(table.source))
      auvdx::fuzz::finding("accepted a source that is not UTF-8");
    for (const auto& c : table.cases) {
      if (!auvdx::valid_utf8(c.id) || !auvdx::valid_utf8(c.label) ||
          !auvdx::valid_utf8(c.scenario_file)) {
        auvdx::fuzz::finding("accepted a case string that is not UTF-8");
      }
    }
  });
}
