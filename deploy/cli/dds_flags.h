// The DDS flags of every networked command (replay, learner, actor, launch, monitor):
//   --domain D       the DDS domain id on the network (0 .. 232); processes of one run share it
//   --tag T          Cyclone's Discovery/Tag: only processes with the same tag meet, so runs on
//                    one machine stay apart even in one domain
//   --dds-config C   a Cyclone config (file://PATH or inline XML) replacing the built-in tuned
//                    loopback one; deploy/cyclonedds-cluster.xml is the template for several hosts
//   --dds-participants N  participant indices the built-in loopback config offers on this host
//                    (1 .. 120; default 32); `dfc launch` sizes it from its plan and passes it
//                    to its children; ignored when --dds-config or CYCLONEDDS_URI gives a config
//   --dds-multicast  discovery and data by multicast too, on the network of --dds-config (a LAN):
//                    one policy sample crosses it once per update, not once per actor
//                    (docs/multi-host.md, "Multicast for the weights"); off: unicast only
//   --security DIR   DDS Security with the run's directory from `dfc security init`: the process
//                    authenticates with its role's certificate, obeys its role's permissions, and
//                    encrypts everything it sends (docs/security.md); never falls back to plain
#pragma once

#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "common/dds/dds_bus.h"
#include "common/status.h"

namespace dfc::deploy {

struct DdsFlags {
  int domain = 0;
  std::string tag;
  std::string config;
  bool multicast = false;  // dds::WithMulticast over `config`
  std::string security;    // a security directory; empty: none
  int participants = 0;    // > 0: the built-in config's participant indices (--dds-participants)
};

void AddDdsFlags(CLI::App& cmd, DdsFlags& flags);
// The environment that makes DDS tools join the run of `flags`: Cyclone's CLI (cyclonedds ps/ls/
// subscribe), ddsperf and the C examples read their config from CYCLONEDDS_URI, which must carry
// dfc's settings and the run's tag (the domain id they take with -i). Lines a user pastes into a
// shell, the first "export CYCLONEDDS_URI='...'". With --security, the tools join as `role`
// (normally "monitor": read-only). Errors: as DomainConfig's, and a bad security file.
StatusOr<std::string> ToolRecipe(const DdsFlags& flags, const std::string& role = "monitor");

// The bus of the flags' domain, config and tag, its participant named for `role` `id` (the
// incarnation a restarted actor counts up): "dfc/<tag>/<role>/<id>/<incarnation>" on the wire.
// With --security it takes `role`'s identity and permissions from the directory.
StatusOr<std::unique_ptr<dds::DdsBus>> MakeBus(const DdsFlags& flags, const std::string& role,
                                               std::uint32_t id = 0, std::uint32_t incarnation = 0);
// The config a bus of `flags` starts from (dds::DomainConfig's first argument): with
// --dds-multicast, --dds-config (or CYCLONEDDS_URI) with multicast switched on after it (an error
// without either: dds::WithMulticast); else --dds-config as given; else CYCLONEDDS_URI when set;
// else, with --dds-participants, the built-in loopback config sized to it; else "" (the built-in
// config at its default size).
StatusOr<std::string> BaseConfig(const DdsFlags& flags);
// Whether `flags` leave the config to dfc's built-in one (no --dds-config, no CYCLONEDDS_URI): only
// then does --dds-participants size anything.
bool UsesBuiltInConfig(const DdsFlags& flags);
// The flags as command-line arguments, for the launcher's children.
std::vector<std::string> DdsArgs(const DdsFlags& flags);

}  // namespace dfc::deploy
