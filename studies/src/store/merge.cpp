// merge_stores (store.hpp): the stores of a sharded study checked against each other and
// combined into one.
#include <sqlite3.h>
#include <unistd.h>

#include <filesystem>

#include "auvdx/core/errors.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using namespace store_detail;
using nlohmann::json;

namespace {

/// The recorded command with --shard removed and --out pointing at `out_dir`.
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

std::vector<std::size_t> points_of(const std::string& path) {
  Db db(path, SQLITE_OPEN_READONLY);
  Stmt st(db, "SELECT point FROM runs ORDER BY point");
  std::vector<std::size_t> pts;
  while (st.step()) pts.push_back(static_cast<std::size_t>(st.integer(0)));
  return pts;
}

std::string runs_schema(const std::string& path) {
  Db db(path, SQLITE_OPEN_READONLY);
  Stmt st(db, "SELECT sql FROM sqlite_master WHERE type='table' AND name='runs'");
  if (!st.step()) throw InputError(path, "runs", "missing; allowed: a store written by auvdx");
  return st.text(0);
}

}  // namespace

StoreMetadata merge_stores(const std::string& out_dir, const std::vector<std::string>& shard_dirs) {
  if (shard_dirs.empty())
    throw InputError("merge", "SHARD_DIR", "no shard directory given; allowed: one or more");
  std::vector<StoreMetadata> metas;
  for (const std::string& d : shard_dirs) {
    StoreMetadata m = read_store_metadata(store_path(d));
    if (!m.shard.active())
      throw InputError(d, "shard",
                       "this store is not a shard (it was written without --shard); allowed: "
                       "directories of --shard K/N runs");
    metas.push_back(std::move(m));
  }
  // Every shard must be the same study: compare what a resume compares, with K left out.
  auto same_study = [](const StoreMetadata& m) {
    json c = comparable(m);
    c["shard"] = "K/" + std::to_string(m.shard.count);
    return c;
  };
  const json first = same_study(metas[0]);
  for (std::size_t i = 1; i < metas.size(); ++i) {
    const json now = same_study(metas[i]);
    if (now != first)
      throw InputError(shard_dirs[i], "store.sqlite",
                       "is a shard of another study than " + shard_dirs[0] +
                           "; differs in: " + describe_difference(first, now) +
                           "; allowed: shards of one command (same inputs, version, N)");
  }
  // Every point exactly once.
  const std::size_t n = metas[0].points;
  std::vector<long> owner(n, -1);
  for (std::size_t i = 0; i < shard_dirs.size(); ++i) {
    for (std::size_t p : points_of(store_path(shard_dirs[i]))) {
      if (p >= n || !metas[i].shard.owns(p))
        throw InputError(shard_dirs[i], "point " + std::to_string(p),
                         "is not a point of shard " + metas[i].shard.text() +
                             "; allowed: a store written by auvdx");
      if (owner[p] >= 0)
        throw InputError(shard_dirs[i], "point " + std::to_string(p),
                         "is also in " + shard_dirs[static_cast<std::size_t>(owner[p])] +
                             " (shard " + metas[static_cast<std::size_t>(owner[p])].shard.text() +
                             "): the shards overlap; allowed: each shard K/N once");
      owner[p] = static_cast<long>(i);
    }
  }
  std::vector<std::size_t> missing;
  for (std::size_t p = 0; p < n; ++p)
    if (owner[p] < 0) missing.push_back(p);
  if (!missing.empty()) {
    std::string first_few;
    for (std::size_t k = 0; k < std::min<std::size_t>(missing.size(), 8); ++k)
      first_few += (k ? ", " : "") + std::to_string(missing[k]);
    if (missing.size() > 8) first_few += ", ...";
    throw InputError("merge", "points",
                     std::to_string(missing.size()) + " of " + std::to_string(n) +
                         " points are in no shard (first: " + first_few +
                         "); allowed: every shard K = 1.." + std::to_string(metas[0].shard.count) +
                         " given and complete (run the missing or unfinished shards again)");
  }

  std::error_code ec;
  fs::create_directories(out_dir, ec);
  const std::string target = store_path(out_dir);
  if (fs::exists(target, ec))
    throw InputError(out_dir, "store.sqlite",
                     "already exists; allowed: a new --out DIR for the merged study");
  StoreMetadata md = metas[0];
  md.shard = ShardSpec{};
  md.command = merged_command(md.command, fs::absolute(out_dir).lexically_normal().string());
  const std::string tmp = out_dir + "/.store-merge-" + std::to_string(::getpid()) + ".sqlite";
  fs::remove(tmp, ec);
  try {
    Db db(tmp, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
    // No transaction around the copies (ATTACH/DETACH need none open): the file becomes the
    // store only by the rename below, after it is complete.
    db.exec("BEGIN");
    write_metadata(db, md);
    db.exec(runs_schema(store_path(shard_dirs[0])));
    db.exec("COMMIT");
    for (const std::string& d : shard_dirs) {
      Stmt att(db, "ATTACH DATABASE ? AS shard");
      att.bind(1, Value(store_path(d)));
      att.step();
      db.exec("INSERT INTO main.runs SELECT * FROM shard.runs");
      db.exec("DETACH DATABASE shard");
    }
    db.exec("PRAGMA journal_mode=WAL");
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, target);
  return md;
}

}  // namespace auvdx::studies
