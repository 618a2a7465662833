// progress.hpp — a one-line terminal progress display: step, simulated time,
// rate and ETA. Redraws in place on a terminal, prints sparse lines otherwise.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace rubble::cli {

class Progress {
 public:
  // label: what is running ("run", "form"); total_steps <= 0: unknown total.
  Progress(std::string label, std::int64_t total_steps);
  // Call as often as you like; it redraws at most ~10 times a second.
  void update(std::int64_t step, double sim_time_s, const std::string& extra = {});
  // Final line with the wall time.
  void finish(std::int64_t step, double sim_time_s);

 private:
  std::string label_;
  std::int64_t total_;
  std::chrono::steady_clock::time_point start_, last_;
  // The first update's step and time: the rate counts from there (a caller
  // may create the display at its first report, or resume a run midway).
  std::int64_t base_step_ = -1;
  std::chrono::steady_clock::time_point base_;
  bool tty_;
};

}  // namespace rubble::cli
