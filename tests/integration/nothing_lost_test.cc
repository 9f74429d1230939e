// Nothing lost on kill -9 (docs/architecture.md, "Nothing lost on kill -9"), end to end: `dfc
// launch` of FQL with 2 actors as real processes over Cyclone DDS on loopback, each run with its
// own domain and tag.
//
//   - The replay is SIGKILLed 5 times in the online phase (3 in one launch, 2 in another), at
//     seeded moments, one of them just after a group fsync (the test watches the replay's acks,
//     dfc_replay_ack, and kills it as it receives one whose durable_seq advanced: the replay
//     publishes one after each durable advance and at most 5 ms apart while online). The launcher
//     restarts it each time. At the end, the (actor, incarnation, seq) keys of the replay's final
//     snapshot (its sequence streams: [0, next_seq) less the missing ranges) are exactly the keys
//     the actors' sent logs list (RUN/actors/actor-ID.sent), each stream's rows are the rows its
//     lines list, and the online rows held are their sum: no batch lost, none held twice.
//   - Actor 0 is SIGKILLed mid-episode (its sent log's last line has episode_done 0). Every batch
//     any incarnation logged is held; the killed incarnation's stream holds exactly its logged
//     seqs (none missing), and at most one more: the batch it may have sent between the write and
//     the log line. What it lost is only the rows of the batch it was filling, never sent: at
//     most --batch-rows - 1 (it flushes at batch_rows), of an episode it had not finished.
//
// Every process the tests start is the launcher's child; a guard stops the launcher (SIGTERM,
// then SIGKILL: it stops its children) whatever the outcome.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "common/dds/participants.h"
#include "replay/snapshot.h"
#include "tests/integration/launch_process.h"
#include "tests/integration/run_files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using dfc::testing::FindProcess;
using dfc::testing::Job;
using dfc::testing::Launch;
using dfc::testing::Slurp;
using dfc::testing::UniqueDomain;
using dfc::testing::UniqueTag;
using dfc::testing::WaitExit;
using dfc::testing::WaitFor;

using Key = std::tuple<std::uint32_t, std::uint32_t, std::uint64_t>;  // actor, incarnation, seq

struct SentLine {
  long rows = 0;
  bool episode_done = false;
};

// The lines of every RUN/actors/actor-*.sent, by key, in file order per actor.
std::map<Key, SentLine> ReadSentLogs(const std::string& out) {
  std::map<Key, SentLine> got;
  if (!fs::exists(out + "/actors")) return got;
  for (const auto& entry : fs::directory_iterator(out + "/actors")) {
    std::istringstream in(Slurp(entry.path().string()));
    std::uint32_t actor = 0, incarnation = 0;
    std::uint64_t seq = 0;
    long rows = 0;
    int done = 0;
    while (in >> actor >> incarnation >> seq >> rows >> done) {
      const bool fresh =
          got.emplace(Key{actor, incarnation, seq}, SentLine{rows, done != 0}).second;
      EXPECT_TRUE(fresh) << entry.path() << " lists " << actor << " " << incarnation << " " << seq
                         << " twice";
    }
  }
  return got;
}

std::string Tail(const std::string& text, std::size_t bytes) {
  return text.size() <= bytes ? text : text.substr(text.size() - bytes);
}

std::size_t Lines(const std::string& path) {
  const std::string text = Slurp(path);
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

// Stops the launch (and so every process it started) unless the test saw it exit.
class LaunchGuard {
 public:
  explicit LaunchGuard(pid_t pid) : pid_(pid) {}
  ~LaunchGuard() {
    if (pid_ > 0) WaitExit(pid_, 0);
  }
  int Wait(double seconds) {
    const int rc = WaitExit(pid_, seconds);
    pid_ = -1;
    return rc;
  }

 private:
  pid_t pid_;
};

// The keys a snapshot's sequence streams hold, and the rows per (actor, incarnation).
struct Held {
  std::set<Key> keys;
  std::map<std::pair<std::uint32_t, std::uint32_t>, long> rows;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint64_t> next_seq;
  long online_rows = 0;
};

Held ReadHeld(const std::string& snapshot) {
  Held h;
  auto header = dfc::replay::ReadSnapshotHeader(snapshot);
  EXPECT_TRUE(header.ok()) << header.status().message();
  if (!header.ok()) return h;
  for (const auto& s : header->sequence().streams()) {
    std::set<std::uint64_t> missing;
    for (const auto& m : s.missing()) {
      for (std::uint64_t q = m.first(); q < m.end(); ++q) missing.insert(q);
    }
    for (std::uint64_t q = 0; q < s.next_seq(); ++q) {
      if (!missing.count(q)) h.keys.insert(Key{s.actor_id(), s.incarnation(), q});
    }
    h.rows[{s.actor_id(), s.incarnation()}] = s.rows();
    h.next_seq[{s.actor_id(), s.incarnation()}] = s.next_seq();
  }
  h.online_rows = header->rows() - header->offline_rows();
  return h;
}

std::string Describe(const std::set<Key>& keys, std::size_t at_most = 20) {
  std::ostringstream s;
  std::size_t n = 0;
  for (const auto& [a, i, q] : keys) {
    if (n++ == at_most) {
      s << "... (" << keys.size() << " in all)";
      break;
    }
    s << "(" << a << "," << i << "," << q << ") ";
  }
  return s.str();
}

// Kills `victim` as soon as an ack of one epoch shows a durable advance (a group fsync just
// completed); returns the milliseconds from that ack's receipt to the kill, or -1 after `seconds`.
double KillJustAfterAGroupFsync(dfc::transport::Subscriber<dfc::transport::ReplayAck>& acks,
                                pid_t victim, double seconds) {
  std::vector<dfc::transport::ReplayAck> got;
  std::uint64_t epoch = 0;
  std::int64_t durable = -1;  // the sum of the streams' durable_seq in the newest ack of `epoch`
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < deadline) {
    acks.Wait(std::chrono::milliseconds(50));
    got.clear();
    acks.Take(got, 64);
    for (const auto& a : got) {
      std::int64_t sum = 0;
      for (const auto& e : a.entries) sum += e.durable_seq + 1;
      if (a.epoch == epoch && sum > durable && durable >= 0) {
        const auto received = std::chrono::steady_clock::now();
        kill(victim, SIGKILL);
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() -
                                                         received)
            .count();
      }
      epoch = a.epoch;
      durable = sum;
    }
  }
  return -1;
}

// One launch whose replay is SIGKILLed `kills` times online, at seeded moments (the trial
// `fsync_trial` instead just after a group fsync, < 0: none), then checked against the sent logs.
// Adds the kill-to-ack delay of the fsync-timed kill to `fsync_kill_ms` and the batches the actors
// re-sent to `total_resent`.
void KillTheReplayOnline(int kills, int fsync_trial, unsigned seed,
                         std::vector<double>& fsync_kill_ms, double& total_resent) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  const int domain = UniqueDomain();
  const std::string tag = UniqueTag();
  auto bus = dfc::dds::DdsBus::Create(
      {.domain_id = domain,
       .config_xml_or_uri = dfc::dds::LocalConfigXml(tag, dfc::dds::kDefaultMaxParticipants),
       .tag = tag,
       .name = dfc::dds::ParticipantName(tag, "monitor", 77, 0)});
  ASSERT_TRUE(bus.ok()) << bus.status().message();
  auto acks = (*bus)->MakeSubscriber<dfc::transport::ReplayAck>();
  ASSERT_TRUE(acks.ok()) << acks.status().message();
  auto statuses = (*bus)->MakeSubscriber<dfc::transport::ProcessStatus>();
  ASSERT_TRUE(statuses.ok()) << statuses.status().message();
  std::map<std::uint32_t, double> resent;  // actor id -> the highest "resent" it reported
  auto read_statuses = [&] {
    std::vector<dfc::transport::ProcessStatus> got;
    (*statuses)->Take(got, 4096);
    for (const auto& st : got) {
      if (st.role != "actor") continue;
      for (const auto& [k, v] : st.metrics) {
        if (k == "resent") resent[st.id] = std::max(resent[st.id], v);
      }
    }
  };

  // Whatever failed, the logs that say why.
  struct DumpOnFailure {
    std::string launch_log, replay_log;
    ~DumpOnFailure() {
      if (!::testing::Test::HasFailure()) return;
      std::printf("--- %s\n%s\n--- %s (tail)\n%s\n", launch_log.c_str(), Slurp(launch_log).c_str(),
                  replay_log.c_str(), Tail(Slurp(replay_log), 4000).c_str());
    }
  } dump{dir.path() + "/launch.log", out + "/logs/replay.log"};
  LaunchGuard launch(Launch(Job(out, domain, 2, 200, 4000), dir.path() + "/launch.log", tag));
  const std::string snapshot = out + "/replay.dfcsnap";
  const std::vector<std::string> replay_cmd = {" replay ", "--snapshot", snapshot};
  std::mt19937 rng(seed);  // the kills' moments: seeded
  std::uniform_real_distribution<double> after_s(0.3, 2.0);
  std::size_t sent_before = 0;
  for (int trial = 0; trial < kills; ++trial) {
    // The online phase is on with this replay incarnation: batches sent since the last kill.
    ASSERT_TRUE(WaitFor(
        [&] {
          return Lines(out + "/actors/actor-0.sent") + Lines(out + "/actors/actor-1.sent") >
                 sent_before + 4;
        },
        180))
        << "trial " << trial << ": no online batches\n"
        << Slurp(dir.path() + "/launch.log");
    const pid_t victim = FindProcess(replay_cmd);
    ASSERT_GT(victim, 0) << "trial " << trial;
    if (trial == fsync_trial) {
      const double ms = KillJustAfterAGroupFsync(**acks, victim, 30);
      ASSERT_GE(ms, 0) << "no ack with a durable advance in 30 s";
      fsync_kill_ms.push_back(ms);
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(after_s(rng)));
      ASSERT_EQ(kill(victim, SIGKILL), 0) << "trial " << trial;
    }
    ASSERT_TRUE(WaitFor(
        [&] {
          const pid_t now = FindProcess(replay_cmd);
          return now > 0 && now != victim;
        },
        20))
        << "trial " << trial << ": the replay was not restarted";
    read_statuses();
    sent_before = Lines(out + "/actors/actor-0.sent") + Lines(out + "/actors/actor-1.sent");
  }
  // Statuses keep coming while the run finishes; the last ones stay in the reader.
  ASSERT_TRUE(WaitFor(
      [&] {
        read_statuses();
        return FindProcess(replay_cmd) < 0;
      },
      400))
      << Slurp(dir.path() + "/launch.log");
  ASSERT_EQ(launch.Wait(60), 0) << Slurp(dir.path() + "/launch.log");
  read_statuses();
  const std::string log = Slurp(dir.path() + "/launch.log");
  std::size_t restarts = 0;
  for (std::size_t at = 0;
       (at = log.find("replay was killed by signal 9", at)) != std::string::npos; ++at) {
    ++restarts;
  }
  EXPECT_EQ(restarts, static_cast<std::size_t>(kills)) << log;

  const std::map<Key, SentLine> sent = ReadSentLogs(out);
  const Held held = ReadHeld(snapshot);
  std::set<Key> listed;
  std::map<std::pair<std::uint32_t, std::uint32_t>, long> listed_rows;
  long rows = 0;
  for (const auto& [key, line] : sent) {
    listed.insert(key);
    listed_rows[{std::get<0>(key), std::get<1>(key)}] += line.rows;
    rows += line.rows;
  }
  ASSERT_GT(listed.size(), 20u);
  std::set<Key> lost, extra;
  std::set_difference(listed.begin(), listed.end(), held.keys.begin(), held.keys.end(),
                      std::inserter(lost, lost.end()));
  std::set_difference(held.keys.begin(), held.keys.end(), listed.begin(), listed.end(),
                      std::inserter(extra, extra.end()));
  EXPECT_TRUE(lost.empty()) << "sent, not held: " << Describe(lost) << "\n"
                            << Slurp(out + "/logs/replay.log");
  EXPECT_TRUE(extra.empty()) << "held, never sent: " << Describe(extra);
  EXPECT_EQ(held.rows, listed_rows);
  EXPECT_EQ(held.online_rows, rows);
  double launch_resent = 0;
  for (const auto& [id, n] : resent) launch_resent += n;
  total_resent += launch_resent;
  std::printf(
      "replay killed %d times: the actors logged %zu batches, %ld online rows; %.0f "
      "re-sent\n",
      kills, listed.size(), rows, launch_resent);
  std::fflush(stdout);  // before the next launch forks
}

// 5 seeded kills over two launches: the launcher gives up a child after 5 identical failures in a
// row within 30 s of each other (deploy/launcher/supervisor.h), and a replay SIGKILLed 5 times
// within seconds is one, so no launch here kills its replay more than 3 times.
TEST(NothingLostTest, TheReplayKilledFiveTimesOnlineLosesNoTransition) {
  std::vector<double> fsync_kill_ms;
  double total_resent = 0;
  KillTheReplayOnline(/*kills=*/3, /*fsync_trial=*/1, /*seed=*/2812, fsync_kill_ms, total_resent);
  if (HasFatalFailure()) return;
  KillTheReplayOnline(/*kills=*/2, /*fsync_trial=*/-1, /*seed=*/2813, fsync_kill_ms, total_resent);
  if (HasFatalFailure()) return;
  ASSERT_EQ(fsync_kill_ms.size(), 1u);
  EXPECT_LT(fsync_kill_ms[0], 100.0);  // the kill came within 100 ms of the fsync's ack
  // The re-sends were exercised: batches sent while the replay was down (or not yet durable when
  // it died) went again to its next incarnation.
  EXPECT_GT(total_resent, 0) << "no actor re-sent anything in 5 replay restarts";
  std::printf("the fsync-timed kill came %.2f ms after its ack\n", fsync_kill_ms[0]);
}

TEST(NothingLostTest, AnActorKilledMidEpisodeLosesOnlyItsUnsentPartialBatch) {
  dfc::testing::ScopedTempDir dir;
  const std::string out = dir.path() + "/run";
  LaunchGuard launch(Launch(Job(out, UniqueDomain(), 2, 200, 2000), dir.path() + "/launch.log"));
  const std::string log0 = out + "/actors/actor-0.sent";
  // Online, and actor 0 in the middle of an episode: its last line did not end one.
  auto last_line_done = [&] {
    const std::string text = Slurp(log0);
    if (text.size() < 2) return true;
    return text[text.size() - 2] == '1';
  };
  ASSERT_TRUE(WaitFor([&] { return Lines(log0) >= 3 && !last_line_done(); }, 180))
      << Slurp(dir.path() + "/launch.log");
  const pid_t victim = FindProcess({" actor ", "--id 0", "--sent-log " + log0});
  ASSERT_GT(victim, 0);
  ASSERT_EQ(kill(victim, SIGKILL), 0);
  ASSERT_EQ(launch.Wait(300), 0) << Slurp(dir.path() + "/launch.log");
  EXPECT_NE(Slurp(dir.path() + "/launch.log")
                .find("actor-0 was killed by signal 9; restarted (incarnation 1"),
            std::string::npos);

  const std::map<Key, SentLine> sent = ReadSentLogs(out);
  const Held held = ReadHeld(out + "/replay.dfcsnap");
  // Incarnation 0 of actor 0 is the killed one: its logged seqs are 0 .. last, contiguous.
  std::uint64_t last = 0;
  std::size_t killed_lines = 0;
  bool last_done = true;
  for (const auto& [key, line] : sent) {
    EXPECT_TRUE(held.keys.count(key)) << "sent, not held: " << Describe({key});
    if (std::get<0>(key) == 0 && std::get<1>(key) == 0) {
      last = std::get<2>(key);
      last_done = line.episode_done;
      ++killed_lines;
    }
  }
  ASSERT_GE(killed_lines, 3u);
  EXPECT_EQ(killed_lines, last + 1);
  EXPECT_FALSE(last_done) << "the kill was meant to land mid-episode";
  // What the replay holds of the killed incarnation: the logged seqs, none missing, and at most
  // the one batch that can be sent and not logged (the kill between the write and the line).
  const std::uint64_t next = held.next_seq.at({0u, 0u});
  EXPECT_GE(next, last + 1);
  EXPECT_LE(next, last + 2);
  for (std::uint64_t q = 0; q < next; ++q) EXPECT_TRUE(held.keys.count(Key{0, 0, q})) << q;
  // The restarted incarnation and the other actor lost nothing either: held == listed for them.
  for (const auto& key : held.keys) {
    if (std::get<0>(key) == 0 && std::get<1>(key) == 0) continue;
    EXPECT_TRUE(sent.count(key)) << "held, never sent: " << Describe({key});
  }
  EXPECT_TRUE(held.next_seq.count({0u, 1u})) << "the restarted actor sent nothing";
}

}  // namespace
