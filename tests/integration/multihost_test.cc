// A multi-host run on one machine: two network namespaces joined by a veth pair stand for two
// hosts on one link. Replay and learner run in one (`dfc launch --roles replay,learner`), two
// actors in the other (`dfc launch --roles actors`), each side with its own copy of the shipped
// cluster config (deploy/cyclonedds-cluster.xml) edited as docs/multi-host.md tells a user to:
// the interface by name and the peers' addresses. The namespaces share nothing but the veth, so
// weights, transitions, statuses and evaluations can only have crossed that link, by unicast
// discovery with multicast off, as on a cluster.
//
// Creating namespaces needs root (or CAP_NET_ADMIN with a writable /run/netns) and iproute2's
// `ip`; without them the test skips, saying what failed. Everything it creates is removed at the
// end whatever the outcome: the processes left in its namespaces, the namespaces, the veth pair.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "tests/integration/launch_process.h"
#include "tests/integration/netns_shell.h"
#include "tests/integration/run_files.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using dfc::testing::ClusterConfig;
using dfc::testing::CmdResult;
using dfc::testing::CsvRows;
using dfc::testing::FindIp;
using dfc::testing::HasNetAdmin;
using dfc::testing::ReadCsv;
using dfc::testing::ReplayCounters;
using dfc::testing::Sh;
using dfc::testing::Slurp;

// Two network namespaces A and B joined by a veth pair (if_a in A with addr_a, if_b in B with
// addr_b, one /30), loopback and both ends up. The destructor SIGKILLs whatever still runs in
// either namespace and deletes them (deleting a namespace deletes the veth end in it, and with it
// the pair), so a failed or interrupted test leaves nothing behind.
class TwoHosts {
 public:
  explicit TwoHosts(std::string ip) : ip_(std::move(ip)) {
    const int pid = static_cast<int>(getpid());
    ns_a = "dfc-a-" + std::to_string(pid);
    ns_b = "dfc-b-" + std::to_string(pid);
    if_a = "dfcva" + std::to_string(pid % 10000000);  // interface names: at most 15 characters
    if_b = "dfcvb" + std::to_string(pid % 10000000);
    // 10.213.x.(4k+1, 4k+2)/30 from the pid: distinct for concurrent tests, although the
    // namespaces would keep even equal addresses apart.
    const std::string net = "10.213." + std::to_string(pid % 256) + ".";
    const int base = 4 * ((pid / 256) % 64);
    addr_a = net + std::to_string(base + 1);
    addr_b = net + std::to_string(base + 2);
  }
  TwoHosts(const TwoHosts&) = delete;
  TwoHosts& operator=(const TwoHosts&) = delete;

  // Empty when both hosts are up; else the command that failed and what it said.
  std::string Create() {
    if (std::string e = Step("netns add " + ns_a); !e.empty()) return e;
    made_a_ = true;
    if (std::string e = Step("netns add " + ns_b); !e.empty()) return e;
    made_b_ = true;
    if (std::string e = Step("link add " + if_a + " type veth peer name " + if_b); !e.empty())
      return e;
    made_veth_ = true;
    for (const std::string& cmd :
         {"link set " + if_a + " netns " + ns_a, "link set " + if_b + " netns " + ns_b,
          "-n " + ns_a + " addr add " + addr_a + "/30 dev " + if_a,
          "-n " + ns_b + " addr add " + addr_b + "/30 dev " + if_b,
          "-n " + ns_a + " link set lo up", "-n " + ns_b + " link set lo up",
          "-n " + ns_a + " link set " + if_a + " up", "-n " + ns_b + " link set " + if_b + " up"}) {
      if (std::string e = Step(cmd); !e.empty()) return e;
    }
    return "";
  }

  ~TwoHosts() {
    for (const auto& [made, ns] : {std::pair{made_a_, ns_a}, std::pair{made_b_, ns_b}}) {
      if (!made) continue;
      // Only processes this test started can be in its namespaces (children of its launchers
      // that outlived them, if any): each by its pid.
      std::istringstream pids(Sh(ip_ + " netns pids " + ns).output);
      for (long p; pids >> p;) kill(static_cast<pid_t>(p), SIGKILL);
      Sh(ip_ + " netns del " + ns);
    }
    // Still in this namespace only when moving it into A failed; gone with A otherwise.
    if (made_veth_) Sh(ip_ + " link del " + if_a + " 2>/dev/null");
  }

  // A file of a namespace's sysfs (`ip netns exec` mounts the namespace's own /sys).
  std::string SysFile(const std::string& ns, const std::string& path) const {
    return Sh(ip_ + " netns exec " + ns + " cat " + path).output;
  }

  std::string ns_a, ns_b, if_a, if_b, addr_a, addr_b;

 private:
  std::string Step(const std::string& args) {
    const CmdResult r = Sh(ip_ + " " + args);
    if (r.rc == 0) return "";
    const std::size_t end = r.output.find_last_not_of(" \n");
    return "'ip " + args +
           "' failed: " + r.output.substr(0, end == std::string::npos ? 0 : end + 1);
  }

  std::string ip_;
  bool made_a_ = false, made_b_ = false, made_veth_ = false;
};

// `ip netns exec NS dfc launch ARGS` in the background, output to `log`. `ip netns exec` execs
// the command in place, so the pid is the launcher's own: a SIGTERM to it stops its side of the
// run. The destructor stops a launcher still running (SIGTERM, then SIGKILL) and reaps it.
class Launcher {
 public:
  Launcher(const std::string& ip, const std::string& ns, const std::vector<std::string>& args,
           const std::string& log) {
    std::vector<std::string> argv_s = {ip, "netns", "exec", ns, DFC_BINARY, "launch"};
    argv_s.insert(argv_s.end(), args.begin(), args.end());
    pid_ = dfc::testing::SpawnLogged(std::move(argv_s), log);
  }
  Launcher(const Launcher&) = delete;
  Launcher& operator=(const Launcher&) = delete;
  ~Launcher() {
    if (pid_ > 0 && exit_code_ < 0) {
      kill(pid_, SIGTERM);
      if (Wait(30) < 0) {
        kill(pid_, SIGKILL);
        Wait(10);
      }
    }
  }

  // The exit code (128 + signal when killed), or -1 if it still runs after `seconds`.
  int Wait(double seconds) {
    if (exit_code_ >= 0 || pid_ <= 0) return exit_code_;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    do {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return exit_code_;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    } while (std::chrono::steady_clock::now() < deadline);
    return -1;
  }
  // SIGTERM (the launcher stops its children within its grace period), then the exit code.
  int Stop(double seconds) {
    if (exit_code_ < 0 && pid_ > 0) kill(pid_, SIGTERM);
    return Wait(seconds);
  }

 private:
  pid_t pid_ = -1;
  int exit_code_ = -1;
};

long long Counter(const std::string& text) {
  try {
    return std::stoll(text);
  } catch (...) {
    return -1;
  }
}

// The files of a `dfc security init` directory one host needs, as docs/security.md lists them:
// the CA certificate, the governance, and the identity of each role it runs plus the launcher's.
// Never the CA's key.
void CopyHostShare(const std::string& from, const std::string& to,
                   const std::vector<std::string>& roles) {
  fs::create_directories(to);
  for (const char* f : {"ca.pem", "governance.p7s"}) fs::copy_file(from + "/" + f, to + "/" + f);
  for (const auto& role : roles) {
    fs::copy(from + "/" + role, to + "/" + role, fs::copy_options::recursive);
  }
}

// The run below, on both hosts; `secured`: with `dfc launch --security`, each host holding only
// its share of the run's security directory.
void RunAcrossTheLink(bool secured) {
  const std::string how =
      "; run this test as root (or with CAP_NET_ADMIN) on a Linux host with iproute2 "
      "(apt-get install iproute2) and network namespaces";
  const std::string ip = FindIp();
  if (ip.empty()) GTEST_SKIP() << "iproute2's `ip` was not found (PATH, /usr/sbin, /sbin)" << how;
  if (geteuid() != 0 && !HasNetAdmin()) {
    GTEST_SKIP() << "not root and no CAP_NET_ADMIN: network namespaces cannot be made" << how;
  }
  // Before the hosts, so it outlives their cleanup (which ends anything still writing into it).
  dfc::testing::ScopedTempDir dir;
  TwoHosts hosts(ip);
  if (std::string e = hosts.Create(); !e.empty()) {
    GTEST_SKIP() << "cannot create the two network namespaces and their veth pair: " << e << how;
  }

  const std::string cfg_a = dir.File("cyclonedds-a.xml"), cfg_b = dir.File("cyclonedds-b.xml");
  for (const auto& [path, iface] : {std::pair{cfg_a, hosts.if_a}, std::pair{cfg_b, hosts.if_b}}) {
    const std::string xml = ClusterConfig(iface, {hosts.addr_a, hosts.addr_b});
    ASSERT_FALSE(xml.empty()) << "deploy/cyclonedds-cluster.xml lost its NetworkInterface, "
                                 "Peers or AllowMulticast=false (docs/multi-host.md edits them)";
    std::ofstream(path) << xml;
  }

  // One run across both hosts: the same domain, tag and training config on each side.
  const int pid = static_cast<int>(getpid());
  const std::string domain = std::to_string(20 + pid % 200);
  const std::string tag = "multihost-test-" + std::to_string(pid);
  const std::vector<std::string> job = {"--env",    "pointmaze-tworoute-v0",
                                        "--agent",  "fql",
                                        "--set",    "hidden_dims=64,64",
                                        "--set",    "batch_size=64",
                                        "--set",    "eval_every=200",
                                        "--set",    "eval_episodes=4",
                                        "--set",    "checkpoint_every=200",
                                        "--domain", domain,
                                        "--tag",    tag};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = job;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  std::vector<std::string> security_a, security_b;
  if (secured) {
    const std::string all = dir.File("security");
    ASSERT_EQ(
        std::system(
            (std::string(DFC_BINARY) + " security init --out " + all + " >/dev/null").c_str()),
        0);
    CopyHostShare(all, dir.File("security-a"), {"launcher", "replay", "learner"});
    CopyHostShare(all, dir.File("security-b"), {"launcher", "actor"});
    security_a = {"--security", dir.File("security-a")};
    security_b = {"--security", dir.File("security-b")};
  }
  auto with_security = [](std::vector<std::string> args, const std::vector<std::string>& extra) {
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  const std::string run_a = dir.File("run"), run_b = dir.File("run-b");
  const std::string log_a = dir.File("launch-a.log"), log_b = dir.File("launch-b.log");
  const auto t0 = std::chrono::steady_clock::now();
  Launcher learner_side(
      ip, hosts.ns_a,
      with_security(with({"--roles", "replay,learner", "--offline-steps", "200", "--online-steps",
                          "400", "--dds-config", "file://" + cfg_a, "--out", run_a}),
                    security_a),
      log_a);
  Launcher actor_side(ip, hosts.ns_b,
                      with_security(with({"--roles", "actors", "--actors", "2", "--actor-id-base",
                                          "0", "--dds-config", "file://" + cfg_b, "--out", run_b}),
                                    security_b),
                      log_b);

  // The learner side ends on its own once the learner is done; the actor side runs until told to
  // stop, as on a real cluster, and reports the interruption with 130.
  const int code_a = learner_side.Wait(300);
  const int code_b = actor_side.Stop(60);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("multi-host run: %.1f s (learner side exit %d, actor side exit %d)\n", seconds,
              code_a, code_b);
  const std::string logs = "--- learner side ---\n" + Slurp(log_a) + "--- actor side ---\n" +
                           Slurp(log_b) + "--- replay.log ---\n" +
                           Slurp(run_a + "/logs/replay.log");
  ASSERT_EQ(code_a, 0) << (code_a < 0 ? "the learner side ran past 300 s\n" : "") << logs;
  EXPECT_TRUE(code_b == 0 || code_b == 130) << code_b << "\n" << logs;

  // Each role ran where it was placed: actors only on B, replay and learner only on A.
  EXPECT_TRUE(fs::exists(run_b + "/logs/actor-0.log")) << logs;
  EXPECT_TRUE(fs::exists(run_b + "/logs/actor-1.log")) << logs;
  EXPECT_FALSE(fs::exists(run_a + "/logs/actor-0.log"));
  EXPECT_FALSE(fs::exists(run_b + "/logs/replay.log"));
  EXPECT_FALSE(fs::exists(run_b + "/logs/learner.log"));
  EXPECT_FALSE(fs::exists(run_b + "/data")) << "the actor side generated a dataset it never uses";

  // Both actors across the link evaluated the policy asked for, online (evaluations at 200, the
  // switch, then 400 and 600).
  const CsvRows eval = ReadCsv(run_a + "/eval.csv");
  ASSERT_FALSE(eval.rows.empty()) << Slurp(run_a + "/eval.csv") << logs;
  const std::size_t last = eval.rows.size() - 1;
  EXPECT_EQ(eval.At(last, "step"), 600) << Slurp(run_a + "/eval.csv");
  EXPECT_EQ(eval.At(last, "online"), 1);
  EXPECT_EQ(eval.At(last, "actors"), 2) << Slurp(run_a + "/eval.csv");
  EXPECT_GE(eval.At(last, "episodes"), 4);
  EXPECT_GE(eval.At(last, "policy_version"), 600);

  // Their transitions reached the replay, valid and once each, at the limiter's ratio: one learner
  // step per inserted transition over 400 online steps, within the error buffer (16) plus what
  // the two actors still held unsent (up to 64 rows each), as in launch_test.
  const auto c = ReplayCounters(run_a + "/logs/replay.log");
  ASSERT_FALSE(c.empty()) << logs;
  EXPECT_GT(c.at("limiter_inserts"), 0);
  EXPECT_GE(c.at("limiter_inserts"), 400 - 16 - 2 * 64);
  EXPECT_LE(c.at("limiter_inserts"), 400 + 16 + 2 * 64);
  EXPECT_EQ(c.at("rejected"), 0);
  EXPECT_EQ(c.at("duplicates"), 0);
  EXPECT_EQ(c.at("gaps"), 0);

  // And it all went over the veth: host A's end received and sent the run's traffic.
  const std::string stats = "/sys/class/net/" + hosts.if_a + "/statistics/";
  EXPECT_GT(Counter(hosts.SysFile(hosts.ns_a, stats + "rx_bytes")), 10000);
  EXPECT_GT(Counter(hosts.SysFile(hosts.ns_a, stats + "tx_bytes")), 10000);
}

TEST(MultiHostTest, ReplayAndLearnerOnOneHostActorsOnAnotherOverTheClusterConfig) {
  RunAcrossTheLink(false);
}

TEST(MultiHostTest, TheSameRunSecuredWithOnlyEachHostsShareOfTheCertificates) {
  RunAcrossTheLink(true);
}

}  // namespace
