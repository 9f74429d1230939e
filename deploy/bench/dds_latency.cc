// The latency case: the paper-size one-step policy from Write to Take returning it, each send
// once the previous one arrived (bench_dds.h).
#include <algorithm>
#include <chrono>
#include <vector>

#include "common/perf/stats.h"
#include "common/transport/messages.h"
#include "deploy/bench/dds_cases.h"

namespace dfc::deploy::bench_dds {
namespace {

constexpr int kObs = 29, kAct = 8;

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

}  // namespace

StatusOr<nlohmann::json> PolicyLatency(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "policy", "learner", "actor"));
  DFC_ASSIGN_OR_RETURN(auto pub, pair.writer->MakePublisher<transport::PolicyWeights>());
  DFC_ASSIGN_OR_RETURN(auto sub, pair.reader->MakeSubscriber<transport::PolicyWeights>());
  if (!WaitMatched(*pub, *sub)) return Status::Error("policy: the two buses never matched");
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
    if (!pub->Write(w).ok()) ++write_errors;
    const auto t1 = std::chrono::steady_clock::now();
    // Keep-last 1: whatever arrives is the newest; done when this version is in.
    bool arrived = false;
    while (!arrived && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
      sub->Wait(std::chrono::milliseconds(10));
      got.clear();
      sub->Take(got, 4);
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

}  // namespace dfc::deploy::bench_dds
