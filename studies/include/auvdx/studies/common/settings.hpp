#pragma once
/// \file settings.hpp
/// The parameters a command line sets: `--set NAME=VALUE` (any bindable name, binding.hpp) and
/// the flags that each stand for one bindable parameter (--xg is x_g, --zg z_g, --duration
/// duration_s, --dt time_step_s, --no-limits limits_enforced=0). Every one is checked when it
/// is added and applied to a loaded run through one Binding, before a study's own axes or
/// draws; the flag that set a parameter is named by every message about it. Also the
/// requirements a command line sets (--require, and --threshold, its deprecated alias).
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "auvdx/core/binding.hpp"
#include "auvdx/core/requirement.hpp"
#include "auvdx/core/run.hpp"

namespace auvdx::studies {

/// One parameter set from the command line.
struct ParamSetting {
  std::string flag;  ///< --set, or the flag that stands for the parameter
  Parameter param;   ///< resolved: the name as given, its kind and range
  double value = 0;
};

class ParamSettings {
 public:
  /// Adds `name` = `value` set by `flag`: an unknown name is InputError(flag, name, …) listing
  /// the bindable names; a value outside the parameter's range (or not finite) and a parameter
  /// set twice (under any of its names) are refused naming the flags.
  void add(const std::string& flag, const std::string& name, double value);
  /// The same for an optional flag (nothing when it was not given).
  void add(const std::string& flag, const std::string& name, const std::optional<double>& value);
  /// Adds every `--set NAME=VALUE`; VALUE is a decimal number.
  void add_set_flags(const std::vector<std::string>& args);

  bool empty() const { return items_.empty(); }
  const std::vector<ParamSetting>& items() const { return items_; }
  /// The setting of the parameter `p` stands for (under any of its names), or nullptr.
  const ParamSetting* find(const Parameter& p) const;
  /// The value set for the bindable `name` (under any of its names), if one is.
  std::optional<double> value(const std::string& name) const;

  /// `run` with every setting applied through one Binding: each changed part is rebuilt and
  /// validated once, errors naming the flags.
  RunSpec apply(const RunSpec& run) const;

  /// Refuses a setting of any of `params`, which the study itself varies: InputError(flag,
  /// name, "… is WHAT; allowed: …").
  void refuse_varied(const std::vector<Parameter>& params, const std::string& what,
                     const std::string& allowed) const;

 private:
  std::vector<ParamSetting> items_;
};

/// The same underlying parameter, under any of its names (x_g and x_g_m, tau_u_N and
/// actuator_limits.tau_u_N).
bool same_parameter(const Parameter& a, const Parameter& b);

/// What --require and the deprecated --threshold wrote.
struct RequireFlags {
  std::vector<std::string> require, threshold;
};
/// The requirements a command runs with: those of --require and --threshold (each --threshold
/// prints what to write instead to `notice`), or else `from_file` when neither is given.
Requirements resolve_requirements(const RequireFlags& flags, const Requirements& from_file,
                                  std::ostream& notice);

}  // namespace auvdx::studies
