// text.hpp — the reproduction's text: it edits the paper's scenario files
// line by line (the aggregate of a quick run, the seed of a realization), so
// that the rest of each file stays as written, and prints its numbers into
// REPORT.md.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "rubble/error.hpp"

namespace rubble::reproduce {

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// The key of a "key = value" line, or "" for other lines.
inline std::string line_key(const std::string& line) {
  const std::string t = trim(line);
  if (t.empty() || t[0] == '#' || t[0] == '[') return {};
  const auto eq = t.find('=');
  if (eq == std::string::npos) return {};
  return trim(t.substr(0, eq));
}

// printf-style formatting of one number; "n/a" for a value not measured
// (NaN) or infinite.
inline std::string num(const char* f, double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace rubble::reproduce
