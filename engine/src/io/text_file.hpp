// text_file.hpp — a text output of the io layer (exports, analysis tables)
// written as <path>.partial and renamed by close(): a failed or abandoned
// write leaves no half file under the final name (engine-internal).
#pragma once

#include <cstdio>
#include <filesystem>
#include <string>

#include "rubble/error.hpp"

namespace rubble::io {

class TextFile {
 public:
  explicit TextFile(std::string path) : path_(std::move(path)), tmp_(path_ + ".partial") {
    f_ = std::fopen(tmp_.c_str(), "w");
    if (!f_) throw Error(path_ + ": cannot create (is the folder writable?)");
  }
  // Not closed (an error on the way): the partial file goes.
  ~TextFile() {
    if (f_) {
      std::fclose(f_);
      std::remove(tmp_.c_str());
    }
  }
  TextFile(const TextFile&) = delete;
  TextFile& operator=(const TextFile&) = delete;
  std::FILE* file() { return f_; }
  // Checks every write, then renames the file into place.
  void close() {
    const bool bad = std::ferror(f_) != 0;
    const bool failed = std::fclose(f_) != 0;
    f_ = nullptr;
    std::error_code ec;
    if (bad || failed) {
      std::filesystem::remove(tmp_, ec);
      throw Error(path_ + ": write failed (disk full?)");
    }
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw Error(path_ + ": cannot rename into place: " + ec.message());
  }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

}  // namespace rubble::io
