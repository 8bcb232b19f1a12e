// `auvdx merge`: the stores of a sharded study (--shard K/N runs) checked against each other,
// combined into one, and the recorded command run on it to write the outputs.
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <iostream>
#include <memory>

#include "auvdx/core/errors.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

namespace {

struct MergeOptions {
  std::string out;
  std::vector<std::string> shards;
  bool replace = false;
};

/// Runs this executable with `args` in `cwd` (the directory the shards ran in, so relative
/// input paths resolve as they did); returns its exit code.
int run_recorded(const std::vector<std::string>& args, const std::string& cwd) {
  std::vector<std::string> argv_s{"auvdx"};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("merge: cannot start the recorded command (fork)");
  if (pid == 0) {
    std::error_code ec;
    if (!cwd.empty() && std::filesystem::is_directory(cwd, ec)) (void)::chdir(cwd.c_str());
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 1;
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 1;
}

int run_merge(const MergeOptions& o) {
  const StoreMetadata md = merge_stores(o.out, o.shards);
  std::cout << "merge: " << o.shards.size() << " shards of " << md.study << ", " << md.points
            << " points, into " << store_path(o.out) << "; writing the outputs with: auvdx";
  for (const std::string& a : md.command) std::cout << " " << a;
  std::cout << std::endl;
  std::vector<std::string> args = md.command;
  if (o.replace) args.push_back("--replace");
  const int rc = run_recorded(args, md.cwd);
  if (rc != 0)
    std::cerr << "auvdx merge: the recorded command ended with exit code " << rc << "; "
              << store_path(o.out) << " holds every point: fix the cause and run that command "
              << "again (it computes nothing)\n";
  return rc;
}

}  // namespace

void register_merge(CLI::App& app, CliContext& ctx) {
  auto opt = std::make_shared<MergeOptions>();
  CLI::App* sub =
      app.add_subcommand("merge", "Merge the stores of a sharded study and write its outputs");
  sub->footer(
      "Each SHARD_DIR is the --out of one 'auvdx STUDY ... --shard K/N' run (K = 1..N). merge\n"
      "checks that every shard is the same study (fingerprint of the resolved inputs, tool\n"
      "version, N), that no point is in two shards and that every point is in one, builds\n"
      "DIR/store.sqlite from them and runs the recorded command with --out DIR and without\n"
      "--shard, in the directory the shards ran in: every point is stored, so it computes\n"
      "nothing and writes the outputs, byte-identical to an unsharded run. DIR must not hold a\n"
      "store yet. Refusals name the shard and what differs, the overlapping point, or the\n"
      "number and the first missing points.\n"
      "MPI: merge computes nothing; under mpirun rank 0 merges and writes as one process (the\n"
      "recorded command too), the other ranks exit at once with 0 and print nothing.\n\n"
      "Examples:\n"
      "  for k in 1 2 3 4; do auvdx sweep --scenario data/scenarios/qv-linear.yaml \\\n"
      "      --xg -0.2:0.2:9 --zg 0:0.4:9 --shard $k/4 --out out/shard-$k; done\n"
      "  auvdx merge --out out/sweep out/shard-1 out/shard-2 out/shard-3 out/shard-4\n"
      "  seq 1 8 | xargs -P 8 -I{} auvdx sweep --scenario S.yaml --xg -0.3:0.3:41 \\\n"
      "      --zg 0:0.4:41 --jobs 1 --shard {}/8 --out out/s{}\n"
      "  auvdx merge --out out/sweep out/s*");
  sub->add_option("--out", opt->out, "Directory of the merged study (new)")->required();
  sub->add_option("SHARD_DIR", opt->shards, "The shards' output directories")->required();
  add_replace_option(sub, opt->replace);
  sub->callback([opt, &ctx] { ctx.exit_code = run_merge(*opt); });
}

}  // namespace auvdx::studies
