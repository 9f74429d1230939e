// DdsBus: the transport::Bus of common/transport/bus.h over Cyclone DDS, across processes and
// hosts, with the per-topic semantics of bus.h's table (QoS in qos.h).
//
// One DdsBus is one Cyclone domain instance and one participant (participant.h): made from
// DdsOptions, it joins network domain `domain_id` with the config `config_xml_or_uri` and the
// Discovery/Tag `tag` (config.h's DomainConfig says how they combine). Buses with the same domain
// id and tag discover each other, in one process or many; any other pair never does. Every
// Publisher / Subscriber it makes owns its own DDS writer or reader (endpoints.h) and keeps the
// participant alive, so they may outlive the bus.
//
// Discovery takes a few milliseconds on loopback (up to the SPDP interval when a peer starts
// later): wait for matched() before writing to a volatile topic that must be heard.
// Thread-safety: as bus.h; the factories may be called from any thread.
#pragma once

#include <memory>
#include <string>

#include "common/status.h"
#include "common/transport/bus.h"

namespace dfc::dds {

class Participant;

struct DdsOptions {
  int domain_id = 0;              // the DDS domain on the network, 0 .. 232
  std::string config_xml_or_uri;  // inline XML, file://PATH, or a list; empty: see DomainConfig
  std::string tag;                // Discovery/Tag: only buses with the same tag meet; may be empty
  // The participant's entity name and USER_DATA, e.g. "dfc/<tag>/learner/0/0" (ParticipantName
  // in participants.h); empty: none.
  std::string name;
  // DDS Security (security.h): a security directory and the role whose identity and permissions
  // the participant takes from it ("learner", "actor", ...). Empty: no security. When set, a bus
  // is secured or not created at all.
  std::string security_dir;
  std::string security_role;
};

class DdsBus final : public transport::Bus {
 public:
  // Errors: a bad domain id or config (config.h), a bad security file (security.h names it), or
  // Cyclone refusing the domain (its reason is printed on stderr; the message says so).
  static StatusOr<std::unique_ptr<DdsBus>> Create(const DdsOptions& options);
  ~DdsBus() override;

#define DFC_DDS_TOPIC(Type, Name, Idl)                                                         \
  StatusOr<std::unique_ptr<transport::Publisher<transport::Type>>> Name##Publisher() override; \
  StatusOr<std::unique_ptr<transport::Subscriber<transport::Type>>> Name##Subscriber() override;
  DFC_TOPICS(DFC_DDS_TOPIC)
#undef DFC_DDS_TOPIC

  const DdsOptions& options() const { return options_; }
  // The bus's participant, for code in common/dds that reads Cyclone's built-in topics through it
  // (participants.h). Participant is an incomplete type outside common/dds, so this exposes no
  // DDS to the bus's users.
  const std::shared_ptr<const Participant>& participant() const { return participant_; }

 private:
  DdsBus(DdsOptions options, std::shared_ptr<const Participant> participant);

  DdsOptions options_;
  std::shared_ptr<const Participant> participant_;
};

}  // namespace dfc::dds
