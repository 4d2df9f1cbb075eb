#pragma once
// Outputs that appear whole or not at all: every file of a run (or a merge) is written
// into a temporary directory beside its target and moved into place at the end.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace blowout {

// A directory being written. The constructor creates what is missing of the target's
// parents and the temporary directory (an InputError says why it cannot); path() is
// where the files go; commit() moves them into place. A StagedDir destroyed without
// commit() removes the temporary directory and every directory it created, so a failure
// leaves nothing behind.
//
// A new target is the temporary directory renamed (one atomic step). A target that
// exists already (a previous run, or any directory) keeps its other files: the
// temporary directory is made inside it and each file is renamed over its namesake, at
// any depth (each file atomically; a subdirectory the target lacks is moved whole). All
// names are checked first, so that a file name taken by a directory, or a directory
// name taken by a file, stops the commit before anything is replaced.
//
// The temporary directory is named after the process (TARGET.blowout-tmp.PID beside a
// new target, .blowout-tmp.PID inside an existing one). One that a killed process left
// behind is removed by the next StagedDir of the same target, once no process of that
// id runs (on this machine: a target on a file system shared with other machines may
// see another machine's process id). That look costs a scan of the target's folder:
// remove_stale = false skips it (a sweep's cases, whose --resume removes the leftovers
// of the whole folder at once).
class StagedDir {
 public:
  explicit StagedDir(std::filesystem::path target, bool remove_stale = true);
  ~StagedDir();
  StagedDir(const StagedDir&) = delete;
  StagedDir& operator=(const StagedDir&) = delete;

  const std::filesystem::path& path() const { return tmp_; }
  // Calls write(path()); an InputError it throws names the target instead of path().
  void write(const std::function<void(const std::filesystem::path&)>& write);
  const std::filesystem::path& target() const { return target_; }
  // message with the temporary directory's path replaced by the target's.
  std::string named(std::string message) const;
  // Whether the target has rel (relative to it) already, as a directory (or a link to
  // one) or as a regular file; an InputError, the one commit() would give, when rel is
  // taken by something else. Lets a writer check its names before its work.
  bool takes(const std::filesystem::path& rel, bool directory) const;
  void commit();

 private:
  void cleanup();
  std::filesystem::path target_, tmp_;
  std::vector<std::filesystem::path> created_;  // parents made here, outermost first
  bool existed_ = false, committed_ = false;
};

// "No space left on device": the message of errno e.
std::string errno_text(int e);

}  // namespace blowout
