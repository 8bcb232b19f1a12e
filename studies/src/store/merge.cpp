// read_shards and merge_stores (store.hpp): the stores of a sharded study, opened read-only,
// checked against each other and combined into one.
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <iterator>

#include "auvdx/core/errors.hpp"
#include "auvdx/version.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using namespace store_detail;
using nlohmann::json;

namespace {

/// The recorded command with --shard removed and --out pointing at `out_dir` (recorded in the
/// merged store as data; merge runs the study from its own checked arguments, merge.hpp).
std::vector<std::string> merged_command(const std::vector<std::string>& cmd,
                                        const std::string& out_dir) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < cmd.size(); ++i) {
    const std::string& a = cmd[i];
    if (a == "--shard" || a == "--out") {
      ++i;  // the value
      if (a == "--out") out.insert(out.end(), {"--out", out_dir});
      continue;
    }
    if (a.rfind("--shard=", 0) == 0) continue;
    if (a.rfind("--out=", 0) == 0) {
      out.insert(out.end(), {"--out", out_dir});
      continue;
    }
    out.push_back(a);
  }
  return out;
}

/// A shard's store opened read-only (nothing is created in the shard's directory), checked.
struct ShardStore {
  std::string dir;
  StoreMetadata md;
  std::vector<Column> columns;
  std::vector<std::size_t> points;  ///< by point
};

ShardStore open_shard(const std::string& dir) {
  const std::string path = store_path(dir);
  check_store_files(path);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "", "does not exist; allowed: the --out DIR of a --shard K/N run");
  Db db(path, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, read_only_uri(path));
  ShardStore s;
  s.dir = dir;
  s.md = read_checked(db, s.columns);
  Stmt st(db, "SELECT point FROM runs ORDER BY point");
  while (st.step()) {
    const long long p = st.integer(0);
    if (p < 0)
      throw InputError(dir, "point " + std::to_string(p),
                       "is not a point of any study; allowed: a store written by auvdx");
    s.points.push_back(static_cast<std::size_t>(p));
  }
  return s;
}

/// Every shard is the same study (what a resume compares, with K left out) and has the same
/// runs columns.
void check_same_study(const std::vector<ShardStore>& shards,
                      const std::vector<std::string>& shard_dirs) {
  auto same_study = [](const StoreMetadata& m) {
    json c = comparable(m);
    c["shard"] = "K/" + std::to_string(m.shard.count);
    return c;
  };
  const json first = same_study(shards[0].md);
  for (std::size_t i = 1; i < shards.size(); ++i) {
    const json now = same_study(shards[i].md);
    if (now != first)
      throw InputError(shard_dirs[i], "store.sqlite",
                       "is a shard of another study than " + shard_dirs[0] +
                           "; differs in: " + describe_difference(first, now) +
                           "; allowed: shards of one command (same inputs, version, N)");
    if (!same_columns(shards[i].columns, shards[0].columns))
      throw InputError(shard_dirs[i], "store.sqlite",
                       "its runs table has other columns (" + describe_columns(shards[i].columns) +
                           ") than " + shard_dirs[0] + "'s (" +
                           describe_columns(shards[0].columns) +
                           "); allowed: shards of one command");
  }
}

/// Every point of the study in exactly one shard.
void check_every_point_once(const std::vector<ShardStore>& shards,
                            const std::vector<std::string>& shard_dirs) {
  // Shard K holds the points p < n with p mod N = K - 1, so two shards overlap when they have
  // the same K, and a point is missing when its K is absent or its shard lacks it. Work and
  // memory follow the stored rows, not the recorded `points`.
  const std::size_t n = shards[0].md.points, count = shards[0].md.shard.count;
  std::size_t stored = 0;
  std::vector<std::pair<std::size_t, std::size_t>> by_residue;  // (K - 1, shard index)
  for (std::size_t i = 0; i < shards.size(); ++i) {
    const ShardStore& s = shards[i];
    for (std::size_t p : s.points)
      if (p >= n || !s.md.shard.owns(p))
        throw InputError(
            shard_dirs[i], "point " + std::to_string(p),
            "is not a point of shard " + s.md.shard.text() + "; allowed: a store written by auvdx");
    for (const auto& [r, j] : by_residue)
      if (r == s.md.shard.index - 1) {
        const std::vector<std::size_t>& a = shards[j].points;
        std::vector<std::size_t> both;
        std::set_intersection(a.begin(), a.end(), s.points.begin(), s.points.end(),
                              std::back_inserter(both));
        const std::string where = both.empty() ? "" : "point " + std::to_string(both.front()) + " ";
        throw InputError(
            shard_dirs[i], both.empty() ? "shard" : "point " + std::to_string(both.front()),
            where + "is also in " + shard_dirs[j] + " (shard " + shards[j].md.shard.text() +
                "): the shards overlap; allowed: each shard K/N once");
      }
    by_residue.emplace_back(s.md.shard.index - 1, i);
    stored += s.points.size();
  }
  if (stored < n) {
    // The first few missing points: per residue, walk its expected points beside its rows.
    std::vector<std::size_t> first;
    auto note = [&](std::size_t p) {
      first.push_back(p);
      std::sort(first.begin(), first.end());
      if (first.size() > 8) first.pop_back();
    };
    for (std::size_t r = 0; r < count && r < n; ++r) {
      const auto it = std::find_if(by_residue.begin(), by_residue.end(),
                                   [r](const auto& e) { return e.first == r; });
      const std::vector<std::size_t> none;
      const std::vector<std::size_t>& have =
          it == by_residue.end() ? none : shards[it->second].points;
      std::size_t k = 0, found = 0;
      for (std::size_t p = r; p < n && found < 8; p += count) {
        if (k < have.size() && have[k] == p) {
          ++k;
          continue;
        }
        note(p);
        ++found;
        if (!first.empty() && first.size() == 8 && p > first.back()) break;
      }
    }
    std::string first_few;
    for (std::size_t k = 0; k < first.size(); ++k)
      first_few += (k ? ", " : "") + std::to_string(first[k]);
    if (n - stored > first.size()) first_few += ", ...";
    throw InputError("merge", "points",
                     std::to_string(n - stored) + " of " + std::to_string(n) +
                         " points are in no shard (first: " + first_few +
                         "); allowed: every shard K = 1.." + std::to_string(count) +
                         " given and complete (run the missing or unfinished shards again)");
  }
}

std::vector<ShardStore> checked_shards(const std::vector<std::string>& shard_dirs) {
  if (shard_dirs.empty())
    throw InputError("merge", "SHARD_DIR", "no shard directory given; allowed: one or more");
  std::vector<ShardStore> shards;
  for (const std::string& d : shard_dirs) {
    ShardStore s = open_shard(d);
    if (!s.md.shard.active())
      throw InputError(d, "shard",
                       "this store is not a shard (it was written without --shard); allowed: "
                       "directories of --shard K/N runs");
    if (s.md.tool_version != AUVDX_VERSION_STRING)
      throw InputError(d, "tool_version",
                       "the shard was written by auvdx " + s.md.tool_version.substr(0, 60) +
                           ", this is auvdx " + AUVDX_VERSION_STRING +
                           "; allowed: shards of this version (run them again with it)");
    shards.push_back(std::move(s));
  }
  check_same_study(shards, shard_dirs);
  check_every_point_once(shards, shard_dirs);
  return shards;
}

}  // namespace

std::vector<StoreMetadata> read_shards(const std::vector<std::string>& shard_dirs) {
  std::vector<StoreMetadata> out;
  for (ShardStore& s : checked_shards(shard_dirs)) out.push_back(std::move(s.md));
  return out;
}

StoreMetadata merge_stores(const std::string& out_dir, const std::vector<std::string>& shard_dirs) {
  const std::vector<ShardStore> shards = checked_shards(shard_dirs);
  const std::string target = store_path(out_dir);
  std::error_code ec;
  if (fs::exists(fs::symlink_status(target, ec)))
    throw InputError(out_dir, "store.sqlite",
                     "already exists; allowed: a new --out DIR for the merged study");
  fs::create_directories(out_dir, ec);
  StoreMetadata md = shards[0].md;
  md.shard = ShardSpec{};
  md.command = merged_command(md.command, fs::absolute(out_dir).lexically_normal().string());
  const std::string tmp = fs::absolute(out_dir).lexically_normal().string() + "/.store-merge-" +
                          std::to_string(::getpid()) + ".sqlite";
  fs::remove(tmp, ec);
  try {
    {
      Db db(tmp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_URI);
      create_store(db, md, shards[0].columns);
      // No transaction around the copies (ATTACH/DETACH need none open): the file becomes the
      // store only by the rename below, after it is complete. The shards are attached
      // read-only (read_only_uri): nothing is written into their directories.
      for (const ShardStore& s : shards) {
        Stmt att(db, "ATTACH DATABASE ? AS shard");
        att.bind(1, Value(read_only_uri(store_path(s.dir))));
        att.step();
        db.exec("INSERT INTO main.runs SELECT * FROM shard.runs");
        db.exec("DETACH DATABASE shard");
      }
      db.exec("PRAGMA journal_mode=WAL");
    }
    fs::rename(tmp, target);
  } catch (...) {
    for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(tmp + suffix, ec);
    throw;
  }
  return md;
}

}  // namespace auvdx::studies
