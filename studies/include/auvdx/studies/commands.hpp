#pragma once
/// \file commands.hpp
/// The `auvdx` subcommands. Each registers itself on the CLI11 app; each study lives in its
/// own source file.
#include <CLI/CLI.hpp>
#include <string>

#include "auvdx/core/engine.hpp"

namespace auvdx::studies {

/// Directory of the bundled data (vehicles, gains, scenarios, paper values).
std::string data_dir();

/// Each subcommand registers itself; `stop` is the CLI's stop token (set by its SIGINT /
/// SIGTERM handler) for the long-running ones.
void register_simulate(CLI::App& app);
void register_tune(CLI::App& app, const StopToken& stop);
void register_reproduce(CLI::App& app, const StopToken& stop);
void register_sweep(CLI::App& app, const StopToken& stop);
void register_report(CLI::App& app);

}  // namespace auvdx::studies
