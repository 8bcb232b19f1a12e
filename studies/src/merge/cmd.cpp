// The `merge` subcommand (registration; the study is built in this folder).
#include <stdexcept>

#include "auvdx/studies/commands.hpp"

namespace auvdx::studies {

void register_merge(CLI::App& app, CliContext&) {
  CLI::App* sub =
      app.add_subcommand("merge", "merge the stores of a sharded study and write its outputs");
  sub->callback([] { throw std::runtime_error("merge: not available in this build"); });
}

}  // namespace auvdx::studies
