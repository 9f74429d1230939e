// Cyclone DDS configuration for dfc's buses: the tuned loopback config tests, benchmarks and
// single-host runs use, and the rules that turn a user's config into the one a DdsBus's domain is
// created with. Plain strings; no DDS headers, so the front end can print or write them.
//
// Why the tuning (docs/architecture.md, "Cyclone DDS settings"): with Cyclone's defaults a multi-MB
// sample (the policy weights) crawls at ~12 samples/s and 100+ ms because fragments overrun the
// socket receive buffer and are retransmitted; 64 KB messages and fragments, a 4 MiB receive buffer
// and a writer history high-water mark above the sample size bring it to ~1.5 ms.
#pragma once

#include <string>

#include "common/status.h"
#include "common/xml_escape.h"

namespace dfc::dds {

enum class Tuning {
  kLargeSamples,     // MaxMessageSize / FragmentSize 65000 B, 4 MiB socket buffers, WhcHigh 16 MiB
  kLibraryDefaults,  // only what loopback discovery needs: Cyclone's own sizes (for comparison)
};

// Participant indices a LocalConfigXml host offers when nobody says otherwise: each DdsBus takes
// one (one per process in a deployment; tests and benchmarks make several per process).
inline constexpr int kDefaultMaxParticipants = 32;
// The most participant indices one host can offer in one domain: the ports of index i are
// 7400 + 250 * domain + 10 + 2 * i and + 11, so beyond 120 indices a domain's ports run into the
// next domain's. `dfc launch` sizes its config up to this and refuses plans above it
// (deploy/cli/launch_plan.h, HostParticipants).
inline constexpr int kMaxParticipantsPerHost = 120;

// A complete <CycloneDDS><Domain id="any"> document for one host: loopback only, no multicast,
// unicast discovery of 127.0.0.1 over participant indices 0 .. max_participants - 1 (Cyclone's
// MaxAutoParticipantIndex = max_participants: it offers indices below the maximum), lease 2 s
// (above kDefaultMaxParticipants, a host of many processes: lease 10 s and SPDP announcements
// every 1 s instead of Cyclone's 30 s, so a participant starved past its lease or whose first
// announcement was lost is found again within a second; docs/multi-host.md), Discovery/Tag `tag`
// (processes with another tag never see each other; may be empty), and the `tuning` above. The
// socket receive buffer is requested with max= (not min=): on a kernel whose net.core.rmem_max is
// smaller the participant still starts, with what the kernel allows. deploy/cyclonedds-local.xml is
// the same document with comments.
std::string LocalConfigXml(const std::string& tag, int max_participants,
                           Tuning tuning = Tuning::kLargeSamples);

// The config string a DdsBus creates its Cyclone domain with: `config_xml_or_uri` (inline XML, a
// file://PATH URI, or a comma-separated list of them, as CYCLONEDDS_URI takes; empty: the
// CYCLONEDDS_URI environment variable, or LocalConfigXml(tag, kDefaultMaxParticipants) when that
// is unset) followed by a fragment that sets Discovery/ExternalDomainId to `domain_id` and, when
// `tag` is not empty, Discovery/Tag to `tag` (later settings win in Cyclone's config lists).
// Errors: a file:// config that cannot be read, and any <Domain id="N"> other than "any": each
// bus's domain has its own process-local id (participant.h), so such a config would be skipped.
StatusOr<std::string> DomainConfig(const std::string& config_xml_or_uri, const std::string& tag,
                                   int domain_id);

// How many participants a user's config lets one host start in one domain, when that can be read:
// the last Discovery/MaxAutoParticipantIndex in `config_xml_or_uri` (inline XML, file://PATH, or
// a comma-separated list of them; later documents win, as in Cyclone), Cyclone's default 9 when
// ParticipantIndex is auto and no maximum is given, and -1 when it cannot be said (no
// ParticipantIndex auto, an unreadable file): `dfc launch` then warns about nothing.
int ParticipantCap(const std::string& config_xml_or_uri);

// `config_xml_or_uri` (as DomainConfig takes it; empty: CYCLONEDDS_URI) followed by a fragment
// that sets General/AllowMulticast to true: discovery and data also go by multicast (Cyclone's
// default group 239.255.0.1, port 7401 + 250 * domain), so one policy sample crosses a LAN once
// per update instead of once per actor. Only for a network that forwards multicast between the
// hosts (a LAN or a bridge; docs/multi-host.md, "Multicast for the weights"). Errors: neither a
// config nor CYCLONEDDS_URI: the built-in config is loopback only, and Linux loopback has no
// multicast unless root turns it on, so the option would change nothing.
StatusOr<std::string> WithMulticast(const std::string& config_xml_or_uri);

using ::dfc::XmlEscape;  // common/xml_escape.h

}  // namespace dfc::dds
