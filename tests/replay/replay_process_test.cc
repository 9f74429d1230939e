// ReplayProcess over an InProcessBus: ingest (validation, per-actor sequence numbers, restarts),
// the credit protocol, the online rate limiter holding samples to inserts (and never blocking
// inserts), status, and snapshot / restore with sampling resuming at once.
#include "replay/replay_process.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <string>
#include <thread>

#include "common/columns.h"
#include "common/transport/in_process.h"
#include "replay/snapshot.h"
#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

using transport::TransitionBatch;

TransitionBatch Batch(std::uint32_t actor, std::uint32_t incarnation, std::uint64_t seq, int rows) {
  TransitionBatch b;
  b.actor_id = actor;
  b.incarnation = incarnation;
  b.seq = seq;
  b.obs_dim = 2;
  b.action_dim = 1;
  for (int r = 0; r < rows; ++r) {
    const float obs[2] = {float(actor), float(seq)}, act[1] = {0.5f}, next[2] = {1, 1};
    b.Append({.observations = obs,
              .actions = act,
              .rewards = -1.0f,
              .next_observations = next,
              .masks = 1.0f});
  }
  transport::Seal(b);
  return b;
}

class ReplayProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.obs_dim = 2;
    options_.action_dim = 1;
    options_.capacity = 1000;
    options_.samples_per_insert = 4;  // batch 4: one learner step per inserted transition
    options_.min_size = 1;
    options_.error_buffer = 8;  // +-2 steps
    options_.status_every_s = 0;
    auto s = ReplayProcess::Make(options_, bus_);
    ASSERT_TRUE(s.ok()) << s.status().message();
    server_ = std::move(s).value();
    actor_ = std::move(bus_.TransitionPublisher()).value();
    requests_ = std::move(bus_.SampleRequestPublisher()).value();
    batches_ = std::move(bus_.SampleBatchSubscriber()).value();
    status_ = std::move(bus_.StatusSubscriber()).value();
  }
  void Poll(int rounds = 3) {
    for (int i = 0; i < rounds; ++i) ASSERT_TRUE(server_->Poll(std::chrono::milliseconds(1)).ok());
  }
  int Received() {
    std::vector<transport::SampleBatch> got;
    batches_->Take(got, 1000);
    for (const auto& b : got) EXPECT_TRUE(transport::Validate(b, 2, 1, b.rows).ok());
    return static_cast<int>(got.size());
  }
  void Request(int credits, bool online) {
    ASSERT_TRUE(requests_
                    ->Write({.learner_id = 0,
                             .request_seq = ++request_seq_,
                             .credits = credits,
                             .batch_size = 4,
                             .online = online})
                    .ok());
  }
  double Metric(const std::string& name) {
    std::vector<transport::ProcessStatus> got;
    status_->Take(got, 1000);
    if (!got.empty()) last_status_ = got.back();
    for (const auto& [k, v] : last_status_.metrics) {
      if (k == name) return v;
    }
    ADD_FAILURE() << "no metric " << name;
    return NAN;
  }

  transport::InProcessBus bus_;
  ReplayProcessOptions options_;
  std::unique_ptr<ReplayProcess> server_;
  std::unique_ptr<transport::Publisher<TransitionBatch>> actor_;
  std::unique_ptr<transport::Publisher<transport::SampleRequest>> requests_;
  std::unique_ptr<transport::Subscriber<transport::SampleBatch>> batches_;
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> status_;
  transport::ProcessStatus last_status_;
  std::uint64_t request_seq_ = 0;
};

// Every column of every row of an actor's batch lands in its table row, whatever the column
// (the loop is over common/columns.h's list): value k of column c in row r is 100 c + 10 r + k,
// masks and terminals r % 2.
TEST_F(ReplayProcessTest, EveryColumnOfEveryRowReachesTheTable) {
  constexpr int kRows = 5;
  const ColumnDims dims{.obs = 2, .action = 1};
  TransitionBatch b;
  b.actor_id = 3;
  b.obs_dim = 2;
  b.action_dim = 1;
  b.rows = kRows;
  auto value = [](const char* name, int c, int r, std::size_t k) {
    const std::string n = name;
    if (n == "masks" || n == "terminals") return static_cast<float>(r % 2);
    return 100.0f * c + 10.0f * r + static_cast<float>(k);
  };
#define DFC_FILL(name, width)                                      \
  for (int r = 0; r < kRows; ++r) {                                \
    for (std::size_t k = 0; k < dims.width; ++k) {                 \
      b.name.push_back(value(#name, Index(ColumnId::name), r, k)); \
    }                                                              \
  }
  DFC_TRANSITION_COLUMNS(DFC_FILL)
#undef DFC_FILL
  transport::Seal(b);
  ASSERT_TRUE(actor_->Write(b).ok());
  Poll();
  const ReplayTable& table = server_->table();
  ASSERT_EQ(table.size(), kRows);
#define DFC_EXPECT_COLUMN(name, width)                                             \
  for (int r = 0; r < kRows; ++r) {                                                \
    for (std::size_t k = 0; k < dims.width; ++k) {                                 \
      EXPECT_EQ(table.UnsafeColumnData(Index(ColumnId::name))[r * dims.width + k], \
                value(#name, Index(ColumnId::name), r, k))                         \
          << #name << " row " << r;                                                \
    }                                                                              \
  }
  DFC_TRANSITION_COLUMNS(DFC_EXPECT_COLUMN)
#undef DFC_EXPECT_COLUMN
}

TEST_F(ReplayProcessTest, CountsDuplicatesGapsRestartsAndRejects) {
  for (std::uint64_t seq : {0, 1, 1, 2, 5}) ASSERT_TRUE(actor_->Write(Batch(1, 0, seq, 3)).ok());
  Poll();
  EXPECT_EQ(server_->counters().duplicates, 1);
  EXPECT_EQ(server_->counters().gaps, 2);  // 3 and 4 never came
  EXPECT_EQ(server_->table().size(), 4 * 3);
  // The launcher restarted actor 1: its new incarnation starts at seq 0 again.
  ASSERT_TRUE(actor_->Write(Batch(1, 1, 0, 3)).ok());
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 6, 3)).ok());  // the old process, late: refused
  Poll();
  EXPECT_EQ(server_->counters().restarts, 1);
  EXPECT_EQ(server_->counters().rejected, 1);
  EXPECT_EQ(server_->table().size(), 5 * 3);
  // Malformed: wrong dims, corrupted after sealing, NaN.
  TransitionBatch dims = Batch(2, 0, 0, 2);
  dims.obs_dim = 3;
  TransitionBatch corrupt = Batch(2, 0, 0, 2);
  corrupt.rewards[1] = 5.0f;
  TransitionBatch nan = Batch(2, 0, 0, 2);
  nan.next_observations[0] = std::nanf("");
  transport::Seal(nan);
  for (const auto* b : {&dims, &corrupt, &nan}) ASSERT_TRUE(actor_->Write(*b).ok());
  Poll();
  EXPECT_EQ(server_->counters().rejected, 4);
  EXPECT_EQ(server_->table().size(), 5 * 3);
  EXPECT_NE(server_->counters().last_error.find("not finite"), std::string::npos);
  EXPECT_EQ(Metric("rejected"), 4);
  EXPECT_EQ(Metric("duplicates"), 1);
  EXPECT_EQ(last_status_.role, "replay");
  EXPECT_EQ(last_status_.steps, 5 * 3);
}

TEST_F(ReplayProcessTest, ServesExactlyTheCreditsOfflineWithoutALimit) {
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 0, 10)).ok());
  Poll();
  Request(3, /*online=*/false);
  Poll();
  EXPECT_EQ(Received(), 3);
  Poll();
  EXPECT_EQ(Received(), 0);  // no credits left
  Request(8, false);
  Poll();
  EXPECT_EQ(Received(), 8);  // offline: no inserts needed
  Request(20, false);        // more than the topic keeps in flight: capped at 8
  Poll();
  EXPECT_EQ(Received(), 8);
  EXPECT_EQ(server_->limiter().state().samples, 0);
}

TEST_F(ReplayProcessTest, OnlineTheLimiterHoldsSamplesToInsertsAndSaysSoInItsStatus) {
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 0, 10)).ok());  // offline-phase data
  Poll();
  // The learner keeps 8 credits outstanding, as its prefetch does.
  int requested = 0, served = 0;
  auto top_up = [&](bool online) {
    Request(8 - (requested - served), online);
    requested += 8 - (requested - served);
  };
  top_up(/*online=*/true);
  Poll();
  served += Received();
  // Online samples wait for the first online transition (min_size 1 of online inserts).
  EXPECT_EQ(served, 0);
  EXPECT_TRUE(server_->online());
  EXPECT_EQ(Metric("can_insert"), 1.0);
  // Then each inserted transition allows one more batch of 4 (SPI 4), plus the error buffer's
  // slack: min_diff = 1 * 4 - 8 = -4 lets the cursor go one batch below zero.
  std::uint64_t seq = 1;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(actor_->Write(Batch(1, 0, seq++, 1)).ok());
    Poll();
    served += Received();
    top_up(true);
  }
  EXPECT_EQ(served, 11);
  EXPECT_EQ(server_->limiter().state().inserts, 10);
  EXPECT_EQ(server_->limiter().state().samples, 11 * 4);
  // An actor running ahead: inserts beyond max_diff (4 + 8) are stored anyway and counted, and
  // the status tells actors to pause.
  const std::int64_t before = server_->table().size();
  ASSERT_TRUE(actor_->Write(Batch(1, 0, seq++, 60)).ok());
  Poll();
  served += Received();
  EXPECT_EQ(server_->table().size(), before + 60);
  EXPECT_EQ(server_->counters().over_limit, 60);
  EXPECT_EQ(Metric("can_insert"), 0.0);
  // The learner catches up: 60 more batches bring the cursor back into range.
  for (int i = 0; i < 20; ++i) {
    top_up(true);
    Poll();
    served += Received();
  }
  EXPECT_EQ(served, 11 + 60);
  EXPECT_EQ(Metric("can_insert"), 1.0);
}

// The limiter's call statistics in the status: a credit the limiter refuses is a sample call held
// back until it is served; can_insert = 0 holds inserts back until the next admitted insert.
TEST_F(ReplayProcessTest, TheStatusCountsTheCallsTheLimiterHeldBackAndForHowLong) {
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 0, 10)).ok());  // offline-phase data
  Poll();
  Request(8, /*online=*/true);
  Poll();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  Poll();
  EXPECT_EQ(Received(), 0);  // online samples wait for the first online transition
  EXPECT_EQ(Metric("limiter_sample_pending"), 1.0);
  EXPECT_GE(Metric("limiter_sample_blocked_s"), 0.020);  // the open wait counts
  EXPECT_EQ(Metric("limiter_sample_limited"), 0.0);
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 1, 1)).ok());
  Poll();
  const int served = Received();
  ASSERT_GE(served, 1);
  // The held credit went through (limited once); the others may wait again for inserts.
  EXPECT_GE(Metric("limiter_sample_limited"), 1.0);
  EXPECT_EQ(Metric("limiter_sample_calls"), served);
  EXPECT_GE(Metric("limiter_sample_blocked_s"), 0.020);
  EXPECT_EQ(Metric("limiter_insert_pending"), 0.0);
  // An actor running ahead: the status says can_insert = 0, and inserts are held from then on,
  // the over-limit one in flight included.
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 2, 60)).ok());
  Poll();
  EXPECT_EQ(Metric("can_insert"), 0.0);
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 3, 1)).ok());  // over the limit too: still held
  Poll();
  EXPECT_EQ(Metric("limiter_insert_pending"), 1.0);
  EXPECT_EQ(Metric("limiter_insert_limited"), 0.0);
  EXPECT_EQ(Metric("limiter_insert_calls"), 3.0);
  for (int i = 0; i < 20; ++i) {  // the learner catches up
    Request(8, true);
    Poll();
    Received();
  }
  ASSERT_EQ(Metric("can_insert"), 1.0);
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 4, 1)).ok());  // admitted: the wait ends
  Poll();
  EXPECT_EQ(Metric("limiter_insert_pending"), 0.0);
  EXPECT_EQ(Metric("limiter_insert_limited"), 1.0);
  EXPECT_EQ(Metric("limiter_insert_calls"), 4.0);
  EXPECT_GT(Metric("limiter_insert_blocked_s"), 0.0);
}

TEST_F(ReplayProcessTest, SnapshotRestoreKeepsEveryRowAndSamplingResumes) {
  testing::ScopedTempDir dir;
  options_.snapshot_path = dir.path() + "/replay.dfcsnap";
  auto s = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(s.ok());
  std::unique_ptr<ReplayProcess> first = std::move(s).value();
  server_.reset();  // one server on this bus
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 0, 7)).ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(first->Poll(std::chrono::milliseconds(1)).ok());
  Request(2, true);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(first->Poll(std::chrono::milliseconds(1)).ok());
  Received();
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 1, 5)).ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(first->Poll(std::chrono::milliseconds(1)).ok());
  ASSERT_TRUE(first->Snapshot().ok());
  const std::int64_t rows = first->table().size();
  first.reset();  // the replay dies

  auto restarted = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(restarted.ok());
  auto restored = (*restarted)->Restore();
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_TRUE(*restored);
  EXPECT_EQ((*restarted)->table().size(), rows);
  EXPECT_TRUE((*restarted)->online());
  // Sampling resumes without new inserts (the limiter was recentred, not left blocking).
  Request(2, true);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*restarted)->Poll(std::chrono::milliseconds(1)).ok());
  EXPECT_GE(Received(), 1);
}

// The sequence state is in the snapshot: after Snapshot + Restore into a new process, what it
// held is still a duplicate and what was missing is still accepted.
TEST_F(ReplayProcessTest, AGapFilledLaterIsAcceptedAndTheSetSurvivesASnapshot) {
  testing::ScopedTempDir dir;
  options_.snapshot_path = dir.path() + "/replay.dfcsnap";
  server_.reset();  // one server on this bus
  auto s = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(s.ok());
  std::unique_ptr<ReplayProcess> first = std::move(s).value();
  // 1, 2 and 5 missing; the re-sent 2 fills its gap (older after newer), and only once.
  for (std::uint64_t seq : {0, 3, 4, 6, 2, 2}) ASSERT_TRUE(actor_->Write(Batch(1, 0, seq, 1)).ok());
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(first->Poll(std::chrono::milliseconds(1)).ok());
  EXPECT_EQ(first->table().size(), 5);
  EXPECT_EQ(first->counters().duplicates, 1);
  EXPECT_EQ(first->counters().gaps, 2);  // 1 and 5 still missing
  EXPECT_EQ(first->counters().gaps_filled, 1);
  ASSERT_TRUE(first->Snapshot().ok());
  first.reset();

  auto restarted = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(restarted.ok());
  ASSERT_TRUE((*restarted)->Restore().ok());
  ReplayProcess& r = **restarted;
  for (std::uint64_t seq : {0, 2, 3, 6, 1, 5, 7}) {
    ASSERT_TRUE(actor_->Write(Batch(1, 0, seq, 1)).ok());
  }
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(r.Poll(std::chrono::milliseconds(1)).ok());
  EXPECT_EQ(r.counters().duplicates, 4);   // 0, 2, 3, 6
  EXPECT_EQ(r.counters().gaps_filled, 2);  // 1, 5
  EXPECT_EQ(r.table().size(), 5 + 3);
  EXPECT_EQ(r.streams().missing(), 0u);
}

// A snapshot written before the sequence state was saved still loads: no streams, as before.
TEST_F(ReplayProcessTest, ASnapshotWithoutSequenceStateStillRestores) {
  testing::ScopedTempDir dir;
  options_.snapshot_path = dir.path() + "/replay.dfcsnap";
  ReplayTable table({.obs_dim = 2, .action_dim = 1, .capacity = 1000});
  const float obs[2] = {1, 2}, act[1] = {0.5f}, next[2] = {3, 4};
  for (int i = 0; i < 4; ++i) {
    table.Append({.observations = obs,
                  .actions = act,
                  .rewards = 1.0f,
                  .next_observations = next,
                  .masks = 1.0f});
  }
  ASSERT_TRUE(WriteTableSnapshot(table, options_.snapshot_path, nullptr, "online").ok());
  server_.reset();
  auto restarted = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(restarted.ok());
  auto restored = (*restarted)->Restore();
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_TRUE(*restored);
  EXPECT_EQ((*restarted)->table().size(), 4);
  EXPECT_TRUE((*restarted)->streams().streams().empty());
}

// Without the log, acks say so (durable = false) and carry the contiguous ingested watermark;
// ingested_seq is the highest seq ingested. The status has no per-actor entries any more.
TEST_F(ReplayProcessTest, WithoutTheLogTheAckCarriesTheIngestedWatermark) {
  auto acks = std::move(bus_.ReplayAckSubscriber()).value();
  for (std::uint64_t seq : {0, 1, 3}) ASSERT_TRUE(actor_->Write(Batch(1, 0, seq, 1)).ok());
  Poll();
  std::vector<transport::ReplayAck> got;
  acks->Take(got, 16);
  ASSERT_FALSE(got.empty());
  const transport::ReplayAck& ack = got.back();
  EXPECT_FALSE(ack.durable);
  EXPECT_NE(ack.epoch, 0u);
  EXPECT_EQ(ack.epoch, server_->epoch());
  ASSERT_EQ(ack.entries.size(), 1u);
  EXPECT_EQ(ack.entries[0].actor_id, 1u);
  EXPECT_EQ(ack.entries[0].durable_seq, 1);  // 2 is missing
  EXPECT_EQ(ack.entries[0].ingested_seq, 3);
  Metric("size");
  for (const auto& [k, v] : last_status_.metrics) EXPECT_NE(k.rfind("seq/", 0), 0u) << k;
  EXPECT_EQ(Metric("wal"), 0.0);
}

}  // namespace
}  // namespace dfc::replay

namespace dfc::replay {
namespace {

// Run: the role's loop, and what it leaves when stopped — its rows in a final snapshot, a
// "stopped" status, the counters in Summary().
TEST_F(ReplayProcessTest, RunServesUntilStoppedThenSnapshotsAndSaysStopped) {
  testing::ScopedTempDir dir;
  options_.snapshot_path = dir.path() + "/replay.dfcsnap";
  options_.print_summary = false;
  server_.reset();
  auto s = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(s.ok());
  std::unique_ptr<ReplayProcess> server = std::move(s).value();
  ASSERT_TRUE(actor_->Write(Batch(1, 0, 0, 6)).ok());
  std::atomic<bool> stop{false};
  std::thread runner([&] { EXPECT_TRUE(server->Run(stop).ok()); });
  for (int i = 0; i < 500 && server->counters().transitions_inserted < 6; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  stop = true;
  runner.join();
  EXPECT_EQ(server->counters().transitions_inserted, 6);
  EXPECT_TRUE(std::filesystem::exists(options_.snapshot_path));
  EXPECT_NE(server->Summary().find("transitions_inserted 6"), std::string::npos)
      << server->Summary();
  std::vector<transport::ProcessStatus> got;
  status_->Take(got, 1000);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().state, "stopped");
  server.reset();  // one server on this bus
  auto restarted = ReplayProcess::Make(options_, bus_);
  ASSERT_TRUE(restarted.ok());
  auto restored = (*restarted)->Restore();
  ASSERT_TRUE(restored.ok() && *restored);
  EXPECT_EQ((*restarted)->table().size(), 6);
}

}  // namespace
}  // namespace dfc::replay
