#include "auvdx/core/controller.hpp"

#include <cstring>

namespace auvdx {

const char* to_string(ControllerKind k) {
  switch (k) {
    case ControllerKind::kQV:
      return "qv";
    case ControllerKind::kCL:
      return "cl";
    case ControllerKind::kOpenLoop:
      return "open-loop";
  }
  return "?";
}

namespace {
// splitmix64: a portable, seedable generator (std distributions differ across libraries).
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

ParamFactors nominal_factors(const NominalSettings& s) {
  ParamFactors f = unit_factors();
  const auto table = vehicle_param_table();
  std::uint64_t state = s.seed;
  for (std::size_t i = 0; i < table.size(); ++i) {
    const ParamRole role = table[i].role;
    if (role != ParamRole::kInertial && role != ParamRole::kDamping) continue;
    if (s.rule == NominalSettings::Rule::kScale) {
      f[i] = 1.0 + s.sign * s.error_W;
    } else {
      const double u01 = static_cast<double>(splitmix64(state) >> 11) * 0x1.0p-53;
      f[i] = 1.0 + s.error_W * (2.0 * u01 - 1.0);
    }
  }
  return f;
}

int gain_index(const std::string& name) {
  for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
    if (name == kGainInfo[i].name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace auvdx
