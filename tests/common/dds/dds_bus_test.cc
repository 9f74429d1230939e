// DdsBus against the Bus contract (bus_contract.h) over real Cyclone DDS on loopback, plus what
// only DDS can get wrong: isolation by Discovery/Tag, a paper-size policy sample, a reader that
// never takes, bounded strings, and the configs we ship.
//
// Every bus pair is two Cyclone domain instances in this process (participant.h) that meet over
// loopback UDP, on domain 100 + pid % 100 with a tag unique to this process and test, so test
// binaries running side by side never see each other's samples.
#include "common/dds/dds_bus.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/participant.h"
#include "common/dds/participants.h"
#include "tests/common/transport/bus_contract.h"

namespace dfc::dds {
namespace {

using transport::testing::BusContractTest;
using transport::testing::BusPair;
using transport::testing::BusPairFactory;
using transport::testing::MakeTransitions;
using transport::testing::MakeWeights;
using transport::testing::TakeAtLeast;
using transport::testing::WaitUntil;

int TestDomainId() { return 100 + static_cast<int>(getpid() % 100); }

std::string UniqueTag() {
  static std::atomic<int> counter{0};
  return "dfc-test-" + std::to_string(getpid()) + "-" + std::to_string(counter++);
}

std::shared_ptr<DdsBus> MakeBus(const std::string& tag, const std::string& config = "") {
  const DdsOptions options{
      .domain_id = TestDomainId(),
      .config_xml_or_uri = config.empty() ? LocalConfigXml(tag, kDefaultMaxParticipants) : config,
      .tag = tag};
  StatusOr<std::unique_ptr<DdsBus>> bus = DdsBus::Create(options);
  DFC_CHECK(bus.ok()) << bus.status().message();
  return std::shared_ptr<DdsBus>(std::move(*bus));
}

BusPair MakePair() {
  const std::string tag = UniqueTag();
  return BusPair{MakeBus(tag), MakeBus(tag)};
}

INSTANTIATE_TEST_SUITE_P(Dds, BusContractTest, ::testing::Values(BusPairFactory(MakePair)));

TEST(DdsBusTest, BusesWithDifferentTagsNeverMeet) {
  const std::string tag = UniqueTag();
  auto one = MakeBus(tag);
  auto other = MakeBus(tag + "-other");
  auto same = MakeBus(tag);  // the control: same tag as `one`
  auto pub = one->PolicyPublisher();
  auto foreign = other->PolicySubscriber();
  auto local = same->PolicySubscriber();
  ASSERT_TRUE(pub.ok() && foreign.ok() && local.ok());
  ASSERT_TRUE((*pub)->Write(MakeWeights(1, 10)).ok());
  // By the time the same-tag subscriber has the sample, discovery has long run its course.
  ASSERT_EQ(TakeAtLeast(**local, 1).size(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<transport::PolicyWeights> got;
  EXPECT_FALSE((*foreign)->Wait(std::chrono::milliseconds(200)));
  EXPECT_EQ((*foreign)->Take(got, 10), 0);
  EXPECT_EQ((*foreign)->matched(), 0);
  EXPECT_EQ((*pub)->matched(), 1);  // only `same`
}

TEST(DdsBusTest, PaperSizePolicyArrivesIntact) {
  BusPair pair = MakePair();
  // The paper's one-step policy (obs 29, act 8, 4 x 512) has ~0.8 M weights: 3.2 MB in one sample.
  constexpr std::size_t kWeights = 800000;
  transport::PolicyWeights w;
  w.version = 12345;
  w.obs_dim = 29;
  w.action_dim = 8;
  w.hidden = {512, 512, 512, 512};
  w.kind = PolicyKind::kGaussian;  // the kind crosses the wire (SAC's actors need it)
  w.weights.resize(kWeights);
  for (std::size_t i = 0; i < kWeights; ++i) {
    w.weights[i] = 0.01f * static_cast<float>(static_cast<int>(i % 2001) - 1000);
  }
  transport::Seal(w);
  auto pub = pair.a->PolicyPublisher();
  auto sub = pair.b->PolicySubscriber();
  ASSERT_TRUE(pub.ok() && sub.ok());
  ASSERT_TRUE(WaitUntil([&] { return (*pub)->matched() == 1; }));
  const Status written = (*pub)->Write(w);
  ASSERT_TRUE(written.ok()) << written.message();
  std::vector<transport::PolicyWeights> got = TakeAtLeast(**sub, 1);
  ASSERT_EQ(got.size(), 1u);
  const Status valid = transport::Validate(got[0], kWeights);
  EXPECT_TRUE(valid.ok()) << valid.message();
  EXPECT_EQ(got[0].version, 12345);
  EXPECT_EQ(got[0].hidden, w.hidden);
  EXPECT_EQ(got[0].kind, PolicyKind::kGaussian);
  EXPECT_TRUE(got[0].weights == w.weights);  // not EXPECT_EQ: no 800k-element failure dump
}

TEST(DdsBusTest, ASubscriberThatNeverTakesDoesNotBlockThePublisher) {
  BusPair pair = MakePair();
  auto pub = pair.a->TransitionPublisher();
  auto idle = pair.b->TransitionSubscriber();  // matched, acknowledges, never takes
  ASSERT_TRUE(pub.ok() && idle.ok());
  ASSERT_TRUE(WaitUntil([&] { return (*pub)->matched() == 1 && (*idle)->matched() == 1; }));
  // 237 rows of obs 29 / act 8: 69 floats a row, 65.4 KB a batch.
  transport::TransitionBatch batch;
  batch.actor_id = 3;
  batch.obs_dim = 29;
  batch.action_dim = 8;
  const std::vector<float> obs(29, 0.25f), action(8, -0.5f);
  for (int r = 0; r < 237; ++r) {
    batch.Append({.observations = obs.data(),
                  .actions = action.data(),
                  .rewards = -1.0f,
                  .next_observations = obs.data(),
                  .masks = 1});
  }
  transport::Seal(batch);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 100; ++i) {
    batch.seq = static_cast<std::uint64_t>(i);
    const Status s = (*pub)->Write(batch);
    ASSERT_TRUE(s.ok()) << "write " << i << ": " << s.message();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 20.0);  // a generous bound: 100 x 50 ms blocking would be 5 s
  // Within the history depth nothing was lost meanwhile.
  EXPECT_EQ(TakeAtLeast(**idle, 100).size(), 100u);
}

// The replay's acknowledgement carries a sequence of structs: every entry crosses, in order, and
// a late subscriber (an actor that joins or restarts) gets the newest ack at once.
TEST(DdsBusTest, ReplayAckArrivesWholeAndLatched) {
  BusPair pair = MakePair();
  auto pub = pair.a->ReplayAckPublisher();
  ASSERT_TRUE(pub.ok());
  transport::ReplayAck ack{.replay_id = 0, .epoch = 0x1234567890abcdefull, .durable = true};
  for (std::uint32_t a = 0; a < 70; ++a) {
    ack.entries.push_back(
        {.actor_id = a, .incarnation = a % 3, .durable_seq = 1000 + a, .ingested_seq = 2000 + a});
  }
  ack.entries.push_back({.actor_id = 99, .incarnation = 1, .durable_seq = -1, .ingested_seq = 5});
  ASSERT_TRUE((*pub)->Write(ack).ok());
  auto sub = pair.b->ReplayAckSubscriber();  // created after the write: transient-local
  ASSERT_TRUE(sub.ok());
  std::vector<transport::ReplayAck> got = TakeAtLeast(**sub, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].epoch, ack.epoch);
  EXPECT_TRUE(got[0].durable);
  ASSERT_EQ(got[0].entries.size(), ack.entries.size());
  for (std::size_t i = 0; i < ack.entries.size(); ++i) {
    EXPECT_EQ(got[0].entries[i].actor_id, ack.entries[i].actor_id);
    EXPECT_EQ(got[0].entries[i].incarnation, ack.entries[i].incarnation);
    EXPECT_EQ(got[0].entries[i].durable_seq, ack.entries[i].durable_seq);
    EXPECT_EQ(got[0].entries[i].ingested_seq, ack.entries[i].ingested_seq);
  }
}

TEST(DdsBusTest, LongStatusStringsAreCutAtCharacterBoundaries) {
  BusPair pair = MakePair();
  transport::ProcessStatus s;
  s.role = "actor-with-a-very-long-role";  // role is string<16>
  s.id = 4;
  s.host = std::string(63, 'h') + "\xc3\xa9" + "tail";  // 'é' straddles the 64-byte bound
  s.state = "running";
  for (int i = 0; i < 70; ++i) s.metrics.emplace_back("m" + std::to_string(i), i);  // bound 64
  s.metrics[0].first = std::string(60, 'n');
  s.last_error = std::string(300, 'e');
  auto pub = pair.a->StatusPublisher();
  ASSERT_TRUE(pub.ok());
  ASSERT_TRUE((*pub)->Write(s).ok());
  auto sub = pair.b->StatusSubscriber();
  ASSERT_TRUE(sub.ok());
  std::vector<transport::ProcessStatus> got = TakeAtLeast(**sub, 1);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].role, "actor-with-a-ver");
  EXPECT_EQ(got[0].host, std::string(63, 'h'));  // the cut 'é' is dropped whole
  EXPECT_EQ(got[0].metrics.size(), 64u);
  EXPECT_EQ(got[0].metrics[0].first, std::string(48, 'n'));
  EXPECT_EQ(got[0].metrics[63].first, "m63");
  EXPECT_EQ(got[0].last_error.size(), 256u);
}

std::string ReadSourceFile(const std::string& relative) {
  std::ifstream in(std::string(DFC_SOURCE_DIR) + "/" + relative);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  for (std::size_t at = text.find(from); at != std::string::npos; at = text.find(from, at)) {
    text.replace(at, from.size(), to);
    at += to.size();
  }
  return text;
}

TEST(DdsBusTest, TheShippedConfigsStartABus) {
  const std::string tag = UniqueTag();
  // The loopback file as it is, by URI.
  BusPair local{
      MakeBus(tag, "file://" + std::string(DFC_SOURCE_DIR) + "/deploy/cyclonedds-local.xml"),
      MakeBus(tag)};
  auto pub = local.a->ControlPublisher();
  auto sub = local.b->ControlSubscriber();
  ASSERT_TRUE(pub.ok() && sub.ok());
  ASSERT_TRUE(
      (*pub)->Write({.channel = 0, .generation = 1, .command = transport::Command::kPause}).ok());
  EXPECT_EQ(TakeAtLeast(**sub, 1).size(), 1u);
  // The cluster template with its placeholders pointed at this host (every other element as
  // shipped: Cyclone refuses unknown elements and malformed values).
  std::string cluster = ReadSourceFile("deploy/cyclonedds-cluster.xml");
  ASSERT_NE(cluster.find("name=\"eth0\""), std::string::npos);
  cluster = Replace(cluster, "name=\"eth0\"", "name=\"lo\"");
  for (const char* peer : {"10.0.0.11", "10.0.0.12", "10.0.0.13"}) {
    cluster = Replace(cluster, peer, "127.0.0.1");
  }
  cluster = cluster.substr(cluster.find("<CycloneDDS"));  // inline XML: no <?xml?> prologue
  auto bus =
      DdsBus::Create({.domain_id = TestDomainId(), .config_xml_or_uri = cluster, .tag = tag});
  EXPECT_TRUE(bus.ok()) << bus.status().message();
}

// Every dfc process names its participant "dfc/<tag>/<role>/<id>/<incarnation>": Cyclone's
// built-in DCPSParticipant topic carries it to every peer (entity name and USER_DATA), so DDS tools
// and `dfc monitor` tell the processes apart.
TEST(DdsBusTest, ParticipantsAreNamedOnTheWire) {
  EXPECT_EQ(ParticipantName("run-a", "actor", 3, 2), "dfc/run-a/actor/3/2");
  EXPECT_EQ(ParticipantName("", "learner", 0, 0), "dfc/-/learner/0/0");
  const std::string tag = UniqueTag();
  auto named = DdsBus::Create({.domain_id = TestDomainId(),
                               .config_xml_or_uri = LocalConfigXml(tag, kDefaultMaxParticipants),
                               .tag = tag,
                               .name = ParticipantName(tag, "actor", 3, 2)});
  ASSERT_TRUE(named.ok()) << named.status().message();
  std::shared_ptr<DdsBus> watcher_bus = MakeBus(tag);
  auto watcher = ParticipantWatcher::Create(*watcher_bus);
  ASSERT_TRUE(watcher.ok()) << watcher.status().message();
  std::vector<ParticipantInfo> seen;
  for (int i = 0; i < 200 && seen.empty(); ++i) {
    auto listed = (*watcher)->List();
    ASSERT_TRUE(listed.ok()) << listed.status().message();
    seen = *listed;
    if (seen.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_EQ(seen[0].name, "dfc/" + tag + "/actor/3/2");
  EXPECT_EQ(seen[0].pid, getpid());
  EXPECT_FALSE(seen[0].process.empty());
}

// Topic discovery is on in the built-in config: another participant's DCPSTopic lists dfc's
// topics, which is what tools that list topics (listtopics, the cyclonedds CLI's ls) read.
TEST(DdsBusTest, DfcTopicsAreAnnouncedToOtherParticipants) {
  const std::string tag = UniqueTag();
  std::shared_ptr<DdsBus> writer_bus = MakeBus(tag);
  auto publisher = writer_bus->PolicyPublisher();
  ASSERT_TRUE(publisher.ok());
  std::shared_ptr<DdsBus> tool = MakeBus(tag);
  const dds_entity_t reader = dds_create_reader(tool->participant()->handle(),
                                                DDS_BUILTIN_TOPIC_DCPSTOPIC, nullptr, nullptr);
  ASSERT_GT(reader, 0) << dds_strretcode(reader);
  bool seen = false;
  for (int i = 0; i < 200 && !seen; ++i) {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_read(reader, samples, infos, 16, 16);
    for (int k = 0; k < n; ++k) {
      const auto* t = static_cast<const dds_builtintopic_topic_t*>(samples[k]);
      if (infos[k].valid_data && std::string(t->topic_name) == "dfc_policy") seen = true;
    }
    if (n > 0) dds_return_loan(reader, samples, n);
    if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  dds_delete(reader);
  EXPECT_TRUE(seen) << "dfc_policy never appeared in DCPSTopic";
}

TEST(DdsConfigTest, RefusesWhatWouldBeIgnoredOrCannotBeRead) {
  EXPECT_TRUE(DomainConfig(LocalConfigXml("t", 4), "t", 7).ok());
  const StatusOr<std::string> numbered =
      DomainConfig("<CycloneDDS><Domain id=\"3\"></Domain></CycloneDDS>", "", 3);
  ASSERT_FALSE(numbered.ok());
  EXPECT_NE(numbered.status().message().find("id=\"any\""), std::string::npos);
  const StatusOr<std::string> missing = DomainConfig("file:///no/such/cyclonedds.xml", "", 0);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("/no/such/cyclonedds.xml"), std::string::npos);
  EXPECT_FALSE(DomainConfig("", "", 233).ok());
  EXPECT_FALSE(DomainConfig("", "", -1).ok());
}

TEST(DdsConfigTest, TheTagAndDomainIdComeLastAndAreEscaped) {
  const StatusOr<std::string> config = DomainConfig(LocalConfigXml("a<b", 4), "a<b", 42);
  ASSERT_TRUE(config.ok());
  EXPECT_NE(config->find("<Tag>a&lt;b</Tag>"), std::string::npos);
  const std::string tail = config->substr(config->rfind(','));
  EXPECT_EQ(tail,
            ",<Discovery><ExternalDomainId>42</ExternalDomainId><Tag>a&lt;b</Tag></Discovery>");
  EXPECT_EQ(LocalConfigXml("", 4, Tuning::kLibraryDefaults).find("MaxMessageSize"),
            std::string::npos);
  // Cyclone offers indices below the maximum: 4 participants need a maximum of 4
  // (dds_config_test.cc starts them).
  EXPECT_NE(LocalConfigXml("", 4).find("<MaxAutoParticipantIndex>4<"), std::string::npos);
}

}  // namespace
}  // namespace dfc::dds
