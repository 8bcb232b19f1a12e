#pragma once
/// \file commands.hpp
/// The `auvdx` subcommands. Each registers itself on the CLI11 app; each study lives in its
/// own source file.
#include <CLI/CLI.hpp>
#include <string>

#include "auvdx/studies/cli.hpp"

namespace auvdx::studies {

/// Directory of the bundled data (vehicles, gains, scenarios, paper values).
std::string data_dir();

/// Registers `--replace` on a subcommand that writes an output set: without it the command
/// refuses an output directory holding another command's set or files auvdx did not write.
inline void add_replace_option(CLI::App* sub, bool& target) {
  sub->add_flag("--replace", target,
                "Replace what is in the output directory although another auvdx command's "
                "output set or files auvdx did not write are there");
}

/// Each subcommand registers itself on the app; `ctx` outlives the parse (it carries the
/// stop token and receives the exit code).
void register_simulate(CLI::App& app, CliContext& ctx);
void register_tune(CLI::App& app, CliContext& ctx);
void register_reproduce(CLI::App& app, CliContext& ctx);
void register_sweep(CLI::App& app, CliContext& ctx);
void register_report(CLI::App& app, CliContext& ctx);
void register_montecarlo(CLI::App& app, CliContext& ctx);
void register_sensitivity(CLI::App& app, CliContext& ctx);
void register_merge(CLI::App& app, CliContext& ctx);

}  // namespace auvdx::studies
