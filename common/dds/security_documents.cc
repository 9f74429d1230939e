#include "common/dds/security_documents.h"

#include "common/check.h"

namespace dfc::dds {
namespace {

constexpr const char* kPolicy = "dfc_policy";
constexpr const char* kTransitions = "dfc_transitions";
constexpr const char* kSampleRequest = "dfc_sample_request";
constexpr const char* kSampleBatch = "dfc_sample_batch";
constexpr const char* kStatus = "dfc_status";
constexpr const char* kControl = "dfc_control";
constexpr const char* kEvalRequest = "dfc_eval_request";
constexpr const char* kEvalResult = "dfc_eval_result";
constexpr const char* kReplayAck = "dfc_replay_ack";

std::string Topics(const std::vector<std::string>& names) {
  std::string out = "<topics>";
  for (const auto& n : names) out += "<topic>" + n + "</topic>";
  return out + "</topics>";
}

}  // namespace

const std::vector<std::string>& SecurityRoles() {
  static const std::vector<std::string> kRoles = {"launcher", "replay", "learner", "actor",
                                                  "monitor"};
  return kRoles;
}

RoleTopics TopicsOfRole(const std::string& role) {
  // Exactly the endpoints each role's process creates (learner_process.cc, actor_process.cc,
  // replay/replay_process.cc, launch_cmd.cc, monitor_cmd.cc), plus the learner's right to write
  // control.
  if (role == "learner") {
    return {{kPolicy, kSampleRequest, kStatus, kControl, kEvalRequest},
            {kSampleBatch, kStatus, kControl, kEvalResult}};
  }
  if (role == "actor") {
    return {{kTransitions, kStatus, kEvalResult},
            {kPolicy, kStatus, kControl, kEvalRequest, kReplayAck}};
  }
  if (role == "replay") {
    return {{kSampleBatch, kStatus, kReplayAck}, {kTransitions, kSampleRequest}};
  }
  if (role == "launcher") return {{kStatus}, {kStatus}};
  if (role == "monitor") {
    return {{},
            {kPolicy, kTransitions, kSampleRequest, kSampleBatch, kStatus, kControl, kEvalRequest,
             kEvalResult, kReplayAck}};
  }
  DFC_CHECK(false) << "no DDS Security role '" << role << "'";
  return {};
}

std::string RoleSubject(const std::string& role) { return "CN=dfc " + role + ",O=dfc"; }

std::string RoleSubjectForOpenssl(const std::string& role) { return "/O=dfc/CN=dfc " + role; }

std::string GovernanceXml() {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- dfc's governance: written by `dfc security init`, signed by the run's CA (governance.p7s). -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string PermissionsXml(const std::string& role, const std::string& not_before,
                           const std::string& not_after) {
  const RoleTopics t = TopicsOfRole(role);
  std::string rule = "<domains><id_range><min>0</min><max>230</max></id_range></domains>";
  if (!t.publish.empty()) rule += "\n        <publish>" + Topics(t.publish) + "</publish>";
  if (!t.subscribe.empty()) rule += "\n        <subscribe>" + Topics(t.subscribe) + "</subscribe>";
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- dfc's permissions of role ')" +
         role + R"(': written by `dfc security init`, signed by the run's CA. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="dfc_)" +
         role + R"(">
      <subject_name>)" +
         RoleSubject(role) + R"(</subject_name>
      <validity><not_before>)" +
         not_before + "</not_before><not_after>" + not_after + R"(</not_after></validity>
      <allow_rule>
        )" +
         rule + R"(
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
}

}  // namespace dfc::dds
