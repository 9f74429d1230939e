// The replay's acknowledgement over real Cyclone DDS on loopback (docs/architecture.md, "Nothing
// lost on kill -9"): a replay with its write-ahead log acks what is fsynced, a subscriber that
// joins late still gets the newest ack (transient-local), and a replay destroyed without a
// snapshot and started again on the same files acks the same durable seqs under a new epoch.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <string>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "replay/replay_process.h"
#include "tests/common/transport/bus_testing.h"
#include "tests/support/temp_dir.h"

namespace dfc {
namespace {

using transport::testing::MakeTransitions;
using transport::testing::WaitUntil;

std::string UniqueTag() {
  static std::atomic<int> counter{0};
  return "dfc-ack-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

std::unique_ptr<dds::DdsBus> MakeBus(const std::string& tag) {
  auto bus = dds::DdsBus::Create({.domain_id = 60 + static_cast<int>(getpid() % 100),
                                  .config_xml_or_uri = dds::LocalConfigXml(tag, 16),
                                  .tag = tag});
  EXPECT_TRUE(bus.ok()) << bus.status().message();
  return std::move(bus).value();
}

// The newest ack's durable seq for actor 1 incarnation 3 (MakeTransitions' stream) (-2: no ack or
// no entry yet).
std::int64_t DurableSeq(const transport::ReplayAck& ack) {
  for (const auto& e : ack.entries) {
    if (e.actor_id == 1 && e.incarnation == 3) return e.durable_seq;
  }
  return -2;
}

TEST(ReplayAckDdsTest, AcksAreDurableSeqsAndARestartedReplayAcksThemUnderANewEpoch) {
  testing::ScopedTempDir dir;
  const std::string tag = UniqueTag();
  auto actor_bus = MakeBus(tag);
  replay::ReplayProcessOptions o;
  o.obs_dim = 2;
  o.action_dim = 2;
  o.capacity = 1000;
  o.wal.dir = dir.path() + "/replay.wal";
  o.wal.sync_every_ms = 2;
  auto pub = actor_bus->TransitionPublisher();
  ASSERT_TRUE(pub.ok());

  std::uint64_t first_epoch = 0;
  {
    auto replay_bus = MakeBus(tag);
    auto replay = replay::ReplayProcess::Make(o, *replay_bus);
    ASSERT_TRUE(replay.ok()) << replay.status().message();
    ASSERT_TRUE((*replay)->Restore().ok());
    ASSERT_TRUE(WaitUntil([&] {
      (void)(*replay)->Poll(std::chrono::milliseconds(5));
      return (*pub)->matched() >= 1;
    }));
    for (std::uint64_t seq = 0; seq < 4; ++seq) {
      ASSERT_TRUE((*pub)->Write(MakeTransitions(1, seq, 3)).ok());
    }
    ASSERT_TRUE(WaitUntil([&] {
      (void)(*replay)->Poll(std::chrono::milliseconds(5));
      return (*replay)->table().size() == 12;
    }));
    // A subscriber created now (an actor that joins late) still gets the newest ack.
    auto acks = actor_bus->ReplayAckSubscriber();
    ASSERT_TRUE(acks.ok());
    transport::ReplayAck last;
    ASSERT_TRUE(WaitUntil([&] {
      (void)(*replay)->Poll(std::chrono::milliseconds(5));
      std::vector<transport::ReplayAck> got;
      (*acks)->Take(got, 16);
      if (!got.empty()) last = got.back();
      return DurableSeq(last) == 3;
    })) << "durable_seq "
        << DurableSeq(last);
    EXPECT_TRUE(last.durable);
    EXPECT_EQ(last.epoch, (*replay)->epoch());
    first_epoch = last.epoch;
  }  // the replay dies without a snapshot

  auto replay_bus = MakeBus(tag);
  auto replay = replay::ReplayProcess::Make(o, *replay_bus);
  ASSERT_TRUE(replay.ok()) << replay.status().message();
  auto restored = (*replay)->Restore();
  ASSERT_TRUE(restored.ok()) << restored.status().message();
  EXPECT_TRUE(*restored);
  EXPECT_EQ((*replay)->table().size(), 12);
  auto acks = actor_bus->ReplayAckSubscriber();
  ASSERT_TRUE(acks.ok());
  transport::ReplayAck last;
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*replay)->Poll(std::chrono::milliseconds(5));
    std::vector<transport::ReplayAck> got;
    (*acks)->Take(got, 16);
    if (!got.empty()) last = got.back();
    return last.epoch != 0 && last.epoch != first_epoch && DurableSeq(last) == 3;
  })) << "epoch "
      << last.epoch << " durable_seq " << DurableSeq(last);
}

}  // namespace
}  // namespace dfc
