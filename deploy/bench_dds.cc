#include "deploy/bench_dds.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "common/perf/stats.h"

namespace dfc::deploy {
namespace {

struct Options {
  int sends = 50;
  double seconds = 2.0;  // per stream case and config
  int domain = 231;      // out of the way of real runs (they are also apart by tag)
  bool json = false;
};

struct Config {
  const char* name;
  dds::Tuning tuning;
};
constexpr Config kConfigs[] = {{"tuned", dds::Tuning::kLargeSamples},
                               {"defaults", dds::Tuning::kLibraryDefaults}};

constexpr int kObs = 29, kAct = 8, kRows = 256;
// Batches in flight (written, not yet taken): the sample topic's history depth, the learner's
// prefetch credit; 32 transition batches (2.2 MB). The bytes in flight must stay below the
// reader's socket receive buffer (4 MiB tuned) or datagrams are dropped and retransmitted: in a
// trial on 2 vCPUs, 128 batches (9 MB) fell from ~26k to ~2.9k batches/s.
constexpr int kSampleWindow = 8, kTransitionWindow = 32;

// Two buses that meet (same domain and a tag unique to this process and case) over loopback.
struct Pair {
  std::unique_ptr<dds::DdsBus> writer, reader;
};

StatusOr<Pair> MakePair(const Options& o, const Config& c, const std::string& what) {
  const std::string tag = "dfc-bench-" + std::to_string(getpid()) + "-" + what + "-" + c.name;
  const dds::DdsOptions options{
      .domain_id = o.domain,
      .config_xml_or_uri = dds::LocalConfigXml(tag, dds::kDefaultMaxParticipants, c.tuning),
      .tag = tag};
  auto a = dds::DdsBus::Create(options);
  if (!a.ok()) return a.status();
  auto b = dds::DdsBus::Create(options);
  if (!b.ok()) return b.status();
  return Pair{std::move(*a), std::move(*b)};
}

bool WaitMatched(const auto& pub, const auto& sub) {
  for (int i = 0; i < 1000; ++i) {
    if (pub.matched() > 0 && sub.matched() > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5);
  return v[std::min(rank, v.size() - 1)];
}

double Ms(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double, std::milli>(d).count();
}

// The paper's one-step policy: 37 inputs (obs + noise), 4 x 512, 8 outputs, weights and biases.
std::size_t PaperPolicyWeights() {
  const std::vector<int> widths = {kObs + kAct, 512, 512, 512, 512, kAct};
  std::size_t n = 0;
  for (std::size_t l = 1; l < widths.size(); ++l) n += widths[l - 1] * widths[l] + widths[l];
  return n;
}

StatusOr<nlohmann::json> PolicyLatency(const Options& o, const Config& c) {
  StatusOr<Pair> pair = MakePair(o, c, "policy");
  if (!pair.ok()) return pair.status();
  auto pub = pair->writer->PolicyPublisher();
  auto sub = pair->reader->PolicySubscriber();
  if (!pub.ok()) return pub.status();
  if (!sub.ok()) return sub.status();
  if (!WaitMatched(**pub, **sub)) return Status::Error("policy: the two buses never matched");
  transport::PolicyWeights w;
  w.obs_dim = kObs;
  w.action_dim = kAct;
  w.hidden = {512, 512, 512, 512};
  w.weights.assign(PaperPolicyWeights(), 0.001f);
  std::vector<double> latency, write;
  int timeouts = 0, write_errors = 0;
  std::vector<transport::PolicyWeights> got;
  constexpr int kWarmUp = 5;
  for (int i = 0; i < kWarmUp + o.sends; ++i) {
    w.version = i + 1;
    transport::Seal(w);
    const auto t0 = std::chrono::steady_clock::now();
    if (!(*pub)->Write(w).ok()) ++write_errors;
    const auto t1 = std::chrono::steady_clock::now();
    // Keep-last 1: whatever arrives is the newest; done when this version is in.
    bool arrived = false;
    while (!arrived && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
      (*sub)->Wait(std::chrono::milliseconds(10));
      got.clear();
      (*sub)->Take(got, 4);
      for (const auto& g : got) arrived = arrived || g.version == w.version;
    }
    const auto t2 = std::chrono::steady_clock::now();
    if (i < kWarmUp) continue;
    if (!arrived) {
      ++timeouts;
      continue;
    }
    latency.push_back(Ms(t2 - t0));
    write.push_back(Ms(t1 - t0));
  }
  const perf::SampleStats s = perf::Summarize(latency);
  return nlohmann::json{{"case", "policy_latency"},
                        {"config", c.name},
                        {"floats", w.weights.size()},
                        {"bytes", w.weights.size() * sizeof(float)},
                        {"sends", o.sends},
                        {"median_ms", s.median},
                        {"p90_ms", Percentile(latency, 0.9)},
                        {"max_ms", s.max},
                        {"write_median_ms", perf::Summarize(write).median},
                        {"timeouts", timeouts},
                        {"write_errors", write_errors}};
}

transport::TransitionBatch MakeTransitions() {
  transport::TransitionBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  const std::vector<float> obs(kObs, 0.5f), action(kAct, -0.25f);
  for (int r = 0; r < kRows; ++r) b.Append(obs.data(), action.data(), -1.0f, obs.data(), 1, 0);
  transport::Seal(b);
  return b;
}

transport::SampleBatch MakeSampleBatch() {
  transport::SampleBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  b.rows = kRows;
  b.observations.assign(kRows * kObs, 0.5f);
  b.actions.assign(kRows * kAct, -0.25f);
  b.rewards.assign(kRows, -1.0f);
  b.next_observations.assign(kRows * kObs, 0.5f);
  b.masks.assign(kRows, 1.0f);
  transport::Seal(b);
  return b;
}

std::size_t Floats(const transport::TransitionBatch& b) {
  return b.observations.size() + b.actions.size() + b.rewards.size() + b.next_observations.size() +
         b.masks.size() + b.terminals.size();
}
std::size_t Floats(const transport::SampleBatch& b) {
  return b.observations.size() + b.actions.size() + b.rewards.size() + b.next_observations.size() +
         b.masks.size();
}

// One writer thread writing `message` for o.seconds with at most `window` batches written but not
// yet taken (the credit a real reader grants: the learner's prefetch, the replay's ingest
// queue), one reader thread taking; then up to 1 s for the reader to drain. Without the window
// the writer outruns the reader and keep-last replaces what the reader had no time to take: that
// measures the reader's speed under a CPU-starved flood, not the transport's.
template <typename T>
nlohmann::json Stream(const Options& o, const Config& c, const char* name, int window,
                      transport::Publisher<T>& pub, transport::Subscriber<T>& sub, T message) {
  std::atomic<bool> reading{true};
  std::atomic<long> received{0};
  std::atomic<std::int64_t> last_ns{0};
  const auto start = std::chrono::steady_clock::now();
  std::thread reader([&] {
    std::vector<T> got;
    while (reading.load()) {
      sub.Wait(std::chrono::milliseconds(10));
      got.clear();
      const int n = sub.Take(got, 1024);
      if (n > 0) {
        received += n;
        last_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now() - start)
                      .count();
      }
    }
  });
  long written = 0, write_errors = 0;
  const auto end = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                               std::chrono::duration<double>(o.seconds));
  while (std::chrono::steady_clock::now() < end) {
    if (written - received.load() >= window) {
      std::this_thread::sleep_for(std::chrono::microseconds(20));
      continue;
    }
    if constexpr (requires { message.seq; }) message.seq = static_cast<std::uint64_t>(written);
    if (pub.Write(message).ok()) {
      ++written;
    } else {
      ++write_errors;
    }
  }
  for (int i = 0; i < 100 && received.load() < written; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  reading = false;
  reader.join();
  const double read_s = std::max(1e-9, static_cast<double>(last_ns.load()) * 1e-9);
  const double bytes = static_cast<double>(Floats(message) * sizeof(float));
  const double per_s = static_cast<double>(received.load()) / read_s;
  return nlohmann::json{{"case", name},
                        {"config", c.name},
                        {"rows", kRows},
                        {"bytes_per_batch", bytes},
                        {"window", window},
                        {"seconds", o.seconds},
                        {"received_per_s", per_s},
                        {"mb_per_s", per_s * bytes / 1e6},
                        {"written", written},
                        {"lost", written - received.load()},
                        {"write_errors", write_errors}};
}

StatusOr<nlohmann::json> TransitionRate(const Options& o, const Config& c) {
  StatusOr<Pair> pair = MakePair(o, c, "transitions");
  if (!pair.ok()) return pair.status();
  auto pub = pair->writer->TransitionPublisher();
  auto sub = pair->reader->TransitionSubscriber();
  if (!pub.ok()) return pub.status();
  if (!sub.ok()) return sub.status();
  if (!WaitMatched(**pub, **sub)) return Status::Error("transitions: the buses never matched");
  return Stream(o, c, "transition_batches", kTransitionWindow, **pub, **sub, MakeTransitions());
}

StatusOr<nlohmann::json> SampleBatchRate(const Options& o, const Config& c) {
  StatusOr<Pair> pair = MakePair(o, c, "samples");
  if (!pair.ok()) return pair.status();
  auto pub = pair->writer->SampleBatchPublisher();
  auto sub = pair->reader->SampleBatchSubscriber();
  if (!pub.ok()) return pub.status();
  if (!sub.ok()) return sub.status();
  if (!WaitMatched(**pub, **sub)) return Status::Error("sample batches: the buses never matched");
  return Stream(o, c, "sample_batches", kSampleWindow, **pub, **sub, MakeSampleBatch());
}

std::string Cell(const nlohmann::json& r) {
  char text[96];
  if (r["case"] == "policy_latency") {
    std::snprintf(text, sizeof(text), "%.2f / %.2f / %.1f ms (write %.2f)%s",
                  r["median_ms"].get<double>(), r["p90_ms"].get<double>(),
                  r["max_ms"].get<double>(), r["write_median_ms"].get<double>(),
                  r["timeouts"].get<int>() > 0 ? ", timeouts" : "");
  } else {
    std::snprintf(text, sizeof(text), "%.0f/s, %.0f MB/s, %ld lost",
                  r["received_per_s"].get<double>(), r["mb_per_s"].get<double>(),
                  r["lost"].get<long>());
  }
  return text;
}

int Run(const Options& o) {
  using Case = StatusOr<nlohmann::json> (*)(const Options&, const Config&);
  const struct {
    const char* label;
    Case run;
  } cases[] = {{"policy 3.25 MB med/p90/max", PolicyLatency},
               {"transition batches 256 rows", TransitionRate},
               {"sample batches 256 rows", SampleBatchRate}};
  if (!o.json) {
    std::printf(
        "dfc bench dds: in-process, two participants (each its own Cyclone domain instance) over\n"
        "loopback UDP, domain %d; remote-process figures come later. %d policy sends, %.1f s per\n"
        "stream. tuned = LocalConfigXml (deploy/cyclonedds-local.xml); defaults = lo only, "
        "Cyclone's\n"
        "own sizes.\n",
        o.domain, o.sends, o.seconds);
    std::printf("%-30s %-40s %s\n", "case", "tuned", "defaults");
  }
  for (const auto& c : cases) {
    std::string cells[2];
    for (int k = 0; k < 2; ++k) {
      StatusOr<nlohmann::json> r = c.run(o, kConfigs[k]);
      if (!r.ok()) {
        std::cerr << "dfc bench dds: " << r.status().message() << std::endl;
        return 1;
      }
      (*r)["transport"] = "in-process, two domain instances, loopback UDP";
      if (o.json) std::cout << r->dump() << std::endl;
      cells[k] = Cell(*r);
    }
    if (!o.json) std::printf("%-30s %-40s %s\n", c.label, cells[0].c_str(), cells[1].c_str());
  }
  return 0;
}

}  // namespace

void AddBenchDdsCommand(CLI::App& bench) {
  auto o = std::make_shared<Options>();
  CLI::App* cmd = bench.add_subcommand(
      "dds",
      "Cyclone DDS bus: policy latency, transition / sample batches per second, tuned vs "
      "Cyclone's defaults");
  cmd->add_option("--sends", o->sends, "Policy sends per config (after 5 warm-up sends)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd->add_option("--seconds", o->seconds, "Seconds per stream case and config")
      ->check(CLI::Range(0.1, 60.0))
      ->capture_default_str();
  cmd->add_option("--domain", o->domain, "DDS domain id (runs are kept apart by a unique tag)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd->add_flag("--json", o->json,
                "One JSON object per case and config: case, config, and median_ms / p90_ms / "
                "max_ms (policy) or received_per_s / mb_per_s / lost (streams)");
  cmd->callback([o] { throw CLI::RuntimeError(Run(*o)); });
}

}  // namespace dfc::deploy
