// `auvdx merge`: the stores of a sharded study (--shard K/N runs) checked against each other,
// combined into one, and the study run on it in this process to write the outputs; the
// recorded command is data for that study's parser, never executed (merge.hpp).
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/studies/commands.hpp"
#include "auvdx/studies/merge.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;

namespace {

/// Options a recorded command may hold that do not change the outputs: merge drops them.
const std::vector<std::string> kExecutionOnly = {"--jobs",    "--max-points", "--max-memory-mb",
                                                 "--replace", "--shard",      "--out"};

struct Mergeable {
  const char* study;
  void (*register_study)(CLI::App&, CliContext&);
  std::vector<std::string> inputs;
};

const std::vector<Mergeable>& mergeable() {
  static const std::vector<Mergeable> studies = {
      {"sweep",
       register_sweep,
       {"--scenario", "--xg", "--zg", "--param", "--controllers", "--gains", "--require",
        "--threshold", "--no-limits", "--set", "--max-runs", "--retune", "--retune-budget",
        "--retune-method"}},
      {"montecarlo",
       register_montecarlo,
       {"--scenario", "--vehicle", "--uncertainty", "--samples", "--controllers", "--gains",
        "--sampling", "--seed", "--require", "--threshold", "--no-limits", "--set"}},
      {"sensitivity",
       register_sensitivity,
       {"--method", "--scenario", "--vehicle", "--gains", "--controllers", "--index", "--duration",
        "--no-limits", "--set", "--uncertainty", "--trajectories", "--levels", "--samples",
        "--sampling", "--second-order", "--seed", "--bootstrap", "--params", "--grid"}}};
  return studies;
}

const Mergeable* find_mergeable(const std::string& study) {
  for (const Mergeable& m : mergeable())
    if (study == m.study) return &m;
  return nullptr;
}

/// The working directory of a recorded command for the lifetime of the object (when it is a
/// directory here), restored after.
class RecordedCwd {
 public:
  explicit RecordedCwd(const std::string& dir) {
    std::error_code ec;
    if (dir.empty() || !fs::is_directory(dir, ec)) return;
    old_ = fs::current_path(ec);
    if (!ec && ::chdir(dir.c_str()) == 0) changed_ = true;
  }
  ~RecordedCwd() {
    if (changed_ && ::chdir(old_.c_str()) != 0)
      std::cerr << "auvdx merge: cannot return to " << old_ << "\n";
  }
  RecordedCwd(const RecordedCwd&) = delete;
  RecordedCwd& operator=(const RecordedCwd&) = delete;

 private:
  fs::path old_;
  bool changed_ = false;
};

/// An app that parses and checks its arguments, then stops before any callback: the
/// subcommand's callback (which holds the options' storage) stays in place and never runs.
class ParseOnly : public CLI::App {
 public:
  struct Parsed {};
  void pre_callback() override { throw Parsed{}; }
};

using Options = std::vector<std::pair<std::string, std::vector<std::string>>>;

std::string shown(const std::string& s) {
  return "'" + (s.size() > 80 ? s.substr(0, 77) + "..." : s) + "'";
}

/// A shard's recorded command parsed by its study's parser alone: the options given (input
/// options only, in the parser's order) with their values.
Options recorded_options(const StoreMetadata& md, const std::string& shard_dir) {
  const std::string where = store_path(shard_dir);
  const Mergeable* m = find_mergeable(md.study);
  std::vector<std::string> names;
  for (const Mergeable& k : mergeable()) names.emplace_back(k.study);
  if (m == nullptr)
    throw InputError(where, "metadata.study",
                     shown(md.study) + " cannot be merged; allowed: " + join(names, ", ") +
                         " (the studies --shard runs)");
  if (md.command.empty() || md.command.front() != md.study)
    throw InputError(where, "metadata.command",
                     "runs " +
                         (md.command.empty() ? std::string("nothing") : shown(md.command.front())) +
                         ", not the store's study " + shown(md.study) +
                         "; allowed: a command of the study the store holds");
  ParseOnly app;
  CliContext ctx;
  m->register_study(app, ctx);
  CLI::App* sub = app.get_subcommand(md.study);
  std::vector<std::string> reversed(md.command.rbegin(), md.command.rend());
  try {
    const RecordedCwd cwd(md.cwd);  // relative input files are checked where they ran
    app.parse(reversed);
  } catch (const ParseOnly::Parsed&) {  // every option parsed and checked; the study not run
  } catch (const CLI::ParseError& e) {
    throw InputError(where, "metadata.command",
                     std::string("the recorded arguments are not those of a ") + md.study +
                         " run (" + e.what() + "); allowed: a command auvdx recorded");
  }
  Options out;
  for (const CLI::Option* o : sub->get_options()) {
    if (o->count() == 0) continue;
    const std::string name = o->get_name();
    if (std::find(kExecutionOnly.begin(), kExecutionOnly.end(), name) != kExecutionOnly.end())
      continue;
    if (std::find(m->inputs.begin(), m->inputs.end(), name) == m->inputs.end())
      throw InputError(where, "metadata.command",
                       "holds " + name + ", which is not an input of " + md.study +
                           "; allowed: " + join(m->inputs, ", ") + " (and " +
                           join(kExecutionOnly, ", ") + ", which merge drops)");
    out.emplace_back(name, o->results());
  }
  if (md.study == "sensitivity") {
    const auto given = [&](const char* name) {
      return std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == name; });
    };
    const auto method = given("--method");
    if (method != out.end() && method->second == std::vector<std::string>{"local"} &&
        given("--grid") == out.end())
      throw InputError(where, "metadata.command",
                       "--method local without --grid keeps no store; allowed: --method morris, "
                       "sobol, or local with --grid");
  }
  return out;
}

std::string describe(const Options& o, const std::string& name) {
  for (const auto& [n, values] : o)
    if (n == name) {
      std::string s;
      for (const std::string& v : values) s += (s.empty() ? "" : " ") + name + " " + shown(v);
      return s;
    }
  return "no " + name;
}

}  // namespace

std::vector<std::string> merge_inputs(const std::string& study) {
  const Mergeable* m = find_mergeable(study);
  return m ? m->inputs : std::vector<std::string>{};
}

std::vector<std::string> merge_arguments(const std::vector<StoreMetadata>& shards,
                                         const std::vector<std::string>& shard_dirs,
                                         const std::string& out_dir) {
  AUVDX_ASSERT(!shards.empty() && shards.size() == shard_dirs.size(),
               "merge: one metadata per shard");
  const Options first = recorded_options(shards[0], shard_dirs[0]);
  for (std::size_t i = 1; i < shards.size(); ++i) {
    const Options now = recorded_options(shards[i], shard_dirs[i]);
    if (now == first) continue;
    std::vector<std::string> all;
    for (const Options* o : {&first, &now})
      for (const auto& e : *o)
        if (std::find(all.begin(), all.end(), e.first) == all.end()) all.push_back(e.first);
    std::string diffs;
    for (const std::string& name : all) {
      const std::string a = describe(first, name), b = describe(now, name);
      if (a != b) diffs += (diffs.empty() ? "" : "; ") + b + " (" + shard_dirs[0] + ": " + a + ")";
    }
    throw InputError(store_path(shard_dirs[i]), "metadata.command",
                     "this shard ran with other options than " + shard_dirs[0] + ": " + diffs +
                         "; allowed: shards of one command (every option but " +
                         join(kExecutionOnly, ", ") + " the same, spelled the same)");
  }
  std::vector<std::string> args{shards[0].study};
  for (const auto& [name, values] : first)
    for (const std::string& v : values) args.push_back(name + "=" + v);
  args.push_back("--out=" + out_dir);
  return args;
}

int run_merge(const std::string& out, const std::vector<std::string>& shard_dirs,
              const CliContext& ctx, bool replace) {
  std::error_code ec;
  fs::path out_path = fs::absolute(out, ec).lexically_normal();
  if (out_path.filename().empty()) out_path = out_path.parent_path();  // "DIR/"
  const std::string out_dir = out_path.string();
  const std::vector<StoreMetadata> shards = read_shards(shard_dirs);
  std::vector<std::string> args = merge_arguments(shards, shard_dirs, out_dir);
  if (replace) args.push_back("--replace");
  const bool created = !fs::exists(out_dir, ec);
  const StoreMetadata md = [&] {
    try {
      return merge_stores(out_dir, shard_dirs);
    } catch (...) {
      if (created) fs::remove_all(out_dir, ec);
      throw;
    }
  }();
  std::cout << "merge: " << shard_dirs.size() << " shards of " << md.study << ", " << md.points
            << " points, into " << store_path(out_dir) << "; writing the outputs with: auvdx";
  for (const std::string& a : args) std::cout << " " << a;
  std::cout << std::endl;
  // The merged store is only worth keeping with the outputs it was made for.
  const auto undo = [&] {
    for (const std::string& f : store_files()) fs::remove(out_dir + "/" + f, ec);
    if (created) fs::remove_all(out_dir, ec);
  };
  CliContext run;
  run.stop = ctx.stop;  // no backend: this process alone writes the outputs
  CLI::App app;
  find_mergeable(md.study)->register_study(app, run);
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    const RecordedCwd cwd(md.cwd);
    app.parse(reversed);
  } catch (const StoreMismatch& e) {
    undo();
    throw InputError(store_path(shard_dirs[0]), "fingerprint",
                     "the inputs the shards' command names resolve now (in " +
                         (md.cwd.empty() ? std::string("this directory") : md.cwd) +
                         ") to another study than the shards ran: " + e.difference() +
                         "; allowed: the input files as the shards read them (restore them, or "
                         "run the shards again)");
  } catch (const CLI::ParseError& e) {
    undo();
    throw InputError(store_path(shard_dirs[0]), "metadata.command",
                     std::string("the recorded arguments do not parse (") + e.what() + ")");
  } catch (...) {
    undo();
    throw;
  }
  if (run.exit_code != 0) {
    undo();
    std::cerr << "auvdx merge: the " << md.study << " run on the merged store ended with exit code "
              << run.exit_code << "; " << out << " is left as it was: run the merge again\n";
  }
  return run.exit_code;
}

void register_merge(CLI::App& app, CliContext& ctx) {
  struct MergeOptions {
    std::string out;
    std::vector<std::string> shards;
    bool replace = false;
  };
  auto opt = std::make_shared<MergeOptions>();
  CLI::App* sub =
      app.add_subcommand("merge", "Merge the stores of a sharded study and write its outputs");
  sub->footer(
      "Each SHARD_DIR is the --out of one 'auvdx STUDY ... --shard K/N' run (K = 1..N; STUDY\n"
      "sweep, montecarlo or sensitivity). merge opens the shards read-only and checks that\n"
      "every shard is the same study (fingerprint of the resolved inputs, tool version, N, the\n"
      "same options but --jobs, --max-points, --shard and --out, spelled the same), that no\n"
      "point is in two shards and that every point is in one; builds DIR/store.sqlite from\n"
      "them and runs the study in this process with the recorded options and --out DIR: every\n"
      "point is stored, so it computes nothing and writes the outputs, byte-identical to an\n"
      "unsharded run. The recorded command is data, never run: only the study's own input\n"
      "options are accepted (any other option is refused), and the inputs they name must\n"
      "resolve to the shards' fingerprint. Relative paths in it are read relative to the\n"
      "directory the shards ran in (when it exists here, else the current one); merge writes\n"
      "only into DIR, which must not hold a store yet. Under mpirun only rank 0 merges.\n"
      "Refusals name the shard and what differs, the overlapping point, or the number and the\n"
      "first missing points; a refused merge leaves DIR as it was.\n"
      "MPI: merge computes nothing; under mpirun rank 0 merges and writes as one process, the\n"
      "other ranks exit at once with 0 and print nothing.\n\n"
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
  sub->callback([opt, &ctx] {
    // Under mpirun the other ranks have nothing to do: rank 0 merges on its own threads.
    ctx.exit_code = ctx.writer() ? run_merge(opt->out, opt->shards, ctx, opt->replace) : 0;
  });
}

}  // namespace auvdx::studies
