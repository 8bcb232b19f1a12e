#pragma once
/// \file commands.hpp
/// The `auvdx` subcommands. Each registers itself on the CLI11 app; each study lives in its
/// own source file.
#include <CLI/CLI.hpp>
#include <string>

namespace auvdx::studies {

/// Directory of the bundled data (vehicles, gains, scenarios, paper values).
std::string data_dir();

void register_simulate(CLI::App& app);
void register_tune(CLI::App& app);
void register_reproduce(CLI::App& app);
void register_sweep(CLI::App& app);
void register_report(CLI::App& app);

}  // namespace auvdx::studies
