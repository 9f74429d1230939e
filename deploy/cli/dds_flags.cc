#include "deploy/cli/dds_flags.h"

#include "common/dds/config.h"
#include "common/dds/participants.h"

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
}

StatusOr<std::unique_ptr<dds::DdsBus>> MakeBus(const DdsFlags& f, const std::string& role,
                                               std::uint32_t id, std::uint32_t incarnation) {
  return dds::DdsBus::Create({.domain_id = f.domain,
                              .config_xml_or_uri = f.config,
                              .tag = f.tag,
                              .name = dds::ParticipantName(f.tag, role, id, incarnation)});
}

StatusOr<std::string> ToolRecipe(const DdsFlags& f) {
  DFC_ASSIGN_OR_RETURN(auto config, dds::DomainConfig(f.config, f.tag, f.domain));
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
  return args;
}

}  // namespace dfc::deploy
