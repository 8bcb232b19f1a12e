#include "auvdx/core/controller.hpp"

#include <cstring>

namespace auvdx {

namespace {
// splitmix64: a portable, seedable generator (std distributions differ across libraries).
std::uint64_t splitmix64(std::uint64_t& x) {
  std::uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
}  // namespace

// Reading R18 (core/MODEL.md): only inertial and damping parameters are scaled.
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
    // A per-parameter error replaces the rule's factor (the random stream is drawn for every
    // parameter all the same, so the other parameters keep their factors).
    if (s.param_error[i]) f[i] = 1.0 + *s.param_error[i];
  }
  return f;
}

// Reading R27 (core/MODEL.md): β_i ≥ kBetaMin through GainInfo::min.
void check_gain(const std::string& source, std::size_t index, double value) {
  AUVDX_ASSERT(index < kGainInfo.size(), "gain index out of range");
  const GainInfo& g = kGainInfo[index];
  if (g.zero_allowed || g.min > 0.0) {
    check_range(source, g.file_key, value, g.min, kGainMax);
  } else {
    check_positive(source, g.file_key, value, kGainMax);
  }
}

void ControllerConfig::validate(const std::string& source) const {
  for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
    check_gain(source, i, gain_ref(gains.gains, static_cast<int>(i)));
  }
  check_range(source, "nominal_model.error_W", nominal.error_W, 0.0, 0.95);
  if (nominal.sign != 1.0 && nominal.sign != -1.0) {
    throw InputError(source, "nominal_model.sign", "allowed: 1 or -1");
  }
  if (nominal.seed > 4294967295ULL) {
    throw InputError(
        source, "nominal_model.seed",
        "value " + std::to_string(nominal.seed) + " is out of range; allowed: [0, 4294967295]");
  }
  if (nominal.bound_W) check_range(source, "nominal_model.bound_W", *nominal.bound_W, 0.0, 10.0);
  const auto table = vehicle_param_table();
  for (std::size_t i = 0; i < table.size(); ++i) {
    if (!nominal.param_error[i]) continue;
    const std::string key = "nominal_model.errors." + field_key(table[i]);
    if (table[i].role != ParamRole::kInertial && table[i].role != ParamRole::kDamping) {
      throw InputError(source, key,
                       "not an inertial or damping parameter; allowed: nominal-model errors on "
                       "the masses, inertias, added masses and damping coefficients only");
    }
    NominalSettings::check_error(source, key, *nominal.param_error[i]);
  }
}

void NominalSettings::check_error(const std::string& source, const std::string& key, double e) {
  if (!(e > -1.0 && e < 1.0)) {
    throw InputError(source, key,
                     "value " + fmt_value(e) +
                         " is outside the allowed range; allowed: a relative error in (-1, 1) "
                         "(p̂ = (1 + e) p)");
  }
}

int gain_index(const std::string& name) {
  for (std::size_t i = 0; i < kGainInfo.size(); ++i) {
    if (name == kGainInfo[i].name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace auvdx
