#include "deploy/cli/dds_flags.h"

#include <cstdlib>
#include <filesystem>

#include "common/dds/config.h"
#include "common/dds/participants.h"
#include "common/dds/security.h"

namespace dfc::deploy {

void AddDdsFlags(CLI::App& cmd, DdsFlags& f) {
  cmd.add_option("--domain", f.domain, "DDS domain id shared by the run's processes")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd.add_option("--tag", f.tag,
                 "Discovery tag: only processes with the same tag see each other (runs on one "
                 "machine stay apart)");
  cmd.add_option("--dds-config", f.config,
                 "Cyclone DDS config (file://PATH or XML) instead of the built-in loopback one; "
                 "see deploy/cyclonedds-cluster.xml for several hosts");
  cmd.add_option("--dds-participants", f.participants,
                 "Participant indices of the built-in loopback config on this host (default " +
                     std::to_string(dds::kDefaultMaxParticipants) +
                     "): one per dfc process there; `dfc launch` sizes it for its own processes "
                     "and prints it for `dfc monitor`. Ignored with --dds-config or "
                     "CYCLONEDDS_URI")
      ->check(CLI::Range(1, dds::kMaxParticipantsPerHost));
  cmd.add_flag("--dds-multicast", f.multicast,
               "Multicast for discovery and data on the network of --dds-config (a LAN that "
               "forwards it): the policy crosses it once per update, not once per actor; see "
               "docs/multi-host.md. Default: unicast only");
  cmd.add_option("--security", f.security,
                 "DDS Security directory from `dfc security init`: authenticated, access-"
                 "controlled and encrypted (see docs/security.md)");
}

bool UsesBuiltInConfig(const DdsFlags& f) {
  const char* env = std::getenv("CYCLONEDDS_URI");
  return f.config.empty() && (env == nullptr || *env == '\0');
}

StatusOr<std::string> BaseConfig(const DdsFlags& f) {
  // Multicast is switched on after the user's config (the built-in one is loopback only, and
  // WithMulticast refuses it).
  if (f.multicast) return dds::WithMulticast(f.config);
  if (!f.config.empty() || !UsesBuiltInConfig(f)) return f.config;  // DomainConfig reads the env
  if (f.participants > 0) return dds::LocalConfigXml(f.tag, f.participants);
  return std::string();
}

StatusOr<std::unique_ptr<dds::DdsBus>> MakeBus(const DdsFlags& f, const std::string& role,
                                               std::uint32_t id, std::uint32_t incarnation) {
  DFC_ASSIGN_OR_RETURN(std::string config, BaseConfig(f));
  return dds::DdsBus::Create({.domain_id = f.domain,
                              .config_xml_or_uri = std::move(config),
                              .tag = f.tag,
                              .name = dds::ParticipantName(f.tag, role, id, incarnation),
                              .security_dir = f.security,
                              .security_role = role});
}

StatusOr<std::string> ToolRecipe(const DdsFlags& f, const std::string& role) {
  DFC_ASSIGN_OR_RETURN(const std::string base, BaseConfig(f));
  DFC_ASSIGN_OR_RETURN(auto config, dds::DomainConfig(base, f.tag, f.domain));
  if (!f.security.empty()) {
    DFC_ASSIGN_OR_RETURN(auto files, dds::RoleSecurityFiles(f.security, role));
    DFC_ASSIGN_OR_RETURN(auto security, dds::SecurityConfigXml(files));
    config += "," + security;
  }
  std::string quoted;  // single-quoted for a POSIX shell: ' becomes '\''
  for (char c : config) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  const std::string d = std::to_string(f.domain);
  return "export CYCLONEDDS_URI='" + quoted + "'\n" + "# then, in that shell: cyclonedds ps -i " +
         d + "   cyclonedds ls -i " + d + "   ddsperf -i " + d + " -D 5 sub\n";
}

std::vector<std::string> DdsArgs(const DdsFlags& f) {
  std::vector<std::string> args = {"--domain", std::to_string(f.domain)};
  if (!f.tag.empty()) args.insert(args.end(), {"--tag", f.tag});
  if (!f.config.empty()) args.insert(args.end(), {"--dds-config", f.config});
  if (f.participants > 0) {
    args.insert(args.end(), {"--dds-participants", std::to_string(f.participants)});
  }
  if (f.multicast) args.push_back("--dds-multicast");
  if (!f.security.empty()) {
    args.insert(args.end(), {"--security", std::filesystem::absolute(f.security).string()});
  }
  return args;
}

}  // namespace dfc::deploy
