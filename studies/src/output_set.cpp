// Output sets: one writer per directory (flock), staging, journaled commit and recovery.
// Every name read back from DIR (a manifest, a journal, a directory listing) is checked to be
// a file of DIR before anything is moved or deleted: DIR may have been copied from elsewhere.
#include "auvdx/studies/output_set.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "auvdx/core/errors.hpp"

namespace auvdx::studies {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kLockName = ".auvdx.lock";
constexpr const char* kManifest = "manifest.json";
constexpr const char* kFormat = "auvdx-output-set-1";
constexpr const char* kStagingPrefix = ".staging-";
constexpr const char* kPreviousPrefix = ".previous-";
constexpr const char* kAsideMarker = ".old-set-aside";  ///< step 1 of a commit is complete
constexpr const char* kRepair = "run the same auvdx command again to restore it";

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A text read from DIR, quoted for a message (control characters escaped).
std::string quote_text(const std::string& s) {
  return json(s).dump(-1, ' ', false, json::error_handler_t::replace);
}

fs::file_type type_of(const fs::path& p) {
  std::error_code ec;
  return fs::symlink_status(p, ec).type();  // never follows a symbolic link
}

/// Why `name` is not a plain relative path ("" when it is): no component empty, "." or "..".
std::string syntax_reason(const std::string& name) {
  if (name.empty()) return "an empty name";
  if (name.find('\0') != std::string::npos) return "a name holding a NUL character";
  if (name.front() == '/') return "an absolute path";
  std::size_t b = 0;
  while (true) {
    const std::size_t e = name.find('/', b);
    const std::string part = name.substr(b, e == std::string::npos ? e : e - b);
    if (part.empty() || part == "." || part == "..") return "a path through '" + part + "'";
    if (e == std::string::npos) return "";
    b = e + 1;
  }
}

/// Why `name` cannot be acted on as a file of `dir` ("" when it can): a plain relative path
/// (syntax_reason), every directory on the way a real directory of `dir` (not a symbolic
/// link) and the file itself, if present, a regular file.
std::string outside_reason(const fs::path& dir, const std::string& name) {
  const std::string bad = syntax_reason(name);
  if (!bad.empty()) return bad;
  fs::path p = dir;
  std::size_t b = 0;
  while (true) {
    const std::size_t e = name.find('/', b);
    p /= name.substr(b, e == std::string::npos ? e : e - b);
    const fs::file_type t = type_of(p);
    if (t == fs::file_type::not_found) return "";  // nothing there to move or delete
    if (t == fs::file_type::symlink) return p.string() + " is a symbolic link";
    if (e == std::string::npos) {
      return t == fs::file_type::regular ? "" : p.string() + " is not a regular file";
    }
    if (t != fs::file_type::directory) return p.string() + " is not a directory";
    b = e + 1;
  }
}

/// A file name of a set as auvdx writes it: no leading dot, not a bookkeeping name.
bool set_file_name(const std::string& name) {
  return !name.empty() && name.rfind("manifest", 0) != 0 && name != kLockName &&
         name.front() != '.';
}

/// Refuses `name` (read from `source`) unless it is a file of `dir` (outside_reason).
void check_inside(const fs::path& dir, const std::string& name, const std::string& source,
                  const std::string& key) {
  std::string why = outside_reason(dir, name);
  if (why.empty() && !set_file_name(name)) why = "a bookkeeping name";
  if (why.empty()) return;
  throw InputError(source, key,
                   "entry " + quote_text(name) + " is not a file of " + dir.string() + " (" + why +
                       "); nothing was moved or deleted; allowed: relative names of regular "
                       "files in the directory, as auvdx writes them (this one was not written "
                       "by auvdx: remove it or choose another --out)");
}

/// DIR's manifest of one set: absent, or checked (format, every entry a file of DIR).
struct Manifest {
  bool present = false;
  std::string command, transaction;
  std::vector<std::string> files;
};

Manifest read_manifest(const fs::path& path, const fs::path& dir) {
  Manifest m;
  const fs::file_type t = type_of(path);
  if (t == fs::file_type::not_found) return m;
  const std::string src = path.string();
  const std::string allowed =
      "; allowed: an output-set manifest auvdx wrote (move it away or "
      "choose another --out)";
  if (t != fs::file_type::regular) throw InputError(src, "", "is not a regular file" + allowed);
  try {
    const json j = json::parse(read_text(path));
    if (j.at("format").get<std::string>() != kFormat) throw std::runtime_error("format");
    m.command = j.at("command").get<std::string>();
    m.transaction = j.at("transaction").get<std::string>();
    for (const auto& f : j.at("files")) m.files.push_back(f.get<std::string>());
  } catch (const std::exception&) {
    throw InputError(src, "",
                     std::string("is not an auvdx output-set manifest (") + kFormat +
                         " with format, command, transaction and files)" + allowed);
  }
  for (const std::string& f : m.files) check_inside(dir, f, src, "files");
  m.present = true;
  return m;
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

/// Flushes a file or directory to disk; throws on failure (a full or failing disk).
void sync_path(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  const int err = errno;
  if (fd >= 0) ::close(fd);
  if (!ok)
    throw std::runtime_error(p.string() + ": cannot be flushed to disk: " + std::strerror(err));
}

/// Writes a whole file and flushes it to disk, or throws naming it.
void write_synced(const fs::path& p, const std::string& content) {
  {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << content;
    out.close();
    if (!out) {
      throw std::runtime_error(p.string() + ": write failed (" + std::strerror(errno) + ")");
    }
  }
  sync_path(p);
}

void move_file(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::rename(from, to);
}

std::string manifest_name(const std::string& set_name) {
  return set_name.empty() ? std::string(kManifest) : "manifest-" + set_name + ".json";
}

/// True when `name` is prefix + tag + a process id (digits only).
bool is_journal_of(const std::string& name, const std::string& prefix, const std::string& tag) {
  const std::string head = prefix + tag;
  if (name.size() <= head.size() || name.rfind(head, 0) != 0) return false;
  return std::all_of(name.begin() + static_cast<long>(head.size()), name.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

/// The entries of a directory, listed before any is removed or renamed.
std::vector<fs::directory_entry> entries_of(const std::string& dir) {
  std::vector<fs::directory_entry> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e);
  return out;
}

/// The files a journal directory holds (relative names), each checked to be a regular file
/// there and a file of `dir` where it goes back; symbolic links are never followed. The
/// marker and the set's manifest are its bookkeeping.
std::vector<std::string> journal_files(const fs::path& journal, const fs::path& dir,
                                       const std::string& manifest) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(journal)) {
    const fs::file_type t = type_of(e.path());
    if (t == fs::file_type::directory) continue;
    if (t != fs::file_type::regular) {
      throw InputError(e.path().string(), "",
                       "is not a regular file; nothing was moved or deleted; allowed: the "
                       "files an interrupted auvdx commit set aside (remove this journal "
                       "directory if you did not expect it, or choose another --out)");
    }
    const std::string rel = e.path().lexically_relative(journal).string();
    if (rel != kAsideMarker && rel != manifest) check_inside(dir, rel, journal.string(), "");
    out.push_back(rel);
  }
  return out;
}

/// Undoes the renames of a failed commit, newest first: the new files back into staging,
/// then the marker removed (an undo interrupted after that is recovered as "old set aside"),
/// then the old set back into DIR. Stops at the first failure, leaving a journal state the
/// next OutputSet recovers; true when everything was undone (the journal is then removed).
bool undo(const std::vector<std::pair<fs::path, fs::path>>& moved, std::size_t aside,
          const fs::path& previous) {
  std::error_code ec;
  for (std::size_t i = moved.size(); i-- > 0;) {
    if (i + 1 == aside) {
      fs::remove(previous / kAsideMarker, ec);
      if (ec) return false;
    }
    fs::rename(moved[i].second, moved[i].first, ec);
    if (ec) return false;
  }
  fs::remove(previous / kAsideMarker, ec);
  if (ec) return false;
  fs::remove_all(previous, ec);
  return !ec;
}

}  // namespace

std::vector<std::string> manifest_files(const std::string& dir, const std::string& set_name) {
  return read_manifest(fs::path(dir) / manifest_name(set_name), dir).files;
}

void require_clean_journal(const std::string& dir, const std::string& set_name,
                           const std::string& writer) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const std::string tag = set_name.empty() ? std::string() : set_name + "-";
  for (const auto& e : entries_of(dir)) {
    const std::string n = e.path().filename().string();
    if (!is_journal_of(n, kPreviousPrefix, tag)) continue;
    throw InputError(dir, "",
                     "holds an interrupted commit of its output set (" + n +
                         "), so its files may be a mix of two runs; allowed: a directory "
                         "whose last commit completed (run the '" +
                         writer + "' command that wrote it again to restore it)");
  }
}

OutputSet::OutputSet(std::string dir, std::string command, std::vector<std::string> kept,
                     std::string set_name, bool replace)
    : dir_(std::move(dir)),
      command_(std::move(command)),
      manifest_(manifest_name(set_name)),
      tag_(set_name.empty() ? std::string() : set_name + "-"),
      kept_(std::move(kept)),
      replace_(replace) {
  AUVDX_ASSERT(set_name.find('/') == std::string::npos && set_name.rfind('.', 0) != 0,
               "a set name is a plain file name");
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec)) {
    throw InputError(dir_, "", "exists and is not a directory; allowed: an output directory");
  }
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_, "", "cannot be created: " + ec.message());
  const std::string lock_path = (fs::path(dir_) / kLockName).string();
  // O_NOFOLLOW: a lock file planted as a symbolic link must not truncate its target.
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (lock_fd_ < 0) {
    throw InputError(lock_path, "",
                     std::string("cannot be written: ") + std::strerror(errno) +
                         "; allowed: a regular file auvdx creates");
  }
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string holder = read_text(lock_path);
    ::close(lock_fd_);
    lock_fd_ = -1;
    throw InputError(dir_, "",
                     "another auvdx process (pid " + (holder.empty() ? "unknown" : holder) +
                         ") is writing this directory; allowed: one process per output "
                         "directory — wait for it or choose another --out");
  }
  const std::string pid = std::to_string(::getpid());
  if (::ftruncate(lock_fd_, 0) != 0 || ::write(lock_fd_, pid.data(), pid.size()) < 0) {
    // The pid is informational; the lock itself is held.
  }
  // A refused directory is not left locked: the destructor does not run after a throw here.
  struct Unlock {
    int& fd;
    bool armed = true;
    ~Unlock() {
      if (!armed) return;
      ::close(fd);
      fd = -1;
    }
  } unlock{lock_fd_};
  recover();
  const Manifest current = read_manifest(fs::path(dir_) / manifest_, dir_);
  if (current.present && current.command != command_ && !replace_) {
    throw InputError(dir_, "",
                     "holds the output set of " + quote_text(current.command) + " (" + manifest_ +
                         "), which " + quote_text(command_) +
                         " would replace; allowed: a new directory, one this command wrote, or "
                         "--replace to replace that set");
  }
  // Stale staging of this set, and temp files auvdx's atomic writes leave beside a file of
  // this set when killed ("NAME.tmp" or "NAME.tmp.PID").
  old_files_ = current.files;
  std::vector<std::string> own = current.files;
  own.insert(own.end(), kept_.begin(), kept_.end());
  for (const auto& e : entries_of(dir_)) {
    const std::string n = e.path().filename().string();
    const fs::file_type t = type_of(e.path());
    // remove_all never follows a link: a planted staging link is removed, not its target.
    bool stale = is_journal_of(n, kStagingPrefix, tag_);
    const std::size_t tmp = n.rfind(".tmp");
    if (!stale && tmp != std::string::npos && t == fs::file_type::regular) {
      const std::string rest = n.substr(tmp + 4);
      const bool pid_suffix =
          rest.empty() || (rest[0] == '.' && rest.size() > 1 &&
                           std::all_of(rest.begin() + 1, rest.end(), ::isdigit));
      stale = pid_suffix && contains(own, n.substr(0, tmp));
    }
    if (stale) fs::remove_all(e.path(), ec);
  }
  staging_ = (fs::path(dir_) / (kStagingPrefix + tag_ + pid)).string();
  fs::create_directory(staging_, ec);
  if (ec || type_of(staging_) != fs::file_type::directory) {
    throw InputError(dir_, "", "cannot be written: " + (ec ? ec.message() : staging_ + " exists"));
  }
  unlock.armed = false;
}

void OutputSet::recover() {
  // Recover what an interrupted commit left. Every name is checked before anything moves.
  const fs::path dir(dir_);
  for (const auto& e : entries_of(dir_)) {
    const std::string n = e.path().filename().string();
    if (!is_journal_of(n, kPreviousPrefix, tag_)) continue;
    if (type_of(e.path()) != fs::file_type::directory) {
      throw InputError(e.path().string(), "",
                       "is not a directory; nothing was moved or deleted; allowed: a journal "
                       "directory an interrupted auvdx commit left (remove it if you did not "
                       "expect it, or choose another --out)");
    }
    const std::string txn = n.substr(std::strlen(kPreviousPrefix));
    const Manifest current = read_manifest(dir / manifest_, dir);
    if (current.transaction != txn) {
      // The new manifest never landed. Once the old set was completely aside (the marker),
      // new files may have been moved in: take them out. Then put the old set back.
      const std::vector<std::string> olds = journal_files(e.path(), dir, manifest_);
      std::vector<std::string> news;
      if (contains(olds, kAsideMarker)) {
        const fs::path staging = dir / (kStagingPrefix + txn);
        if (type_of(staging) == fs::file_type::directory) {
          news = read_manifest(staging / manifest_, dir).files;
        }
      }
      for (const std::string& f : news) fs::remove(dir / f);
      if (contains(olds, kAsideMarker)) fs::remove(e.path() / kAsideMarker);
      for (const std::string& f : olds) {
        if (f != kAsideMarker) move_file(e.path() / f, dir / f);
      }
    }
    fs::remove_all(e.path());
  }
}

OutputSet::~OutputSet() {
  std::error_code ec;
  if (!committed_ && !staging_.empty()) fs::remove_all(staging_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

void OutputSet::claim(const std::string& name) {
  AUVDX_ASSERT(set_file_name(name) && syntax_reason(name).empty(),
               "output-set file names are relative paths without '..' or a leading dot");
  const fs::path target = fs::path(dir_) / name;
  const std::string why = outside_reason(dir_, name);
  if (!why.empty()) {
    throw InputError(target.string(), "",
                     "cannot be written (" + why +
                         "); allowed: regular files and directories "
                         "in the output directory (remove it or choose another --out)");
  }
  if (type_of(target) == fs::file_type::not_found) return;
  const bool ours = contains(old_files_, name) || contains(adopted_, name);
  if (contains(kept_, name) || (!ours && !replace_)) {
    throw InputError(dir_, name,
                     "exists and is not part of an output set auvdx wrote here; allowed: a "
                     "new or auvdx-written output directory (move the file, choose another "
                     "--out, or pass --replace to replace it)");
  }
  if (!ours) adopted_.push_back(name);
}

std::string OutputSet::staged_path(const std::string& name) {
  claim(name);
  const fs::path p = fs::path(staging_) / name;
  fs::create_directories(p.parent_path());
  return p.string();
}

void OutputSet::add_existing(const std::string& name) {
  AUVDX_ASSERT(!committed_, "add_existing after commit");
  std::error_code ec;
  AUVDX_ASSERT(fs::is_regular_file(fs::path(staging_) / name, ec),
               "add_existing names a file that was not staged");
  if (!contains(files_, name)) files_.push_back(name);
}

void OutputSet::adopt(const std::string& name) {
  AUVDX_ASSERT(set_file_name(name), "output-set file names have no leading dot");
  adopted_.push_back(name);
}

void OutputSet::write(const std::string& name, const std::string& content) {
  AUVDX_ASSERT(!committed_, "write after commit");
  const std::string p = staged_path(name);
  {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << content;
    out.close();
    if (!out) {
      throw std::runtime_error(p + ": write failed (" + std::strerror(errno) + "); nothing in " +
                               dir_ + " was changed");
    }
  }
  if (!contains(files_, name)) files_.push_back(name);
}

void OutputSet::commit() {
  AUVDX_ASSERT(!committed_, "commit twice");
  const std::string txn =
      fs::path(staging_).filename().string().substr(std::strlen(kStagingPrefix));
  std::vector<std::string> names = files_;
  std::sort(names.begin(), names.end());
  json m;
  m["format"] = kFormat;
  m["command"] = command_;
  m["transaction"] = txn;
  m["files"] = names;
  const fs::path dir(dir_), staging(staging_), previous = dir / (kPreviousPrefix + txn);
  try {
    // The staged files reach the disk before the manifest that declares them complete.
    for (const std::string& f : names) sync_path(staging / f);
    write_synced(staging / manifest_, m.dump(2) + "\n");
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string(e.what()) + "; nothing in " + dir_ + " was changed");
  }
  std::vector<std::string> old = old_files_;
  for (const std::string& a : adopted_) {
    if (!contains(old, a)) old.push_back(a);
  }
  old.push_back(manifest_);
  // 1. The old set (and its manifest) aside; 2. the new files in; 3. the manifest last. Each
  // rename is recorded, so a failure (a full or failing disk) undoes them before it is
  // reported: no reader sees a mix of the two sets, even before the next run.
  std::vector<std::pair<fs::path, fs::path>> moved;
  std::size_t aside = 0;  // the first `aside` moves put the old set aside
  auto move = [&moved](const fs::path& from, const fs::path& to) {
    move_file(from, to);
    moved.emplace_back(from, to);
  };
  try {
    fs::create_directories(previous);
    for (const std::string& f : old) {
      if (type_of(dir / f) == fs::file_type::regular) move(dir / f, previous / f);
    }
    aside = moved.size();
    write_synced(previous / kAsideMarker, "\n");
    for (const std::string& f : names) move(staging / f, dir / f);
    move(staging / manifest_, dir / manifest_);
    std::vector<fs::path> parents{dir};
    for (const std::string& f : names) parents.push_back((dir / f).parent_path());
    std::sort(parents.begin(), parents.end());
    parents.erase(std::unique(parents.begin(), parents.end()), parents.end());
    for (const fs::path& p : parents) sync_path(p);
  } catch (const std::exception& e) {
    const bool undone = undo(moved, aside, previous);
    // An undo that failed leaves the journal to the next OutputSet, which needs the staged
    // manifest: the staging directory is kept (as after a commit).
    committed_ = !undone;
    throw std::runtime_error(std::string(e.what()) + "; " +
                             (undone ? "the previous set in " + dir_ + " is intact"
                                     : dir_ + " holds an interrupted commit: " + kRepair));
  }
  committed_ = true;
  std::error_code ec;
  fs::remove_all(previous, ec);
  fs::remove_all(staging_, ec);
}

}  // namespace auvdx::studies
