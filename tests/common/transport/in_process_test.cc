// InProcessBus against the Bus contract (bus_contract.h), plus what only a process-local bus can
// promise: two buses never see each other.
#include "common/transport/in_process.h"

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "tests/common/transport/bus_contract.h"

namespace dfc::transport::testing {
namespace {

INSTANTIATE_TEST_SUITE_P(InProcess, BusContractTest, ::testing::Values([] {
                           auto bus = std::make_shared<InProcessBus>();
                           return BusPair{bus, bus};
                         }));

TEST(InProcessBusTest, TwoBusesAreIsolated) {
  InProcessBus one, two;
  auto pub = one.PolicyPublisher();
  auto sub = two.PolicySubscriber();
  ASSERT_TRUE(pub.ok() && sub.ok());
  ASSERT_TRUE((*pub)->Write(MakeWeights(1, 10)).ok());
  std::vector<PolicyWeights> got;
  EXPECT_FALSE((*sub)->Wait(std::chrono::milliseconds(20)));
  EXPECT_EQ((*sub)->Take(got, 10), 0);
  EXPECT_EQ((*pub)->matched(), 0);
}

TEST(MessagesTest, ValidateNamesWhatIsWrong) {
  TransitionBatch b = MakeTransitions(1, 0, 2);
  EXPECT_TRUE(Validate(b, 2, 2).ok());
  EXPECT_NE(Validate(b, 3, 2).message().find("dims"), std::string::npos);
  TransitionBatch corrupt = b;
  corrupt.rewards[0] = -2.0f;  // changed after sealing
  EXPECT_NE(Validate(corrupt, 2, 2).message().find("checksum"), std::string::npos);
  TransitionBatch nan = b;
  nan.observations[1] = std::nanf("");
  Seal(nan);
  EXPECT_NE(Validate(nan, 2, 2).message().find("not finite"), std::string::npos);
  TransitionBatch mask = b;
  mask.masks[0] = 0.5f;
  Seal(mask);
  EXPECT_NE(Validate(mask, 2, 2).message().find("only 0 and 1"), std::string::npos);
  TransitionBatch ragged = b;
  ragged.actions.pop_back();
  Seal(ragged);
  EXPECT_NE(Validate(ragged, 2, 2).message().find("actions"), std::string::npos);

  PolicyWeights w = MakeWeights(3, 50);
  EXPECT_TRUE(Validate(w, 50).ok());
  EXPECT_FALSE(Validate(w, 51).ok());
  PolicyWeights layout = w;
  layout.hidden = {8, 16};
  EXPECT_NE(Validate(layout, 50).message().find("layout"), std::string::npos);
  PolicyWeights flipped = w;
  flipped.weights[7] += 1.0f;
  EXPECT_NE(Validate(flipped, 50).message().find("checksum"), std::string::npos);
  // The noise is covered by the checksum, not by the layout, and must be a std.
  PolicyWeights noise = w;
  noise.exploration_noise = 0.3;
  EXPECT_NE(Validate(noise, 50).message().find("checksum"), std::string::npos);
  Seal(noise);
  EXPECT_EQ(noise.layout_id, w.layout_id);
  EXPECT_TRUE(Validate(noise, 50).ok());
  for (double bad : {-0.1, std::nan("")}) {
    noise.exploration_noise = bad;
    Seal(noise);
    EXPECT_NE(Validate(noise, 50).message().find("exploration noise"), std::string::npos) << bad;
  }
  // The precision too (it changes every action); the learner's description is informational.
  PolicyWeights precision = w;
  precision.matmul_precision = 0;
  EXPECT_NE(Validate(precision, 50).message().find("checksum"), std::string::npos);
  precision.learner_precision = "elsewhere";
  Seal(precision);
  EXPECT_EQ(precision.layout_id, w.layout_id);
  EXPECT_TRUE(Validate(precision, 50).ok());
  precision.matmul_precision = 2;
  Seal(precision);
  EXPECT_NE(Validate(precision, 50).message().find("matmul precision 2 unknown"),
            std::string::npos);
  EXPECT_NE(PolicyLayoutId(PolicyKind::kOneStep, 2, 2, {8, 8}, false),
            PolicyLayoutId(PolicyKind::kOneStep, 2, 2, {8, 8}, true));
  EXPECT_NE(PolicyLayoutId(PolicyKind::kOneStep, 2, 2, {8, 8}, false),
            PolicyLayoutId(PolicyKind::kGaussian, 2, 2, {8, 8}, false));
}

// Every topic of DFC_TOPICS through the generic factories: a message written is taken once,
// and its TopicTraits name is its own. A topic added to the list is covered here unchanged.
template <typename T>
void RoundTrip(InProcessBus& bus, std::set<std::string>& names) {
  auto sub = bus.MakeSubscriber<T>();
  auto pub = bus.MakePublisher<T>();
  ASSERT_TRUE(sub.ok() && pub.ok()) << TopicTraits<T>::kTopic;
  EXPECT_EQ((*pub)->matched(), 1) << TopicTraits<T>::kTopic;
  ASSERT_TRUE((*pub)->Write(T{}).ok());
  std::vector<T> got;
  EXPECT_EQ((*sub)->Take(got, 8), 1) << TopicTraits<T>::kTopic;
  EXPECT_TRUE(names.insert(TopicTraits<T>::kTopic).second) << TopicTraits<T>::kTopic;
  EXPECT_GE(TopicTraits<T>::kDepth, 1);
}

TEST(InProcessBusTest, EveryTopicOfTheListRoundTripsThroughTheGenericFactories) {
  InProcessBus bus;
  std::set<std::string> names;
#define DFC_ROUND_TRIP(Type, Name, Idl) RoundTrip<Type>(bus, names);
  DFC_TOPICS(DFC_ROUND_TRIP)
#undef DFC_ROUND_TRIP
  EXPECT_EQ(names.size(), 9u);  // dfc_replay_ack is the ninth
}

}  // namespace
}  // namespace dfc::transport::testing
