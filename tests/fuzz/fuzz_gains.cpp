// Fuzz target: the gains file loader (auvdx::parse_gains).
#include <cmath>

#include "auvdx/core/loader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    const auvdx::GainSet g = auvdx::parse_gains(t, "fuzz-gains.yaml");
    for (std::size_t i = 0; i < auvdx::kGainInfo.size(); ++i) {
      const double x = auvdx::gain_ref(g.gains, static_cast<int>(i));
      if (!std::isfinite(x) || x < 0)
        auvdx::fuzz::finding("accepted a gain that is negative or not finite");
    }
    if (!auvdx::valid_utf8(g.name) || !auvdx::valid_utf8(g.source)) {
      auvdx::fuzz::finding("accepted a name that is not UTF-8");
    }
  });
}
