#include "deploy/bench/fanout.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <sstream>
#include <thread>

#include "deploy/launcher/stop_signal.h"

namespace dfc::deploy::bench_dds {
namespace {

constexpr int kObs = 29, kAct = 8;

std::atomic<bool> g_taking{true};

void StopTaking(int) { g_taking.store(false); }
void TakeAgain(int) { g_taking.store(true); }

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

double ThreadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e3 + static_cast<double>(t.tv_nsec) / 1e6;
}

double Ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace

transport::PolicyWeights PaperPolicy() {
  const std::vector<int> widths = {kObs + kAct, 512, 512, 512, 512, kAct};
  std::size_t n = 0;
  for (std::size_t l = 1; l < widths.size(); ++l) n += widths[l - 1] * widths[l] + widths[l];
  transport::PolicyWeights w;
  w.obs_dim = kObs;
  w.action_dim = kAct;
  w.hidden = {512, 512, 512, 512};
  w.weights.assign(n, 0.001f);
  return w;
}

int RunFanoutReader(transport::Bus& bus, const std::string& out_path) {
  const std::atomic<bool>& stop = InstallStopSignals();
  struct sigaction sa = {};
  sa.sa_handler = StopTaking;
  sigaction(SIGUSR1, &sa, nullptr);
  sa.sa_handler = TakeAgain;
  sigaction(SIGUSR2, &sa, nullptr);
  std::FILE* out = std::fopen(out_path.c_str(), "w");
  if (out == nullptr) {
    std::fprintf(stderr, "dfc bench dds-reader: cannot write %s: %s (give a writable --out)\n",
                 out_path.c_str(), std::strerror(errno));
    return 1;
  }
  auto sub = bus.MakeSubscriber<transport::PolicyWeights>();
  if (!sub.ok()) {
    std::fprintf(stderr, "dfc bench dds-reader: %s\n", sub.status().message().c_str());
    std::fclose(out);
    return 1;
  }
  std::vector<transport::PolicyWeights> got;
  while (!stop.load()) {
    if (!g_taking.load()) {
      // Not taking: the sample waits in the reader's keep-last-1 cache (acknowledged there).
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }
    if (!(*sub)->Wait(std::chrono::milliseconds(100))) continue;
    got.clear();
    (*sub)->Take(got, 4);
    const std::int64_t now = NowNs();
    for (const auto& w : got) {
      std::fprintf(out, "%lld %lld\n", static_cast<long long>(w.version),
                   static_cast<long long>(now));
    }
    std::fflush(out);  // the writer reads the file as it grows
  }
  std::fclose(out);
  return 0;
}

ReaderLogs::ReaderLogs(std::vector<std::string> paths)
    : paths_(std::move(paths)),
      fds_(paths_.size(), -1),
      offsets_(paths_.size(), 0),
      partial_(paths_.size()),
      taken_(paths_.size()) {}

ReaderLogs::~ReaderLogs() {
  for (int fd : fds_) {
    if (fd >= 0) ::close(fd);
  }
}

void ReaderLogs::Poll() {
  char buf[4096];
  for (std::size_t i = 0; i < paths_.size(); ++i) {
    // Kept open: at 64 readers, reopening every file every 2 ms would load the cores it measures.
    if (fds_[i] < 0) fds_[i] = ::open(paths_[i].c_str(), O_RDONLY | O_CLOEXEC);
    if (fds_[i] < 0) continue;  // not created yet
    for (;;) {
      const ssize_t n = ::pread(fds_[i], buf, sizeof(buf), offsets_[i]);
      if (n <= 0) break;
      offsets_[i] += n;
      partial_[i].append(buf, static_cast<std::size_t>(n));
    }
    std::size_t start = 0;
    for (std::size_t nl; (nl = partial_[i].find('\n', start)) != std::string::npos;
         start = nl + 1) {
      std::istringstream line(partial_[i].substr(start, nl - start));
      long long version = 0, ns = 0;
      if (line >> version >> ns) taken_[i].emplace(version, ns);  // the first take counts
    }
    partial_[i].erase(0, start);
  }
}

std::int64_t ReaderLogs::TakenAt(int i, std::int64_t version) const {
  const auto& m = taken_[static_cast<std::size_t>(i)];
  const auto it = m.find(version);
  return it == m.end() ? -1 : it->second;
}

std::vector<Round> PublishRounds(transport::Publisher<transport::PolicyWeights>& pub,
                                 transport::PolicyWeights& w, ReaderLogs& logs,
                                 const std::vector<int>& wait_on, int rounds,
                                 std::int64_t first_version, std::chrono::milliseconds timeout) {
  std::vector<Round> out;
  for (int r = 0; r < rounds; ++r) {
    Round round;
    round.version = first_version + r;
    w.version = round.version;
    transport::Seal(w);
    const double cpu0 = ThreadCpuMs();
    const auto t0 = std::chrono::steady_clock::now();
    round.write = pub.Write(w);
    const auto t1 = std::chrono::steady_clock::now();
    round.write_cpu_ms = ThreadCpuMs() - cpu0;
    round.write_ms = Ms(t1 - t0);
    const std::int64_t t0_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(t0.time_since_epoch()).count();
    for (;;) {
      logs.Poll();
      std::int64_t last = 0;
      bool all = true;
      for (int i : wait_on) {
        const std::int64_t at = logs.TakenAt(i, round.version);
        if (at < 0) {
          all = false;
          break;
        }
        last = std::max(last, at);
      }
      if (all) {
        round.complete = true;
        round.to_last_ms = static_cast<double>(last - t0_ns) / 1e6;
        break;
      }
      if (std::chrono::steady_clock::now() - t0 > timeout) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    out.push_back(std::move(round));
  }
  return out;
}

double Quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(rank, v.size() - 1)];
}

}  // namespace dfc::deploy::bench_dds
