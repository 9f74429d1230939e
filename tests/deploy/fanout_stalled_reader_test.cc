// The learner never waits on a slow actor: the paper-size policy (3.25 MB) from a writer in this
// process to 8 `dfc bench dds-reader` processes over loopback DDS (the tuned config, as a run
// uses), with one reader that stops taking (SIGUSR1) and then one that is SIGSTOPped, so it
// acknowledges nothing. In both, every Write returns OK and each of the 7 healthy readers takes
// every version; the stopped one is still matched afterwards (the rounds ran within its lease,
// 10 s here, so the writer had an unacknowledging reader throughout) and, once resumed, takes the
// newest version. No timing is asserted. A writer that waited on the stopped reader (KEEP_ALL, or a
// high-water mark below one sample) would have Write time out after its 1 s max blocking.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "deploy/bench/fanout.h"
#include "tests/integration/launch_process.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::deploy::bench_dds::PaperPolicy;
using dfc::deploy::bench_dds::PublishRounds;
using dfc::deploy::bench_dds::ReaderLogs;
using dfc::deploy::bench_dds::Round;

constexpr int kReaders = 8;
constexpr int kDomain = 203;
constexpr int kRounds = 10;
constexpr auto kRoundTimeout = std::chrono::seconds(10);

// The reader processes; the destructor stops (SIGCONT first, for a stopped one) and reaps them.
class Readers {
 public:
  Readers(const std::string& dir, const std::string& tag, const std::string& config) {
    for (int i = 0; i < kReaders; ++i) {
      files.push_back(dir + "/reader-" + std::to_string(i) + ".txt");
      pids.push_back(dfc::testing::SpawnLogged(
          {DFC_BINARY, "bench", "dds-reader", "--out", files.back(), "--domain",
           std::to_string(kDomain), "--tag", tag, "--dds-config", config},
          dir + "/reader-" + std::to_string(i) + ".log"));
    }
  }
  Readers(const Readers&) = delete;
  Readers& operator=(const Readers&) = delete;
  ~Readers() {
    for (pid_t p : pids) {
      if (p <= 0) continue;
      kill(p, SIGCONT);
      kill(p, SIGTERM);
    }
    for (pid_t p : pids) {
      if (p <= 0) continue;
      int status = 0;
      for (int i = 0; i < 100 && waitpid(p, &status, WNOHANG) == 0; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      if (waitpid(p, &status, WNOHANG) == 0) {
        kill(p, SIGKILL);
        waitpid(p, &status, 0);
      }
    }
  }
  std::vector<std::string> files;
  std::vector<pid_t> pids;
};

void ExpectAllDelivered(const std::vector<Round>& rounds, const char* variant) {
  ASSERT_EQ(rounds.size(), static_cast<std::size_t>(kRounds));
  for (const Round& r : rounds) {
    EXPECT_TRUE(r.write.ok()) << variant << ": Write of version " << r.version
                              << " failed: " << r.write.message();
    EXPECT_TRUE(r.complete) << variant << ": a healthy reader never took version " << r.version;
  }
}

TEST(FanoutStalledReaderTest, HealthyReadersGetEveryVersionWhileOneIsStopped) {
  dfc::testing::ScopedTempDir dir;
  const std::string tag = dfc::testing::UniqueTag();
  // A 10 s lease instead of the config's 2 s (later settings win): the stopped reader stays
  // matched, unacknowledging, through every stopped round even on loaded cores.
  const std::string config = dfc::dds::LocalConfigXml(tag, kReaders + 4) +
                             ",<Discovery><LeaseDuration>10s</LeaseDuration></Discovery>";
  Readers readers(dir.path(), tag, config);
  auto bus =
      dfc::dds::DdsBus::Create({.domain_id = kDomain, .config_xml_or_uri = config, .tag = tag});
  ASSERT_TRUE(bus.ok()) << bus.status().message();
  auto pub = (*bus)->MakePublisher<dfc::transport::PolicyWeights>();
  ASSERT_TRUE(pub.ok()) << pub.status().message();
  for (int i = 0; i < 3000 && (*pub)->matched() < kReaders; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ((*pub)->matched(), kReaders)
      << "the reader processes never matched; logs in " << dir.path();
  ReaderLogs logs(readers.files);
  dfc::transport::PolicyWeights w = PaperPolicy();
  std::vector<int> all, healthy;
  for (int i = 0; i < kReaders; ++i) all.push_back(i);
  healthy.assign(all.begin() + 1, all.end());
  // Every reader takes: they all run.
  ExpectAllDelivered(PublishRounds(**pub, w, logs, all, kRounds, 1, kRoundTimeout), "healthy");

  // Reader 0 stops taking: its cache holds the newest sample, acknowledged.
  kill(readers.pids[0], SIGUSR1);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  logs.Poll();
  ExpectAllDelivered(PublishRounds(**pub, w, logs, healthy, kRounds, kRounds + 1, kRoundTimeout),
                     "not taking");
  kill(readers.pids[0], SIGUSR2);

  // Reader 0 is stopped: it acknowledges nothing.
  kill(readers.pids[0], SIGSTOP);
  const std::int64_t first = 2 * kRounds + 1, last = 3 * kRounds;
  ExpectAllDelivered(PublishRounds(**pub, w, logs, healthy, kRounds, first, kRoundTimeout),
                     "stopped");
  EXPECT_EQ((*pub)->matched(), kReaders)
      << "the stopped reader's lease (10 s) ran out during the rounds: the writer no longer had "
         "it, so the rounds did not test a stalled reader (machine too loaded?)";
  logs.Poll();
  for (std::int64_t v = first; v <= last; ++v) {
    EXPECT_LT(logs.TakenAt(0, v), 0) << "the stopped reader took version " << v;
  }
  kill(readers.pids[0], SIGCONT);
  // Resumed, it gets the newest version (keep-last 1, transient-local).
  bool caught_up = false;
  for (int i = 0; i < 500 && !caught_up; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    logs.Poll();
    caught_up = logs.TakenAt(0, last) >= 0;
  }
  EXPECT_TRUE(caught_up) << "the resumed reader never took version " << last;
}

}  // namespace
