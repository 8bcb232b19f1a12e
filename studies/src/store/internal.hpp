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
/// an InputError ("is not an auvdx store"); other SQLite errors are runtime errors.
class Db {
 public:
  Db(const std::string& path, int flags);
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
std::map<std::string, std::string> read_metadata_map(Db& db);
StoreMetadata metadata_from_map(const std::map<std::string, std::string>& m,
                                const std::string& path);
void write_metadata(Db& db, const StoreMetadata& md);
/// The metadata entries a resume (and merge) compares, as JSON.
nlohmann::json comparable(const StoreMetadata& md);
void set_pragmas(Db& db);

}  // namespace auvdx::studies::store_detail
