// The results store (store.hpp): one SQLite file per output directory, WAL mode, written by
// one process; metadata checked on resume.
#include "auvdx/studies/store.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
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

Db::Db(const std::string& path, int flags) : path_(path) {
  if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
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

std::map<std::string, std::string> read_metadata_map(Db& db) {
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
  try {
    md.schema_version = std::stoi(get("schema_version"));
    md.tool_version = get("tool_version");
    md.study = get("study");
    md.command = json::parse(get("command")).get<std::vector<std::string>>();
    md.cwd = get("cwd");
    md.fingerprint = json::parse(get("fingerprint"));
    md.points = static_cast<std::size_t>(std::stoull(get("points")));
    md.shard = parse_shard(get("shard"));
  } catch (const InputError&) {
    throw;
  } catch (const std::exception&) {
    throw InputError(path, "metadata", "is malformed; allowed: a store written by auvdx");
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

void set_pragmas(Db& db) {
  db.exec("PRAGMA journal_mode=WAL");
  db.exec("PRAGMA synchronous=NORMAL");
}

}  // namespace store_detail

using namespace store_detail;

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
                  "write no outputs; combine the N shard directories with auvdx merge");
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
  explicit Impl(const std::string& path)
      : db(path, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_FULLMUTEX) {}
};

Store::Store(const std::string& dir, const StoreMetadata& meta,
             const std::vector<Column>& columns) {
  const std::string path = store_path(dir);
  impl_ = std::make_unique<Impl>(path);
  Db& db = impl_->db;
  StoreMetadata md = meta;
  md.tool_version = AUVDX_VERSION_STRING;
  md.schema_version = kSchemaVersion;
  if (has_table(db, "metadata")) {
    const StoreMetadata old = metadata_from_map(read_metadata_map(db), path);
    const json a = comparable(old), b = comparable(md);
    if (a != b)
      throw InputError(path, "metadata",
                       "this directory holds a different " + old.study +
                           " study; differs in: " + describe_difference(a, b) +
                           ". Use another --out DIR, or delete DIR to start over");
    if (!has_table(db, "runs"))
      throw InputError(path, "runs", "missing; allowed: a store written by auvdx");
    set_pragmas(db);
  } else {
    set_pragmas(db);
    std::string create = "CREATE TABLE runs (point INTEGER PRIMARY KEY";
    for (const Column& c : columns) {
      AUVDX_ASSERT(c.name != "point" && c.name != "record", "store: reserved column name");
      create += ", " + quote_ident(c.name) + " " + type_name(c.type);
    }
    create += ", record TEXT NOT NULL)";
    db.exec("BEGIN");
    write_metadata(db, md);
    db.exec(create);
    db.exec("COMMIT");
  }
  std::string ins = "INSERT OR REPLACE INTO runs (point";
  std::string qs = "?";
  for (const Column& c : columns) {
    ins += ", " + quote_ident(c.name);
    qs += ", ?";
  }
  ins += ", record) VALUES (" + qs + ", ?)";
  impl_->put = std::make_unique<Stmt>(db, ins);
  impl_->erase = std::make_unique<Stmt>(db, "DELETE FROM runs WHERE point = ?");
}

Store::~Store() = default;

const std::string& Store::path() const {
  return impl_->db.path();
}

std::vector<std::pair<std::size_t, std::string>> Store::records() const {
  std::vector<std::pair<std::size_t, std::string>> out;
  Stmt st(impl_->db, "SELECT point, record FROM runs ORDER BY point");
  while (st.step()) {
    const long long p = st.integer(0);
    if (p < 0) continue;
    out.emplace_back(static_cast<std::size_t>(p), st.text(1));
  }
  return out;
}

void Store::put(std::size_t point, const std::vector<Value>& values, const std::string& record) {
  Stmt& st = *impl_->put;
  st.bind(1, Value(static_cast<long long>(point)));
  int i = 2;
  for (const Value& v : values) st.bind(i++, v);
  st.bind(i, Value(record));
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

StoreMetadata read_store_metadata(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError(path, "", "does not exist; allowed: a store written by auvdx");
  Db db(path, SQLITE_OPEN_READONLY);
  if (!has_table(db, "metadata") || !has_table(db, "runs"))
    throw InputError(path, "", "is not an auvdx store (no metadata or runs table)");
  return metadata_from_map(read_metadata_map(db), path);
}

}  // namespace auvdx::studies
