#pragma once
/// \file store.hpp
/// The results store of every study: one SQLite file per output directory, DIR/store.sqlite,
/// written by one process (the writer: the only process of a plain run, MPI rank 0), in WAL
/// mode, each committed point its own transaction (synchronous=NORMAL: a crash or kill -9 of
/// the process loses at most the points in flight; a power loss may also lose the last
/// transactions, never corrupt the file). Resume reads what is there.
///
/// A store is data auvdx did not necessarily write (directories travel: shards come back from
/// a cluster, a store is copied between machines), so nothing in it is trusted:
///   - It is auvdx's only when its header says so: PRAGMA application_id = 0x61757678
///     ("auvx", Store::kApplicationId) and PRAGMA user_version = the schema version, both set
///     at creation. Every open (resume, merge) first opens the file read-only and checks the
///     header, the metadata and the runs table's columns; a file that is not an auvdx store
///     (another application's SQLite database, another schema) is refused with an InputError
///     "… is not an auvdx store …" and never modified; a store of an older schema is refused
///     naming both versions. DIR/store.sqlite (and its -wal, -shm, -journal) must be regular
///     files: a symbolic link, a device or a directory there is refused.
///   - Every record carries a checksum bound to its study and point (see runs below): a record
///     edited, copied from another point or from another study is refused, never decoded, and
///     its point computed again (the run says how many). The checksum is FNV-1a, not a
///     signature: it catches copies and edits, not someone who recomputes it.
///   - Decoders (Study::decode) read records through RecordReader, which bounds their size and
///     nesting and checks every field's type and count, so no record can crash a reader.
///
/// Schema (schema_version 2; application_id 0x61757678, user_version 2):
///   metadata(key TEXT PRIMARY KEY, value TEXT) with the keys
///     schema_version  "2"
///     tool_version    AUVDX_VERSION_STRING of the writer
///     study           the command's name, e.g. "sweep"
///     command         the command line after the executable, a JSON array of strings
///     cwd             the working directory the command ran in (paths in it are relative to
///                     it: merge parses the recorded command and reads its input files there
///                     when that directory exists, else in its own; it writes only under its
///                     --out, given to the study as an absolute path)
///     fingerprint     canonical JSON (keys sorted, no spaces) of the study's RESOLVED inputs
///     points          number of points of the whole study (all shards)
///     shard           "K/N" for a --shard run, "" otherwise
///   runs(point INTEGER PRIMARY KEY, <the study's columns, typed>, record TEXT NOT NULL,
///        checksum TEXT NOT NULL)
///     one row per committed point; the columns are for queries (sqlite3 DIR/store.sqlite …),
///     `record` is the study's encoding of the result (Study::encode), what resume decodes;
///     `checksum` the 16 hex digits of fnv1a64 of "auvdx-record\n" study "\n" fingerprint "\n"
///     point "\n" record (record_checksum).
///
/// Resume: a store whose schema_version, tool_version, study, fingerprint, points or shard
/// differ from the command's is refused with a StoreMismatch (an InputError) naming
/// DIR/store.sqlite and each differing entry, "a.b (was X, now Y)". The command line and cwd
/// are recorded, not compared (--jobs and the spelling of a path do not change results; the
/// fingerprint covers what does).
///
/// Shards: `--shard K/N` (1 ≤ K ≤ N) evaluates the points p with p mod N = K − 1 into its own
/// DIR; such a run writes no outputs (it is incomplete by design) and says so. `auvdx merge
/// --out DIR SHARD_DIR…` (merge.hpp) opens the shards read-only, checks that they agree
/// (fingerprint, study, version, N, runs columns), do not overlap and hold every point exactly
/// once, builds DIR/store.sqlite from them and runs the study in its own process on it: every
/// point is already stored, so it only writes the outputs — the same bytes as an unsharded
/// run. merge never runs a recorded command: the recorded arguments are data, checked against
/// an allow-list of the study's inputs (merge.hpp).
///
/// How a study adopts it: it describes itself as a StudyPlan (study.hpp) — its points with an
/// `encode`/`decode` pair (decode(encode(r)) == r, bit for bit for every number, through
/// RecordWriter and RecordReader, so that a record edited by hand is refused and no text can
/// crash a decoder), the fingerprint JSON of its RESOLVED inputs (values, not file names) and
/// its query columns with `values`, which maps a point and its result to one Value per
/// column — and runs it with run_plan and an ExecutionOptions whose store_dir is DIR. The
/// writer holds DIR's OutputSet (lock), with store_files() in its `kept` names, while it
/// runs; run_plan calls run_stored_study below on every process (it is collective under MPI);
/// only the writer opens the store. When the outcome is complete and the shard is not active,
/// the writer writes the outputs; a sharded run writes nothing and says so (shard_notice).
#include <CLI/CLI.hpp>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "auvdx/core/engine.hpp"
#include "auvdx/core/errors.hpp"

namespace auvdx::studies {

enum class ColumnType { kInteger, kReal, kText };

/// A query column of the runs table (quoted in SQL, so any name but `point` and `record`).
struct Column {
  std::string name;
  ColumnType type = ColumnType::kReal;
};

/// A column value: NULL, INTEGER, REAL (NaN is stored as NULL) or TEXT.
using Value = std::variant<std::monostate, long long, double, std::string>;

/// Which points a run evaluates: all, or those with point mod count = index − 1.
struct ShardSpec {
  std::size_t index = 0;  ///< K, 1-based; 0 when not sharded
  std::size_t count = 0;  ///< N; 0 when not sharded
  bool active() const { return count > 0; }
  bool owns(std::size_t point) const { return !active() || point % count == index - 1; }
  /// "K/N", or "" when not sharded.
  std::string text() const;
};
/// Parses "K/N" (1 ≤ K ≤ N ≤ 1000000); "" (the option not given, or a store's "unsharded")
/// gives an inactive spec. InputError("--shard", …).
ShardSpec parse_shard(const std::string& text);
/// Registers `--shard K/N` on a study's subcommand (the text is parsed by parse_shard). An
/// empty value (`--shard ''`, an unset shell variable) is refused at parse time, naming
/// --shard and the form K/N: only leaving the option out means "not sharded".
void add_shard_option(CLI::App* sub, std::string& target);

/// FNV-1a, 64 bit, of `text`, continuing from `h` (the FNV offset basis by default).
std::uint64_t fnv1a64(const std::string& text, std::uint64_t h = 1469598103934665603ULL);

/// The file names the store may leave in DIR (for OutputSet's `kept` list).
std::vector<std::string> store_files();
/// DIR/store.sqlite.
std::string store_path(const std::string& dir);
/// The arguments of this process after the executable (from /proc/self/cmdline).
std::vector<std::string> command_line();
/// Canonical JSON text of a fingerprint (keys sorted, no spaces, invalid UTF-8 replaced).
std::string canonical_json(const nlohmann::json& j);
/// "a.b (was X, now Y); …" for the entries that differ (at most six, then "and N more").
std::string describe_difference(const nlohmann::json& old_fp, const nlohmann::json& new_fp);

/// The metadata of a store (see the file comment).
struct StoreMetadata {
  std::string study;
  std::vector<std::string> command;
  std::string cwd;
  nlohmann::json fingerprint;
  std::size_t points = 0;
  ShardSpec shard;
  std::string tool_version;  ///< set by the Store (the running version) when written
  int schema_version = 2;
};

/// The checksum of the record of `point` in a store of `md`'s study and fingerprint (16 hex
/// digits; see the file comment).
std::string record_checksum(const StoreMetadata& md, std::size_t point, const std::string& record);

/// A committed record, and whether its checksum binds it to this store's study and point.
struct StoredRecord {
  std::size_t point = 0;
  std::string record;
  bool intact = false;
};

/// A store whose metadata differ from the command's (resume of another study in DIR).
/// `difference` is the describe_difference text of the compared metadata.
class StoreMismatch : public InputError {
 public:
  StoreMismatch(const std::string& path, const std::string& study, std::string difference);
  const std::string& difference() const { return difference_; }

 private:
  std::string difference_;
};

/// A store opened by its writer. Not thread-safe: the engine serialises commits.
class Store {
 public:
  static constexpr int kSchemaVersion = 2;
  static constexpr std::uint32_t kApplicationId = 0x61757678;  // "auvx"
  /// Opens DIR/store.sqlite, creating it with `meta` and `columns` when absent (or an empty
  /// file); refuses a store whose metadata differ (StoreMismatch, see the file comment), whose
  /// runs table has other columns, or a file that is not an auvdx store (InputError naming the
  /// file; such a file is only ever opened read-only).
  Store(const std::string& dir, const StoreMetadata& meta, const std::vector<Column>& columns);
  ~Store();
  Store(const Store&) = delete;
  Store& operator=(const Store&) = delete;

  /// Every committed record, by point, each with whether its checksum holds.
  std::vector<StoredRecord> records() const;
  /// Commits one point with its checksum (one transaction; replaces a row of the same point).
  void put(std::size_t point, const std::vector<Value>& values, const std::string& record);
  /// Removes a point (its record was refused or could not be decoded; it is computed again).
  void erase(std::size_t point);
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads the metadata of an existing store read-only, after the checks of the file comment
/// (InputError when it is not an auvdx store of this schema). Creates no file beside it.
StoreMetadata read_store_metadata(const std::string& path);
/// The metadata and every committed record of an existing store (by point, each with whether
/// its checksum holds), read read-only after the checks of read_store_metadata. Creates no file
/// beside it and writes nothing.
StoreMetadata read_store(const std::string& path, std::vector<StoredRecord>& records);

/// The metadata of the shards' stores, read read-only, once they are checked to be the shards
/// of one study of this auvdx version with the same runs columns, not overlapping and holding
/// every point exactly once. Refusals are InputErrors naming the shard dir and what differs,
/// the overlapping point, or the count and first few missing points. Writes nothing.
std::vector<StoreMetadata> read_shards(const std::vector<std::string>& shard_dirs);

/// Builds out_dir/store.sqlite from the stores of `shard_dirs` (checked by read_shards; read
/// only) and returns the merged metadata (shard inactive; its command, recorded as data, the
/// first shard's without --shard and with --out out_dir). Refuses an out_dir that holds a
/// store. Writes nothing on refusal and nothing but out_dir/store.sqlite otherwise.
StoreMetadata merge_stores(const std::string& out_dir, const std::vector<std::string>& shard_dirs);

/// The one codec of a stored record (Study::encode / Study::decode of every study): one JSON
/// object on one line, versioned ("v": kVersion) and checksummed ("checksum": the 16 hex digits
/// of fnv1a64 of the object's text without it), so a record edited by hand, truncated or
/// written by another version is refused, never decoded. Every number round-trips bit for bit:
/// a finite number as JSON's shortest exact form, NaN as null, ±infinity as "inf" / "-inf".
/// A field may have any key but "v" and "checksum" (asserted).
class RecordWriter {
 public:
  static constexpr int kVersion = 1;
  RecordWriter& text(const char* key, const std::string& v);
  RecordWriter& number(const char* key, double v);
  RecordWriter& integer(const char* key, long long v);
  RecordWriter& numbers(const char* key, const std::vector<double>& v);
  /// Many numbers as one string: each number's 8-byte bit pattern (little-endian), base64.
  /// Every value is kept as it is (NaN payloads too) in 10.7 bytes, written and read without
  /// formatting: for long series (a run's time series), where numbers() costs more than the
  /// run itself.
  RecordWriter& doubles(const char* key, const std::vector<double>& v);
  /// The record's text (the fields, "v" and "checksum").
  std::string str() const;

 private:
  nlohmann::json j_ = nlohmann::json::object();
};

/// Reading a record that anyone may have edited: at most `max_bytes` (1 MiB unless the study
/// bounds its records otherwise, e.g. by the samples its runs can have), nesting at most 4
/// deep, an object of RecordWriter's version whose checksum holds; every accessor checks the
/// field's presence, type and count and throws InputError("store record", key, …) otherwise.
/// Never crashes or hangs on any text.
class RecordReader {
 public:
  static constexpr std::size_t kMaxBytes = 1 << 20;
  explicit RecordReader(const std::string& text, std::size_t max_bytes = kMaxBytes);
  bool has(const char* key) const;
  std::string text(const char* key) const;
  /// A number (null: NaN; "inf" / "-inf": ±infinity).
  double number(const char* key) const;
  long long integer(const char* key) const;
  /// An array of exactly `count` numbers (elements as number()).
  std::vector<double> numbers(const char* key, std::size_t count) const;
  /// An array of numbers whose size is one of `counts`.
  std::vector<double> numbers(const char* key, std::initializer_list<std::size_t> counts) const;
  /// Exactly `count` numbers written by RecordWriter::doubles.
  std::vector<double> doubles(const char* key, std::size_t count) const;

 private:
  const nlohmann::json& field(const char* key) const;
  nlohmann::json j_;
};

/// What a study needs from the store (see the contract in the file comment).
template <class R>
struct StoreSpec {
  std::string dir;
  std::string study;  ///< the command's name, e.g. "sweep"
  /// The command line to record; empty: command_line() of this process.
  std::vector<std::string> command;
  nlohmann::json fingerprint;
  ShardSpec shard;
  std::vector<Column> columns;
  /// One Value per column for a committed point.
  std::function<std::vector<Value>(std::size_t point, const R& result)> values;
  /// One-line notices for the user (records dropped because they did not decode).
  std::function<void(const std::string&)> notice;
  /// Called on the writer after the store is read, before any evaluation, with the number of
  /// points of the shard already stored and still to compute (e.g. to start a Progress).
  std::function<void(std::size_t resumed, std::size_t to_run)> on_start;
};

struct StoredOutcome : EngineOutcome {
  /// Stored records refused (checksum of another point or study, edited, not decodable) and
  /// computed again.
  std::size_t dropped = 0;
};

/// The metadata a spec records for a study of `points` points.
StoreMetadata make_metadata(const std::string& study, const std::vector<std::string>& command,
                            const nlohmann::json& fingerprint, std::size_t points,
                            const ShardSpec& shard);

/// The sentence a run prints when it refused `dropped` stored records of `store`.
std::string dropped_notice(const std::string& study, const Store& store, std::size_t dropped);

/// The sentence a sharded run prints instead of writing outputs.
std::string shard_notice(const std::string& dir, const ShardSpec& shard, const EngineOutcome& o);

/// Loads what DIR's store holds, evaluates the missing points of the shard on eo.backend,
/// commits each into the store as it finishes (writer only), and returns with `stored`
/// holding every stored result (on every process). Collective under MPI.
template <class R>
StoredOutcome run_stored_study(const Study<R>& study, const StoreSpec<R>& spec,
                               std::vector<std::optional<R>>& stored, EngineOptions eo) {
  AUVDX_ASSERT(study.encode && study.decode && spec.values, "run_stored_study: codec and values");
  const bool writer = eo.backend == nullptr || eo.backend->writer();
  StoredOutcome out;
  stored.assign(study.size, std::nullopt);
  std::unique_ptr<Store> store;
  if (writer) {
    AUVDX_ASSERT(!spec.dir.empty(), "run_stored_study: a store needs its directory");
    store = std::make_unique<Store>(
        spec.dir,
        make_metadata(spec.study, spec.command.empty() ? command_line() : spec.command,
                      spec.fingerprint, study.size, spec.shard),
        spec.columns);
    for (const StoredRecord& r : store->records()) {
      bool ok = r.intact && r.point < study.size && spec.shard.owns(r.point);
      if (ok) {
        try {
          stored[r.point] = study.decode(r.record);
        } catch (const std::exception&) {
          ok = false;
        }
      }
      if (!ok) {
        store->erase(r.point);
        ++out.dropped;
      }
    }
    if (out.dropped > 0 && spec.notice)
      spec.notice(dropped_notice(spec.study, *store, out.dropped));
  }
  if (writer && spec.on_start) {
    std::size_t selected = 0, have = 0;
    for (std::size_t p = 0; p < study.size; ++p) {
      if (!spec.shard.owns(p) || (eo.select && !eo.select(p))) continue;
      ++selected;
      have += stored[p] ? 1 : 0;
    }
    spec.on_start(have, selected - have);
  }
  Study<R> s = study;
  s.on_result = [&](std::size_t p, const R& r) {
    store->put(p, spec.values(p, r), study.encode(r));
    if (study.on_result) study.on_result(p, r);
  };
  if (spec.shard.active()) {
    const ShardSpec shard = spec.shard;
    std::function<bool(std::size_t)> outer = eo.select;
    eo.select = [shard, outer](std::size_t p) { return shard.owns(p) && (!outer || outer(p)); };
  }
  static_cast<EngineOutcome&>(out) = run_study(s, stored, eo);
  return out;
}

}  // namespace auvdx::studies
