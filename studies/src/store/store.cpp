// The results store (store.hpp): one SQLite file per output directory, WAL mode, written by
// one process; header, metadata and runs table checked (read-only) before every open, every
// record's checksum checked before it is decoded.
#include "auvdx/studies/store.hpp"

#include <sqlite3.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "auvdx/core/errors.hpp"
#include "auvdx/core/text.hpp"
#include "auvdx/version.hpp"
#include "internal.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace store_detail {

namespace {

const char* type_name(ColumnType t) {
  switch (t) {
    case ColumnType::kInteger:
      return "INTEGER";
    case ColumnType::kReal:
      return "REAL";
    case ColumnType::kText:
      return "TEXT";
  }
  return "TEXT";
}

}  // namespace

Db::Db(const std::string& path, int flags, const std::string& filename) : path_(path) {
  const std::string& name = filename.empty() ? path : filename;
  if (sqlite3_open_v2(name.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(path, "", "cannot be opened as a store (" + msg + ")");
  }
  sqlite3_busy_timeout(db_, 5000);
  sqlite3_extended_result_codes(db_, 1);
}

Db::~Db() {
  sqlite3_close(db_);
}

void Db::fail(int rc, const std::string& what) const {
  const int primary = rc & 0xff;
  if (primary == SQLITE_NOTADB || primary == SQLITE_CORRUPT)
    throw InputError(
        path_, "",
        "is not an auvdx store (" + std::string(sqlite3_errstr(rc)) + "); use another --out DIR");
  std::string msg = path_ + ": " + what + ": " + sqlite3_errmsg(db_);
  // A full disk or a file-size limit (ulimit -f: EFBIG) is an I/O error to SQLite: name the
  // system's error when SQLite kept it.
  if (primary == SQLITE_IOERR || primary == SQLITE_FULL || primary == SQLITE_CANTOPEN) {
    const int os_error = sqlite3_system_errno(db_);
    msg.append(" (");
    msg.append(os_error != 0 ? std::error_code(os_error, std::generic_category()).message()
                             : std::string("is the disk full, or a file-size limit reached?"));
    msg.append(")");
  }
  throw std::runtime_error(msg);
}

void Db::exec(const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  sqlite3_free(err);
  if (rc != SQLITE_OK) fail(rc, sql.substr(0, 40));
}

Stmt::Stmt(Db& db, const std::string& sql) : db_(&db) {
  const int rc = sqlite3_prepare_v2(db.handle(), sql.c_str(), -1, &st_, nullptr);
  if (rc != SQLITE_OK) db.fail(rc, "prepare " + sql.substr(0, 40));
}

Stmt::~Stmt() {
  sqlite3_finalize(st_);
}

bool Stmt::step() {
  const int rc = sqlite3_step(st_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  db_->fail(rc, "step");
  return false;
}

void Stmt::reset() {
  sqlite3_reset(st_);
  sqlite3_clear_bindings(st_);
}

void Stmt::bind(int i, const Value& v) {
  int rc = SQLITE_OK;
  if (std::holds_alternative<long long>(v)) {
    rc = sqlite3_bind_int64(st_, i, std::get<long long>(v));
  } else if (std::holds_alternative<double>(v) && std::isfinite(std::get<double>(v))) {
    rc = sqlite3_bind_double(st_, i, std::get<double>(v));
  } else if (std::holds_alternative<std::string>(v)) {
    const std::string& s = std::get<std::string>(v);
    rc = sqlite3_bind_text(st_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
  } else {
    rc = sqlite3_bind_null(st_, i);
  }
  if (rc != SQLITE_OK) db_->fail(rc, "bind");
}

long long Stmt::integer(int col) const {
  return sqlite3_column_int64(st_, col);
}

std::string Stmt::text(int col) const {
  const unsigned char* t = sqlite3_column_text(st_, col);
  return t ? std::string(reinterpret_cast<const char*>(t),
                         static_cast<std::size_t>(sqlite3_column_bytes(st_, col)))
           : std::string();
}

std::string quote_ident(const std::string& name) {
  std::string q = "\"";
  for (char c : name) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

bool has_table(Db& db, const std::string& name) {
  Stmt st(db, "SELECT count(*) FROM sqlite_master WHERE type='table' AND name=?");
  st.bind(1, Value(name));
  return st.step() && st.integer(0) > 0;
}

namespace {

constexpr const char* kNotAStore = "is not an auvdx store";
/// More points than any study can hold (a store's `points` is read as untrusted).
constexpr std::size_t kMaxStorePoints = 1000000000000000ULL;

std::string hex64(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

long long pragma_integer(Db& db, const char* name) {
  Stmt st(db, std::string("PRAGMA ") + name);
  return st.step() ? st.integer(0) : 0;
}

/// Digits only, at most `max` (std::stoull would take "-1" and "2abc").
std::size_t count_value(const std::string& text, std::size_t max) {
  if (text.empty() || text.size() > 16 || text.find_first_not_of("0123456789") != std::string::npos)
    throw std::invalid_argument("not a count");
  const unsigned long long v = std::stoull(text);
  if (v > max) throw std::out_of_range("count too large");
  return static_cast<std::size_t>(v);
}

/// JSON of metadata (the command, the fingerprint), nested at most 64 deep.
json metadata_json(const std::string& text) {
  if (nesting_depth(text) > 64) throw std::invalid_argument("nested too deeply");
  return json::parse(text);
}

[[noreturn]] void not_a_store(const std::string& path, const std::string& why) {
  throw InputError(path, "",
                   std::string(kNotAStore) + " (" + why +
                       "); it is left unchanged; allowed: a store written by auvdx (use "
                       "another --out DIR)");
}

}  // namespace

int nesting_depth(const std::string& s) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char c = s[i];
    if (in_string) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

std::map<std::string, std::string> read_metadata_map(Db& db) {
  std::vector<std::string> names;
  {
    Stmt info(db, "PRAGMA table_info(metadata)");
    while (info.step()) names.push_back(info.text(1));
  }
  if (names != std::vector<std::string>{"key", "value"})
    not_a_store(db.path(), "its metadata table is not (key, value)");
  std::map<std::string, std::string> m;
  Stmt st(db, "SELECT key, value FROM metadata");
  while (st.step()) m[st.text(0)] = st.text(1);
  return m;
}

StoreMetadata metadata_from_map(const std::map<std::string, std::string>& m,
                                const std::string& path) {
  auto get = [&](const char* key) {
    const auto it = m.find(key);
    if (it == m.end())
      throw InputError(path, std::string("metadata.") + key,
                       "missing; allowed: a store written by auvdx");
    return it->second;
  };
  StoreMetadata md;
  const char* key = "";
  try {
    key = "schema_version";
    md.schema_version = static_cast<int>(count_value(get(key), 1000000));
    key = "tool_version";
    md.tool_version = get(key);
    key = "study";
    md.study = get(key);
    key = "command";
    md.command = metadata_json(get(key)).get<std::vector<std::string>>();
    key = "cwd";
    md.cwd = get(key);
    key = "fingerprint";
    md.fingerprint = metadata_json(get(key));
    key = "points";
    md.points = count_value(get(key), kMaxStorePoints);
    key = "shard";
    md.shard = parse_shard(get(key));
  } catch (const InputError& e) {
    if (e.file() == path) throw;  // a key that is missing
    throw InputError(path, std::string("metadata.") + key,
                     "is malformed (" + e.problem() + "); allowed: a store written by auvdx");
  } catch (const std::exception&) {
    throw InputError(path, std::string("metadata.") + key,
                     "is malformed; allowed: a store written by auvdx");
  }
  return md;
}

std::map<std::string, std::string> metadata_to_map(const StoreMetadata& md) {
  return {{"schema_version", std::to_string(md.schema_version)},
          {"tool_version", md.tool_version},
          {"study", md.study},
          {"command", canonical_json(json(md.command))},
          {"cwd", md.cwd},
          {"fingerprint", canonical_json(md.fingerprint)},
          {"points", std::to_string(md.points)},
          {"shard", md.shard.text()}};
}

json comparable(const StoreMetadata& md) {
  return {{"schema_version", md.schema_version},
          {"tool_version", md.tool_version},
          {"study", md.study},
          {"points", md.points},
          {"shard", md.shard.text()},
          {"fingerprint", md.fingerprint}};
}

void write_metadata(Db& db, const StoreMetadata& md) {
  db.exec("CREATE TABLE metadata (key TEXT PRIMARY KEY, value TEXT)");
  Stmt ins(db, "INSERT INTO metadata (key, value) VALUES (?, ?)");
  for (const auto& [k, v] : metadata_to_map(md)) {
    ins.bind(1, Value(k));
    ins.bind(2, Value(v));
    ins.step();
    ins.reset();
  }
}

std::string read_only_uri(const std::string& path) {
  std::error_code ec;
  const std::string abs = fs::absolute(path, ec).lexically_normal().string();
  std::string uri = "file:";
  for (unsigned char c : abs) {
    if (std::isalnum(c) || c == '/' || c == '.' || c == '_' || c == '-' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      uri += buf;
    }
  }
  const bool wal = fs::exists(fs::symlink_status(path + "-wal", ec));
  return uri + (wal ? "?mode=ro" : "?immutable=1");
}

void check_store_files(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) {
    const std::string f = path + suffix;
    struct stat st {};
    if (::lstat(f.c_str(), &st) != 0) continue;  // absent
    if (S_ISREG(st.st_mode)) continue;
    const std::string what = S_ISLNK(st.st_mode)                          ? "a symbolic link"
                             : S_ISDIR(st.st_mode)                        ? "a directory"
                             : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                                                                          : "not a regular file";
    throw InputError(f, "",
                     "is " + what +
                         "; allowed: a regular file that auvdx created (remove it, or use "
                         "another --out DIR)");
  }
}

StoreMetadata read_checked(Db& db, std::vector<Column>& columns) {
  const std::string& path = db.path();
  const long long app = pragma_integer(db, "application_id");
  const long long version = pragma_integer(db, "user_version");
  if (app != Store::kApplicationId) {
    // A store of schema 1 (before the header was set) says so in its metadata.
    if (app == 0 && has_table(db, "metadata")) {
      const auto m = read_metadata_map(db);
      const auto sv = m.find("schema_version");
      const auto tv = m.find("tool_version");
      if (sv != m.end() && sv->second == "1")
        throw InputError(path, "schema_version",
                         "the store was written by an older auvdx (store schema 1" +
                             (tv != m.end() ? ", auvdx " + tv->second.substr(0, 40) : "") +
                             "); this auvdx reads schema " + std::to_string(Store::kSchemaVersion) +
                             " only; allowed: delete it to compute its points again, or use "
                             "another --out DIR");
    }
    char id[16];
    std::snprintf(id, sizeof id, "0x%08llx", static_cast<unsigned long long>(app & 0xffffffff));
    not_a_store(path, std::string("its application_id is ") + id + ", auvdx's is 0x61757678");
  }
  if (version != Store::kSchemaVersion)
    throw InputError(path, "user_version",
                     "store schema " + std::to_string(version) + "; this auvdx reads schema " +
                         std::to_string(Store::kSchemaVersion) +
                         " only; allowed: a store of this auvdx version (delete it to compute "
                         "its points again, or use another --out DIR)");
  if (!has_table(db, "metadata") || !has_table(db, "runs"))
    not_a_store(path, "no metadata or runs table");
  // runs(point INTEGER PRIMARY KEY, <columns>, record TEXT NOT NULL, checksum TEXT NOT NULL).
  struct Info {
    std::string name, type;
    long long notnull = 0, pk = 0;
  };
  std::vector<Info> info;
  Stmt st(db, "PRAGMA table_info(runs)");
  while (st.step()) info.push_back({st.text(1), st.text(2), st.integer(3), st.integer(5)});
  const auto is = [](const Info& i, const char* name, const char* type, long long pk) {
    return i.name == name && i.type == type && i.pk == pk;
  };
  if (info.size() < 3 || !is(info.front(), "point", "INTEGER", 1) ||
      !is(info[info.size() - 2], "record", "TEXT", 0) || !is(info.back(), "checksum", "TEXT", 0) ||
      info[info.size() - 2].notnull != 1 || info.back().notnull != 1)
    not_a_store(path,
                "its runs table is not (point INTEGER PRIMARY KEY, ..., record TEXT NOT "
                "NULL, checksum TEXT NOT NULL)");
  columns.clear();
  for (std::size_t i = 1; i + 2 < info.size(); ++i) {
    const Info& c = info[i];
    Column col{c.name, ColumnType::kReal};
    if (c.type == "INTEGER")
      col.type = ColumnType::kInteger;
    else if (c.type == "TEXT")
      col.type = ColumnType::kText;
    else if (c.type != "REAL")
      not_a_store(path, "column " + c.name.substr(0, 40) + " of its runs table has type " +
                            c.type.substr(0, 20) + "; allowed: INTEGER, REAL or TEXT");
    if (c.pk != 0 || c.name == "point" || c.name == "record" || c.name == "checksum")
      not_a_store(path, "its runs table has a second " + c.name.substr(0, 40) + " column");
    columns.push_back(col);
  }
  StoreMetadata md = metadata_from_map(read_metadata_map(db), path);
  if (md.schema_version != Store::kSchemaVersion)
    throw InputError(path, "metadata.schema_version",
                     std::to_string(md.schema_version) + "; allowed: " +
                         std::to_string(Store::kSchemaVersion) + " (the header's user_version)");
  return md;
}

std::string describe_columns(const std::vector<Column>& columns) {
  std::vector<std::string> parts;
  for (const Column& c : columns) parts.push_back(c.name + " " + type_name(c.type));
  const std::string s = join(parts, ", ");
  return s.size() > 200 ? s.substr(0, 197) + "..." : s;
}

bool same_columns(const std::vector<Column>& a, const std::vector<Column>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].name != b[i].name || a[i].type != b[i].type) return false;
  return true;
}

void create_store(Db& db, const StoreMetadata& md, const std::vector<Column>& columns) {
  std::string create = "CREATE TABLE runs (point INTEGER PRIMARY KEY";
  for (const Column& c : columns) {
    AUVDX_ASSERT(c.name != "point" && c.name != "record" && c.name != "checksum",
                 "store: reserved column name");
    create += ", " + quote_ident(c.name) + " " + type_name(c.type);
  }
  create += ", record TEXT NOT NULL, checksum TEXT NOT NULL)";
  db.exec("BEGIN");
  db.exec("PRAGMA application_id = " + std::to_string(Store::kApplicationId));
  db.exec("PRAGMA user_version = " + std::to_string(Store::kSchemaVersion));
  write_metadata(db, md);
  db.exec(create);
  db.exec("COMMIT");
}

void set_pragmas(Db& db) {
  db.exec("PRAGMA journal_mode=WAL");
  db.exec("PRAGMA synchronous=NORMAL");
}

}  // namespace store_detail

using namespace store_detail;

namespace {

std::string short_dump(const json& j) {
  std::string s = canonical_json(j);
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

void collect_differences(const json& a, const json& b, const std::string& path,
                         std::vector<std::string>& out) {
  if (a == b) return;
  const std::string here = path.empty() ? "format" : path;
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : b.items()) {
      const std::string p = path.empty() ? k : path + "." + k;
      if (!a.contains(k))
        out.push_back(p + " (absent in DIR, now " + short_dump(v) + ")");
      else
        collect_differences(a[k], v, p, out);
    }
    for (const auto& [k, v] : a.items())
      if (!b.contains(k)) out.push_back((path.empty() ? k : path + "." + k) + " (no longer given)");
    return;
  }
  if (a.is_array() && b.is_array() && a.size() == b.size()) {
    for (std::size_t i = 0; i < a.size(); ++i)
      collect_differences(a[i], b[i], path + "[" + std::to_string(i) + "]", out);
    return;
  }
  if (a.is_array() && b.is_array()) {
    out.push_back(here + " (" + std::to_string(a.size()) + " values, now " +
                  std::to_string(b.size()) + ")");
    return;
  }
  out.push_back(here + " (was " + short_dump(a) + ", now " + short_dump(b) + ")");
}

}  // namespace

std::string ShardSpec::text() const {
  if (!active()) return "";
  return std::to_string(index) + "/" + std::to_string(count);
}

ShardSpec parse_shard(const std::string& text) {
  if (text.empty()) return {};
  const std::string allowed = "'" + text + "'; allowed: K/N with integers 1 <= K <= N <= 1000000";
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw InputError("--shard", "shard", "no '/' in " + allowed);
  auto number = [&](const std::string& s) -> std::size_t {
    if (s.empty() || s.size() > 7 || s.find_first_not_of("0123456789") != std::string::npos)
      throw InputError("--shard", "shard", "not a number in " + allowed);
    return static_cast<std::size_t>(std::stoul(s));
  };
  ShardSpec sh;
  sh.index = number(text.substr(0, slash));
  sh.count = number(text.substr(slash + 1));
  if (sh.index < 1 || sh.index > sh.count || sh.count > 1000000)
    throw InputError("--shard", "shard", "out of range: " + allowed);
  return sh;
}

void add_shard_option(CLI::App* sub, std::string& target) {
  sub->add_option("--shard", target,
                  "K/N: evaluate only the points p with p mod N = K-1 into DIR's store and "
                  "write no outputs; combine the N shard directories with auvdx merge")
      ->check(
          [](const std::string& v) {
            return v.empty() ? std::string(
                                   "an empty value (an unset shell variable?) is not a "
                                   "shard; allowed: K/N with integers 1 <= K <= N <= "
                                   "1000000, or no --shard for the whole study")
                             : std::string();
          },
          "K/N");
}

std::uint64_t fnv1a64(const std::string& s, std::uint64_t h) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

namespace {

/// The hash state after the part of every record checksum of a store that is the same for all
/// its records.
std::uint64_t checksum_basis(const StoreMetadata& md) {
  return fnv1a64("auvdx-record\n" + md.study + "\n" + canonical_json(md.fingerprint) + "\n");
}

std::string checksum_from(std::uint64_t basis, std::size_t point, const std::string& record) {
  return hex64(fnv1a64(record, fnv1a64(std::to_string(point) + "\n", basis)));
}

/// Every committed record of `db` by point, each with whether its checksum holds.
std::vector<StoredRecord> read_records(Db& db, std::uint64_t basis) {
  std::vector<StoredRecord> out;
  Stmt st(db, "SELECT point, record, checksum FROM runs ORDER BY point");
  while (st.step()) {
    const long long p = st.integer(0);
    if (p < 0) continue;
    StoredRecord r{static_cast<std::size_t>(p), st.text(1), false};
    r.intact = st.text(2) == checksum_from(basis, r.point, r.record);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

std::string record_checksum(const StoreMetadata& md, std::size_t point, const std::string& record) {
  return checksum_from(checksum_basis(md), point, record);
}

StoreMismatch::StoreMismatch(const std::string& path, const std::string& study,
                             std::string difference)
    : InputError(path, "metadata",
                 "this directory holds a different " + study + " study; differs in: " + difference +
                     ". Use another --out DIR, or delete DIR to start over"),
      difference_(std::move(difference)) {}

std::string dropped_notice(const std::string& study, const Store& store, std::size_t dropped) {
  const bool one = dropped == 1;
  return study + ": dropped " + std::to_string(dropped) + (one ? " record" : " records") + " of " +
         store.path() + " (edited, copied from another point or study, or not readable): " +
         (one ? "recomputing its point" : "recomputing their points");
}

std::vector<std::string> store_files() {
  return {"store.sqlite", "store.sqlite-wal", "store.sqlite-shm", "store.sqlite-journal"};
}

std::string store_path(const std::string& dir) {
  return dir + "/store.sqlite";
}

std::vector<std::string> command_line() {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  std::vector<std::string> args;
  std::size_t start = 0;
  while (start < all.size()) {
    std::size_t end = all.find('\0', start);
    if (end == std::string::npos) end = all.size();
    args.push_back(all.substr(start, end - start));
    start = end + 1;
  }
  if (!args.empty()) args.erase(args.begin());
  return args;
}

std::string canonical_json(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string describe_difference(const json& old_fp, const json& new_fp) {
  std::vector<std::string> diffs;
  collect_differences(old_fp, new_fp, "", diffs);
  if (diffs.empty()) return "nothing";
  const std::size_t shown = std::min<std::size_t>(diffs.size(), 6);
  std::vector<std::string> head(diffs.begin(), diffs.begin() + static_cast<long>(shown));
  std::string s = join(head, "; ");
  if (shown < diffs.size()) s += "; and " + std::to_string(diffs.size() - shown) + " more";
  return s;
}

StoreMetadata make_metadata(const std::string& study, const std::vector<std::string>& command,
                            const json& fingerprint, std::size_t points, const ShardSpec& shard) {
  StoreMetadata md;
  md.study = study;
  md.command = command;
  std::error_code ec;
  md.cwd = fs::current_path(ec).string();
  // Compared as stored: names with invalid UTF-8 are kept replaced.
  md.fingerprint = json::parse(canonical_json(fingerprint));
  md.points = points;
  md.shard = shard;
  md.tool_version = AUVDX_VERSION_STRING;
  md.schema_version = Store::kSchemaVersion;
  return md;
}

std::string shard_notice(const std::string& dir, const ShardSpec& shard, const EngineOutcome& o) {
  return "shard " + shard.text() + ": " + std::to_string(o.resumed + o.computed) + " of " +
         std::to_string(o.total) + " points of this shard stored in " + store_path(dir) + " (" +
         std::to_string(o.computed) + " computed now); a shard writes no outputs: " +
         (o.complete ? "when every shard is done, combine them with auvdx merge --out DIR "
                       "SHARD_DIR..."
                     : "run the same command again to finish it");
}

struct Store::Impl {
  Db db;
  std::unique_ptr<Stmt> put, erase;
  std::uint64_t basis = 0;  ///< checksum_basis of the store's metadata
  explicit Impl(const std::string& path)
      : db(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX |
                     SQLITE_OPEN_NOFOLLOW) {}
};

Store::Store(const std::string& dir, const StoreMetadata& meta,
             const std::vector<Column>& columns) {
  const std::string path = store_path(dir);
  StoreMetadata md = meta;
  md.tool_version = AUVDX_VERSION_STRING;
  md.schema_version = kSchemaVersion;
  check_store_files(path);
  std::error_code ec;
  // An empty file holds nothing (SQLite reads it as an empty database): it becomes the store.
  const bool exists = fs::exists(path, ec) && fs::file_size(path, ec) > 0;
  if (exists) {  // checked read-only first: a file that is not ours is never written
    Db ro(path, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, read_only_uri(path));
    std::vector<Column> have;
    const StoreMetadata old = read_checked(ro, have);
    const json a = comparable(old), b = comparable(md);
    if (a != b) throw StoreMismatch(path, old.study, describe_difference(a, b));
    if (!same_columns(have, columns))
      throw InputError(path, "runs",
                       "its columns (" + describe_columns(have) +
                           ") are not those this study writes (" + describe_columns(columns) +
                           "); allowed: a store written by this study (use another --out DIR)");
  }
  impl_ = std::make_unique<Impl>(path);
  impl_->basis = checksum_basis(md);
  Db& db = impl_->db;
  if (!exists) create_store(db, md, columns);
  set_pragmas(db);
  std::string ins = "INSERT OR REPLACE INTO runs (point";
  std::string qs = "?";
  for (const Column& c : columns) {
    ins += ", " + quote_ident(c.name);
    qs += ", ?";
  }
  ins += ", record, checksum) VALUES (" + qs + ", ?, ?)";
  impl_->put = std::make_unique<Stmt>(db, ins);
  impl_->erase = std::make_unique<Stmt>(db, "DELETE FROM runs WHERE point = ?");
}

Store::~Store() = default;

const std::string& Store::path() const {
  return impl_->db.path();
}

std::vector<StoredRecord> Store::records() const {
  return read_records(impl_->db, impl_->basis);
}

void Store::put(std::size_t point, const std::vector<Value>& values, const std::string& record) {
  Stmt& st = *impl_->put;
  st.bind(1, Value(static_cast<long long>(point)));
  int i = 2;
  for (const Value& v : values) st.bind(i++, v);
  st.bind(i++, Value(record));
  st.bind(i, Value(checksum_from(impl_->basis, point, record)));
  try {
    st.step();
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {  // the disk (full, a file-size limit)
    st.reset();
    throw std::runtime_error(std::string(e.what()) +
                             "; the points committed before are kept: make room and run the "
                             "same command again to resume");
  }
  st.reset();
}

void Store::erase(std::size_t point) {
  Stmt& st = *impl_->erase;
  st.bind(1, Value(static_cast<long long>(point)));
  st.step();
  st.reset();
}

namespace {

StoreMetadata read_existing(const std::string& path, std::vector<StoredRecord>* records) {
  check_store_files(path);
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "", "does not exist; allowed: a store written by auvdx");
  Db db(path, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, read_only_uri(path));
  std::vector<Column> columns;
  const StoreMetadata md = read_checked(db, columns);
  if (records) *records = read_records(db, checksum_basis(md));
  return md;
}

}  // namespace

StoreMetadata read_store_metadata(const std::string& path) {
  return read_existing(path, nullptr);
}

StoreMetadata read_store(const std::string& path, std::vector<StoredRecord>& records) {
  return read_existing(path, &records);
}

}  // namespace auvdx::studies
