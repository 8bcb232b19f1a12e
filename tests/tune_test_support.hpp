#pragma once
// Shared by the suites of the tune command (test_tune_cli, test_tune_robust): the command run
// through its registered subcommand and a temporary output directory per test.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "auvdx/studies/cli.hpp"
#include "auvdx/studies/commands.hpp"

namespace tune_test {

/// Runs `auvdx tune ARGS…` through the registered subcommand.
inline void run_cli(std::vector<std::string> args) {
  CLI::App app;
  auvdx::studies::CliContext ctx;
  auvdx::studies::register_tune(app, ctx);
  args.insert(args.begin(), "tune");
  std::reverse(args.begin(), args.end());  // CLI11 parses a reversed vector
  app.parse(args);
}

/// A path in the temporary directory for the test `tag` of this process (not created).
inline std::string temp_out(const std::string& tag) {
  return (std::filesystem::temp_directory_path() /
          ("auvdx-test-tune-" + tag + "-" + std::to_string(::getpid())))
      .string();
}

}  // namespace tune_test
