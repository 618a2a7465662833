// rubble/folder_lock.hpp — one writer per output folder: every command that
// writes into a folder (run, form, render, export, analyze, reproduce,
// sweep) holds this lock from before it touches anything until it returns.
#pragma once

#include <string>

namespace rubble {

// An exclusive flock on DIR/.rubble.lock. The kernel drops it when the
// process dies, so a killed writer never leaves a stale lock (the empty
// file stays). Within one process the lock is shared: a command that locks
// its folder and then calls another writer on the same folder (a run that
// renders into its own folder) does not lock itself out.
class FolderLock {
 public:
  // Locks `dir`, which must exist. Throws rubble::Error naming the folder
  // if another process holds the lock ("another rubble process is writing
  // this folder") or the lock file cannot be created.
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(FolderLock&& other) noexcept;
  FolderLock& operator=(FolderLock&& other) noexcept;
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  void release() noexcept;
  std::string key_;  // canonical folder path; empty once moved from
};

// The lock of the folder an output file goes into (its parent; "." for a
// bare file name). The folder must exist.
FolderLock lock_folder_of(const std::string& file);

}  // namespace rubble
