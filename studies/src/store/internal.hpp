#pragma once
// Thin RAII wrappers over the SQLite C API shared by the store's source files (not part of the
// public API).
#include <map>
#include <string>

#include "auvdx/studies/store.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace auvdx::studies::store_detail {

/// One connection. Open errors are InputErrors naming the file; a file that is not SQLite is
/// an InputError ("is not an auvdx store"); other SQLite errors are runtime errors. `path`
/// names the file in messages; `filename` is what SQLite opens (a file: URI with
/// SQLITE_OPEN_URI), `path` when empty.
class Db {
 public:
  Db(const std::string& path, int flags, const std::string& filename = "");
  ~Db();
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;
  sqlite3* handle() { return db_; }
  const std::string& path() const { return path_; }
  void exec(const std::string& sql);
  [[noreturn]] void fail(int rc, const std::string& what) const;

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

/// One prepared statement; bind() indices start at 1, column indices at 0.
class Stmt {
 public:
  Stmt(Db& db, const std::string& sql);
  ~Stmt();
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  bool step();  ///< true while a row is available
  void reset();
  void bind(int i, const Value& v);
  long long integer(int col) const;
  std::string text(int col) const;

 private:
  Db* db_;
  sqlite3_stmt* st_ = nullptr;
};

std::string quote_ident(const std::string& name);
bool has_table(Db& db, const std::string& name);
/// Deepest nesting of JSON arrays/objects outside strings (bounded work for any text).
int nesting_depth(const std::string& s);
/// The file: URI that opens `path` read-only and creates nothing beside it: immutable when it
/// has no -wal file (no writer holds it and nothing waits to be checkpointed), else mode=ro.
std::string read_only_uri(const std::string& path);
/// Refuses (InputError) a store path, or its -wal, -shm or -journal, that exists and is not
/// a regular file (a symbolic link, a device, a directory).
void check_store_files(const std::string& path);
/// The checks of a store opened read-only (store.hpp): header, metadata, runs table. Returns
/// the metadata; `columns` receives the study's columns of the runs table.
StoreMetadata read_checked(Db& db, std::vector<Column>& columns);
/// Creates the schema of a new store (header, metadata, runs) in one transaction.
void create_store(Db& db, const StoreMetadata& md, const std::vector<Column>& columns);
/// "a REAL, b TEXT" for messages.
std::string describe_columns(const std::vector<Column>& columns);
bool same_columns(const std::vector<Column>& a, const std::vector<Column>& b);
/// The metadata entries a resume (and merge) compares, as JSON.
nlohmann::json comparable(const StoreMetadata& md);
void set_pragmas(Db& db);

}  // namespace auvdx::studies::store_detail
