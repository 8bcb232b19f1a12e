// The `montecarlo` subcommand (registration; the study is built in this folder).
#include <stdexcept>

#include "auvdx/studies/commands.hpp"

namespace auvdx::studies {

void register_montecarlo(CLI::App& app, CliContext&) {
  CLI::App* sub =
      app.add_subcommand("montecarlo", "Monte Carlo robustness over uncertain parameters");
  sub->callback([] { throw std::runtime_error("montecarlo: not available in this build"); });
}

}  // namespace auvdx::studies
