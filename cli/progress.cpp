#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace rubble::cli {

Progress::Progress(std::string label, std::int64_t total_steps)
    : label_(std::move(label)),
      total_(total_steps),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::hours(1)),
      tty_(isatty(fileno(stderr)) != 0) {}

void Progress::update(std::int64_t step, double sim_time_s, const std::string& extra) {
  const auto now = std::chrono::steady_clock::now();
  // A terminal gets ~10 redraws a second; a log gets a line every 10 s.
  const auto interval = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(10000);
  if (now - last_ < interval) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(step) / elapsed : 0.0;
  char eta[32] = "?";
  if (total_ > 0 && rate > 0) {
    const double left = static_cast<double>(total_ - step) / rate;
    std::snprintf(eta, sizeof eta, "%.0f s", left);
  }
  char line[256];
  if (total_ > 0) {
    std::snprintf(
        line, sizeof line, "%s: step %lld/%lld (%4.1f%%)  t = %.4g s  %.0f steps/s  ETA %s",
        label_.c_str(), static_cast<long long>(step), static_cast<long long>(total_),
        100.0 * static_cast<double>(step) / static_cast<double>(total_), sim_time_s, rate, eta);
  } else {
    std::snprintf(line, sizeof line, "%s: step %lld  t = %.4g s  %.0f steps/s", label_.c_str(),
                  static_cast<long long>(step), sim_time_s, rate);
  }
  std::fprintf(stderr, tty_ ? "\r%s %s\033[K" : "%s %s\n", line, extra.c_str());
  std::fflush(stderr);
}

void Progress::finish(std::int64_t step, double sim_time_s) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s: done, %lld steps, t = %.4g s simulated, %.1f s wall\n",
               tty_ ? "\r\033[K" : "", label_.c_str(), static_cast<long long>(step), sim_time_s,
               elapsed);
}

}  // namespace rubble::cli
