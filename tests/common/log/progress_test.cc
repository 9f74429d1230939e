// Progress: the formatting helpers, and the exact lines printed under a fake clock: throttling,
// sliding-window rate and ETA, percentages, unknown totals, resumed starts, and the line endings
// on a terminal (carriage-return redraws, a real pseudo-terminal included) and off one.
#include "common/log/progress.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <stdlib.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace dfc::logging {
namespace {

// A clock the test moves by hand.
struct FakeClock {
  double now = 0.0;
  Progress::Clock fn() {
    return [this] { return now; };
  }
};

// Everything written to `f` so far.
std::string Contents(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), f)) > 0;) text.append(buf, n);
  return text;
}

class TmpFile {
 public:
  TmpFile() : f_(std::tmpfile()) { EXPECT_NE(f_, nullptr); }
  ~TmpFile() { std::fclose(f_); }
  std::FILE* get() const { return f_; }

 private:
  std::FILE* f_;
};

TEST(FormatDuration, PicksUnitsAfterRounding) {
  EXPECT_EQ(FormatDuration(0), "0ms");
  EXPECT_EQ(FormatDuration(0.85), "850ms");
  EXPECT_EQ(FormatDuration(0.9996), "1.0s");
  EXPECT_EQ(FormatDuration(4.24), "4.2s");
  EXPECT_EQ(FormatDuration(42), "42s");
  EXPECT_EQ(FormatDuration(59.7), "1m00s");
  EXPECT_EQ(FormatDuration(35 * 60 + 31), "35m31s");
  EXPECT_EQ(FormatDuration(2 * 3600 + 5 * 60 + 10), "2h05m");
  EXPECT_EQ(FormatDuration(3 * 86400 + 4 * 3600), "3d04h");
  EXPECT_EQ(FormatDuration(-1), "--");
  EXPECT_EQ(FormatDuration(std::numeric_limits<double>::infinity()), "--");
  EXPECT_EQ(FormatDuration(std::nan("")), "--");
}

TEST(FormatCount, GroupsThousands) {
  EXPECT_EQ(FormatCount(0), "0");
  EXPECT_EQ(FormatCount(999), "999");
  EXPECT_EQ(FormatCount(1000), "1,000");
  EXPECT_EQ(FormatCount(12000), "12,000");
  EXPECT_EQ(FormatCount(100000), "100,000");
  EXPECT_EQ(FormatCount(1234567), "1,234,567");
  EXPECT_EQ(FormatCount(-1234567), "-1,234,567");
  EXPECT_EQ(FormatCount(std::numeric_limits<std::int64_t>::min()), "-9,223,372,036,854,775,808");
}

TEST(FormatValue, KeepsAboutThreeDigits) {
  EXPECT_EQ(FormatValue(0.123), "0.123");
  EXPECT_EQ(FormatValue(-12.3), "-12.3");
  EXPECT_EQ(FormatValue(0.0), "0");
  EXPECT_EQ(FormatValue(1234.4), "1234");
  EXPECT_EQ(FormatValue(12345678.0), "1.23e+07");
  EXPECT_EQ(FormatValue(0.0000123), "1.23e-05");
  EXPECT_EQ(FormatValue(std::nan("")), "nan");
  EXPECT_EQ(FormatValue(-std::numeric_limits<double>::infinity()), "-inf");
}

TEST(Progress, PrintsFullLinesOffATerminal) {
  TmpFile out;
  ASSERT_EQ(::isatty(::fileno(out.get())), 0);
  FakeClock clock;
  Progress p("train", 100000, out.get(), clock.fn());
  clock.now = 0.5;
  p.Update(500, {{"loss", 1.0}});  // within min_interval_s of the start: nothing yet
  EXPECT_EQ(Contents(out.get()), "");
  clock.now = 10.0;
  p.Update(12000, {{"loss", 0.123}, {"q", -12.3}});
  clock.now = 10.5;
  p.Update(12600, {{"loss", 0.2}});  // throttled again
  EXPECT_EQ(Contents(out.get()),
            "train 12,000/100,000 (12.0%)  1,200 steps/s  ETA 1m13s  loss 0.123  q -12.3\n");
  clock.now = 20.0;
  p.Update(24000, {{"loss", 0.1}});
  clock.now = 25.0;
  p.Finish();
  p.Finish();  // once only
  p.Update(30000, {});
  EXPECT_EQ(Contents(out.get()),
            "train 12,000/100,000 (12.0%)  1,200 steps/s  ETA 1m13s  loss 0.123  q -12.3\n"
            "train 24,000/100,000 (24.0%)  1,200 steps/s  ETA 1m03s  loss 0.1\n"
            "train 24,000/100,000 (24.0%)  done in 25s  960.0 steps/s  loss 0.1\n");
}

TEST(Progress, NoteEndsTheInPlaceLineAndPrintsItsOwn) {
  TmpFile out;
  FakeClock clock;
  Progress p("train", 100, out.get(), clock.fn());
  p.set_tty(true);
  clock.now = 2.0;
  p.Update(10);
  p.Note("eval step 10: success 50.0");
  clock.now = 4.0;
  p.Update(20);
  const std::string text = Contents(out.get());
  const std::size_t note = text.find("\neval step 10: success 50.0\n");
  ASSERT_NE(note, std::string::npos) << text;
  EXPECT_EQ(text.find('\r', note), note + 28);  // the next Update redraws on a fresh line
}

TEST(Progress, RateFollowsTheSlidingWindowNotTheStart) {
  TmpFile out;
  FakeClock clock;
  Progress p("train", 100000, out.get(), clock.fn());
  p.set_window_s(30);
  // 1000 steps/s for 30 s, then 100 steps/s.
  for (int t = 10; t <= 70; t += 10) {
    clock.now = t;
    p.Update(t <= 30 ? t * 1000 : 30000 + (t - 30) * 100, {});
  }
  const std::string text = Contents(out.get());
  const std::string last = text.substr(text.rfind('\n', text.size() - 2) + 1);
  // Over the last 30 s: (34,000 - 31,000) / 30 s; since the start it would be 486 steps/s.
  EXPECT_EQ(last, "train 34,000/100,000 (34.0%)  100.0 steps/s  ETA 11m00s\n");
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 7);
}

TEST(Progress, MinIntervalIsSettable) {
  TmpFile out;
  FakeClock clock;
  Progress p("x", 10, out.get(), clock.fn());
  p.set_min_interval_s(5);
  clock.now = 4;
  p.Update(4, {});
  EXPECT_EQ(Contents(out.get()), "");
  clock.now = 5;
  p.Update(5, {});
  EXPECT_EQ(Contents(out.get()), "x 5/10 (50.0%)  1.00 steps/s  ETA 5.0s\n");
}

TEST(Progress, UnknownTotalHasNoPercentageOrEta) {
  TmpFile out;
  FakeClock clock;
  Progress p("load", 0, out.get(), clock.fn());
  p.set_unit("rows");
  clock.now = 10;
  p.Update(5000, {});
  EXPECT_EQ(Contents(out.get()), "load 5,000  500.0 rows/s\n");
}

TEST(Progress, ResumedStartCountsRateFromThere) {
  TmpFile out;
  FakeClock clock;
  Progress p("train", 100000, out.get(), clock.fn());
  clock.now = 3;
  p.set_start(50000);
  clock.now = 13;
  p.Update(51000, {});
  clock.now = 23;
  p.Finish();
  EXPECT_EQ(Contents(out.get()),
            "train 51,000/100,000 (51.0%)  100.0 steps/s  ETA 8m10s\n"
            "train 51,000/100,000 (51.0%)  done in 20s  50.0 steps/s\n");
}

TEST(Progress, RedrawsInPlaceOnATerminal) {
  TmpFile out;
  FakeClock clock;
  {
    Progress p("train", 1000, out.get(), clock.fn());
    p.set_tty(true);
    clock.now = 1;
    p.Update(100, {{"loss", 0.5}});
    clock.now = 2;
    p.Update(200, {});  // shorter: blanks the rest of the previous line
    EXPECT_EQ(Contents(out.get()),
              "\rtrain 100/1,000 (10.0%)  100.0 steps/s  ETA 9.0s  loss 0.5"
              "\rtrain 200/1,000 (20.0%)  100.0 steps/s  ETA 8.0s          ");
  }
  // Destroyed without Finish: the pending line is ended, nothing claims the loop finished.
  const std::string text = Contents(out.get());
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(text.find("done"), std::string::npos);

  TmpFile finished;
  Progress p("eval", 4, finished.get(), clock.fn());
  p.set_tty(true);
  clock.now = 4;
  p.Update(4, {});
  clock.now = 6;
  p.Finish();
  EXPECT_EQ(Contents(finished.get()),
            "\reval 4/4 (100.0%)  2.00 steps/s  ETA 0ms"
            "\reval 4/4 (100.0%)  done in 4.0s  1.00 steps/s\n");
}

// Reads what the pseudo-terminal's master side has, waiting briefly for it.
std::string Drain(int master) {
  std::string text;
  char buf[1024];
  pollfd pfd{master, POLLIN, 0};
  while (::poll(&pfd, 1, 200) > 0 && (pfd.revents & POLLIN)) {
    const ssize_t n = ::read(master, buf, sizeof(buf));
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  return text;
}

TEST(Progress, DetectsARealTerminal) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || ::grantpt(master) != 0 || ::unlockpt(master) != 0) {
    if (master >= 0) ::close(master);
    GTEST_SKIP() << "no pseudo-terminals here";
  }
  const int slave = ::open(::ptsname(master), O_RDWR | O_NOCTTY);
  ASSERT_GE(slave, 0);
  termios raw;
  ASSERT_EQ(::tcgetattr(slave, &raw), 0);
  ::cfmakeraw(&raw);  // no '\n' -> "\r\n" translation: the bytes read are the bytes written
  ASSERT_EQ(::tcsetattr(slave, TCSANOW, &raw), 0);
  std::FILE* tty = ::fdopen(slave, "w");
  ASSERT_NE(tty, nullptr);
  FakeClock clock;
  {
    Progress p("train", 10, tty, clock.fn());
    clock.now = 1;
    p.Update(5, {});
    EXPECT_EQ(Drain(master), "\rtrain 5/10 (50.0%)  5.00 steps/s  ETA 1.0s");
    clock.now = 2;
    p.Finish();
    EXPECT_EQ(Drain(master), "\rtrain 5/10 (50.0%)  done in 2.0s  2.50 steps/s\n");
  }
  std::fclose(tty);
  ::close(master);
}

}  // namespace
}  // namespace dfc::logging
