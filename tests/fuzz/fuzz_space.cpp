// Fuzz target: the search-space file loader (auvdx::tuning::parse_space). An accepted space
// must map the whole unit box into its bounds with finite values.
#include <cmath>

#include "auvdx/tuning/space.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    const auvdx::tuning::SearchSpace s = auvdx::tuning::parse_space(t, "fuzz-space.yaml");
    for (const auvdx::tuning::ParamSpec& p : s.free) {
      for (const double u : {0.0, 0.25, 0.5, 1.0}) {
        const double x = auvdx::tuning::from_unit(p, u);
        const double tol = 1e-12 * (std::abs(p.lo) + std::abs(p.hi));
        if (!std::isfinite(x) || x < p.lo - tol || x > p.hi + tol) {
          auvdx::fuzz::finding("space '" + p.name + "' maps u = " + std::to_string(u) +
                               " to a value outside its finite bounds");
        }
      }
    }
  });
}
