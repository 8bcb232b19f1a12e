// Command-line values checked as they are read (flags.hpp).
#include "auvdx/studies/common/flags.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <string>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/scenario.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/common/shared_options.hpp"

namespace auvdx::studies {

namespace {

std::string key_of(const std::string& flag) {
  return flag.substr(
      flag.find_first_not_of('-') == std::string::npos ? flag.size() : flag.find_first_not_of('-'));
}

/// What an option takes, for the message about its empty value.
std::string accepted(const CLI::Option& o) {
  const std::string& d = o.get_description();
  if (o.get_name() == "--out" && d.find("HTML") == std::string::npos) return "a directory path";
  if (d.empty()) return "a value";
  std::string s = d.substr(0, d.find('\n'));
  if (s.size() > 1 && std::isupper(static_cast<unsigned char>(s[0])) &&
      std::islower(static_cast<unsigned char>(s[1])))
    s[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(s[0])));
  return s;
}

}  // namespace

CLI::Option* integer_in(CLI::Option* opt, long long lo, long long hi) {
  const std::string flag = opt->get_name();
  return opt->transform(CLI::Validator(
      [flag, lo, hi](std::string& text) {
        const std::string allowed = "an integer in [" + std::to_string(lo) + ", " +
                                    std::to_string(hi) + "] (decimal digits only)";
        std::size_t at = text.size() > 1 && text[0] == '-' ? 1 : 0;
        bool digits = at < text.size() && text.size() <= 40;
        for (std::size_t i = at; i < text.size(); ++i)
          digits = digits && text[i] >= '0' && text[i] <= '9';
        if (!digits)
          throw InputError(flag, key_of(flag),
                           "'" + printable(text) + "' is not an integer; allowed: " + allowed);
        while (at + 1 < text.size() && text[at] == '0') text.erase(at, 1);  // "010" is ten
        errno = 0;
        const long long v = std::strtoll(text.c_str(), nullptr, 10);
        if (errno == ERANGE || v < lo || v > hi)
          throw InputError(flag, key_of(flag),
                           "value " + text + " is out of range; allowed: " + allowed);
        return std::string();
      },
      ""));
}

void refuse_empty_values(const CLI::App& app, int argc, char** argv) {
  const CLI::App* sub = nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (sub == nullptr && i == 1 && !arg.empty() && arg[0] != '-') {
      for (const CLI::App* s : app.get_subcommands({}))
        if (s->get_name() == arg) sub = s;
      continue;
    }
    const std::size_t eq = arg.find('=');
    std::string flag;
    if (arg.rfind("--", 0) == 0 && eq != std::string::npos && eq + 1 == arg.size()) {
      flag = arg.substr(0, eq);
    } else if (arg.empty()) {
      flag = i > 1 ? std::string(argv[i - 1]) : std::string();
    } else {
      continue;
    }
    const CLI::Option* o = sub != nullptr && !flag.empty() && flag[0] == '-'
                               ? sub->get_option_no_throw(flag)
                               : nullptr;
    if (o != nullptr && o->get_items_expected_max() > 0)
      throw InputError(
          o->get_name(), key_of(o->get_name()),
          "is empty (an unset shell variable expands to nothing); allowed: " + accepted(*o));
    throw InputError("argument " + std::to_string(i), "",
                     "is empty (an unset shell variable expands to nothing); allowed: "
                     "a non-empty value (see 'auvdx " +
                         (sub != nullptr ? sub->get_name() + " " : std::string()) + "--help')");
  }
}

}  // namespace auvdx::studies

// The options several subcommands share (shared_options.hpp), one help text each.
namespace auvdx::studies {

namespace {

const std::string kScenarioHelp = "Scenario file (YAML)";
const std::string kGainsHelp = "Gains file (default: the scenario's)";

}  // namespace

CLI::Option* add_scenario_option(CLI::App* sub, std::string& file) {
  return sub->add_option("--scenario", file, kScenarioHelp)->required()->check(CLI::ExistingFile);
}

CLI::Option* add_scenario_option(CLI::App* sub, std::vector<std::string>& files) {
  return sub->add_option("--scenario", files, kScenarioHelp + "; repeat for several")
      ->required()
      ->check(CLI::ExistingFile);
}

CLI::Option* add_vehicle_option(CLI::App* sub, std::string& file) {
  return sub->add_option("--vehicle", file, "Vehicle file (default: the scenario's)")
      ->check(CLI::ExistingFile);
}

CLI::Option* add_gains_option(CLI::App* sub, std::string& file) {
  return sub->add_option("--gains", file, kGainsHelp)->check(CLI::ExistingFile);
}

CLI::Option* add_gains_option(CLI::App* sub, std::vector<std::string>& per_controller) {
  return sub->add_option("--gains", per_controller,
                         kGainsHelp +
                             ": FILE for every controller, or CONTROLLER=FILE once per "
                             "controller");
}

CLI::Option* add_controllers_option(CLI::App* sub, std::string& list) {
  return sub->add_option("--controllers", list, "Comma-separated: qv,cl (default qv,cl)");
}

CLI::Option* add_jobs_option(CLI::App* sub, int& jobs) {
  return integer_in(
      sub->add_option("--jobs", jobs, "Threads (0 = all cores, the default; 1 = serial)"), 0,
      kMaxJobs);
}

CLI::Option* add_seed_option(CLI::App* sub, std::string& seed, const std::string& seeds) {
  return sub->add_option("--seed", seed, "Seed of " + seeds + ", an integer >= 0 (default 1)");
}

CLI::Option* add_duration_option(CLI::App* sub, std::optional<double>& duration) {
  return sub->add_option("--duration", duration,
                         "Duration in s, in (0, " + fmt_value(ScenarioLimits::kMaxDuration_s) +
                             "] (default: the scenario's); the same as --set duration_s=S");
}

CLI::Option* add_no_limits_option(CLI::App* sub, bool& no_limits) {
  return sub->add_flag("--no-limits", no_limits,
                       "Do not apply the actuator limits (the same as --set limits_enforced=0)");
}

CLI::Option* add_set_option(CLI::App* sub, std::vector<std::string>& sets) {
  return sub->add_option("--set", sets,
                         "NAME=VALUE (repeatable): a parameter of the run, set after the "
                         "scenario is loaded\nNAME: a gain, x_g, z_g, W, duration_s, "
                         "limits_enforced, a vehicle field, ... (an unknown NAME lists them all)");
}

void add_require_options(CLI::App* sub, RequireFlags& flags, const std::string& use) {
  sub->add_option("--require", flags.require,
                  "'INDEX<=VALUE' (repeatable; also <, >=, >; all must hold; a diverged run "
                  "never meets them):\n" +
                      use)
      ->type_name("REQ");
  sub->add_option("--threshold", flags.threshold,
                  "Deprecated: 'INDEX=VALUE' or 'INDEX<=VALUE' is --require 'INDEX<=VALUE'")
      ->type_name("INDEX<=VALUE");
}

}  // namespace auvdx::studies
