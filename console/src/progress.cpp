// progress.cpp — the one-line progress display (see progress.hpp): rate and
// ETA from the first report on, redrawn in place on a terminal.
#include "rubble/console/progress.hpp"

#include <unistd.h>

#include <cstdio>
#include <string>

namespace rubble::console {

Progress::Progress(std::string label, std::int64_t total, ProgressUnit unit)
    : label_(std::move(label)),
      total_(total),
      unit_(unit),
      start_(std::chrono::steady_clock::now()),
      last_(start_ - std::chrono::hours(1)),
      tty_(isatty(fileno(stderr)) != 0) {}

void Progress::update(std::int64_t count, double sim_time_s, const std::string& extra) {
  const bool frames = unit_ == ProgressUnit::kFrames;
  const auto now = std::chrono::steady_clock::now();
  // A terminal gets ~10 redraws a second; a log gets a line every 10 s.
  const auto interval = tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(10000);
  if (base_step_ < 0) {
    base_step_ = count;
    base_ = now;
  }
  if (now - last_ < interval) return;
  last_ = now;
  // Steps since the first update over the time since: the first update
  // itself has no rate yet (one that counted from the display's creation
  // would claim millions of steps a second for a display created lazily).
  const double elapsed = std::chrono::duration<double>(now - base_).count();
  const double rate =
      count > base_step_ && elapsed > 0 ? static_cast<double>(count - base_step_) / elapsed : 0.0;
  char speed[32], eta[32] = "?";
  if (rate > 0) {
    // Frames come a few a second, steps thousands.
    std::snprintf(speed, sizeof speed, frames ? "%.1f frames/s" : "%.0f steps/s", rate);
  } else {
    std::snprintf(speed, sizeof speed, "? %s/s", frames ? "frames" : "steps");
  }
  if (total_ > 0 && rate > 0) {
    const double left = static_cast<double>(total_ - count) / rate;
    std::snprintf(eta, sizeof eta, "%.0f s", left);
  }
  // "LABEL: step K/TOTAL (P%)  t = T s  RATE  ETA E [extra]"; frames have no t.
  char buf[64];
  std::string line = label_ + (frames ? ": frame " : ": step ") + std::to_string(count);
  if (total_ > 0) {
    std::snprintf(buf, sizeof buf, "/%lld (%4.1f%%)", static_cast<long long>(total_),
                  100.0 * static_cast<double>(count) / static_cast<double>(total_));
    line += buf;
  }
  if (!frames) {
    std::snprintf(buf, sizeof buf, "  t = %.4g s", sim_time_s);
    line += buf;
  }
  line += std::string("  ") + speed;
  if (total_ > 0) line += std::string("  ETA ") + eta;
  if (!extra.empty()) line += " " + extra;
  std::fprintf(stderr, tty_ ? "\r%s\033[K" : "%s\n", line.c_str());
  line_open_ = tty_;
  std::fflush(stderr);
}

void Progress::finish(std::int64_t step, double sim_time_s) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  line_open_ = false;
  std::fprintf(stderr, "%s%s: done, %lld steps, t = %.4g s simulated, %.1f s wall\n",
               tty_ ? "\r\033[K" : "", label_.c_str(), static_cast<long long>(step), sim_time_s,
               elapsed);
}

void Progress::finish(const std::string& summary) {
  line_open_ = false;
  std::fprintf(stderr, "%s%s\n", tty_ ? "\r\033[K" : "", summary.c_str());
}

}  // namespace rubble::console
