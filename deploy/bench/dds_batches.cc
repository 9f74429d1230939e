// The batches case: transition batches and sample batches per second, one writer thread with a
// window of batches in flight, one reader thread taking (bench_dds.h); and the transition stream
// with the reader logging each batch as the replay does (replay/wal.h), so the log's cost reads
// against the DDS path's rate.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <thread>
#include <type_traits>
#include <vector>

#include "common/columns.h"
#include "common/transport/messages.h"
#include "deploy/bench/dds_cases.h"
#include "replay/wal.h"
#include "replay/wal_codec.h"

namespace dfc::deploy::bench_dds {
namespace {

constexpr int kObs = 29, kAct = 8, kRows = 256;
// Batches in flight (written, not yet taken): the sample topic's history depth, the learner's
// prefetch credit; 32 transition batches (2.2 MB). The bytes in flight must stay below the
// reader's socket receive buffer (4 MiB tuned) or datagrams are dropped and retransmitted: in a
// trial on 2 vCPUs, 128 batches (9 MB) fell from ~26k to ~2.9k batches/s.
constexpr int kSampleWindow = 8, kTransitionWindow = 32;
// The log is kept under this size by dropping what is durable, as the replay's snapshots would.
constexpr std::int64_t kWalKeepBytes = std::int64_t{256} << 20;

transport::TransitionBatch MakeTransitions(int rows = kRows, int obs_dim = kObs,
                                           int action_dim = kAct) {
  transport::TransitionBatch b;
  b.obs_dim = obs_dim;
  b.action_dim = action_dim;
  const std::vector<float> obs(obs_dim, 0.5f), action(action_dim, -0.25f);
  for (int r = 0; r < rows; ++r) {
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
// With `wal`, the reader appends each transition batch it takes to the log before counting it,
// and runs the log's deadline rule every loop, as the replay's poll loop does.
template <typename T>
nlohmann::json Stream(const Options& o, const Config& c, const char* name, int window,
                      transport::Publisher<T>& pub, transport::Subscriber<T>& sub, T message,
                      replay::WalWriter* wal = nullptr) {
  std::atomic<bool> reading{true};
  std::atomic<long> received{0};
  std::atomic<std::int64_t> last_ns{0};
  Status wal_error;
  const auto start = std::chrono::steady_clock::now();
  std::thread reader([&] {
    std::vector<T> got;
    while (reading.load()) {
      sub.Wait(std::chrono::milliseconds(10));
      got.clear();
      const int n = sub.Take(got, 1024);
      if constexpr (std::is_same_v<T, transport::TransitionBatch>) {
        if (wal != nullptr && wal_error.ok()) {
          // The replay's path: AppendTransitionBatch after Validate (the batches here are
          // sealed; Validate's own cost is the replay's with or without the log).
          for (const T& b : got) {
            wal_error = replay::AppendTransitionBatch(*wal, b).status();
            if (!wal_error.ok()) break;
          }
          if (wal_error.ok()) wal_error = wal->MaybeSync(std::chrono::steady_clock::now());
          if (wal_error.ok() && wal->bytes() > kWalKeepBytes) {
            wal_error = wal->DropThrough(wal->durable_lsn());
          }
        }
      }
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
  nlohmann::json line{{"case", name},
                      {"config", c.name},
                      {"rows", message.rows},
                      {"bytes_per_batch", bytes},
                      {"window", window},
                      {"seconds", o.seconds},
                      {"received_per_s", per_s},
                      {"mb_per_s", per_s * bytes / 1e6},
                      {"written", written},
                      {"lost", written - received.load()},
                      {"write_errors", write_errors}};
  if (wal != nullptr) {
    line["wal_error"] = wal_error.ok() ? "" : wal_error.message();
  }
  return line;
}

}  // namespace

StatusOr<nlohmann::json> TransitionRate(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "transitions", "actor", "replay"));
  DFC_ASSIGN_OR_RETURN(auto pub, pair.writer->MakePublisher<transport::TransitionBatch>());
  DFC_ASSIGN_OR_RETURN(auto sub, pair.reader->MakeSubscriber<transport::TransitionBatch>());
  if (!WaitMatched(*pub, *sub)) return Status::Error("transitions: the buses never matched");
  return Stream(o, c, "transition_batches", kTransitionWindow, *pub, *sub, MakeTransitions());
}

StatusOr<nlohmann::json> TransitionRateWithWal(const Options& o, const Config& c, int rows,
                                               int obs_dim, int action_dim) {
  std::unique_ptr<ScratchDir> scratch;
  std::string dir = o.wal_dir;
  if (dir.empty()) {
    DFC_ASSIGN_OR_RETURN(scratch, ScratchDir::Make());
    dir = scratch->path();
  }
  dir += "/bench-" + std::string(c.name) + ".wal";
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  replay::WalOptions wo;
  wo.dir = dir;
  wo.sync_every_ms = o.wal_sync_ms;
  wo.sync_every_records = o.wal_sync_records;
  wo.sync_thread = !o.wal_inline_fsync;
  wo.buffer_bytes = o.wal_buffer_bytes;
  DFC_ASSIGN_OR_RETURN(std::unique_ptr<replay::WalWriter> wal, replay::WalWriter::Open(wo, 1));
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "transitions-wal", "actor", "replay"));
  DFC_ASSIGN_OR_RETURN(auto pub, pair.writer->MakePublisher<transport::TransitionBatch>());
  DFC_ASSIGN_OR_RETURN(auto sub, pair.reader->MakeSubscriber<transport::TransitionBatch>());
  if (!WaitMatched(*pub, *sub)) return Status::Error("transitions: the buses never matched");
  // Off, on, on, off on this one pair, each half of --seconds: the load of shared cores drifts,
  // and both sides see the same drift.
  Options half = o;
  half.seconds = o.seconds / 2;
  const std::int64_t syncs0 = wal->syncs();
  const double sync_s0 = wal->sync_seconds();
  double off = 0, on = 0;
  nlohmann::json line;
  for (const bool logged : {false, true, true, false}) {
    nlohmann::json r =
        Stream(half, c, "transition_batches_wal", kTransitionWindow, *pub, *sub,
               MakeTransitions(rows, obs_dim, action_dim), logged ? wal.get() : nullptr);
    (logged ? on : off) += 0.5 * r["received_per_s"].get<double>();
    if (!logged) continue;
    if (!r["wal_error"].get<std::string>().empty()) {
      return Status::Error("the write-ahead log in " + dir + ": " +
                           r["wal_error"].get<std::string>());
    }
    if (line.is_null()) {
      line = r;
    } else {
      line["written"] = line["written"].get<long>() + r["written"].get<long>();
      line["lost"] = line["lost"].get<long>() + r["lost"].get<long>();
    }
  }
  const std::int64_t syncs = wal->syncs() - syncs0;
  const double sync_s = wal->sync_seconds() - sync_s0;
  const double seconds = o.seconds;  // logged: two halves
  line["seconds"] = o.seconds;
  line["obs_dim"] = obs_dim;
  line["action_dim"] = action_dim;
  line["received_per_s"] = on;
  line["mb_per_s"] = on * line["bytes_per_batch"].get<double>() / 1e6;
  line["log_off_per_s"] = off;
  line["vs_log_off"] = on / off;
  line["sync_every_ms"] = wo.sync_every_ms;
  line["sync_every_records"] = wo.sync_every_records;
  line["sync_thread"] = wo.sync_thread;
  line["buffer_bytes"] = wo.buffer_bytes;
  line["fsyncs_per_s"] = static_cast<double>(syncs) / seconds;
  line["mean_fsync_ms"] = syncs > 0 ? 1e3 * sync_s / static_cast<double>(syncs) : 0.0;
  line["wal_dir"] = o.wal_dir.empty() ? "scratch under /tmp" : o.wal_dir;
  DFC_RETURN_IF_ERROR_CTX(wal->Sync(), "the write-ahead log in " + dir);
  wal.reset();
  std::filesystem::remove_all(dir, ec);
  return line;
}

StatusOr<nlohmann::json> SampleBatchRate(const Options& o, const Config& c) {
  DFC_ASSIGN_OR_RETURN(auto pair, MakePair(o, c, "samples", "replay", "learner"));
  DFC_ASSIGN_OR_RETURN(auto pub, pair.writer->MakePublisher<transport::SampleBatch>());
  DFC_ASSIGN_OR_RETURN(auto sub, pair.reader->MakeSubscriber<transport::SampleBatch>());
  if (!WaitMatched(*pub, *sub)) return Status::Error("sample batches: the buses never matched");
  return Stream(o, c, "sample_batches", kSampleWindow, *pub, *sub, MakeSampleBatch());
}

}  // namespace dfc::deploy::bench_dds
