#pragma once
/// \file output_set.hpp
/// A command's outputs appear as a whole set or not at all, and one process writes an output
/// directory at a time.
///
///  - Lock: opening an OutputSet takes an exclusive flock on DIR/.auvdx.lock (which holds the
///    holder's pid); a second process fails at once with an InputError naming that pid.
///  - Staging: every file is written into DIR/.staging-PID/ (temp file + rename there).
///  - Commit: the set is moved into DIR as a journaled transaction. The files of the previous
///    set (those its DIR/manifest.json lists) are first moved into DIR/.previous-PID/, then
///    the new files, then the new manifest.json last; then .previous-PID is removed.
///  - A commit that fails (a full or failing disk) undoes its renames before it throws, so
///    the old set is back in place before the process exits.
///  - Recovery: the next OutputSet on DIR finds what an interrupted commit left (a killed
///    process, an undo that failed too) and restores the complete old set, or completes the
///    new one when its manifest is already in place; stale staging directories and temp
///    files are removed. Until then readers refuse DIR (require_clean_journal).
/// So after any failure DIR holds the complete old set or the complete new set.
///
/// DIR may have been copied from elsewhere: every name read from a manifest, a journal or a
/// directory listing is checked to be a plain relative name of a regular file in DIR (no
/// "..", no absolute path, no symbolic link on the way) before anything is moved or deleted;
/// a manifest or journal that fails is refused (InputError naming it and the entry) and
/// nothing is changed. Symbolic links are never followed.
///
/// DIR may also hold files that are not part of the set (a sweep's checkpoint.jsonl and
/// command.json, the user's own files): an OutputSet only moves the files it wrote and those
/// its old manifest lists, and refuses to replace an existing file that no manifest of its
/// set lists (unless the caller adopts it, having checked it is its own kind of file), so an
/// output directory pointed at the wrong place never loses a file.
///
/// Several sets may share a directory (a sweep's results and the reports written beside
/// them): each named set has its own manifest (manifest-NAME.json) and journal; the lock is
/// per directory. A manifest records the command that wrote the set: another command's set of
/// the same name is not replaced unless the caller passes `replace` (the CLI's --replace).
#include <string>
#include <vector>

namespace auvdx::studies {

class OutputSet {
 public:
  /// Locks `dir` (creating it), recovers an interrupted commit, clears stale staging.
  /// `command` names the set in the manifest (e.g. "auvdx simulate"); `kept` lists names of
  /// files other than a previous set that may already be in DIR (e.g. a sweep's checkpoint).
  /// InputError when DIR's set of this name was written by another command, unless
  /// `replace`; `replace` also allows replacing existing files no manifest lists (not kept
  /// ones).
  OutputSet(std::string dir, std::string command, std::vector<std::string> kept = {},
            std::string set_name = "", bool replace = false);
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  const std::string& dir() const { return dir_; }
  /// Where a staged file lives (for writers that need a path, e.g. gnuplot); `name` may
  /// contain sub-directories ("figures/a.png"), created on demand.
  std::string staged_path(const std::string& name);
  /// Refuses now (InputError) a name staged_path would refuse: an existing DIR/name that is
  /// not this set's (nor adopted, nor `replace`), a kept name, a symbolic link on the way.
  /// Lets a command refuse before it computes anything.
  void claim(const std::string& name);
  /// Writes one file of the set into staging.
  void write(const std::string& name, const std::string& content);
  /// Registers a file a writer put at staged_path(name) itself.
  void add_existing(const std::string& name);
  /// Allows replacing an existing DIR/name that no manifest lists (the caller has checked it
  /// is a file of its own kind, e.g. a report written before manifests existed).
  void adopt(const std::string& name);
  /// The staging directory (a writer that renders several files at once works there, then
  /// registers each with add_existing).
  const std::string& staging_dir() const { return staging_; }
  /// Moves the whole set into DIR (see the file comment). After commit() the object only
  /// holds the lock until it is destroyed.
  void commit();
  /// Names of the files of the committed or staged set.
  const std::vector<std::string>& files() const { return files_; }

 private:
  void recover();

  std::string dir_, command_, staging_, manifest_, tag_;
  std::vector<std::string> kept_, files_, adopted_, old_files_;
  int lock_fd_ = -1;
  bool replace_ = false, committed_ = false;
};

/// Reads DIR's manifest of set `set_name` (manifest.json for the unnamed set): the files of
/// that set in DIR (empty if there is none). InputError for a manifest auvdx did not write.
std::vector<std::string> manifest_files(const std::string& dir, const std::string& set_name = "");

/// For readers of a set: InputError when DIR holds an interrupted commit of set `set_name`
/// (its files may be a mix of two runs), naming the repair (running `writer`, e.g.
/// "auvdx sweep", again).
void require_clean_journal(const std::string& dir, const std::string& set_name,
                           const std::string& writer);

}  // namespace auvdx::studies
