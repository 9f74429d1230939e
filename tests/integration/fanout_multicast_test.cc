// The multicast option on a LAN: four network namespaces stand for four hosts on one Linux bridge
// (in a fifth namespace, multicast snooping off so the bridge floods multicast as a plain switch
// does): a policy writer (`dfc bench dds-writer`) in one, a reader (`dfc bench dds-reader`) in each
// of the other three, each with its own copy of the shipped cluster config edited as
// docs/multi-host.md says (its interface, every host as a peer). Five versions of the paper-size
// policy (3.25 MB); the writer exits 0 only when every reader took every version. The writer's
// interface counter (tx_bytes of its veth) over those five updates shows what crossed the wire:
//   unicast (the default)    one copy per reader per update: at least 2.5 x 3.25 MB per update;
//   --dds-multicast          one copy per update: under 2 x 3.25 MB per update.
// The margins leave room for discovery, heartbeats and retransmits (multicast read 1.03-1.27
// copies here, the more retransmits the busier the cores; unicast 3.08-3.30); the counts are
// bytes, not times. The writer's own summary (Write call and publish-to-last-reader medians) is
// printed.
//
// Needs root (or CAP_NET_ADMIN with a writable /run/netns) and iproute2's `ip`; skips with the
// reason otherwise. Whatever the outcome, the destructor kills what runs in its namespaces and
// deletes them (the veth ends and the bridge go with them).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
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

using dfc::testing::ClusterConfig;
using dfc::testing::CmdResult;
using dfc::testing::FindIp;
using dfc::testing::HasNetAdmin;
using dfc::testing::Sh;
using dfc::testing::Slurp;

constexpr int kReaders = 3;
constexpr int kRounds = 5;
constexpr double kSampleBytes = 3246112;  // the paper-size policy's floats

// Hosts 0..3 (0 the writer), each a namespace with one veth end (iface[i], addr[i] in one /24),
// the other end on a bridge in namespace `bridge_ns`.
class BridgedHosts {
 public:
  explicit BridgedHosts(std::string ip) : ip_(std::move(ip)) {
    const int pid = static_cast<int>(getpid());
    bridge_ns = "dfc-fb-" + std::to_string(pid);
    const std::string net = "10.214." + std::to_string(pid % 256) + ".";
    for (int i = 0; i <= kReaders; ++i) {
      ns.push_back("dfc-f" + std::to_string(i) + "-" + std::to_string(pid));
      iface.push_back("dfch" + std::to_string(i) + std::to_string(pid % 1000000));
      port.push_back("dfcb" + std::to_string(i) + std::to_string(pid % 1000000));
      addr.push_back(net + std::to_string(i + 1));
    }
  }
  BridgedHosts(const BridgedHosts&) = delete;
  BridgedHosts& operator=(const BridgedHosts&) = delete;

  // Empty when all is up; else the command that failed and what it said.
  std::string Create() {
    if (std::string e = AddNs(bridge_ns); !e.empty()) return e;
    for (const std::string& cmd : {"-n " + bridge_ns + " link add br0 type bridge mcast_snooping 0",
                                   "-n " + bridge_ns + " link set br0 up"}) {
      if (std::string e = Step(cmd); !e.empty()) return e;
    }
    for (int i = 0; i <= kReaders; ++i) {
      if (std::string e = AddNs(ns[i]); !e.empty()) return e;
      if (std::string e = Step("link add " + iface[i] + " type veth peer name " + port[i]);
          !e.empty()) {
        return e;
      }
      made_veth_.push_back(iface[i]);
      for (const std::string& cmd :
           {"link set " + iface[i] + " netns " + ns[i],
            "link set " + port[i] + " netns " + bridge_ns,
            "-n " + bridge_ns + " link set " + port[i] + " master br0",
            "-n " + bridge_ns + " link set " + port[i] + " up",
            "-n " + ns[i] + " addr add " + addr[i] + "/24 dev " + iface[i],
            "-n " + ns[i] + " link set lo up", "-n " + ns[i] + " link set " + iface[i] + " up"}) {
        if (std::string e = Step(cmd); !e.empty()) return e;
      }
    }
    return "";
  }

  ~BridgedHosts() {
    for (const std::string& n : made_ns_) {
      // Only processes this test started can be in its namespaces: each by its pid.
      std::istringstream pids(Sh(ip_ + " netns pids " + n).output);
      for (long p; pids >> p;) kill(static_cast<pid_t>(p), SIGKILL);
      Sh(ip_ + " netns del " + n);
    }
    // A veth end still here only when moving it failed; gone with its namespace otherwise.
    for (const std::string& v : made_veth_) Sh(ip_ + " link del " + v + " 2>/dev/null");
  }

  long long TxBytes(int host) const {
    const CmdResult r = Sh(ip_ + " netns exec " + ns[host] + " cat /sys/class/net/" + iface[host] +
                           "/statistics/tx_bytes");
    try {
      return std::stoll(r.output);
    } catch (...) {
      return -1;
    }
  }

  std::string bridge_ns;
  std::vector<std::string> ns, iface, port, addr;

 private:
  std::string AddNs(const std::string& n) {
    if (std::string e = Step("netns add " + n); !e.empty()) return e;
    made_ns_.push_back(n);
    return "";
  }
  std::string Step(const std::string& args) {
    const CmdResult r = Sh(ip_ + " " + args);
    if (r.rc == 0) return "";
    return "'ip " + args + "' failed: " + r.output;
  }

  std::string ip_;
  std::vector<std::string> made_ns_, made_veth_;
};

struct Fanout {
  int writer_rc = -1;
  std::string writer_output;
  double copies_per_update = 0;  // writer tx bytes per update / sample bytes
  nlohmann::json summary;
};

// The readers in their namespaces, then the writer in its own, timed by the writer's tx_bytes.
Fanout RunFanout(const BridgedHosts& hosts, const std::string& dir,
                 const std::vector<std::string>& configs, bool multicast, const std::string& ip) {
  const std::string mode = multicast ? "multicast" : "unicast";
  const std::string tag = "fanout-mc-" + std::to_string(getpid()) + "-" + mode;
  const std::string domain = std::to_string(20 + getpid() % 200);
  std::vector<std::string> dds = {"--domain", domain, "--tag", tag};
  if (multicast) dds.push_back("--dds-multicast");
  std::vector<pid_t> readers;
  std::string files;
  for (int i = 1; i <= kReaders; ++i) {
    const std::string out = dir + "/" + mode + "-reader-" + std::to_string(i) + ".txt";
    files += (files.empty() ? "" : ",") + out;
    std::vector<std::string> argv = {
        ip,      "netns", "exec",         hosts.ns[i],           DFC_BINARY, "bench", "dds-reader",
        "--out", out,     "--dds-config", "file://" + configs[i]};
    argv.insert(argv.end(), dds.begin(), dds.end());
    readers.push_back(dfc::testing::SpawnLogged(
        argv, dir + "/" + mode + "-reader-" + std::to_string(i) + ".log"));
  }
  Fanout f;
  const long long before = hosts.TxBytes(0);
  std::string cmd = ip + " netns exec " + hosts.ns[0] + " " + DFC_BINARY +
                    " bench dds-writer --reader-logs " + files + " --rounds " +
                    std::to_string(kRounds) + " --dds-config file://" + configs[0];
  for (const auto& a : dds) cmd += " " + a;
  const CmdResult w = Sh(cmd);
  const long long after = hosts.TxBytes(0);
  f.writer_rc = w.rc;
  f.writer_output = w.output;
  f.copies_per_update = static_cast<double>(after - before) / kRounds / kSampleBytes;
  std::istringstream lines(w.output);
  for (std::string line; std::getline(lines, line);) {
    if (line.find("fanout_summary") != std::string::npos) f.summary = nlohmann::json::parse(line);
  }
  for (pid_t p : readers) kill(p, SIGTERM);
  for (pid_t p : readers) {
    int status = 0;
    for (int i = 0; i < 100 && waitpid(p, &status, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (waitpid(p, &status, WNOHANG) == 0) {
      kill(p, SIGKILL);
      waitpid(p, &status, 0);
    }
  }
  return f;
}

TEST(FanoutMulticastTest, MulticastSendsOneCopyPerUpdateUnicastOnePerReader) {
  const std::string how =
      "; run this test as root (or with CAP_NET_ADMIN) on a Linux host with iproute2 "
      "(apt-get install iproute2) and network namespaces";
  const std::string ip = FindIp();
  if (ip.empty())
    GTEST_SKIP() << "iproute2's `ip` was not found in /usr/sbin, /sbin, /usr/bin" << how;
  if (geteuid() != 0 && !HasNetAdmin()) {
    GTEST_SKIP() << "not root and no CAP_NET_ADMIN: network namespaces cannot be made" << how;
  }
  dfc::testing::ScopedTempDir dir;  // before the hosts: it outlives their cleanup
  BridgedHosts hosts(ip);
  if (std::string e = hosts.Create(); !e.empty()) {
    GTEST_SKIP() << "cannot create the namespaces and their bridge: " << e << how;
  }
  std::vector<std::string> configs;
  for (int i = 0; i <= kReaders; ++i) {
    const std::string xml = ClusterConfig(hosts.iface[i], hosts.addr);
    ASSERT_FALSE(xml.empty()) << "deploy/cyclonedds-cluster.xml lost its NetworkInterface or "
                                 "Peers (docs/multi-host.md edits them)";
    configs.push_back(dir.path() + "/cyclonedds-" + std::to_string(i) + ".xml");
    std::ofstream(configs.back()) << xml;
  }

  const Fanout unicast = RunFanout(hosts, dir.path(), configs, false, ip);
  ASSERT_EQ(unicast.writer_rc, 0) << "unicast: not every reader took every version:\n"
                                  << unicast.writer_output;
  const Fanout multicast = RunFanout(hosts, dir.path(), configs, true, ip);
  ASSERT_EQ(multicast.writer_rc, 0) << "multicast: not every reader took every version:\n"
                                    << multicast.writer_output;
  std::printf("unicast:   %.2f copies of the policy per update on the writer's wire; %s\n",
              unicast.copies_per_update, unicast.summary.dump().c_str());
  std::printf("multicast: %.2f copies of the policy per update on the writer's wire; %s\n",
              multicast.copies_per_update, multicast.summary.dump().c_str());
  EXPECT_GE(unicast.copies_per_update, kReaders - 0.5) << "unicast should send one copy per reader";
  EXPECT_LT(multicast.copies_per_update, 2.0) << "multicast should send one copy per update";
}

}  // namespace
