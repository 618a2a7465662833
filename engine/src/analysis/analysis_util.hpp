// analysis_util.hpp — small helpers the analysis files share (internal):
// the 2D cross product, NaN, and the length check of input spans.
#pragma once

#include <cstddef>
#include <limits>
#include <string>

#include "rubble/error.hpp"

namespace rubble::analysis_detail {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// 2D cross product a x b.
inline double cross(double ax, double ay, double bx, double by) {
  return ax * by - ay * bx;
}

// Throws rubble::Error "CALL: WHAT has GOT entries, expected N" unless got == n.
inline void require_length(std::size_t got, std::size_t n, const char* what, const char* call) {
  if (got != n) {
    throw Error(std::string(call) + ": " + what + " has " + std::to_string(got) +
                " entries, expected " + std::to_string(n));
  }
}

}  // namespace rubble::analysis_detail
