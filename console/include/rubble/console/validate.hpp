// validate.hpp — CLI11 checks for numeric options: every number is
// validated where it enters, with the range in the user's terms and the
// option's name (CLI11 prefixes it: "--alpha: = nan: must be a finite
// number in (0, 1]"). CLI11's own Range lets NaN through.
#pragma once

#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdlib>
#include <string>

namespace rubble::console {

// A finite number in [lo, hi]; open_lo / open_hi exclude the bound.
inline CLI::Validator number_in(double lo, double hi, bool open_lo = false, bool open_hi = false) {
  auto text = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", v);
    return std::string(b);
  };
  const std::string range =
      std::string(open_lo ? "(" : "[") + text(lo) + ", " + text(hi) + (open_hi ? ")" : "]");
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(s.c_str(), &end);
        if (s.empty() || end == nullptr || *end != '\0') return "= " + s + ": not a number";
        const bool ok =
            std::isfinite(v) && (open_lo ? v > lo : v >= lo) && (open_hi ? v < hi : v <= hi);
        if (!ok) return "= " + s + ": must be a finite number in " + range;
        return std::string();
      },
      "NUMBER in " + range);
}

// An integer in [lo, hi].
inline CLI::Validator integer_in(long long lo, long long hi) {
  const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(s.c_str(), &end, 10);
        if (s.empty() || end == nullptr || *end != '\0' || errno == ERANGE) {
          return "= " + s + ": not an integer in " + range;
        }
        if (v < lo || v > hi) return "= " + s + ": must be an integer in " + range;
        return std::string();
      },
      "INT in " + range);
}

}  // namespace rubble::console
