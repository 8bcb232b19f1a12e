// auvdx: design exploration for underactuated underwater vehicles with a shifted CG.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/common/flags.hpp"
#include "auvdx/studies/mpi.hpp"
#include "auvdx/version.hpp"

namespace auvdx::studies {
/// The bundled data: $AUVDX_DATA_DIR, ./data, the installed copy (../share/auvdx beside the
/// executable's directory), or the source tree it was built from.
std::string data_dir() {
  namespace fs = std::filesystem;
  if (const char* d = std::getenv("AUVDX_DATA_DIR")) return d;
  if (fs::exists("data/paper/table2.yaml")) return "data";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "auvdx";
    if (fs::exists(installed / "paper" / "table2.yaml", ec)) return installed.string();
  }
  return AUVDX_DATA_DIR;
}
}  // namespace auvdx::studies

namespace {
// Subcommands whose studies run on the MPI backend: under mpirun every rank evaluates points
// and rank 0 writes. The others (simulate, report, merge) have nothing to spread over ranks:
// rank 0 runs them as one process, without MPI, and the other ranks end at once with exit
// code 0 and no output. Each subcommand's --help says which it is.
bool distributes(const std::string& subcommand) {
  for (const char* s : {"reproduce", "tune", "sweep", "montecarlo", "sensitivity"})
    if (subcommand == s) return true;
  return false;
}

// The subcommand the command line names: its first argument unless that is an option.
std::string subcommand_of(int argc, char** argv) {
  return argc > 1 && argv[1][0] != '-' ? std::string(argv[1]) : std::string();
}

// "" when the command line names a subcommand of `app` (or only --help/--version), else the
// refusal: "unknown subcommand 'X'; allowed: simulate, tune, …".
std::string subcommand_problem(const CLI::App& app, int argc, const std::string& subcommand) {
  std::string names;
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands({})) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
    known = known || sub->get_name() == subcommand;
  }
  if (argc > 1 && (subcommand.empty() || known)) return "";
  return (argc == 1 ? std::string("a subcommand is required")
                    : "unknown subcommand '" + auvdx::printable(subcommand) + "'") +
         "; allowed: " + names + " (run 'auvdx --help')";
}

// The CLI's one stop flag: SIGINT and SIGTERM set it; the studies receive a token of it and
// end at their next point or evaluation, keeping what they finished.
std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) {
  if (g_stop.exchange(true)) std::_Exit(130);  // a second signal ends the process at once
}
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  // A file-size limit (ulimit -f) makes a write fail with EFBIG instead of killing the process,
  // so the output set is abandoned cleanly and the old set stays.
  std::signal(SIGXFSZ, SIG_IGN);
  auvdx::studies::CliContext ctx;
  ctx.stop = auvdx::StopToken(&g_stop);
  const std::string subcommand = subcommand_of(argc, argv);
  // Under mpirun every rank runs a distributing command on the MPI backend (rank 0 writes);
  // any other command line runs on rank 0 alone.
  std::unique_ptr<auvdx::studies::MpiBackend> mpi;
  if (auvdx::studies::mpirun_world_size() > 1 && !distributes(subcommand)) {
    if (auvdx::studies::mpirun_rank() != 0) return 0;
    auvdx::studies::leave_mpirun_job();
  } else if (auvdx::studies::mpirun_world_size() > 1) {
    try {
      mpi = std::make_unique<auvdx::studies::MpiBackend>(argc, argv);
    } catch (const std::exception& e) {
      std::cerr << "auvdx: error: " << e.what() << "\n";
      return 2;
    }
    ctx.backend = mpi.get();
    // The other ranks compute and write nothing: their copies of stdout are dropped.
    if (!mpi->writer() && std::freopen("/dev/null", "w", stdout) == nullptr) return 1;
  }
  // An error on one rank ends every rank (the others may wait in a study for it).
  auto fail = [&](int code, const char* what, bool input_error) {
    if (!mpi || mpi->writer() || !input_error)
      std::cerr << "auvdx"
                << (mpi && !mpi->writer() ? " (rank " + std::to_string(mpi->rank()) + ")" : "")
                << ": error: " << what << "\n";
    if (mpi) mpi->abort(code);
    return code;
  };
  CLI::App app{
      "auvdx — closed-loop simulation, reproduction, auto-tuning and coupling sweeps for\n"
      "underactuated underwater vehicles with a shifted centre of gravity (Herman 2024)."};
  app.footer(
      "Run 'auvdx SUBCOMMAND --help' for the options and examples of each subcommand.\n"
      "Exit codes: 0 success, 1 interrupted or failed run, 2 bad input (the message names\n"
      "the file or flag, the key and what is allowed).\n"
      "MPI: under mpirun, reproduce, tune, sweep, montecarlo and sensitivity spread their runs\n"
      "over the ranks (rank 0 writes); simulate, report and merge run on rank 0 alone and the\n"
      "other ranks exit with 0.");
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("auvdx ") + AUVDX_VERSION_STRING);
  auvdx::studies::register_simulate(app, ctx);
  auvdx::studies::register_tune(app, ctx);
  auvdx::studies::register_reproduce(app, ctx);
  auvdx::studies::register_sweep(app, ctx);
  auvdx::studies::register_report(app, ctx);
  auvdx::studies::register_montecarlo(app, ctx);
  auvdx::studies::register_sensitivity(app, ctx);
  auvdx::studies::register_merge(app, ctx);
  if (const std::string problem = subcommand_problem(app, argc, subcommand); !problem.empty()) {
    std::cerr << "auvdx: error: " << problem << "\n";
    return 2;
  }
  try {
    auvdx::studies::refuse_empty_values(app, argc, argv);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    if (mpi && !mpi->writer()) mpi->abort(2);
    app.exit(e);  // prints the message and the usage hint
    if (mpi) mpi->abort(2);
    return 2;  // every command-line error is bad input
  } catch (const auvdx::InputError& e) {
    return fail(2, e.what(), true);
  } catch (const std::exception& e) {
    return fail(1, e.what(), false);
  }
  return ctx.exit_code;
}
