// ReplayProcess with its write-ahead log (docs/architecture.md, "Nothing lost on kill -9"), over
// an InProcessBus and the real log files: a replay destroyed without a final snapshot (as a
// kill -9 leaves it) restores the same rows and sequence state from the log; a snapshot drops the
// segments it covers; acks never run ahead of the fsync; a damaged log is reported and the rest
// kept; a batch the log refuses is not ingested.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "common/transport/in_process.h"
#include "replay/replay_process.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

namespace fs = std::filesystem;
using transport::TransitionBatch;

// Rows whose every value depends on (actor, seq, row), so that bit-equal tables mean the same rows
// in the same order.
TransitionBatch Batch(std::uint32_t actor, std::uint32_t incarnation, std::uint64_t seq, int rows) {
  TransitionBatch b;
  b.actor_id = actor;
  b.incarnation = incarnation;
  b.seq = seq;
  b.obs_dim = 2;
  b.action_dim = 1;
  for (int r = 0; r < rows; ++r) {
    const float base = 1000.0f * actor + 10.0f * seq + r;
    const float obs[2] = {base, base + 0.25f}, act[1] = {0.5f / (1 + r)},
                next[2] = {base + 0.5f, -base};
    b.Append({.observations = obs,
              .actions = act,
              .rewards = -base,
              .next_observations = next,
              .masks = static_cast<float>(r % 2)});
  }
  transport::Seal(b);
  return b;
}

std::vector<std::vector<float>> Columns(const ReplayTable& t) {
  std::vector<std::vector<float>> out;
  for (int c = 0; c < ReplayTable::kNumColumns; ++c) {
    const float* d = t.UnsafeColumnData(c);
    out.emplace_back(d, d + t.size() * t.ColumnWidth(c));
  }
  return out;
}

bool BitEqual(const std::vector<std::vector<float>>& a, const std::vector<std::vector<float>>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t c = 0; c < a.size(); ++c) {
    if (a[c].size() != b[c].size() ||
        std::memcmp(a[c].data(), b[c].data(), a[c].size() * sizeof(float)) != 0) {
      return false;
    }
  }
  return true;
}

std::vector<fs::path> Segments(const std::string& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".seg") out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

class ReplayWalTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.obs_dim = 2;
    options_.action_dim = 1;
    options_.capacity = 1000;
    options_.samples_per_insert = 4;
    options_.error_buffer = 8;
    options_.status_every_s = 0;
    options_.print_summary = false;
    options_.snapshot_path = dir_.path() + "/replay.dfcsnap";
    options_.wal.dir = dir_.path() + "/replay.wal";
    options_.wal.sync_every_ms = 1;
    options_.wal.sync_every_records = 1;
    actor_ = std::move(bus_.TransitionPublisher()).value();
    acks_ = std::move(bus_.ReplayAckSubscriber()).value();
    status_ = std::move(bus_.StatusSubscriber()).value();
  }
  // A replay on the same files, restored (snapshot, then log), as the launcher restarts it.
  std::unique_ptr<ReplayProcess> Start() {
    auto s = ReplayProcess::Make(options_, bus_);
    EXPECT_TRUE(s.ok()) << s.status().message();
    if (!s.ok()) return nullptr;
    auto restored = (*s)->Restore();
    EXPECT_TRUE(restored.ok()) << restored.status().message();
    return std::move(s).value();
  }
  void Send(const TransitionBatch& b) { ASSERT_TRUE(actor_->Write(b).ok()); }
  void Poll(ReplayProcess& r, int rounds = 3) {
    for (int i = 0; i < rounds; ++i) {
      const auto polled = r.Poll(std::chrono::milliseconds(1));
      ASSERT_TRUE(polled.ok()) << polled.status().message();
    }
  }
  // The newest ack's entry for (actor, incarnation); polls `r` until `until` holds (2 s at most).
  transport::AckEntry AckFor(
      ReplayProcess& r, std::uint32_t actor, std::uint32_t inc,
      const std::function<bool(const transport::AckEntry&)>& until =
          [](const transport::AckEntry&) { return true; }) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    transport::AckEntry found;
    while (true) {
      Poll(r, 1);
      std::vector<transport::ReplayAck> got;
      acks_->Take(got, 16);
      if (!got.empty()) last_ack_ = got.back();
      for (const auto& e : last_ack_.entries) {
        if (e.actor_id == actor && e.incarnation == inc) found = e;
      }
      if (until(found) || std::chrono::steady_clock::now() > deadline) return found;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

  testing::ScopedTempDir dir_;
  transport::InProcessBus bus_;
  ReplayProcessOptions options_;
  std::unique_ptr<transport::Publisher<TransitionBatch>> actor_;
  std::unique_ptr<transport::Subscriber<transport::ReplayAck>> acks_;
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> status_;
  transport::ReplayAck last_ack_;
};

TEST_F(ReplayWalTest, KilledWithoutASnapshotTheLogRestoresTheSameRowsAndStreams) {
  auto first = Start();
  ASSERT_NE(first, nullptr);
  // Actor 1 skips seq 4 (in flight when the replay dies), actor 2 repeats one.
  for (std::uint64_t seq : {0, 1, 2, 5, 3}) Send(Batch(1, 0, seq, 3));
  for (std::uint64_t seq : {0, 1, 1, 2}) Send(Batch(2, 0, seq, 2));
  Poll(*first);
  ASSERT_EQ(first->table().size(), 5 * 3 + 3 * 2);
  ASSERT_EQ(first->counters().duplicates, 1);
  const auto columns = Columns(first->table());
  const auto streams = first->streams().streams();
  first.reset();  // no final snapshot: what a kill -9 leaves on disk
  ASSERT_FALSE(fs::exists(options_.snapshot_path));

  auto second = Start();
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->counters().wal_recovered, 8);
  EXPECT_EQ(second->counters().wal_torn, 0);
  ASSERT_EQ(second->table().size(), 5 * 3 + 3 * 2);
  EXPECT_TRUE(BitEqual(Columns(second->table()), columns));
  ASSERT_EQ(second->streams().streams().size(), streams.size());
  for (const auto& [key, s] : streams) {
    const auto& back = second->streams().streams().at(key);
    EXPECT_EQ(back.next_seq, s.next_seq) << key.actor_id;
    EXPECT_EQ(back.missing, s.missing) << key.actor_id;
    EXPECT_EQ(back.rows, s.rows) << key.actor_id;
  }
  // The restarted replay still refuses what it holds and takes the missing batch when re-sent.
  Send(Batch(1, 0, 3, 3));
  Send(Batch(1, 0, 4, 3));
  Send(Batch(2, 0, 2, 2));
  Poll(*second);
  EXPECT_EQ(second->counters().duplicates, 2);
  EXPECT_EQ(second->counters().gaps_filled, 2);  // 3 while replaying the log, then 4
  EXPECT_EQ(second->table().size(), 6 * 3 + 3 * 2);
}

TEST_F(ReplayWalTest, AfterASnapshotOnlyTheLogPastItIsReplayedAndItsSegmentsAreGone) {
  auto first = Start();
  ASSERT_NE(first, nullptr);
  for (std::uint64_t seq = 0; seq < 3; ++seq) Send(Batch(1, 0, seq, 4));
  Poll(*first);
  ASSERT_EQ(first->table().size(), 12);
  const auto before = Segments(options_.wal.dir);
  ASSERT_FALSE(before.empty());
  ASSERT_TRUE(first->Snapshot().ok());
  // The segments holding LSNs 1..3 are covered by the snapshot: deleted.
  for (const fs::path& p : Segments(options_.wal.dir)) {
    EXPECT_TRUE(std::find(before.begin(), before.end(), p) == before.end()) << p;
  }
  for (std::uint64_t seq = 3; seq < 5; ++seq) Send(Batch(1, 0, seq, 4));
  Poll(*first);
  const auto columns = Columns(first->table());
  first.reset();  // killed after the snapshot

  auto second = Start();
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->counters().wal_recovered, 2);  // only what came after the snapshot
  EXPECT_EQ(second->table().size(), 20);
  EXPECT_TRUE(BitEqual(Columns(second->table()), columns));
  EXPECT_EQ(second->streams().streams().at({1, 0}).next_seq, 5u);
  EXPECT_EQ(second->counters().duplicates, 0);  // nothing ingested twice
}

TEST_F(ReplayWalTest, DurableSeqNeverRunsAheadOfTheFsyncAndEachIncarnationHasItsEpoch) {
  options_.wal.sync_every_ms = 1e7;         // no deadline rule in this test's lifetime
  options_.wal.sync_every_records = 1'000;  // nor a count rule, for the first process
  auto first = Start();
  ASSERT_NE(first, nullptr);
  EXPECT_NE(first->epoch(), 0u);
  for (std::uint64_t seq = 0; seq < 5; ++seq) Send(Batch(1, 0, seq, 2));
  const transport::AckEntry ingested =
      AckFor(*first, 1, 0, [](const auto& e) { return e.ingested_seq == 4; });
  EXPECT_EQ(ingested.ingested_seq, 4);
  EXPECT_EQ(ingested.durable_seq, -1);  // logged, not fsynced
  EXPECT_TRUE(last_ack_.durable);
  EXPECT_EQ(last_ack_.epoch, first->epoch());
  for (int i = 0; i < 20; ++i) Poll(*first, 1);
  EXPECT_EQ(AckFor(*first, 1, 0).durable_seq, -1);
  ASSERT_TRUE(first->Snapshot().ok());  // a snapshot makes everything it holds durable
  EXPECT_EQ(AckFor(*first, 1, 0).durable_seq, 4);
  const std::uint64_t first_epoch = first->epoch();
  first.reset();

  options_.wal.sync_every_records = 3;  // now a group of three batches is synced
  auto second = Start();
  ASSERT_NE(second, nullptr);
  EXPECT_NE(second->epoch(), first_epoch);
  EXPECT_NE(second->epoch(), 0u);
  Send(Batch(1, 0, 5, 2));
  Send(Batch(1, 0, 6, 2));
  const transport::AckEntry two =
      AckFor(*second, 1, 0, [](const auto& e) { return e.ingested_seq == 6; });
  EXPECT_EQ(last_ack_.epoch, second->epoch());
  EXPECT_EQ(two.durable_seq, 4);  // 5 and 6 wait for their group
  Send(Batch(1, 0, 7, 2));
  EXPECT_EQ(AckFor(*second, 1, 0, [](const auto& e) { return e.durable_seq == 7; }).durable_seq, 7);
}

// Record `i` of a segment of equal-sized records starts at i * size / n.
TEST_F(ReplayWalTest, ATornTailAndACorruptRecordAreReportedAndEveryOtherBatchKept) {
  auto first = Start();
  ASSERT_NE(first, nullptr);
  constexpr int kBatches = 6;
  for (std::uint64_t seq = 0; seq < kBatches; ++seq) Send(Batch(1, 0, seq, 3));
  Poll(*first);
  ASSERT_EQ(first->table().size(), kBatches * 3);
  first.reset();
  const auto segments = Segments(options_.wal.dir);
  ASSERT_EQ(segments.size(), 1u);
  const std::uintmax_t size = fs::file_size(segments[0]);
  ASSERT_EQ(size % kBatches, 0u) << "records of equal batches have equal sizes";
  const std::uintmax_t record = size / kBatches;
  {  // a flipped payload byte in record 2, and the last record cut short by the kill
    std::fstream f(segments[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(2 * record + 50));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x40);
    f.seekp(static_cast<std::streamoff>(2 * record + 50));
    f.write(&c, 1);
  }
  fs::resize_file(segments[0], size - 7);

  ::testing::internal::CaptureStderr();
  auto second = Start();
  const std::string report = ::testing::internal::GetCapturedStderr();
  ASSERT_NE(second, nullptr);
  EXPECT_EQ(second->counters().wal_recovered, kBatches - 2);
  EXPECT_EQ(second->counters().wal_torn, 1);
  EXPECT_GE(second->counters().wal_corrupt_bytes, static_cast<std::int64_t>(record) - 1);
  EXPECT_NE(report.find("recovered 4 batches"), std::string::npos) << report;
  EXPECT_NE(report.find("torn tail dropped at " + std::to_string(5 * record)), std::string::npos)
      << report;
  EXPECT_NE(report.find("skipped "), std::string::npos) << report;
  EXPECT_NE(report.find(segments[0].filename().string() + ":" + std::to_string(2 * record)),
            std::string::npos)
      << report;
  EXPECT_NE(second->counters().last_error.find("torn tail"), std::string::npos);
  EXPECT_EQ(second->table().size(), (kBatches - 2) * 3);
  // The lost batches are missing (seq 2) or not yet seen (seq 5): the actor's re-sends are taken.
  const auto& stream = second->streams().streams().at({1, 0});
  EXPECT_EQ(stream.next_seq, 5u);
  EXPECT_EQ(stream.missing_count, 1u);
  Send(Batch(1, 0, 2, 3));
  Send(Batch(1, 0, 5, 3));
  Poll(*second);
  EXPECT_EQ(second->table().size(), kBatches * 3);
  EXPECT_EQ(second->counters().duplicates, 0);
  // And the status says what recovery found.
  std::vector<transport::ProcessStatus> got;
  status_->Take(got, 1000);
  ASSERT_FALSE(got.empty());
  auto metric = [&](const std::string& name) {
    for (const auto& [k, v] : got.back().metrics) {
      if (k == name) return v;
    }
    return -1.0;
  };
  EXPECT_EQ(metric("wal_recovered"), kBatches - 2);
  EXPECT_EQ(metric("wal_torn"), 1);
  EXPECT_GT(metric("wal_bytes"), 0);
}

// A batch whose log append fails never reaches the table (a restarted replay would not have
// it), is counted, and is taken when its actor re-sends it. The append fails because the
// process may not grow files past RLIMIT_FSIZE (SIGXFSZ ignored: write returns EFBIG).
TEST_F(ReplayWalTest, ABatchTheLogRefusesIsNotIngestedAndIsTakenWhenResent) {
  auto replay = Start();
  ASSERT_NE(replay, nullptr);
  Send(Batch(1, 0, 0, 3));
  Poll(*replay);
  ASSERT_EQ(replay->table().size(), 3);
  const auto segments = Segments(options_.wal.dir);
  ASSERT_FALSE(segments.empty());
  std::uintmax_t logged = 0;
  for (const auto& p : segments) logged = std::max(logged, fs::file_size(p));
  rlimit old{};
  ASSERT_EQ(getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = signal(SIGXFSZ, SIG_IGN);
  rlimit tight = old;
  tight.rlim_cur = logged + 16;  // room for less than one more record
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &tight), 0);
  Send(Batch(1, 0, 1, 3));
  Poll(*replay);
  ASSERT_EQ(setrlimit(RLIMIT_FSIZE, &old), 0);
  signal(SIGXFSZ, old_handler);
  EXPECT_EQ(replay->counters().wal_failed, 1);
  EXPECT_EQ(replay->table().size(), 3);  // not sampleable: the log does not have it
  EXPECT_NE(replay->counters().last_error.find("write-ahead log"), std::string::npos)
      << replay->counters().last_error;
  EXPECT_EQ(replay->streams().streams().at({1, 0}).next_seq, 1u);
  Send(Batch(1, 0, 1, 3));  // the actor re-sends what was never acknowledged
  Poll(*replay);
  EXPECT_EQ(replay->table().size(), 6);
  EXPECT_EQ(replay->counters().duplicates, 0);
}

}  // namespace
}  // namespace dfc::replay
