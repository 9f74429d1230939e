// The behaviour every transport::Bus promises (common/transport/bus.h), as a parameterised test
// suite: InProcessBus runs it (in_process_test.cc) and the Cyclone DDS bus runs the same cases over
// loopback (tests/common/dds/dds_bus_test.cc). A BusPair gives two endpoints of one "network" (two
// participants for DDS; the same bus twice in process).
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <memory>

#include "tests/common/transport/bus_testing.h"

namespace dfc::transport::testing {

struct BusPair {
  std::shared_ptr<Bus> a;
  std::shared_ptr<Bus> b;
};
using BusPairFactory = std::function<BusPair()>;

class BusContractTest : public ::testing::TestWithParam<BusPairFactory> {
 protected:
  void SetUp() override { pair_ = GetParam()(); }
  BusPair pair_;
};

TEST_P(BusContractTest, PolicyLateSubscriberGetsOnlyTheNewest) {
  auto pub = pair_.a->PolicyPublisher();
  ASSERT_TRUE(pub.ok()) << pub.status().message();
  for (int v = 1; v <= 5; ++v) ASSERT_TRUE((*pub)->Write(MakeWeights(v, 1000)).ok());
  auto sub = pair_.b->PolicySubscriber();
  ASSERT_TRUE(sub.ok()) << sub.status().message();
  std::vector<PolicyWeights> got = TakeAtLeast(**sub, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 5);
  EXPECT_EQ(got[0].weights, MakeWeights(5, 1000).weights);
  EXPECT_EQ(got[0].hidden, (std::vector<int>{8, 8}));
  EXPECT_EQ(got[0].exploration_noise, 0.25);  // the run's noise reaches late joiners too
  EXPECT_EQ(got[0].matmul_precision, 1u);     // and so does its precision, with the learner's
  EXPECT_EQ(got[0].learner_precision, "avx512_bf16 / bf16_inference");
  EXPECT_TRUE(Validate(got[0], 1000).ok());
  // Later versions arrive as they are written.
  ASSERT_TRUE((*pub)->Write(MakeWeights(6, 1000)).ok());
  got = TakeAtLeast(**sub, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].version, 6);
}

TEST_P(BusContractTest, TransitionsRoundTripInOrderAndAreNotKeptForLateSubscribers) {
  auto pub = pair_.a->TransitionPublisher();
  ASSERT_TRUE(pub.ok()) << pub.status().message();
  ASSERT_TRUE((*pub)->Write(MakeTransitions(1, 0, 4)).ok());  // nobody listens: gone
  auto sub = pair_.b->TransitionSubscriber();
  ASSERT_TRUE(sub.ok());
  ASSERT_TRUE(WaitUntil([&] { return (*pub)->matched() >= 1 && (*sub)->matched() >= 1; }));
  for (std::uint64_t s = 1; s <= 10; ++s) {
    ASSERT_TRUE((*pub)->Write(MakeTransitions(s % 2 == 0 ? 2 : 1, s, 3)).ok());
  }
  std::vector<TransitionBatch> got = TakeAtLeast(**sub, 10);
  ASSERT_EQ(got.size(), 10u);
  std::uint64_t last1 = 0, last2 = 0;
  for (const TransitionBatch& b : got) {
    EXPECT_NE(b.seq, 0u);  // the one written before the subscription never arrives
    EXPECT_TRUE(Validate(b, 2, 2).ok()) << Validate(b, 2, 2).message();
    std::uint64_t& last = b.actor_id == 1 ? last1 : last2;
    EXPECT_GT(b.seq, last);  // in order per actor
    last = b.seq;
    EXPECT_EQ(b.incarnation, 3u);
    EXPECT_EQ(b.policy_version, 40 + static_cast<std::int64_t>(b.seq));
    EXPECT_EQ(b.rows, 3);
  }
}

TEST_P(BusContractTest, ASubscriberThatFallsBehindKeepsTheNewestPerKey) {
  auto pub = pair_.a->TransitionPublisher();
  auto sub = pair_.b->TransitionSubscriber();
  ASSERT_TRUE(pub.ok() && sub.ok());
  ASSERT_TRUE(WaitUntil([&] { return (*pub)->matched() >= 1 && (*sub)->matched() >= 1; }));
  // 300 batches from one actor while the subscriber takes nothing: its history holds the 256
  // newest (seq 44 .. 299), and the publisher was never blocked.
  for (std::uint64_t s = 0; s < 300; ++s) ASSERT_TRUE((*pub)->Write(MakeTransitions(7, s, 1)).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<TransitionBatch> got = TakeAtLeast(**sub, 256, 5.0);
  ASSERT_EQ(got.size(), 256u);
  EXPECT_EQ(got.front().seq, 44u);
  EXPECT_EQ(got.back().seq, 299u);
}

TEST_P(BusContractTest, StatusKeepsTheNewestPerRoleAndId) {
  auto pub = pair_.a->StatusPublisher();
  ASSERT_TRUE(pub.ok());
  ProcessStatus s;
  s.role = "actor";
  s.host = "here";
  s.pid = 42;
  s.state = "running";
  for (std::uint32_t id : {0u, 1u}) {
    for (int steps = 1; steps <= 3; ++steps) {
      s.id = id;
      s.steps = steps * 100 + id;
      s.metrics = {{"env_steps_per_s", 1000.0 + steps}, {"episodes", double(steps)}};
      ASSERT_TRUE((*pub)->Write(s).ok());
    }
  }
  auto sub = pair_.b->StatusSubscriber();
  ASSERT_TRUE(sub.ok());
  std::vector<ProcessStatus> got = TakeAtLeast(**sub, 2);
  ASSERT_EQ(got.size(), 2u);
  for (const ProcessStatus& g : got) {
    EXPECT_EQ(g.role, "actor");
    EXPECT_EQ(g.steps, 300 + g.id);
    EXPECT_EQ(g.pid, 42);
    EXPECT_EQ(g.host, "here");
    EXPECT_EQ(g.state, "running");
    ASSERT_EQ(g.metrics.size(), 2u);
    EXPECT_EQ(g.metrics[0].first, "env_steps_per_s");
    EXPECT_DOUBLE_EQ(g.metrics[0].second, 1003.0);
  }
}

TEST_P(BusContractTest, RequestsBatchesControlAndEvalRoundTrip) {
  auto req_pub = pair_.a->SampleRequestPublisher();
  auto req_sub = pair_.b->SampleRequestSubscriber();
  auto batch_pub = pair_.b->SampleBatchPublisher();
  auto batch_sub = pair_.a->SampleBatchSubscriber();
  auto ctl_pub = pair_.a->ControlPublisher();
  auto ev_pub = pair_.a->EvalRequestPublisher();
  auto res_pub = pair_.b->EvalResultPublisher();
  auto res_sub = pair_.a->EvalResultSubscriber();
  ASSERT_TRUE(req_pub.ok() && req_sub.ok() && batch_pub.ok() && batch_sub.ok() && ctl_pub.ok() &&
              ev_pub.ok() && res_pub.ok() && res_sub.ok());
  ASSERT_TRUE(WaitUntil([&] {
    return (*req_pub)->matched() >= 1 && (*batch_pub)->matched() >= 1 && (*res_pub)->matched() >= 1;
  }));
  ASSERT_TRUE(
      (*req_pub)
          ->Write(
              {.learner_id = 1, .request_seq = 9, .credits = 4, .batch_size = 3, .online = true})
          .ok());
  auto reqs = TakeAtLeast(**req_sub, 1);
  ASSERT_EQ(reqs.size(), 1u);
  EXPECT_EQ(reqs[0].request_seq, 9u);
  EXPECT_EQ(reqs[0].credits, 4);
  EXPECT_EQ(reqs[0].batch_size, 3);
  EXPECT_TRUE(reqs[0].online);

  SampleBatch b;
  b.learner_id = 1;
  b.seq = 5;
  b.obs_dim = 2;
  b.action_dim = 1;
  b.rows = 3;
  b.observations = {1, 2, 3, 4, 5, 6};
  b.actions = {0.1f, 0.2f, 0.3f};
  b.rewards = {-1, 0, -1};
  b.next_observations = {2, 3, 4, 5, 6, 7};
  b.masks = {1, 0, 1};
  Seal(b);
  ASSERT_TRUE((*batch_pub)->Write(b).ok());
  auto batches = TakeAtLeast(**batch_sub, 1);
  ASSERT_EQ(batches.size(), 1u);
  EXPECT_TRUE(Validate(batches[0], 2, 1, 3).ok());
  EXPECT_EQ(batches[0].next_observations, b.next_observations);

  ASSERT_TRUE((*ctl_pub)->Write({.channel = 0, .generation = 7, .command = Command::kStop}).ok());
  ASSERT_TRUE(
      (*ev_pub)
          ->Write(
              {.channel = 0, .request_id = 3, .min_policy_version = 100, .episodes = 5, .seed = 11})
          .ok());
  auto ctl_sub = pair_.b->ControlSubscriber();  // late: gets the latched command
  auto ev_sub = pair_.b->EvalRequestSubscriber();
  ASSERT_TRUE(ctl_sub.ok() && ev_sub.ok());
  auto ctl = TakeAtLeast(**ctl_sub, 1);
  ASSERT_EQ(ctl.size(), 1u);
  EXPECT_EQ(ctl[0].generation, 7u);
  EXPECT_EQ(ctl[0].command, Command::kStop);
  auto ev = TakeAtLeast(**ev_sub, 1);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].request_id, 3u);
  EXPECT_EQ(ev[0].min_policy_version, 100);
  EXPECT_EQ(ev[0].episodes, 5);
  EXPECT_EQ(ev[0].seed, 11u);

  EvalResult r{.actor_id = 2,
               .request_id = 3,
               .policy_version = 120,
               .episodes = 5,
               .successes = 4,
               .return_sum = -50.5,
               .return_sq_sum = 600.25,
               .length_sum = 400};
  ASSERT_TRUE((*res_pub)->Write(r).ok());
  auto res = TakeAtLeast(**res_sub, 1);
  ASSERT_EQ(res.size(), 1u);
  EXPECT_EQ(res[0].successes, 4);
  EXPECT_DOUBLE_EQ(res[0].return_sq_sum, 600.25);
}

}  // namespace dfc::transport::testing
