#pragma once
/// \file shared_options.hpp
/// The options several subcommands take, each registered by one function with one help text
/// (so `--jobs` reads the same in every command). Where a command's option differs in what it
/// takes (tune's --scenario is repeatable, a study's --gains is per controller) the function
/// has a parameter or an overload, never a second text. The bounds a help text names come
/// from the constants that enforce them.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "auvdx/studies/common/settings.hpp"

namespace auvdx::studies {

/// Most threads --jobs takes (0 = all cores).
inline constexpr int kMaxJobs = 4096;

/// --scenario FILE (required, an existing file).
CLI::Option* add_scenario_option(CLI::App* sub, std::string& file);
/// --scenario FILE, repeatable: one case per file.
CLI::Option* add_scenario_option(CLI::App* sub, std::vector<std::string>& files);
/// --vehicle FILE instead of the scenario's.
CLI::Option* add_vehicle_option(CLI::App* sub, std::string& file);
/// --gains FILE instead of the scenario's (one controller).
CLI::Option* add_gains_option(CLI::App* sub, std::string& file);
/// --gains FILE for every controller, or CONTROLLER=FILE once per controller (parse_gains).
CLI::Option* add_gains_option(CLI::App* sub, std::vector<std::string>& per_controller);
/// --controllers qv,cl (parse_controllers).
CLI::Option* add_controllers_option(CLI::App* sub, std::string& list);
/// --jobs N: threads, an integer in [0, kMaxJobs].
CLI::Option* add_jobs_option(CLI::App* sub, int& jobs);
/// --seed N, of what `seeds` names (e.g. "the draws and the bootstrap"); parse_seed reads it.
CLI::Option* add_seed_option(CLI::App* sub, std::string& seed, const std::string& seeds);
/// --duration S: the bindable duration_s (ParamSettings), in (0, ScenarioLimits::kMaxDuration_s].
CLI::Option* add_duration_option(CLI::App* sub, std::optional<double>& duration);
/// --no-limits: limits_enforced = 0.
CLI::Option* add_no_limits_option(CLI::App* sub, bool& no_limits);
/// --set NAME=VALUE (repeatable): any bindable parameter (ParamSettings::add_set_flags).
CLI::Option* add_set_option(CLI::App* sub, std::vector<std::string>& sets);

/// --require 'INDEX<=VALUE' (repeatable; also <, >=, >; all must hold) and --threshold, its
/// deprecated alias; `use` says what the command does with them (one line).
void add_require_options(CLI::App* sub, RequireFlags& flags, const std::string& use);

}  // namespace auvdx::studies
