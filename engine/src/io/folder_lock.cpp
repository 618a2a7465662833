// folder_lock.cpp — rubble::FolderLock (rubble/folder_lock.hpp).
#include "rubble/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>

#include "rubble/error.hpp"

namespace rubble {

namespace fs = std::filesystem;

namespace {

// flock is per open file description: a second open() of the same lock
// file in this process would be refused by the first. The process's locks
// are counted here instead.
struct Held {
  int fd = -1;
  int count = 0;
};
std::mutex& table_mutex() {
  static std::mutex m;
  return m;
}
std::map<std::string, Held>& table() {
  static std::map<std::string, Held> t;
  return t;
}

}  // namespace

FolderLock::FolderLock(const std::string& dir) {
  std::error_code ec;
  const fs::path canon = fs::canonical(dir.empty() ? fs::path(".") : fs::path(dir), ec);
  if (ec) throw Error(dir + ": cannot lock this output folder: " + ec.message());
  const std::lock_guard<std::mutex> guard(table_mutex());
  auto it = table().find(canon.string());
  if (it != table().end()) {
    ++it->second.count;
    key_ = canon.string();
    return;
  }
  const std::string path = (canon / ".rubble.lock").string();
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error(dir + ": cannot create the lock file .rubble.lock: " + std::strerror(errno));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd);
    if (e == EWOULDBLOCK) {
      throw Error(dir +
                  ": another rubble process is writing this folder (it holds .rubble.lock); "
                  "wait for it to finish or choose another output folder");
    }
    throw Error(dir + ": cannot lock .rubble.lock: " + std::strerror(e));
  }
  table()[canon.string()] = Held{fd, 1};
  key_ = canon.string();
}

void FolderLock::release() noexcept {
  if (key_.empty()) return;
  const std::lock_guard<std::mutex> guard(table_mutex());
  auto it = table().find(key_);
  if (it != table().end() && --it->second.count == 0) {
    ::close(it->second.fd);  // drops the flock
    table().erase(it);
  }
  key_.clear();
}

FolderLock::~FolderLock() {
  release();
}

FolderLock::FolderLock(FolderLock&& other) noexcept : key_(std::move(other.key_)) {
  other.key_.clear();
}

FolderLock& FolderLock::operator=(FolderLock&& other) noexcept {
  if (this != &other) {
    release();
    key_ = std::move(other.key_);
    other.key_.clear();
  }
  return *this;
}

FolderLock lock_folder_of(const std::string& file) {
  const fs::path parent = fs::path(file).parent_path();
  std::error_code ec;
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    throw Error(file + ": the folder " + parent.string() + " does not exist");
  }
  return FolderLock(parent.empty() ? std::string(".") : parent.string());
}

}  // namespace rubble
