// Output sets: one writer per directory (flock), staging, journaled commit and recovery.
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
constexpr const char* kStagingPrefix = ".staging-";
constexpr const char* kPreviousPrefix = ".previous-";
constexpr const char* kAsideMarker = ".old-set-aside";  ///< step 1 of a commit is complete

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Files a manifest lists; empty when there is none or it cannot be read (a torn manifest
/// cannot exist: it is renamed into place whole).
std::vector<std::string> manifest_entries(const fs::path& manifest, std::string* txn) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_regular_file(manifest, ec)) return out;
  try {
    const json j = json::parse(read_text(manifest));
    for (const auto& f : j.at("files")) out.push_back(f.get<std::string>());
    if (txn != nullptr) *txn = j.at("transaction").get<std::string>();
  } catch (const std::exception&) {
    out.clear();
  }
  return out;
}

/// A file name of a set: relative, no "..", not one of the bookkeeping names.
void check_name(const std::string& dir, const std::string& name) {
  const fs::path p(name);
  bool ok = !name.empty() && p.is_relative();
  for (const auto& part : p) ok = ok && part != ".." && part != ".";
  ok = ok && name.rfind("manifest", 0) != 0 && name != kLockName && name.rfind('.', 0) != 0;
  AUVDX_ASSERT(ok, "output-set file names are relative paths without '..' or a leading dot");
  (void)dir;
}

void move_file(const fs::path& from, const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::rename(from, to);
}

}  // namespace

namespace {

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

}  // namespace

std::vector<std::string> manifest_files(const std::string& dir, const std::string& set_name) {
  return manifest_entries(fs::path(dir) / manifest_name(set_name), nullptr);
}

OutputSet::OutputSet(std::string dir, std::string command, std::vector<std::string> kept,
                     std::string set_name)
    : dir_(std::move(dir)),
      command_(std::move(command)),
      manifest_(manifest_name(set_name)),
      tag_(set_name.empty() ? std::string() : set_name + "-"),
      kept_(std::move(kept)) {
  AUVDX_ASSERT(set_name.find('/') == std::string::npos && set_name.rfind('.', 0) != 0,
               "a set name is a plain file name");
  std::error_code ec;
  if (fs::exists(dir_, ec) && !fs::is_directory(dir_, ec)) {
    throw InputError(dir_, "", "exists and is not a directory; allowed: an output directory");
  }
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_, "", "cannot be created: " + ec.message());
  const std::string lock_path = (fs::path(dir_) / kLockName).string();
  lock_fd_ = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) {
    throw InputError(dir_, "", std::string("cannot be written: ") + std::strerror(errno));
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
  // Recover what an interrupted commit left, then clear stale staging and temp files.
  for (const auto& e : entries_of(dir_)) {
    const std::string n = e.path().filename().string();
    if (!is_journal_of(n, kPreviousPrefix, tag_) || !e.is_directory()) continue;
    const std::string txn = n.substr(std::strlen(kPreviousPrefix));
    std::string current_txn;
    manifest_entries(fs::path(dir_) / manifest_, &current_txn);
    if (current_txn != txn) {
      // The new manifest never landed. Once the old set was completely aside (the marker),
      // new files may have been moved in: take them out. Then put the old set back.
      const fs::path staging = fs::path(dir_) / (kStagingPrefix + txn);
      if (fs::exists(e.path() / kAsideMarker, ec)) {
        for (const std::string& f : manifest_entries(staging / manifest_, nullptr)) {
          fs::remove(fs::path(dir_) / f, ec);
        }
        fs::remove(e.path() / kAsideMarker, ec);
      }
      std::vector<fs::path> olds;
      for (const auto& old : fs::recursive_directory_iterator(e.path())) {
        if (old.is_regular_file()) olds.push_back(old.path());
      }
      for (const fs::path& old : olds) {
        move_file(old, fs::path(dir_) / fs::relative(old, e.path()));
      }
    }
    fs::remove_all(e.path(), ec);
  }
  // Stale staging of this set, and temp files auvdx's atomic writes leave beside a file of
  // this set when killed ("NAME.tmp" or "NAME.tmp.PID").
  std::vector<std::string> own = manifest_files(dir_, set_name);
  own.insert(own.end(), kept_.begin(), kept_.end());
  for (const auto& e : entries_of(dir_)) {
    const std::string n = e.path().filename().string();
    bool stale = e.is_directory() && is_journal_of(n, kStagingPrefix, tag_);
    const std::size_t t = n.rfind(".tmp");
    if (!stale && t != std::string::npos && e.is_regular_file()) {
      const std::string rest = n.substr(t + 4);
      const bool pid_suffix =
          rest.empty() || (rest[0] == '.' && rest.size() > 1 &&
                           std::all_of(rest.begin() + 1, rest.end(), ::isdigit));
      stale = pid_suffix && std::find(own.begin(), own.end(), n.substr(0, t)) != own.end();
    }
    if (stale) fs::remove_all(e.path(), ec);
  }
  staging_ = (fs::path(dir_) / (kStagingPrefix + tag_ + pid)).string();
  fs::create_directories(staging_, ec);
  if (ec) throw InputError(dir_, "", "cannot be written: " + ec.message());
}

OutputSet::~OutputSet() {
  std::error_code ec;
  if (!committed_ && !staging_.empty()) fs::remove_all(staging_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

std::string OutputSet::staged_path(const std::string& name) {
  check_name(dir_, name);
  const fs::path target = fs::path(dir_) / name;
  std::error_code ec;
  if (fs::exists(target, ec)) {
    const std::vector<std::string> old = manifest_entries(fs::path(dir_) / manifest_, nullptr);
    const bool ours = std::find(old.begin(), old.end(), name) != old.end() ||
                      std::find(adopted_.begin(), adopted_.end(), name) != adopted_.end();
    const bool kept = std::find(kept_.begin(), kept_.end(), name) != kept_.end();
    if (!ours || kept || !fs::is_regular_file(target, ec)) {
      throw InputError(dir_, name,
                       "exists and is not part of an output set auvdx wrote here; allowed: a "
                       "new or auvdx-written output directory (move the file or choose "
                       "another --out)");
    }
  }
  const fs::path p = fs::path(staging_) / name;
  fs::create_directories(p.parent_path());
  return p.string();
}

void OutputSet::add_existing(const std::string& name) {
  AUVDX_ASSERT(!committed_, "add_existing after commit");
  std::error_code ec;
  AUVDX_ASSERT(fs::is_regular_file(fs::path(staging_) / name, ec),
               "add_existing names a file that was not staged");
  if (std::find(files_.begin(), files_.end(), name) == files_.end()) files_.push_back(name);
}

void OutputSet::adopt(const std::string& name) {
  check_name(dir_, name);
  adopted_.push_back(name);
}

void OutputSet::write(const std::string& name, const std::string& content) {
  AUVDX_ASSERT(!committed_, "write after commit");
  const std::string p = staged_path(name);
  {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out << content;
    out.flush();
    if (!out) {
      throw std::runtime_error(p + ": write failed (" + std::strerror(errno) + "); nothing in " +
                               dir_ + " was changed");
    }
  }
  if (std::find(files_.begin(), files_.end(), name) == files_.end()) files_.push_back(name);
}

void OutputSet::commit() {
  AUVDX_ASSERT(!committed_, "commit twice");
  const std::string txn =
      fs::path(staging_).filename().string().substr(std::strlen(kStagingPrefix));
  std::vector<std::string> names = files_;
  std::sort(names.begin(), names.end());
  json m;
  m["format"] = "auvdx-output-set-1";
  m["command"] = command_;
  m["transaction"] = txn;
  m["files"] = names;
  {
    std::ofstream out(fs::path(staging_) / manifest_, std::ios::binary | std::ios::trunc);
    out << m.dump(2) << "\n";
    out.flush();
    if (!out) {
      throw std::runtime_error(staging_ + "/" + manifest_ + ": write failed; nothing in " + dir_ +
                               " was changed");
    }
  }
  // 1. The old set (and its manifest) aside; 2. the new files in; 3. the manifest last.
  const fs::path dir(dir_), previous = dir / (kPreviousPrefix + txn);
  fs::create_directories(previous);
  std::vector<std::string> old = manifest_entries(dir / manifest_, nullptr);
  for (const std::string& a : adopted_) {
    if (std::find(old.begin(), old.end(), a) == old.end()) old.push_back(a);
  }
  old.push_back(manifest_);
  std::error_code ec;
  for (const std::string& f : old) {
    if (fs::is_regular_file(dir / f, ec)) move_file(dir / f, previous / f);
  }
  std::ofstream(previous / kAsideMarker).put('\n');
  for (const std::string& f : names) move_file(fs::path(staging_) / f, dir / f);
  fs::rename(fs::path(staging_) / manifest_, dir / manifest_);
  committed_ = true;
  fs::remove_all(previous, ec);
  fs::remove_all(staging_, ec);
}

}  // namespace auvdx::studies
