// What the network-namespace tests share (multihost_test, fanout_multicast_test,
// namespaces_scale_test): finding iproute2's `ip`, running a shell command for its exit code and
// output, telling whether this process may create namespaces (for the skip message), and the
// shipped cluster config as a user edits it for one host.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/integration/run_files.h"

#ifndef DFC_SOURCE_DIR
#error "netns_shell.h reads the shipped cluster config: define DFC_SOURCE_DIR for the test"
#endif

namespace dfc::testing {

// iproute2's `ip` on PATH or in the usual system directories; "" when there is none.
inline std::string FindIp() {
  std::vector<std::string> dirs;
  std::stringstream path(std::getenv("PATH") != nullptr ? std::getenv("PATH") : "");
  for (std::string d; std::getline(path, d, ':');) dirs.push_back(d);
  dirs.insert(dirs.end(), {"/usr/sbin", "/sbin", "/usr/bin", "/bin"});
  for (const auto& d : dirs) {
    const std::string p = d + "/ip";
    if (!d.empty() && access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

struct CmdResult {
  int rc = -1;
  std::string output;  // stdout and stderr
};

// `command` through the shell. Only for names the tests make up (no quoting needed).
inline CmdResult Sh(const std::string& command) {
  CmdResult r;
  std::FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p) != nullptr) r.output += buf;
  const int status = pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Whether this process holds CAP_NET_ADMIN (bit 12 of CapEff), for the skip message.
inline bool HasNetAdmin() {
  std::istringstream in(Slurp("/proc/self/status"));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("CapEff:", 0) == 0) {
      return (std::stoull(line.substr(7), nullptr, 16) >> 12) & 1;
    }
  }
  return false;
}

// The shipped cluster template (DFC_SOURCE_DIR/deploy/cyclonedds-cluster.xml) with the two edits
// docs/multi-host.md names: the interface (by name) and the Peers list (every host; a host's own
// entry is harmless, the template says). Everything else, multicast off and the tuning included,
// stays as shipped, so the tests test the template a user copies. Empty when the template no
// longer has those parts (or multicast is no longer off in it).
inline std::string ClusterConfig(const std::string& interface,
                                 const std::vector<std::string>& peers) {
  std::string xml = Slurp(std::string(DFC_SOURCE_DIR) + "/deploy/cyclonedds-cluster.xml");
  const std::regex iface(R"(<NetworkInterface name="[^"]*"\s*/>)");
  const std::regex peer_list(R"(<Peers>[\s\S]*?</Peers>)");
  if (!std::regex_search(xml, iface) || !std::regex_search(xml, peer_list) ||
      xml.find("<AllowMulticast>false</AllowMulticast>") == std::string::npos) {
    return "";
  }
  std::string peer_xml = "<Peers>";
  for (const auto& p : peers) peer_xml += "<Peer address=\"" + p + "\"/>";
  peer_xml += "</Peers>";
  xml = std::regex_replace(xml, iface, "<NetworkInterface name=\"" + interface + "\"/>");
  return std::regex_replace(xml, peer_list, peer_xml);
}

}  // namespace dfc::testing
