// Fuzz target: the vehicle file loader (auvdx::parse_vehicle).
#include <cmath>

#include "auvdx/core/loader.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return auvdx::fuzz::run(data, size, [](const std::string& t) {
    const auvdx::Vehicle v = auvdx::parse_vehicle(t, "fuzz-vehicle.yaml");
    const auvdx::VehicleParams& p = v.params();
    if (!std::isfinite(p.mass_kg) || !(p.mass_kg > 0)) auvdx::fuzz::finding("accepted mass");
    if (!auvdx::valid_utf8(p.name) || !auvdx::valid_utf8(p.source)) {
      auvdx::fuzz::finding("accepted a name that is not UTF-8");
    }
  });
}
