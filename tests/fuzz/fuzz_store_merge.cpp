// Fuzz target: the metadata of a shard's store → auvdx merge. The input edits the metadata
// rows of a synthetic one-shard store (lines "KEY<TAB>VALUE" replace or add rows; the other
// keys keep those of a valid montecarlo shard of AUVDX_DATA_DIR's files); the store is written
// with auvdx's header and a runs row per point, then read_shards, merge_arguments (the
// recorded command parsed by its study's parser alone, in-process) and merge_stores run on it.
// Only InputError may leave them; the arguments merge would run are the study's allowed
// inputs and --out; nothing but OUT/store.sqlite is written (the shard's directory, the
// working directory and the temporary root gain no file).
#include <sqlite3.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "auvdx/studies/merge.hpp"
#include "auvdx/studies/store.hpp"
#include "auvdx/version.hpp"
#include "fuzz_support.hpp"

namespace {

namespace fs = std::filesystem;
namespace st = auvdx::studies;

// The temporary root of the synthetic shard and OUT, removed at exit.
const fs::path& root() {
  static const struct Root {
    fs::path path;
    Root() {
      std::string t = (fs::temp_directory_path() / "auvdx-fuzz-store-merge-XXXXXX").string();
      if (::mkdtemp(t.data()) == nullptr) auvdx::fuzz::finding("mkdtemp");
      path = t;
    }
    ~Root() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  } r;
  return r.path;
}

std::map<std::string, std::string> base_metadata() {
  const std::string data = AUVDX_DATA_DIR;
  const std::vector<std::string> command = {"montecarlo",
                                            "--scenario",
                                            data + "/scenarios/qv-linear.yaml",
                                            "--uncertainty",
                                            data + "/uncertainty/coefficients-20pct.yaml",
                                            "--samples",
                                            "8",
                                            "--controllers",
                                            "qv",
                                            "--threshold",
                                            "RMS_e_L<=0.5",
                                            "--shard",
                                            "1/1",
                                            "--jobs",
                                            "2",
                                            "--out",
                                            "shard"};
  return {{"schema_version", "2"},  {"tool_version", AUVDX_VERSION_STRING},
          {"study", "montecarlo"},  {"command", nlohmann::json(command).dump()},
          {"cwd", root().string()}, {"fingerprint", "{\"format\":\"auvdx-montecarlo-1\"}"},
          {"points", "4"},          {"shard", "1/1"}};
}

void exec(sqlite3* db, const std::string& sql) {
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK)
    auvdx::fuzz::finding("cannot write the synthetic store: " + sql.substr(0, 60));
}

void write_store(const std::string& path, const std::map<std::string, std::string>& md) {
  sqlite3* db = nullptr;
  if (sqlite3_open(path.c_str(), &db) != SQLITE_OK) auvdx::fuzz::finding("sqlite3_open");
  exec(db, "PRAGMA application_id = " + std::to_string(st::Store::kApplicationId) +
               "; PRAGMA user_version = " + std::to_string(st::Store::kSchemaVersion) +
               "; CREATE TABLE metadata (key TEXT PRIMARY KEY, value TEXT); CREATE TABLE runs "
               "(point INTEGER PRIMARY KEY, record TEXT NOT NULL, checksum TEXT NOT NULL)");
  sqlite3_stmt* ins = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO metadata VALUES (?, ?)", -1, &ins, nullptr);
  for (const auto& [k, v] : md) {
    sqlite3_bind_text(ins, 1, k.data(), static_cast<int>(k.size()), SQLITE_TRANSIENT);
    sqlite3_bind_text(ins, 2, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    sqlite3_step(ins);
    sqlite3_reset(ins);
  }
  sqlite3_finalize(ins);
  // One row per point when `points` is a small count (else the merge refuses missing points).
  const auto it = md.find("points");
  const std::string n = it == md.end() ? "" : it->second;
  if (!n.empty() && n.size() <= 2 && n.find_first_not_of("0123456789") == std::string::npos)
    for (int p = 0; p < std::stoi(n); ++p)
      exec(db, "INSERT INTO runs VALUES (" + std::to_string(p) + ", 'x', 'y')");
  sqlite3_close(db);
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = auvdx::fuzz::text(data, size);
  std::map<std::string, std::string> md = base_metadata();
  std::size_t start = 0;
  while (start <= input.size()) {
    std::size_t end = input.find('\n', start);
    if (end == std::string::npos) end = input.size();
    const std::string line = input.substr(start, end - start);
    const std::size_t tab = line.find('\t');
    if (tab != std::string::npos) md[line.substr(0, tab)] = line.substr(tab + 1);
    start = end + 1;
  }
  std::error_code ec;
  const fs::path shard = root() / "shard", out = root() / "out";
  fs::remove_all(shard, ec);
  fs::remove_all(out, ec);
  fs::create_directories(shard);
  write_store(st::store_path(shard.string()), md);
  const fs::path cwd = fs::current_path();
  const std::vector<std::string> before = entries(cwd);
  auvdx::fuzz::run(data, size, [&](const std::string&) {
    const std::vector<std::string> dirs{shard.string()};
    const std::vector<st::StoreMetadata> shards = st::read_shards(dirs);
    const std::vector<std::string> args = st::merge_arguments(shards, dirs, out.string());
    const std::vector<std::string> allowed = st::merge_inputs(shards[0].study);
    if (allowed.empty() || args.empty() || args.front() != shards[0].study)
      auvdx::fuzz::finding("merge would run a study it does not accept");
    for (std::size_t i = 1; i + 1 < args.size(); ++i) {
      const std::string name = args[i].substr(0, args[i].find('='));
      if (std::find(allowed.begin(), allowed.end(), name) == allowed.end())
        auvdx::fuzz::finding("merge would pass " + name);
    }
    if (args.back() != "--out=" + out.string()) auvdx::fuzz::finding("merge's --out moved");
    st::merge_stores(out.string(), dirs);
    if (entries(out) != std::vector<std::string>{"store.sqlite"})
      auvdx::fuzz::finding("merge_stores wrote more than OUT/store.sqlite");
  });
  if (fs::current_path() != cwd) auvdx::fuzz::finding("the working directory changed");
  if (entries(cwd) != before) auvdx::fuzz::finding("a file appeared in the working directory");
  if (entries(shard) != std::vector<std::string>{"store.sqlite"})
    auvdx::fuzz::finding("a file appeared in the shard's directory");
  for (const std::string& e : entries(root()))
    if (e != "shard" && e != "out") auvdx::fuzz::finding("a file appeared beside OUT: " + e);
  return 0;
}
