// The `sensitivity` subcommand (registration; the study is built in this folder).
#include <stdexcept>

#include "auvdx/studies/commands.hpp"

namespace auvdx::studies {

void register_sensitivity(CLI::App& app, CliContext&) {
  CLI::App* sub =
      app.add_subcommand("sensitivity", "Morris, Sobol and local sensitivity of the indices");
  sub->callback([] { throw std::runtime_error("sensitivity: not available in this build"); });
}

}  // namespace auvdx::studies
