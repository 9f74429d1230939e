// Progress: a terminal progress line for long loops (training steps, dataset rows), e.g.
//
//   train 12,000/100,000 (12.0%)  41.3 steps/s  ETA 35m31s  loss 0.123  q -12.3
//
// The rate is measured over a sliding window (default the last 30 s), not since the start, so it
// follows a loop that speeds up or slows down (evaluation pauses, warm-up) and the ETA, computed
// from it, stays honest. On a terminal (isatty(fileno(out))) the line is redrawn in place with a
// carriage return; anywhere else (log files, CI) each update is a full line, so nothing is buried
// under '\r's.
//
// Call order: construct, Update(done, metrics) as often as convenient (it returns after one clock
// read unless min_interval_s has passed since the last line), Finish() once at the end for the
// final line with the total time. A total <= 0 means unknown: no percentage and no ETA.
//
// Thread-safety: none; one loop drives one Progress.
#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace dfc::logging {

// "850ms", "4.2s", "42s", "35m31s", "2h05m", "3d04h"; "--" for negative or non-finite seconds.
std::string FormatDuration(double seconds);
// 12000 -> "12,000", -1234567 -> "-1,234,567".
std::string FormatCount(std::int64_t n);
// A metric value, about 3 significant digits: 0.123, -12.3, 1234, 1.23e+07, nan.
std::string FormatValue(double value);

class Progress {
 public:
  // Seconds on a monotonic clock; injectable for tests.
  using Clock = std::function<double()>;

  // A null clock means std::chrono::steady_clock. The time of construction is the start.
  Progress(std::string label, std::int64_t total, std::FILE* out = stderr, Clock clock = nullptr);
  // Ends a pending in-place line with a newline; prints nothing else (a loop that failed must
  // not claim to be done).
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void set_min_interval_s(double seconds) { min_interval_s_ = seconds; }
  void set_window_s(double seconds) { window_s_ = seconds; }
  void set_unit(std::string unit) { unit_ = std::move(unit); }  // "steps" by default
  // Treats the loop as starting at `done` now (a resumed run): rate and ETA count from here.
  void set_start(std::int64_t done);
  // Overrides the isatty() detection (for tests and for callers that know better).
  void set_tty(bool tty) { tty_ = tty; }

  // Prints the line when min_interval_s has passed since the last one (or since the start).
  void Update(std::int64_t done, const std::vector<std::pair<std::string, double>>& metrics = {});
  // Prints a line of its own (an evaluation result, a warning) without disturbing the progress
  // line: an in-place line is ended first and redrawn by the next Update.
  void Note(const std::string& line);
  // Prints the final line: done/total, total time, average rate and the last printed metrics.
  // Later calls do nothing.
  void Finish();

 private:
  struct Sample {
    double t;
    std::int64_t done;
  };
  void Print(const std::string& line, bool final_line);
  std::string CountText(std::int64_t done) const;
  std::string MetricsText() const;

  std::string label_;
  std::int64_t total_;
  std::FILE* out_;
  Clock clock_;
  bool tty_;
  std::string unit_ = "steps";
  double min_interval_s_ = 1.0;
  double window_s_ = 30.0;
  double start_t_;
  std::int64_t start_done_ = 0;
  double last_print_t_;
  std::int64_t last_done_ = 0;
  std::deque<Sample> window_;  // one sample per printed line, oldest first
  std::vector<std::pair<std::string, double>> metrics_;  // as of the last printed line
  std::size_t last_width_ = 0;                           // of the in-place line, to blank it
  bool pending_cr_line_ = false;
  bool finished_ = false;
};

}  // namespace dfc::logging
