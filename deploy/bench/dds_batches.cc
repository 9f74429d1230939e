// The batches case: transition batches and sample batches per second, one writer thread with a
// window of batches in flight, one reader thread taking (bench_dds.h).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

#include "common/columns.h"
#include "common/transport/messages.h"
#include "deploy/bench/dds_cases.h"

namespace dfc::deploy::bench_dds {
namespace {

constexpr int kObs = 29, kAct = 8, kRows = 256;
// Batches in flight (written, not yet taken): the sample topic's history depth, the learner's
// prefetch credit; 32 transition batches (2.2 MB). The bytes in flight must stay below the
// reader's socket receive buffer (4 MiB tuned) or datagrams are dropped and retransmitted: in a
// trial on 2 vCPUs, 128 batches (9 MB) fell from ~26k to ~2.9k batches/s.
constexpr int kSampleWindow = 8, kTransitionWindow = 32;

transport::TransitionBatch MakeTransitions() {
  transport::TransitionBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  const std::vector<float> obs(kObs, 0.5f), action(kAct, -0.25f);
  for (int r = 0; r < kRows; ++r) {
    b.Append({.observations = obs.data(),
              .actions = action.data(),
              .rewards = -1.0f,
              .next_observations = obs.data(),
              .masks = 1.0f});
  }
  transport::Seal(b);
  return b;
}

// The same rows as a sample batch (which carries no terminals).
transport::SampleBatch MakeSampleBatch() {
  const transport::TransitionBatch t = MakeTransitions();
  transport::SampleBatch b;
  b.obs_dim = kObs;
  b.action_dim = kAct;
  b.rows = kRows;
#define DFC_COPY_COLUMN(name, width) b.name = t.name;
  DFC_SAMPLE_COLUMNS(DFC_COPY_COLUMN)
#undef DFC_COPY_COLUMN
  transport::Seal(b);
  return b;
}

#define DFC_ADD_COLUMN_SIZE(name, width) +b.name.size()
std::size_t Floats(const transport::TransitionBatch& b) {
  return 0 DFC_TRANSITION_COLUMNS(DFC_ADD_COLUMN_SIZE);
}
std::size_t Floats(const transport::SampleBatch& b) {
  return 0 DFC_SAMPLE_COLUMNS(DFC_ADD_COLUMN_SIZE);
}
#undef DFC_ADD_COLUMN_SIZE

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

}  // namespace

StatusOr<nlohmann::json> TransitionRate(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "transitions", "actor", "replay"));
  DFC_ASSIGN_OR_RETURN(auto pub, pair.writer->MakePublisher<transport::TransitionBatch>());
  DFC_ASSIGN_OR_RETURN(auto sub, pair.reader->MakeSubscriber<transport::TransitionBatch>());
  if (!WaitMatched(*pub, *sub)) return Status::Error("transitions: the buses never matched");
  return Stream(o, c, "transition_batches", kTransitionWindow, *pub, *sub, MakeTransitions());
}

StatusOr<nlohmann::json> SampleBatchRate(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "samples", "replay", "learner"));
  DFC_ASSIGN_OR_RETURN(auto pub, pair.writer->MakePublisher<transport::SampleBatch>());
  DFC_ASSIGN_OR_RETURN(auto sub, pair.reader->MakeSubscriber<transport::SampleBatch>());
  if (!WaitMatched(*pub, *sub)) return Status::Error("sample batches: the buses never matched");
  return Stream(o, c, "sample_batches", kSampleWindow, *pub, *sub, MakeSampleBatch());
}

}  // namespace dfc::deploy::bench_dds
