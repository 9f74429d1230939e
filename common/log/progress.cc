#include "common/log/progress.h"

#include <unistd.h>

#include <chrono>
#include <cmath>

namespace dfc::logging {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Printf(const char* format, double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, value);
  return buf;
}

std::string FormatRate(double per_s) {
  if (!std::isfinite(per_s) || per_s < 0) return "--";
  if (per_s < 10) return Printf("%.2f", per_s);
  if (per_s < 1000) return Printf("%.1f", per_s);
  return FormatCount(std::llround(per_s));
}

}  // namespace

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  char buf[64];
  // Each unit is decided after rounding, so 59.7 s reads "1m00s", never "60s" or "0m60s".
  const long long ms = std::llround(seconds * 1e3);
  if (ms < 1000) {
    std::snprintf(buf, sizeof(buf), "%lldms", ms);
    return buf;
  }
  const long long tenths = std::llround(seconds * 10);
  if (tenths < 100) {
    std::snprintf(buf, sizeof(buf), "%lld.%llds", tenths / 10, tenths % 10);
    return buf;
  }
  const long long s = std::llround(seconds);
  if (s < 60) {
    std::snprintf(buf, sizeof(buf), "%llds", s);
  } else if (s < 3600) {
    std::snprintf(buf, sizeof(buf), "%lldm%02llds", s / 60, s % 60);
  } else if (const long long m = std::llround(seconds / 60); m < 24 * 60) {
    std::snprintf(buf, sizeof(buf), "%lldh%02lldm", m / 60, m % 60);
  } else {
    const long long h = std::llround(seconds / 3600);
    std::snprintf(buf, sizeof(buf), "%lldd%02lldh", h / 24, h % 24);
  }
  return buf;
}

std::string FormatCount(std::int64_t n) {
  // Through unsigned so that INT64_MIN has a magnitude.
  const bool negative = n < 0;
  std::uint64_t magnitude = negative ? ~static_cast<std::uint64_t>(n) + 1 : std::uint64_t(n);
  std::string digits = std::to_string(magnitude);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return negative ? "-" + out : out;
}

std::string FormatValue(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  const double magnitude = std::fabs(value);
  if (magnitude >= 1000 && magnitude < 1e7) return Printf("%.0f", value);
  return Printf("%.3g", value);
}

Progress::Progress(std::string label, std::int64_t total, std::FILE* out, Clock clock)
    : label_(std::move(label)),
      total_(total),
      out_(out),
      clock_(clock ? std::move(clock) : Clock(SteadySeconds)),
      tty_(::isatty(::fileno(out)) == 1),
      start_t_(clock_()),
      last_print_t_(start_t_) {
  window_.push_back({start_t_, 0});
}

Progress::~Progress() {
  if (pending_cr_line_) {
    std::fputc('\n', out_);
    std::fflush(out_);
  }
}

void Progress::set_start(std::int64_t done) {
  start_t_ = clock_();
  start_done_ = done;
  last_done_ = done;
  last_print_t_ = start_t_;
  window_.clear();
  window_.push_back({start_t_, done});
}

void Progress::Update(std::int64_t done,
                      const std::vector<std::pair<std::string, double>>& metrics) {
  last_done_ = done;
  if (finished_) return;
  const double now = clock_();
  if (now - last_print_t_ < min_interval_s_) return;
  last_print_t_ = now;
  window_.push_back({now, done});
  // Keep the newest sample at or before the window's start, so the rate spans the whole window.
  while (window_.size() > 2 && window_[1].t <= now - window_s_) window_.pop_front();
  const Sample& oldest = window_.front();
  const double dt = now - oldest.t;
  const double rate = dt > 0 ? static_cast<double>(done - oldest.done) / dt : NAN;
  metrics_ = metrics;

  std::string line = label_ + " " + CountText(done) + "  " + FormatRate(rate) + " " + unit_ + "/s";
  if (total_ > 0) {
    const double remaining = static_cast<double>(std::max<std::int64_t>(total_ - done, 0));
    line += "  ETA " + (rate > 0 ? FormatDuration(remaining / rate)
                                 : std::string(remaining == 0 ? "0ms" : "--"));
  }
  Print(line + MetricsText(), /*final_line=*/false);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  const double elapsed = clock_() - start_t_;
  const double rate = elapsed > 0 ? static_cast<double>(last_done_ - start_done_) / elapsed : NAN;
  Print(label_ + " " + CountText(last_done_) + "  done in " + FormatDuration(elapsed) + "  " +
            FormatRate(rate) + " " + unit_ + "/s" + MetricsText(),
        /*final_line=*/true);
}

std::string Progress::CountText(std::int64_t done) const {
  if (total_ <= 0) return FormatCount(done);
  return FormatCount(done) + "/" + FormatCount(total_) + " (" +
         Printf("%.1f", 100.0 * static_cast<double>(done) / static_cast<double>(total_)) + "%)";
}

std::string Progress::MetricsText() const {
  std::string text;
  for (const auto& [name, value] : metrics_) text += "  " + name + " " + FormatValue(value);
  return text;
}

void Progress::Note(const std::string& line) {
  if (pending_cr_line_) std::fputc('\n', out_);
  pending_cr_line_ = false;
  last_width_ = 0;
  std::fputs((line + "\n").c_str(), out_);
  std::fflush(out_);
}

void Progress::Print(const std::string& line, bool final_line) {
  std::string text;
  if (tty_) {
    // Redraw in place; spaces blank what a longer previous line left behind.
    text = "\r" + line;
    if (line.size() < last_width_) text.append(last_width_ - line.size(), ' ');
    last_width_ = line.size();
    pending_cr_line_ = !final_line;
    if (final_line) text += "\n";
  } else {
    text = line + "\n";
  }
  std::fputs(text.c_str(), out_);
  std::fflush(out_);
}

}  // namespace dfc::logging
