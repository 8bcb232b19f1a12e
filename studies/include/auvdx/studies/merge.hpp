#pragma once
/// \file merge.hpp
/// `auvdx merge --out DIR SHARD_DIR…`: the shards of one sharded study (store.hpp) combined
/// into DIR, and the study's outputs written there — in this process; nothing recorded in a
/// store is ever executed.
///
/// A shard's store records the command it ran (metadata.command, metadata.cwd). merge treats
/// them as data for the parser of one study only:
///   - the store's study must be one of those --shard runs (sweep, montecarlo, sensitivity)
///     and the recorded command's subcommand must be that study;
///   - the recorded arguments are parsed by a parser holding only that study's options
///     (register_sweep, register_montecarlo or register_sensitivity on a fresh CLI::App whose
///     callback does nothing): anything else fails to parse and is refused;
///   - every option given must be on the study's allow-list of inputs (merge_inputs); the
///     execution-only options --jobs, --max-points, --shard and --out are dropped; any other
///     option (one that would write elsewhere, or is not an input) is refused, naming it;
///   - every shard's options but the execution-only ones must be the same, spelled the same
///     (thresholds, requirements, bootstrap resamples and the like change the outputs without
///     changing the runs, so they are not in the fingerprint): a difference is refused, naming
///     the option and both shards;
///   - the study is then run from the first shard's options plus --out DIR (absolute), with a
///     fresh CliContext without an MPI backend: it opens DIR/store.sqlite, whose fingerprint
///     must be exactly that of the inputs the options resolve to now (a StoreMismatch is shown
///     as such, naming each difference), computes nothing when every record is intact and
///     writes its outputs into DIR only.
/// Relative paths: the recorded arguments were relative to the recorded cwd, so they are
/// parsed and the input files read with that directory as the working directory (when it
/// exists here; else the current one); --out is absolute, so nothing is written anywhere but
/// DIR. Reading an input relative to a recorded directory is safe: what it resolves to must
/// give the shards' fingerprint, or the merge is refused.
/// Under mpirun only rank 0 merges (on threads); the other ranks do nothing and exit 0.
#include <string>
#include <utility>
#include <vector>

#include "auvdx/studies/cli.hpp"
#include "auvdx/studies/store.hpp"

namespace auvdx::studies {

/// The options of a study that merge accepts in a recorded command (its inputs); empty for a
/// study merge does not accept.
std::vector<std::string> merge_inputs(const std::string& study);

/// The arguments (after the executable) merge runs the study with: the first shard's checked
/// options (see the file comment) and --out out_dir. `shards` are read_shards(shard_dirs).
/// InputError naming the shard's store and the option on any refusal. Writes nothing.
std::vector<std::string> merge_arguments(const std::vector<StoreMetadata>& shards,
                                         const std::vector<std::string>& shard_dirs,
                                         const std::string& out_dir);

/// The whole merge: read_shards, merge_arguments, merge_stores, then the study run in this
/// process on ctx's stop token (with --replace when `replace`: the merged outputs may replace
/// another command's set in out_dir). Returns the study's exit code. On a refusal or failure
/// of the study, out_dir is left as it was (the merged store removed, out_dir too if merge
/// created it).
int run_merge(const std::string& out_dir, const std::vector<std::string>& shard_dirs,
              const CliContext& ctx, bool replace = false);

}  // namespace auvdx::studies
