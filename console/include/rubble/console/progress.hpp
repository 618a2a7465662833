// progress.hpp — a one-line terminal progress display: step and simulated
// time (or frame), rate and ETA. Redraws in place on a terminal, prints
// sparse lines otherwise.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace rubble::console {

// What the display counts: simulation steps (shown with the simulated time)
// or rendered frames.
enum class ProgressUnit { kSteps, kFrames };

class Progress {
 public:
  // label: what is running ("run", "form"); total <= 0: unknown total.
  Progress(std::string label, std::int64_t total, ProgressUnit unit = ProgressUnit::kSteps);
  // The total, once known (a renderer learns it from the record).
  void set_total(std::int64_t total) { total_ = total; }
  // Call as often as you like; it redraws at most ~10 times a second.
  // sim_time_s is ignored for frames.
  void update(std::int64_t count, double sim_time_s, const std::string& extra = {});
  // Final line with the wall time (steps).
  void finish(std::int64_t step, double sim_time_s);
  // Final line of the caller's, e.g. "render: 108 frames in 7.3 s" (on a
  // terminal it replaces the display's line instead of running on after it).
  void finish(const std::string& summary);
  // Whether a display's line is open on the terminal (drawn, not finished):
  // an error message must then start on a new line.
  static bool line_open() { return line_open_; }

 private:
  std::string label_;
  std::int64_t total_;
  ProgressUnit unit_;
  std::chrono::steady_clock::time_point start_, last_;
  // The first update's step and time: the rate counts from there (a caller
  // may create the display at its first report, or resume a run midway).
  std::int64_t base_step_ = -1;
  std::chrono::steady_clock::time_point base_;
  bool tty_;
  static inline bool line_open_ = false;
};

}  // namespace rubble::console
