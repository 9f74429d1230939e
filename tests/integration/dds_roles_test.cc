// The roles over real Cyclone DDS on loopback (two participants in this process, a domain and tag
// of its own): malformed or mismatched messages — wrong dims, wrong layout, NaN, a wrong checksum
// — are rejected and counted by the replay and the actors, which keep running and keep what was
// valid; and an actor that joins late gets the newest weights from the transient-local topic.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <string>

#include "actor/actor_process.h"
#include "actor/one_step_policy.h"
#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "replay/replay_process.h"
#include "tests/common/transport/bus_testing.h"

namespace dfc {
namespace {

using transport::testing::MakeTransitions;
using transport::testing::WaitUntil;

std::string UniqueTag() {
  static std::atomic<int> counter{0};
  return "dfc-roles-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

std::unique_ptr<dds::DdsBus> MakeBus(const std::string& tag) {
  auto bus = dds::DdsBus::Create({.domain_id = 60 + static_cast<int>(getpid() % 100),
                                  .config_xml_or_uri = dds::LocalConfigXml(tag, 16),
                                  .tag = tag});
  EXPECT_TRUE(bus.ok()) << bus.status().message();
  return std::move(bus).value();
}

TEST(DdsRolesTest, ReplayRejectsMalformedTransitionsAndKeepsTheValidOnes) {
  const std::string tag = UniqueTag();
  auto server_bus = MakeBus(tag);
  auto peer_bus = MakeBus(tag);
  replay::ReplayProcessOptions o;
  o.obs_dim = 2;
  o.action_dim = 2;
  o.capacity = 1000;
  auto server = replay::ReplayProcess::Make(o, *server_bus);
  ASSERT_TRUE(server.ok()) << server.status().message();
  auto pub = peer_bus->TransitionPublisher();
  ASSERT_TRUE(pub.ok());
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*server)->Poll(std::chrono::milliseconds(5));
    return (*pub)->matched() >= 1;
  }));
  transport::TransitionBatch dims = MakeTransitions(1, 0, 4);
  dims.obs_dim = 3;  // another task's observations
  transport::TransitionBatch checksum = MakeTransitions(1, 1, 4);
  checksum.rewards[2] = 7.0f;  // changed after sealing
  transport::TransitionBatch nan = MakeTransitions(1, 2, 4);
  nan.actions[1] = std::nanf("");
  transport::Seal(nan);
  transport::TransitionBatch ragged = MakeTransitions(1, 3, 4);
  ragged.next_observations.resize(5);
  transport::Seal(ragged);
  for (const auto* b : {&dims, &checksum, &nan, &ragged}) ASSERT_TRUE((*pub)->Write(*b).ok());
  ASSERT_TRUE((*pub)->Write(MakeTransitions(1, 4, 4)).ok());
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*server)->Poll(std::chrono::milliseconds(5));
    return (*server)->counters().batches_received >= 5;
  }));
  EXPECT_EQ((*server)->counters().rejected, 4);
  EXPECT_EQ((*server)->table().size(), 4);  // only the valid batch's rows
  EXPECT_FALSE((*server)->counters().last_error.empty());
}

TEST(DdsRolesTest, ActorRefusesBadWeightsAndALateActorGetsTheNewest) {
  const std::string tag = UniqueTag();
  auto learner_bus = MakeBus(tag);
  auto weights = learner_bus->PolicyPublisher();
  ASSERT_TRUE(weights.ok());
  // Weights for another network layout and corrupt ones, then valid v7, all before any actor.
  const std::size_t count =
      actor::OneStepPolicy(2, 2, {.input_dim = 4, .hidden = {8, 8}, .output_dim = 2})
          .weight_count();
  transport::PolicyWeights good = transport::testing::MakeWeights(7, count);
  ASSERT_TRUE((*weights)->Write(good).ok());

  // A late joiner: created after v7 was written, it still receives it (transient-local).
  auto actor_bus = MakeBus(tag);
  actor::ActorProcessOptions ao;
  ao.env = "pointmaze-medium-navigate-singletask-task1-v0";
  ao.status_every_s = 0.05;
  auto actor = actor::ActorProcess::Make(ao, *actor_bus);
  ASSERT_TRUE(actor.ok()) << actor.status().message();
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*actor)->Poll(std::chrono::milliseconds(5));
    return (*actor)->policy_version() == 7;
  }));
  // It acts with the noise those weights carry (it was given none of its own).
  EXPECT_EQ((*actor)->exploration_noise(), 0.25);

  transport::PolicyWeights corrupt = transport::testing::MakeWeights(8, count);
  corrupt.weights[0] += 1.0f;
  ASSERT_TRUE((*weights)->Write(corrupt).ok());
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*actor)->Poll(std::chrono::milliseconds(5));
    return (*actor)->counters().weights_rejected >= 1;
  }));
  transport::PolicyWeights nan = transport::testing::MakeWeights(9, count);
  nan.weights[3] = std::nanf("");
  transport::Seal(nan);
  ASSERT_TRUE((*weights)->Write(nan).ok());
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*actor)->Poll(std::chrono::milliseconds(5));
    return (*actor)->counters().weights_rejected >= 2;
  }));
  transport::PolicyWeights dims = transport::testing::MakeWeights(10, count);
  dims.obs_dim = 29;  // an antmaze policy
  transport::Seal(dims);
  ASSERT_TRUE((*weights)->Write(dims).ok());
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*actor)->Poll(std::chrono::milliseconds(5));
    return (*actor)->counters().weights_rejected >= 3;
  }));
  EXPECT_EQ((*actor)->policy_version(), 7);  // still acting with the last good weights
  ASSERT_TRUE((*weights)->Write(transport::testing::MakeWeights(11, count)).ok());
  ASSERT_TRUE(WaitUntil([&] {
    (void)(*actor)->Poll(std::chrono::milliseconds(5));
    return (*actor)->policy_version() == 11;
  }));
}

}  // namespace
}  // namespace dfc
