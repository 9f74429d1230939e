// A failed step changes nothing (agent.h's TrainStep contract, docs/architecture.md): for every
// agent, float and double, and each of its parts in turn, a NaN loss, a NaN gradient element and
// an infinite one (failed_step.h's StepFault, the test seam) make TrainStep return the error
// naming that loss (or the gradient and its network) and leave every State() tensor, every
// Counters() value and the random stream bitwise as before the step; the next step is then
// bitwise the step of a twin agent that never failed. The part faulted last (the actor) is
// reached only after every critic has stepped, so its cases check the undo of all the others.
#include "learner/agents/failed_step.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "common/rng.h"
#include "learner/agents/agent.h"
#include "learner/agents/dc.h"
#include "learner/agents/dfc.h"
#include "learner/agents/fc.h"
#include "learner/agents/fql.h"
#include "learner/agents/sac.h"
#include "tests/learner/agents/agent_testing.h"

namespace dfc::learner {
namespace {

using testing::Small;

// Random transitions in T: observations, actions in [-1, 1], rewards, next observations, masks.
template <typename T>
struct Columns {
  std::vector<T> obs, act, rew, next, mask;
  BatchView<T> view(int rows) const {
    return {rows, obs.data(), act.data(), rew.data(), next.data(), mask.data()};
  }
};

template <typename T>
Columns<T> RandomColumns(const AgentOptions& o, std::uint64_t seed) {
  Rng rng(seed);
  Columns<T> c;
  for (int i = 0; i < o.batch_size * o.obs_dim; ++i) {
    c.obs.push_back(static_cast<T>(rng.Normal()));
    c.next.push_back(static_cast<T>(rng.Normal()));
  }
  for (int i = 0; i < o.batch_size * o.action_dim; ++i) {
    c.act.push_back(static_cast<T>(rng.Uniform(-1, 1)));
  }
  for (int i = 0; i < o.batch_size; ++i) {
    c.rew.push_back(static_cast<T>(rng.Normal()));
    c.mask.push_back(i % 5 == 0 ? T(0) : T(1));
  }
  return c;
}

// Everything a step may change, as bytes: State() tensors, Counters(), the random stream.
struct Snapshot {
  std::vector<std::string> names;
  std::vector<std::vector<unsigned char>> bytes;
};

template <typename Agent>
Snapshot Take(Agent& agent) {
  Snapshot s;
  for (const auto& t : agent.State()) {
    const auto* p = reinterpret_cast<const unsigned char*>(t.data);
    s.names.push_back(t.name);
    s.bytes.emplace_back(p, p + t.size * sizeof(*t.data));
  }
  for (const auto& [name, value] : agent.Counters()) {
    const auto* p = reinterpret_cast<const unsigned char*>(value);
    s.names.push_back(name);
    s.bytes.emplace_back(p, p + sizeof(*value));
  }
  std::uint64_t words[Rng::kStateWords];
  agent.rng().SaveState(words);
  const auto* p = reinterpret_cast<const unsigned char*>(words);
  s.names.push_back("rng");
  s.bytes.emplace_back(p, p + sizeof(words));
  return s;
}

void ExpectSame(const Snapshot& a, const Snapshot& b, const std::string& what) {
  ASSERT_EQ(a.names, b.names) << what;
  for (std::size_t i = 0; i < a.bytes.size(); ++i) {
    ASSERT_EQ(a.bytes[i].size(), b.bytes[i].size()) << what << ": " << a.names[i];
    EXPECT_EQ(std::memcmp(a.bytes[i].data(), b.bytes[i].data(), a.bytes[i].size()), 0)
        << what << ": " << a.names[i] << " differs";
  }
}

void ExpectSameMetrics(const StepMetrics& a, const StepMetrics& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_STREQ(a[k].first, b[k].first) << what;
    EXPECT_EQ(std::memcmp(&a[k].second, &b[k].second, sizeof(double)), 0)
        << what << ": " << a[k].first << " " << a[k].second << " vs " << b[k].second;
  }
}

// A part by its loss, and the network its gradient fault lands in (the part's last-stepped one).
struct Part {
  const char* loss;
  const char* network;
};

struct Fault {
  bool gradient;
  double value;
  const char* name;
};

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// One fault in one part; its own function, so that a failed assertion ends only this case.
template <typename Agent, typename T>
void CheckFailedStep(const AgentOptions& o, const Part& part, const Fault& fault,
                     const std::string& what) {
  SCOPED_TRACE(what);
  const Columns<T> first = RandomColumns<T>(o, 7), second = RandomColumns<T>(o, 8);
  Agent agent(o), twin(o);
  StepMetrics m, twin_m;
  // A first good step: the Adam moments and counters are no longer zero.
  ASSERT_TRUE(agent.TrainStep(first.view(o.batch_size), m).ok());
  ASSERT_TRUE(twin.TrainStep(first.view(o.batch_size), twin_m).ok());
  const Snapshot before = Take(agent);

  agent.set_fault_for_testing(
      StepFault{.loss = part.loss, .gradient = fault.gradient, .value = fault.value});
  const Status failed = agent.TrainStep(second.view(o.batch_size), m);
  ASSERT_FALSE(failed.ok());
  const std::string expected =
      fault.gradient ? std::string("non-finite gradient of ") + part.loss + " in " + part.network
                     : std::string("non-finite ") + part.loss + " (nan)";
  EXPECT_NE(failed.message().find(expected), std::string::npos) << failed.message();
  EXPECT_NE(failed.message().find("the step was undone"), std::string::npos) << failed.message();
  ExpectSame(before, Take(agent), what + ", after the failed step");

  agent.set_fault_for_testing(StepFault{});
  ASSERT_TRUE(agent.TrainStep(second.view(o.batch_size), m).ok());
  ASSERT_TRUE(twin.TrainStep(second.view(o.batch_size), twin_m).ok());
  ExpectSame(Take(agent), Take(twin), what + ", the next step against the twin's");
  ExpectSameMetrics(m, twin_m, what + ", the next step's metrics");
}

template <typename Agent, typename T>
void CheckFailedSteps(const AgentOptions& o, const std::vector<Part>& parts,
                      const std::string& agent_name) {
  for (const Part& part : parts) {
    for (const Fault& fault : {Fault{false, kNan, "NaN loss"}, Fault{true, kNan, "NaN gradient"},
                               Fault{true, kInf, "infinite gradient"}}) {
      CheckFailedStep<Agent, T>(o, part, fault,
                                agent_name + ", " + fault.name + " of " + part.loss);
    }
  }
}

const std::vector<Part> kFqlParts = {{"critic_loss", "critic1"}, {"actor_loss", "actor/one_step"}};
const std::vector<Part> kDfcParts = {{"flow_critic_loss", "flow_critic"},
                                     {"main_critic_loss", "main_critic"},
                                     {"actor_loss", "actor/one_step"}};
const std::vector<Part> kFcParts = {{"flow_critic_loss", "flow_critic"},
                                    {"actor_loss", "actor/one_step"}};
const std::vector<Part> kDcParts = {{"main_critic_loss", "main_critic"},
                                    {"actor_loss", "actor/one_step"}};
const std::vector<Part> kSacParts = {{"critic_loss", "critic1"},
                                     {"actor_loss", "actor/gaussian"},
                                     {"alpha_loss", "temperature/log_alpha"}};

// Float and double, on one thread (the steps are thread-count independent anyway).
template <template <typename> class Agent>
void CheckBothTypes(const AgentOptions& o, const std::vector<Part>& parts,
                    const std::string& name) {
  omp_set_num_threads(1);
  CheckFailedSteps<Agent<float>, float>(o, parts, name + " float");
  CheckFailedSteps<Agent<double>, double>(o, parts, name + " double");
}

TEST(FailedStepTest, Fql) { CheckBothTypes<FqlAgent>(Small("fql"), kFqlParts, "fql"); }
TEST(FailedStepTest, Dfc) { CheckBothTypes<DfcAgent>(Small("dfc"), kDfcParts, "dfc"); }
TEST(FailedStepTest, DfcQuantileHead) {
  CheckBothTypes<DfcAgent>(Small("dfc", /*head=*/true), kDfcParts, "dfc head");
}
TEST(FailedStepTest, Fc) { CheckBothTypes<FcAgent>(Small("fc"), kFcParts, "fc"); }
TEST(FailedStepTest, Dc) { CheckBothTypes<DcAgent>(Small("dc"), kDcParts, "dc"); }
TEST(FailedStepTest, DcQuantileHead) {
  CheckBothTypes<DcAgent>(Small("dc", /*head=*/true), kDcParts, "dc head");
}
TEST(FailedStepTest, Sac) { CheckBothTypes<SacAgent>(Small("sac"), kSacParts, "sac"); }

// The seam's own control: unset, it changes nothing (an agent with StepFault{} set steps exactly
// as one never touched), and a fault on a loss the agent does not have is never met.
TEST(FailedStepTest, AnUnsetOrUnknownFaultChangesNothing) {
  omp_set_num_threads(1);
  const AgentOptions o = Small("dfc");
  const Columns<float> batch = RandomColumns<float>(o, 7);
  DfcAgent<float> a(o), b(o);
  a.set_fault_for_testing(StepFault{});
  b.set_fault_for_testing(StepFault{.loss = "critic_loss", .gradient = true});  // FQL's, not DFC's
  StepMetrics ma, mb;
  for (int i = 0; i < 2; ++i) {
    ASSERT_TRUE(a.TrainStep(batch.view(o.batch_size), ma).ok());
    ASSERT_TRUE(b.TrainStep(batch.view(o.batch_size), mb).ok());
  }
  ExpectSame(Take(a), Take(b), "dfc");
}

}  // namespace
}  // namespace dfc::learner
