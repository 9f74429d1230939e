#include "common/dds/dds_bus.h"

#include "common/dds/config.h"
#include "common/dds/endpoints.h"
#include "common/dds/participant.h"
#include "common/dds/security.h"

namespace dfc::dds {

using transport::Publisher;
using transport::Subscriber;

StatusOr<std::unique_ptr<DdsBus>> DdsBus::Create(const DdsOptions& options) {
  DFC_ASSIGN_OR_RETURN(std::string config,
                       DomainConfig(options.config_xml_or_uri, options.tag, options.domain_id));
  if (!options.security_dir.empty()) {
    DFC_ASSIGN_OR_RETURN(auto files,
                         RoleSecurityFiles(options.security_dir, options.security_role));
    DFC_ASSIGN_OR_RETURN(auto security, SecurityConfigXml(files));
    config += "," + security;
  }
  DFC_ASSIGN_OR_RETURN(
      std::shared_ptr<Participant> participant,
      Participant::Create(options.domain_id, config, options.name, !options.security_dir.empty()));
  return std::unique_ptr<DdsBus>(new DdsBus(options, std::move(participant)));
}

DdsBus::DdsBus(DdsOptions options, std::shared_ptr<const Participant> participant)
    : options_(std::move(options)), participant_(std::move(participant)) {}

DdsBus::~DdsBus() = default;

#define DFC_DDS_TOPIC(Type, Name, Idl)                                                \
  StatusOr<std::unique_ptr<Publisher<transport::Type>>> DdsBus::Name##Publisher() {   \
    return DdsPublisher<transport::Type>::Create(participant_);                       \
  }                                                                                   \
  StatusOr<std::unique_ptr<Subscriber<transport::Type>>> DdsBus::Name##Subscriber() { \
    return DdsSubscriber<transport::Type>::Create(participant_);                      \
  }

DFC_TOPICS(DFC_DDS_TOPIC)

#undef DFC_DDS_TOPIC

}  // namespace dfc::dds
