// ActorProcess and the replay's acks, over an InProcessBus (the acks are the test's): an actor
// whose acks stop keeps collecting until its resend buffer is full, then says "backlog" and stops
// (nothing dropped); an ack frees it; a new epoch re-sends exactly the kept batches above the new
// durable_seq, oldest first; a batch un-acked while later ones are ingested is re-sent; and the
// sent log lists each batch's first send.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "actor/actor_process.h"
#include "actor/one_step_policy.h"
#include "common/transport/in_process.h"

namespace dfc::actor {
namespace {

constexpr char kEnv[] = "pointmaze-medium-navigate-singletask-task1-v0";
constexpr std::uint32_t kId = 3;
constexpr std::uint32_t kIncarnation = 2;

transport::PolicyWeights Weights() {
  transport::PolicyWeights w;
  w.version = 100;
  w.obs_dim = 2;
  w.action_dim = 2;
  w.hidden = {16, 16};
  w.weights.assign(
      OneStepPolicy(2, 2, {.input_dim = 4, .hidden = {16, 16}, .output_dim = 2}).weight_count(),
      0.01f);
  transport::Seal(w);
  return w;
}

transport::ProcessStatus Role(const char* role, const char* metric, double value) {
  transport::ProcessStatus s;
  s.role = role;
  s.state = "running";
  s.metrics = {{metric, value}};
  return s;
}

// An ack of `epoch` for this actor's stream (no entry for it when durable < -1), and one for
// another incarnation of the same id that the actor must ignore.
transport::ReplayAck Ack(std::uint64_t epoch, std::int64_t durable, std::int64_t ingested) {
  transport::ReplayAck a;
  a.epoch = epoch;
  a.entries.push_back({.actor_id = kId,
                       .incarnation = kIncarnation - 1,
                       .durable_seq = 1000,
                       .ingested_seq = 1000});
  if (durable >= -1) {
    a.entries.push_back({.actor_id = kId,
                         .incarnation = kIncarnation,
                         .durable_seq = durable,
                         .ingested_seq = ingested});
  }
  return a;
}

class ActorResendTest : public ::testing::Test {
 protected:
  void Start(int buffer, double resend_after_s = 2.0, std::string sent_log = "") {
    ActorProcessOptions o;
    o.id = kId;
    o.incarnation = kIncarnation;
    o.env = kEnv;
    o.batch_rows = 8;
    o.exploration_noise = 0.3;
    o.status_every_s = 0;
    o.resend_buffer = buffer;
    o.resend_after_s = resend_after_s;
    o.sent_log = std::move(sent_log);
    o.seed = 5;
    auto a = ActorProcess::Make(o, bus_);
    ASSERT_TRUE(a.ok()) << a.status().message();
    actor_ = std::move(a).value();
    weights_ = std::move(bus_.PolicyPublisher()).value();
    status_ = std::move(bus_.StatusPublisher()).value();
    acks_ = std::move(bus_.ReplayAckPublisher()).value();
    transitions_ = std::move(bus_.TransitionSubscriber()).value();
    statuses_ = std::move(bus_.StatusSubscriber()).value();
    ASSERT_TRUE(weights_->Write(Weights()).ok());
    ASSERT_TRUE(status_->Write(Role("replay", "can_insert", 1.0)).ok());
  }
  void Collect(bool on) { ASSERT_TRUE(status_->Write(Role("learner", "collect", on)).ok()); }
  void Poll(int n) {
    for (int i = 0; i < n; ++i) ASSERT_TRUE(actor_->Poll(std::chrono::milliseconds(1)).ok());
  }
  std::vector<transport::TransitionBatch> Sent() {
    std::vector<transport::TransitionBatch> got;
    transitions_->Take(got, 100000);
    return got;
  }
  static std::vector<std::uint64_t> Seqs(const std::vector<transport::TransitionBatch>& b) {
    std::vector<std::uint64_t> s;
    for (const auto& x : b) s.push_back(x.seq);
    return s;
  }
  // The value of `metric` in the actor's newest published status (-1 when none says it).
  double ActorMetric(const char* metric) {
    std::vector<transport::ProcessStatus> got;
    statuses_->Take(got, 100000);
    for (const auto& s : got) {
      if (s.role != "actor") continue;
      for (const auto& [k, v] : s.metrics) last_[k] = v;
    }
    return last_.count(metric) ? last_[metric] : -1.0;
  }

  transport::InProcessBus bus_;
  std::unique_ptr<ActorProcess> actor_;
  std::unique_ptr<transport::Publisher<transport::PolicyWeights>> weights_;
  std::unique_ptr<transport::Publisher<transport::ProcessStatus>> status_;
  std::unique_ptr<transport::Publisher<transport::ReplayAck>> acks_;
  std::unique_ptr<transport::Subscriber<transport::TransitionBatch>> transitions_;
  std::unique_ptr<transport::Subscriber<transport::ProcessStatus>> statuses_;
  std::map<std::string, double> last_;
};

TEST_F(ActorResendTest, StopsCollectingWhenTheBufferIsFullAndAnAckFreesIt) {
  Start(/*buffer=*/4);
  ASSERT_TRUE(acks_->Write(Ack(7, /*durable=*/-1, /*ingested=*/-1)).ok());
  Collect(true);
  Poll(200);  // far more steps than 4 batches of 8 rows take
  EXPECT_EQ(actor_->state(), "backlog");
  EXPECT_EQ(actor_->unacked(), 4);
  EXPECT_EQ(Seqs(Sent()), (std::vector<std::uint64_t>{0, 1, 2, 3}));  // sent once each
  EXPECT_NE(actor_->counters().last_error.find("has not acknowledged 4 batches"), std::string::npos)
      << actor_->counters().last_error;
  EXPECT_EQ(ActorMetric("backlog_full"), 1.0);
  EXPECT_EQ(ActorMetric("unacked"), 4.0);
  const std::int64_t steps = actor_->counters().env_steps;
  Poll(50);
  EXPECT_EQ(actor_->counters().env_steps, steps);  // stopped, not dropping
  EXPECT_EQ(actor_->counters().batches_sent, 4);

  // The replay catches up through seq 1: two slots free, the actor collects two more batches.
  ASSERT_TRUE(acks_->Write(Ack(7, /*durable=*/1, /*ingested=*/3)).ok());
  Poll(200);
  EXPECT_EQ(actor_->state(), "backlog");
  EXPECT_EQ(Seqs(Sent()), (std::vector<std::uint64_t>{4, 5}));
  EXPECT_GT(actor_->counters().env_steps, steps);
  EXPECT_EQ(actor_->counters().resent, 0);  // same epoch, nothing lost: nothing re-sent

  // Everything durable: it runs again and says the backlog is over.
  ASSERT_TRUE(acks_->Write(Ack(7, /*durable=*/5, /*ingested=*/5)).ok());
  Poll(1);
  EXPECT_EQ(actor_->state(), "running");
  EXPECT_EQ(actor_->counters().last_error, "");
  EXPECT_EQ(ActorMetric("backlog_full"), 0.0);
}

TEST_F(ActorResendTest, ANewEpochResendsExactlyTheKeptBatchesAboveItsDurableSeqInOrder) {
  Start(/*buffer=*/64);
  ASSERT_TRUE(acks_->Write(Ack(7, -1, -1)).ok());
  Collect(true);
  while (actor_->counters().batches_sent < 6) Poll(1);
  Collect(false);
  Poll(2);  // idle: the partial batch goes out too
  ASSERT_EQ(actor_->state(), "idle");
  const std::vector<transport::TransitionBatch> first = Sent();
  const auto n = static_cast<std::uint64_t>(first.size());
  ASSERT_GE(n, 6u);
  ASSERT_TRUE(acks_->Write(Ack(7, /*durable=*/1, /*ingested=*/n - 1)).ok());
  Poll(2);
  EXPECT_EQ(actor_->unacked(), static_cast<int>(n) - 2);
  EXPECT_TRUE(Sent().empty());

  // The replay restarted and recovered through seq 3: seqs 4 .. n-1 go again, oldest first, each
  // the same batch as the first time.
  ASSERT_TRUE(acks_->Write(Ack(8, /*durable=*/3, /*ingested=*/3)).ok());
  Poll(3);
  const std::vector<transport::TransitionBatch> again = Sent();
  std::vector<std::uint64_t> want;
  for (std::uint64_t s = 4; s < n; ++s) want.push_back(s);
  ASSERT_EQ(Seqs(again), want);
  for (const auto& b : again) {
    EXPECT_EQ(b.rows, first[b.seq].rows);
    EXPECT_EQ(b.observations, first[b.seq].observations);
    EXPECT_EQ(b.checksum, first[b.seq].checksum);
  }
  EXPECT_EQ(actor_->counters().resent, static_cast<std::int64_t>(n - 4));
  EXPECT_EQ(ActorMetric("resent"), static_cast<double>(n - 4));

  // A restarted replay that holds nothing of this incarnation (no entry for it): all kept again.
  ASSERT_TRUE(acks_->Write(Ack(9, /*no entry*/ -2, -2)).ok());
  Poll(3);
  EXPECT_EQ(Seqs(Sent()), want);
  EXPECT_EQ(actor_->unacked(), static_cast<int>(n) - 4);
}

TEST_F(ActorResendTest, ReSendsABatchLostInFlightWhileLaterOnesAreIngested) {
  Start(/*buffer=*/64, /*resend_after_s=*/0.05);
  ASSERT_TRUE(acks_->Write(Ack(7, -1, -1)).ok());
  Collect(true);
  while (actor_->counters().batches_sent < 6) Poll(1);
  Collect(false);
  Poll(2);
  const auto n = static_cast<std::int64_t>(Sent().size());
  // Seqs 0..1 durable, 2 never arrived, the rest did: the replay's durable seq waits at the gap.
  ASSERT_TRUE(acks_->Write(Ack(7, /*durable=*/1, /*ingested=*/n - 1)).ok());
  Poll(1);
  EXPECT_TRUE(Sent().empty());  // not yet: un-acked for less than resend_after_s
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  Poll(1);
  // Every kept batch below the highest ingested seq has waited long enough: 2 .. n-2 (n-1 is the
  // newest ingested; nothing later says it was lost).
  std::vector<std::uint64_t> want;
  for (std::int64_t s = 2; s < n - 1; ++s) want.push_back(static_cast<std::uint64_t>(s));
  EXPECT_EQ(Seqs(Sent()), want);
  EXPECT_EQ(actor_->counters().resent, static_cast<std::int64_t>(want.size()));
  // The gap filled: they are durable and gone from the buffer; nothing is sent again.
  ASSERT_TRUE(acks_->Write(Ack(7, n - 1, n - 1)).ok());
  std::this_thread::sleep_for(std::chrono::milliseconds(250));
  Poll(2);
  EXPECT_TRUE(Sent().empty());
  EXPECT_EQ(actor_->unacked(), 0);
}

// The insert budget: an actor's share of the replay's announced budget, less the rows it sent that
// the replay had not ingested by its last ack (ingested_seq), so the overshoot stays bounded.
TEST_F(ActorResendTest, TheBudgetCountsTheRowsAboveTheAcksIngestedSeqAsInFlight) {
  Start(/*buffer=*/64);
  ASSERT_TRUE(acks_->Write(Ack(7, -1, -1)).ok());
  auto budget = [&](double rows) {
    transport::ProcessStatus s = Role("replay", "can_insert", 1.0);
    s.metrics.push_back({"online", 1.0});
    s.metrics.push_back({"insert_budget", rows});
    s.metrics.push_back({"actors", 1.0});
    ASSERT_TRUE(status_->Write(s).ok());
  };
  budget(1e9);
  Collect(true);
  while (actor_->counters().batches_sent < 4) Poll(1);
  Collect(false);
  Poll(2);  // idle: the partial batch goes out too
  std::int64_t sent_rows = 0;
  std::uint64_t last = 0;
  for (const auto& b : Sent()) {
    sent_rows += b.rows;
    last = b.seq;
  }
  // Nothing ingested yet: all of it is in flight, so a budget of that plus 5 admits 5 rows.
  budget(static_cast<double>(sent_rows + 5));
  Collect(true);
  std::int64_t steps = actor_->counters().env_steps;
  Poll(100);
  EXPECT_EQ(actor_->state(), "throttled");
  EXPECT_EQ(actor_->counters().env_steps - steps, 5);
  // The replay ingested everything (durable or not): the same budget admits all of it.
  Collect(false);
  Poll(2);
  last = Sent().back().seq;
  ASSERT_TRUE(
      acks_->Write(Ack(7, /*durable=*/-1, /*ingested=*/static_cast<std::int64_t>(last))).ok());
  Poll(1);
  budget(static_cast<double>(sent_rows + 5));
  Collect(true);
  steps = actor_->counters().env_steps;
  Poll(400);
  EXPECT_EQ(actor_->counters().env_steps - steps, sent_rows + 5);
}

TEST_F(ActorResendTest, TheSentLogListsEachBatchOnceWhenFirstSent) {
  const std::string dir = ::testing::TempDir() + "/actor_resend_sent_log";
  std::filesystem::remove_all(dir);
  const std::string path = dir + "/actors/actor-3.sent";
  Start(/*buffer=*/512, 2.0, path);
  ASSERT_TRUE(acks_->Write(Ack(7, -1, -1)).ok());
  Collect(true);
  while (actor_->counters().episodes < 1 || actor_->counters().batches_sent < 4) Poll(1);
  Collect(false);
  Poll(2);
  const std::vector<transport::TransitionBatch> sent = Sent();
  ASSERT_TRUE(acks_->Write(Ack(8, -1, -1)).ok());  // a new epoch: all re-sent, none logged again
  Poll(5);
  ASSERT_GT(actor_->counters().resent, 0);
  std::ifstream in(path);
  ASSERT_TRUE(in) << path;
  std::string line;
  std::size_t i = 0;
  bool an_episode_ended = false;
  while (std::getline(in, line)) {
    ASSERT_LT(i, sent.size()) << "more lines than batches: " << line;
    const transport::TransitionBatch& b = sent[i++];
    const bool done = b.terminals[b.rows - 1] != 0.0f;
    an_episode_ended = an_episode_ended || done;
    std::ostringstream want;
    want << kId << ' ' << kIncarnation << ' ' << b.seq << ' ' << b.rows << ' ' << (done ? 1 : 0);
    EXPECT_EQ(line, want.str());
  }
  EXPECT_EQ(i, sent.size());
  EXPECT_TRUE(an_episode_ended);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace dfc::actor
