// cli_util.hpp — running the `rubble` binary from a test (its exit status
// and its output, stdout and stderr together).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace rubble {

struct Cli {
  int status = 0;
  std::string output;  // stdout + stderr
};

inline Cli run_cli(const std::string& args) {
  const std::string cmd = std::string(RUBBLE_BINARY_DIR "/rubble ") + args + " 2>&1";
  Cli res;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return {-1, "popen failed"};
  std::array<char, 4096> buf;
  while (std::size_t n = std::fread(buf.data(), 1, buf.size(), p)) res.output.append(buf.data(), n);
  const int st = ::pclose(p);
  res.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return res;
}

}  // namespace rubble
