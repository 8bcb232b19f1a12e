// The parameters a command line sets (--set and the flags that stand for one parameter),
// checked when added and applied through one Binding.
#include "auvdx/studies/common/settings.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"

namespace auvdx::studies {

bool same_parameter(const Parameter& a, const Parameter& b) {
  return a.kind == b.kind && a.index == b.index && a.field == b.field;
}

const ParamSetting* ParamSettings::find(const Parameter& p) const {
  for (const ParamSetting& s : items_)
    if (same_parameter(s.param, p)) return &s;
  return nullptr;
}

std::optional<double> ParamSettings::value(const std::string& name) const {
  const ParamSetting* s = find(resolve_parameter(name, "code"));
  return s ? std::optional<double>(s->value) : std::nullopt;
}

void ParamSettings::add(const std::string& flag, const std::string& name, double value) {
  ParamSetting s;
  s.flag = flag;
  s.param = resolve_parameter(name, flag);
  s.value = value;
  Binding({s.param}).check_value(0, value, flag);
  if (const ParamSetting* prev = find(s.param)) {
    const std::string first =
        prev->flag == "--set" ? "--set " + prev->param.name : std::string(prev->flag);
    throw InputError(
        flag, name,
        "the parameter is already set by " + first + "; allowed: each parameter set once");
  }
  items_.push_back(std::move(s));
}

void ParamSettings::add(const std::string& flag, const std::string& name,
                        const std::optional<double>& value) {
  if (value) add(flag, name, *value);
}

void ParamSettings::add_set_flags(const std::vector<std::string>& args) {
  for (const std::string& arg : args) {
    const std::size_t eq = arg.find('=');
    if (eq == std::string::npos || eq == 0)
      throw InputError("--set", eq == 0 || arg.empty() ? "NAME" : arg.substr(0, eq),
                       "'" + printable(arg) +
                           "' is not NAME=VALUE; allowed: NAME=VALUE with NAME a bindable "
                           "parameter (e.g. W=0.1, mass_kg=21, limits_enforced=0)");
    const std::string name = arg.substr(0, eq), text = arg.substr(eq + 1);
    const Parameter p = resolve_parameter(name, "--set");
    double v = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, v);
    if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(v))
      throw InputError("--set", name,
                       "'" + printable(text) + "' is not a finite number; allowed: a number in " +
                           p.allowed_values());
    add("--set", name, v);
  }
}

RunSpec ParamSettings::apply(const RunSpec& run) const {
  if (items_.empty()) return run;
  std::vector<Parameter> params;
  std::vector<double> values;
  std::vector<std::string> flags;
  for (const ParamSetting& s : items_) {
    params.push_back(s.param);
    values.push_back(s.value);
    if (std::find(flags.begin(), flags.end(), s.flag) == flags.end()) flags.push_back(s.flag);
  }
  return Binding(std::move(params)).apply(run, values, join(flags, "/"));
}

void ParamSettings::refuse_varied(const std::vector<Parameter>& params, const std::string& what,
                                  const std::string& allowed) const {
  for (const Parameter& p : params)
    if (const ParamSetting* s = find(p))
      throw InputError(s->flag, s->param.name,
                       "'" + s->param.name + "' is " + what +
                           ", so a value set for it would be "
                           "replaced; allowed: " +
                           allowed);
}

Requirements resolve_requirements(const RequireFlags& flags, const Requirements& from_file,
                                  std::ostream& notice) {
  if (flags.require.empty() && flags.threshold.empty()) return from_file;
  Requirements out = parse_requirements(flags.require, "--require", "require");
  for (const std::string& t : flags.threshold) {
    const DeprecatedThreshold d = parse_deprecated_threshold(t, "--threshold");
    notice << "auvdx: " << d.message << "\n";
    out.add(d.requirement, "--threshold", "threshold");
  }
  return out;
}

}  // namespace auvdx::studies
