// Input checks shared by the subcommands (UTF-8 text, finite numbers, seeds).
#include "auvdx/studies/common/checks.hpp"

#include <cmath>
#include <cstdio>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx::studies {

void require_utf8(const std::string& source, const std::string& key, const std::string& text) {
  const std::size_t at = first_invalid_utf8(text);
  if (at == std::string_view::npos) return;
  char byte[8];
  std::snprintf(byte, sizeof byte, "0x%02X", static_cast<unsigned char>(text[at]));
  throw InputError(source, key,
                   "is not valid UTF-8 (byte " + std::string(byte) + " at offset " +
                       std::to_string(at) + "); allowed: UTF-8 text");
}

void require_finite(const std::string& flag, const std::string& key, double value,
                    const std::string& allowed) {
  if (std::isfinite(value)) return;
  throw InputError(flag, key,
                   "value " + fmt_value(value) + " is not a finite number; allowed: " + allowed);
}

void require_finite(const std::string& flag, const std::string& key,
                    const std::optional<double>& value, const std::string& allowed) {
  if (value) require_finite(flag, key, *value, allowed);
}

std::uint64_t parse_seed(const std::string& flag, const std::string& key, const std::string& text) {
  const std::string allowed = "allowed: an integer in [0, 18446744073709551615]";
  bool digits = !text.empty() && text.size() <= 20;
  for (char c : text) digits = digits && c >= '0' && c <= '9';
  if (!digits) throw InputError(flag, key, "'" + text + "' is not a seed; " + allowed);
  std::uint64_t v = 0;
  for (char c : text) {
    const std::uint64_t d = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10)
      throw InputError(flag, key, "'" + text + "' is too large; " + allowed);
    v = v * 10 + d;
  }
  return v;
}

void check_time_settings(const Scenario& sc, const ParamSettings& settings) {
  const ParamSetting *dt = nullptr, *duration = nullptr;
  for (const ParamSetting& s : settings.items()) {
    if (s.param.kind == ParamKind::kTimeStep) dt = &s;
    if (s.param.kind == ParamKind::kDuration) duration = &s;
  }
  const double step_s = dt ? dt->value : sc.time_step_s;
  const double length_s = duration ? duration->value : sc.duration_s;
  if (!(step_s > length_s)) return;
  // A flag is named as typed; a --set with its name.
  const auto spelled = [](const ParamSetting& s) {
    return s.flag == "--set" ? "--set " + s.param.name : s.flag;
  };
  const auto key = [](const ParamSetting& s) {
    return s.flag == "--set" ? s.param.name : s.flag.substr(2);
  };
  const std::string step = fmt_value(step_s), length = fmt_value(length_s);
  if (dt && duration)
    throw InputError(dt->flag, key(*dt),
                     "value " + step + " s exceeds " + spelled(*duration) + " " + length +
                         " s; allowed: " + spelled(*dt) + " no longer than " + spelled(*duration));
  if (dt)
    throw InputError(dt->flag, key(*dt),
                     "value " + step + " s exceeds the duration_s " + length + " s of " + sc.file +
                         "; allowed: " + spelled(*dt) + " in (0, " + length +
                         "] s, or a longer --duration");
  throw InputError(duration->flag, key(*duration),
                   "value " + length + " s is shorter than the time_step_s " + step + " s of " +
                       sc.file + "; allowed: " + spelled(*duration) + " of at least " + step +
                       " s");
}

void require_utf8_run(const RunSpec& run, const RunSources& from) {
  const Scenario& sc = run.scenario();
  require_utf8(from.scenario_flag, "scenario", sc.file);
  require_utf8(sc.file, "name", sc.name);
  require_utf8(from.vehicle_file, "name", run.vehicle().name());
  const GainSet& g = run.controller().gains;
  require_utf8(from.gains_file, "name", g.name);
  require_utf8(from.gains_file, "source", g.source);
}

RunSpec make_checked_run(const ScenarioFile& file, const RunOverrides& ov,
                         const ParamSettings& settings) {
  check_time_settings(file.scenario, settings);
  RunSpec run = make_run(file, ov);
  RunSources from;
  from.vehicle_file = ov.vehicle_file.empty() ? file.vehicle_file : ov.vehicle_file;
  from.gains_file = ov.gains_file.empty() ? file.gains_file : ov.gains_file;
  require_utf8_run(run, from);
  return settings.apply(run);
}

}  // namespace auvdx::studies
