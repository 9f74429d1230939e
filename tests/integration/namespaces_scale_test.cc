// 64 actors over the multi-host path (issue 28): four network namespaces of 16 actors each and a
// fifth with the replay and the learner stand for five hosts on one LAN, joined by a Linux bridge
// in a sixth (the switch). Each "host" runs `dfc launch` with its share of the roles and its own
// copy of the shipped cluster config (deploy/cyclonedds-cluster.xml: its interface, every host in
// Peers, multicast off), as docs/multi-host.md tells a user. Every actor must join: each actor
// host's launcher reports 16/16, and the learner host's launcher sees all 64 actors' statuses
// across the bridge; the run then finishes, its transitions valid.
//
// Needs root (or CAP_NET_ADMIN) and iproute2's `ip`; skips otherwise, saying why. Everything it
// makes is removed whatever the outcome: the processes in its namespaces, the namespaces (with
// them the veths and the bridge). Labelled slow (minutes on 2 cores).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "replay/snapshot.h"
#include "tests/integration/launch_process.h"
#include "tests/integration/netns_shell.h"
#include "tests/integration/run_files.h"
#include "tests/support/temp_dir.h"

namespace {

using dfc::testing::FindIp;
using dfc::testing::ReplayCounters;
using dfc::testing::Sh;
using dfc::testing::Slurp;

constexpr int kHosts = 4;
constexpr int kActorsPerHost = 16;

// Namespaces host-0 .. host-4 and a switch namespace with a bridge; host k's veth end has
// 10.214.X.(k+1)/24 and its peer end is a bridge port. The destructor SIGKILLs what still runs
// in the namespaces and deletes them, and with them every veth and the bridge.
class Lan {
 public:
  explicit Lan(std::string ip) : ip_(std::move(ip)) {
    const int pid = static_cast<int>(getpid());
    prefix_ = "dfc-s" + std::to_string(pid) + "-";
    net_ = "10.214." + std::to_string(pid % 256) + ".";
    for (int k = 0; k <= kHosts; ++k) {
      ns.push_back(prefix_ + std::to_string(k));
      iface.push_back("dsh" + std::to_string(k) + "-" + std::to_string(pid % 100000));
      addr.push_back(net_ + std::to_string(k + 1));
    }
  }
  Lan(const Lan&) = delete;
  Lan& operator=(const Lan&) = delete;
  ~Lan() {
    for (const std::string& n : made_) {
      std::istringstream pids(Sh(ip_ + " netns pids " + n).output);
      for (long p; pids >> p;) kill(static_cast<pid_t>(p), SIGKILL);
      Sh(ip_ + " netns del " + n);
    }
  }

  // Empty when the LAN is up; else the command that failed and what it said.
  std::string Create() {
    const std::string sw = prefix_ + "sw";
    const int pid = static_cast<int>(getpid());
    for (const std::string& n : ns) {
      if (std::string e = Step("netns add " + n); !e.empty()) return e;
      made_.push_back(n);
    }
    if (std::string e = Step("netns add " + sw); !e.empty()) return e;
    made_.push_back(sw);
    if (std::string e = Step("-n " + sw + " link add br0 type bridge"); !e.empty()) return e;
    if (std::string e = Step("-n " + sw + " link set br0 up"); !e.empty()) return e;
    for (int k = 0; k <= kHosts; ++k) {
      const std::string port = "dss" + std::to_string(k) + "-" + std::to_string(pid % 100000);
      // Made inside the switch namespace, so a failure half-way leaves nothing in this one.
      for (const std::string& cmd :
           {"-n " + sw + " link add " + port + " type veth peer name " + iface[k] + " netns " +
                ns[k],
            "-n " + sw + " link set " + port + " master br0 up",
            "-n " + ns[k] + " addr add " + addr[k] + "/24 dev " + iface[k],
            "-n " + ns[k] + " link set lo up", "-n " + ns[k] + " link set " + iface[k] + " up"}) {
        if (std::string e = Step(cmd); !e.empty()) return e;
      }
    }
    return "";
  }

  std::vector<std::string> ns, iface, addr;

 private:
  std::string Step(const std::string& args) {
    const auto [rc, out] = Sh(ip_ + " " + args);
    return rc == 0 ? "" : "'ip " + args + "' failed: " + out;
  }
  std::string ip_, prefix_, net_;
  std::vector<std::string> made_;
};

// `ip netns exec NS dfc launch ARGS` in the background (the pid is the launcher's: `ip netns
// exec` execs in place); stopped (SIGTERM, then SIGKILL) and reaped when destroyed.
class Launcher {
 public:
  Launcher(const std::string& ip, const std::string& ns, const std::vector<std::string>& args,
           const std::string& log) {
    std::vector<std::string> argv = {ip, "netns", "exec", ns, DFC_BINARY, "launch"};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = dfc::testing::SpawnLogged(std::move(argv), log);
  }
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;
  ~Launcher() {
    if (Stop(30) < 0) {
      kill(pid_, SIGKILL);
      Wait(10);
    }
  }
  // The exit code, or -1 while it still runs after `seconds`.
  int Wait(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (code_ < 0 && pid_ > 0) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() > deadline) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return code_;
  }
  int Stop(double seconds) {
    if (code_ < 0 && pid_ > 0) kill(pid_, SIGTERM);
    return Wait(seconds);
  }

 private:
  pid_t pid_ = -1;
  int code_ = -1;
};

// Host `interface`'s copy of the shipped cluster config (netns_shell.h's edits), and one more.
std::string ClusterConfig(const std::string& interface, const std::vector<std::string>& peers) {
  std::string xml = dfc::testing::ClusterConfig(interface, peers);
  // A congested network's edit (docs/multi-host.md, "Many processes per host"): here one 2-core
  // machine holds five hosts' 70 processes, whose threads starve for seconds. With the 2 s lease
  // and Cyclone's 30 s SPDP interval only 44-51 of the 64 actors had joined after 330 s (twice):
  // a participant whose announcements are lost or whose lease lapses under that load is found
  // again only at the next SPDP round. A 10 s lease and a 1 s SPDP interval: all joined in 52 s.
  const std::regex lease("<LeaseDuration>[^<]*</LeaseDuration>");
  if (!std::regex_search(xml, lease)) return "";
  return std::regex_replace(xml, lease,
                            "<LeaseDuration>10s</LeaseDuration><SPDPInterval>1s</SPDPInterval>");
}

TEST(NamespacesScaleTest, FourHostsOfSixteenActorsAllJoinTheLearnerHostOverABridge) {
  const std::string how = "; run it as root (or with CAP_NET_ADMIN) with iproute2 installed";
  const std::string ip = FindIp();
  if (ip.empty()) GTEST_SKIP() << "iproute2's `ip` was not found" << how;
  if (geteuid() != 0) GTEST_SKIP() << "not root: network namespaces cannot be made" << how;
  dfc::testing::ScopedTempDir dir;  // before the LAN, so it outlives the processes' cleanup
  Lan lan(ip);
  if (std::string e = lan.Create(); !e.empty()) {
    GTEST_SKIP() << "cannot create the namespaces, veths and bridge: " << e << how;
  }
  const int pid = static_cast<int>(getpid());
  const std::string domain = std::to_string(20 + pid % 200);
  const std::string tag = "scale-ns-" + std::to_string(pid);
  auto job = [&](int k, std::vector<std::string> extra) {
    const std::string cfg = dir.File("cyclonedds-" + std::to_string(k) + ".xml");
    std::ofstream(cfg) << ClusterConfig(lan.iface[k], lan.addr);
    std::vector<std::string> a = {"--env",        "pointmaze-tworoute-v0",
                                  "--agent",      "fql",
                                  "--set",        "hidden_dims=64,64",
                                  "--set",        "batch_size=64",
                                  "--set",        "eval_every=200",
                                  "--set",        "eval_episodes=4",
                                  "--domain",     domain,
                                  "--tag",        tag,
                                  "--dds-config", "file://" + cfg};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  ASSERT_FALSE(ClusterConfig("x", {}).empty()) << "deploy/cyclonedds-cluster.xml lost its "
                                                  "NetworkInterface or Peers (multi-host.md)";

  // The actor hosts first; the learner host once each has seen its 16 actors join, so the run's
  // short online phase finds all 64.
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<Launcher>> actor_hosts;
  std::vector<std::string> actor_logs;
  for (int k = 1; k <= kHosts; ++k) {
    actor_logs.push_back(dir.File("launch-" + std::to_string(k) + ".log"));
    actor_hosts.push_back(std::make_unique<Launcher>(
        ip, lan.ns[k],
        job(k, {"--roles", "actors", "--actors", std::to_string(kActorsPerHost), "--actor-id-base",
                std::to_string(kActorsPerHost * (k - 1)), "--out",
                dir.File("run-" + std::to_string(k))}),
        actor_logs.back()));
  }
  auto all_joined = [&] {
    for (const auto& log : actor_logs) {
      if (Slurp(log).find("actors 16/16") == std::string::npos) return false;
    }
    return true;
  };
  while (!all_joined() && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(330)) {
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  const double joined_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::string logs;
  for (const auto& log : actor_logs) logs += "--- " + log + " ---\n" + Slurp(log);
  ASSERT_TRUE(all_joined()) << "not every actor host reported 16/16 within 330 s\n" << logs;

  const std::string run = dir.File("run-0"), log0 = dir.File("launch-0.log");
  Launcher learner_host(ip, lan.ns[0],
                        job(0, {"--roles", "replay,learner", "--offline-steps", "200",
                                "--online-steps", "3000", "--out", run}),
                        log0);
  const int code = learner_host.Wait(200);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& host : actor_hosts) EXPECT_EQ(host->Stop(60), 130);
  const std::string text0 = Slurp(log0);
  std::printf(
      "4 x 16 actors: every actor host reported 16/16 after %.1f s; run done after %.1f s\n",
      joined_s, seconds);
  ASSERT_EQ(code, 0) << text0 << Slurp(run + "/logs/replay.log");
  // The learner host's launcher heard every actor of the other four hosts.
  EXPECT_NE(text0.find("| 64 actor(s) of other hosts"), std::string::npos) << text0;
  const auto c = ReplayCounters(run + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << Slurp(run + "/logs/replay.log");
  EXPECT_GT(c.at("limiter_inserts"), 0);
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_EQ(c.at("duplicates"), 0);
  EXPECT_EQ(c.at("gaps"), 0);
  // And every one of them inserted: the replay's final snapshot holds a stream with rows from each.
  const auto header = dfc::replay::ReadSnapshotHeader(run + "/replay.dfcsnap");
  ASSERT_TRUE(header.ok()) << header.status().message();
  std::set<std::uint32_t> inserted;
  for (const auto& stream : header->sequence().streams()) {
    if (stream.rows() > 0) inserted.insert(stream.actor_id());
  }
  EXPECT_EQ(inserted.size(), static_cast<std::size_t>(kHosts * kActorsPerHost));
}

}  // namespace
