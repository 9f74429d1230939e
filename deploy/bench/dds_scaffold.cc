#include "deploy/bench/dds_scaffold.h"

#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "deploy/cli/command.h"
#include "learner/presets.h"

namespace dfc::deploy::bench_dds {

bool Wants(const Options& o, const char* name) {
  return std::find(o.cases.begin(), o.cases.end(), name) != o.cases.end();
}

StatusOr<Pair> MakePair(const Options& o, const Config& c, const std::string& what,
                        const std::string& writer_role, const std::string& reader_role) {
  const std::string tag = "dfc-bench-" + std::to_string(getpid()) + "-" + what + "-" + c.name;
  dds::DdsOptions options{
      .domain_id = o.domain,
      .config_xml_or_uri = dds::LocalConfigXml(tag, dds::kDefaultMaxParticipants, c.tuning),
      .tag = tag};
  if (c.secured) options.security_dir = o.security_dir;
  options.security_role = c.secured ? writer_role : "";
  DFC_ASSIGN_OR_RETURN(auto a, dds::DdsBus::Create(options));
  options.security_role = c.secured ? reader_role : "";
  DFC_ASSIGN_OR_RETURN(auto b, dds::DdsBus::Create(options));
  return Pair{std::move(a), std::move(b)};
}

StatusOr<std::unique_ptr<ScratchDir>> ScratchDir::Make() {
  std::string pattern = "/tmp/dfc-bench-dds-XXXXXX";
  if (::mkdtemp(pattern.data()) == nullptr) {
    return Status::Error("cannot create a directory under /tmp: " +
                         std::string(std::strerror(errno)));
  }
  return std::unique_ptr<ScratchDir>(new ScratchDir(pattern));
}

ScratchDir::~ScratchDir() {
  std::error_code ignored;  // best effort: a leftover scratch dir must not fail the bench
  std::filesystem::remove_all(path_, ignored);
}

namespace {

std::string LogTail(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return text.size() > 2000 ? text.substr(text.size() - 2000) : text;
}

}  // namespace

std::string DeadChild(Supervisor& sup, const std::string& log_dir) {
  sup.Poll();
  for (const ChildState& c : sup.children()) {
    if (!c.running) {
      return c.spec.name + " exited (code " + std::to_string(c.last_exit) + "); its log " +
             log_dir + "/" + c.spec.name + ".log ends:\n" +
             LogTail(log_dir + "/" + c.spec.name + ".log");
    }
  }
  return "";
}

DdsFlags RoleDds(const Options& o, const std::string& what) {
  DdsFlags f;
  f.domain = o.domain;
  f.tag = "dfc-bench-" + std::to_string(getpid()) + "-" + what;
  return f;
}

ChildSpec Child(std::string name, std::vector<std::string> args, const DdsFlags& dds) {
  const std::vector<std::string> extra = DdsArgs(dds);
  args.insert(args.end(), extra.begin(), extra.end());
  ChildSpec c;
  c.name = std::move(name);
  c.args = std::move(args);
  c.max_restarts = 0;
  return c;
}

StatusOr<learner::RunConfig> BenchConfig(const Options& o) {
  learner::RunConfig config = learner::DefaultRunConfig();
  config.mutable_agent()->set_agent(o.agent);
  for (const auto& p : o.presets) DFC_RETURN_IF_ERROR(learner::ApplyPreset(&config, p));
  for (const auto& s : o.sets) DFC_RETURN_IF_ERROR(learner::ApplyOverride(&config, s));
  DFC_RETURN_IF_ERROR(learner::Validate(config));
  return config;
}

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

std::string Join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) s += (s.empty() ? "" : ",") + std::to_string(x);
  return s;
}

void ReexecWithPassiveOpenMp() {
  if (std::getenv("OMP_WAIT_POLICY") != nullptr) return;
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  const std::string cmdline{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  std::vector<std::string> args;
  for (std::size_t at = 0; at < cmdline.size();) {
    const std::size_t end = cmdline.find('\0', at);
    args.push_back(cmdline.substr(at, end == std::string::npos ? std::string::npos : end - at));
    if (end == std::string::npos) break;
    at = end + 1;
  }
  if (args.empty()) return;
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::setenv("OMP_WAIT_POLICY", "passive", 1);
  std::fflush(nullptr);
  const std::string exe = SelfExe();
  ::execv(exe.c_str(), argv.data());
  std::fprintf(stderr, "dfc bench dds: could not restart with OMP_WAIT_POLICY=passive (%s)\n",
               std::strerror(errno));
}

}  // namespace dfc::deploy::bench_dds
