// The fanout case of `dfc bench dds`: the paper-size policy (3.25 MB) from one writer in this
// process to N `dfc bench dds-reader` processes over loopback unicast, N in --fanout-counts. Per
// N, --fanout-rounds rounds (after 3 warm-up rounds) of each variant:
//   healthy      every reader takes;
//   not taking   reader 0 stops taking (SIGUSR1): its cache holds the newest sample;
//   stopped      reader 0 is SIGSTOPped: it acknowledges nothing while the others are timed
//                (the variants run within its 2 s lease, so the writer still counts it matched);
// the time of the Write call and from the call to the last healthy reader taking the version
// (median, p90), with the ratio to 1 reader. The learner publishes on its training thread, so the
// Write call is what a policy update costs the learner's step.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.h"
#include "deploy/bench/dds_cases.h"
#include "deploy/bench/fanout.h"
#include "deploy/cli/command.h"
#include "deploy/launcher/stop_signal.h"

namespace dfc::deploy::bench_dds {
namespace {

constexpr int kWarmUpRounds = 3;
constexpr auto kRoundTimeout = std::chrono::seconds(10);

nlohmann::json Summary(int n, const char* variant, const std::vector<Round>& rounds) {
  std::vector<double> write_ms, write_cpu_ms, to_last_ms;
  int incomplete = 0, write_errors = 0;
  for (const Round& r : rounds) {
    write_ms.push_back(r.write_ms);
    write_cpu_ms.push_back(r.write_cpu_ms);
    if (r.complete) to_last_ms.push_back(r.to_last_ms);
    incomplete += r.complete ? 0 : 1;
    write_errors += r.write.ok() ? 0 : 1;
  }
  return nlohmann::json{{"case", "fanout"},
                        {"readers", n},
                        {"variant", variant},
                        {"rounds", rounds.size()},
                        {"write_median_ms", Quantile(write_ms, 0.5)},
                        {"write_p90_ms", Quantile(write_ms, 0.9)},
                        {"write_max_ms", Quantile(write_ms, 1.0)},
                        {"write_cpu_median_ms", Quantile(write_cpu_ms, 0.5)},
                        {"to_last_median_ms", Quantile(to_last_ms, 0.5)},
                        {"to_last_p90_ms", Quantile(to_last_ms, 0.9)},
                        {"incomplete", incomplete},
                        {"write_errors", write_errors}};
}

StatusOr<std::vector<nlohmann::json>> FanoutRun(const Options& o, int n) {
  DFC_ASSIGN_OR_RETURN(auto scratch, ScratchDir::Make());
  const std::string logs_dir = scratch->path() + "/logs";
  std::filesystem::create_directories(logs_dir);
  DdsFlags dds = RoleDds(o, "fanout" + std::to_string(n));
  // The readers, this process and a margin: more than the default 32 indices at 32 readers and up.
  dds.config = dds::LocalConfigXml(dds.tag, std::min(120, n + 4));
  Supervisor sup(SelfExe(), logs_dir);
  std::vector<std::string> files;
  for (int i = 0; i < n; ++i) {
    files.push_back(scratch->path() + "/reader-" + std::to_string(i) + ".txt");
    DFC_RETURN_IF_ERROR(sup.Start(
        Child("reader-" + std::to_string(i), {"bench", "dds-reader", "--out", files.back()}, dds)));
  }
  DFC_ASSIGN_OR_RETURN(auto bus, MakeBus(dds, "learner"));
  DFC_ASSIGN_OR_RETURN(auto pub, bus->MakePublisher<transport::PolicyWeights>());
  const auto start = std::chrono::steady_clock::now();
  while (pub->matched() < n) {
    if (InstallStopSignals().load()) return Status::Error("interrupted");
    if (const std::string dead = DeadChild(sup, logs_dir); !dead.empty()) {
      return Status::Error(dead);
    }
    if (std::chrono::steady_clock::now() - start > std::chrono::seconds(90)) {
      return Status::Error(std::to_string(pub->matched()) + " of " + std::to_string(n) +
                           " readers matched within 90 s; logs in " + logs_dir);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const double match_s = Seconds(std::chrono::steady_clock::now() - start);
  ReaderLogs logs(files);
  transport::PolicyWeights w = PaperPolicy();
  std::vector<int> all(n), healthy;
  for (int i = 0; i < n; ++i) all[i] = i;
  healthy.assign(all.begin() + 1, all.end());
  std::int64_t version = 1;
  auto rounds = [&](const std::vector<int>& wait_on, int count) {
    std::vector<Round> r = PublishRounds(*pub, w, logs, wait_on, count, version, kRoundTimeout);
    version += count;
    return r;
  };
  rounds(all, kWarmUpRounds);
  std::vector<nlohmann::json> lines;
  lines.push_back(Summary(n, "healthy", rounds(all, o.fanout_rounds)));
  if (n >= 2) {
    const pid_t first = sup.children().front().pid;
    kill(first, SIGUSR1);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // it stops between two takes
    lines.push_back(Summary(n, "not_taking", rounds(healthy, o.fanout_rounds)));
    kill(first, SIGUSR2);
    kill(first, SIGSTOP);
    const auto stopped_at = std::chrono::steady_clock::now();
    lines.push_back(Summary(n, "stopped", rounds(healthy, o.fanout_rounds)));
    lines.back()["stopped_for_s"] = Seconds(std::chrono::steady_clock::now() - stopped_at);
    kill(first, SIGCONT);
    // Once resumed it catches up with the newest version (keep-last 1, transient-local).
    const auto resumed = std::chrono::steady_clock::now();
    bool caught_up = false;
    while (!caught_up && std::chrono::steady_clock::now() - resumed < std::chrono::seconds(10)) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      logs.Poll();
      caught_up = logs.TakenAt(0, version - 1) >= 0;
    }
    lines.back()["resumed_reader_caught_up"] = caught_up;
  }
  for (auto& l : lines) {
    l["match_s"] = match_s;
    l["bytes"] = w.weights.size() * sizeof(float);
    l["transport"] = "in-process writer -> N dfc bench dds-reader processes, loopback unicast";
  }
  sup.Stop(10.0);
  return lines;
}

}  // namespace

StatusOr<std::vector<nlohmann::json>> FanoutCase(const Options& o) {
  std::vector<nlohmann::json> lines;
  for (int n : o.fanout_counts) {
    DFC_ASSIGN_OR_RETURN(auto r, FanoutRun(o, n));
    lines.insert(lines.end(), r.begin(), r.end());
  }
  // Ratios against the first count's healthy run (1 reader by default), variant by variant.
  double write_1 = 0, last_1 = 0;
  for (const auto& l : lines) {
    if (l["readers"] == o.fanout_counts.front() && l["variant"] == "healthy") {
      write_1 = l["write_median_ms"].get<double>();
      last_1 = l["to_last_median_ms"].get<double>();
    }
  }
  for (auto& l : lines) {
    l["write_vs_first"] = write_1 > 0 ? l["write_median_ms"].get<double>() / write_1 : 0.0;
    l["to_last_vs_first"] = last_1 > 0 ? l["to_last_median_ms"].get<double>() / last_1 : 0.0;
  }
  return lines;
}

Status RunFanoutCase(const Options& o) {
  DFC_ASSIGN_OR_RETURN(const std::vector<nlohmann::json> lines, FanoutCase(o));
  if (o.json) {
    for (const auto& l : lines) std::cout << l.dump() << std::endl;
    return Status::Ok();
  }
  std::printf(
      "\nWeights fan-out: the 3.25 MB policy from this process to N `dfc bench dds-reader`\n"
      "processes, loopback unicast (tuned config), %d rounds per variant after %d warm-up;\n"
      "each round waits for every healthy reader. Ratios against %d reader(s), healthy.\n"
      "not taking / stopped: reader 0 stops taking (SIGUSR1) / is SIGSTOPped; the others timed.\n"
      "CPU ms: the writer thread's CPU time in Write (median); the rest of Write is waiting.\n",
      o.fanout_rounds, kWarmUpRounds, o.fanout_counts.front());
  std::printf("%-8s %-11s %22s %8s %8s %26s %8s %s\n", "readers", "variant", "Write med/p90/max ms",
              "x", "CPU ms", "to last reader med/p90 ms", "x", "incomplete / write errors");
  for (const auto& l : lines) {
    std::printf("%-8d %-11s %8.2f/%6.2f/%6.1f %7.1fx %8.2f %17.1f / %6.1f %7.1fx %5d / %d\n",
                l["readers"].get<int>(), l["variant"].get<std::string>().c_str(),
                l["write_median_ms"].get<double>(), l["write_p90_ms"].get<double>(),
                l["write_max_ms"].get<double>(), l["write_vs_first"].get<double>(),
                l["write_cpu_median_ms"].get<double>(), l["to_last_median_ms"].get<double>(),
                l["to_last_p90_ms"].get<double>(), l["to_last_vs_first"].get<double>(),
                l["incomplete"].get<int>(), l["write_errors"].get<int>());
  }
  return Status::Ok();
}

}  // namespace dfc::deploy::bench_dds
