#include "common/dds/config.h"

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>

#include "common/check.h"

namespace dfc::dds {
namespace {

// Every <Domain id="..."> in `xml` must say "any" (or have no id): see DomainConfig.
Status CheckDomainIds(const std::string& xml, const std::string& where) {
  static const std::regex kDomainId(R"re(<Domain\b[^>]*\b[Ii][Dd]\s*=\s*["']([^"']*)["'])re");
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), kDomainId);
       it != std::sregex_iterator(); ++it) {
    const std::string id = (*it)[1].str();
    if (id != "any") {
      return Status::Error(
          where + ": <Domain id=\"" + id +
          "\"> would be ignored: dfc gives every bus its own process-local Cyclone domain and "
          "sets the network domain id through Discovery/ExternalDomainId (the --domain option). "
          "Write <Domain id=\"any\"> instead");
    }
  }
  return Status::Ok();
}

// The contents of every file:// URI in `config`, checked like inline XML.
Status CheckConfigFiles(const std::string& config) {
  static const std::regex kFileUri(R"(file://([^,<\s]+))");
  for (auto it = std::sregex_iterator(config.begin(), config.end(), kFileUri);
       it != std::sregex_iterator(); ++it) {
    const std::string path = (*it)[1].str();
    std::ifstream in(path);
    if (!in) {
      return Status::Error("Cyclone DDS config " + path +
                           ": cannot be read (give an existing file as file:///absolute/path)");
    }
    std::stringstream text;
    text << in.rdbuf();
    DFC_RETURN_IF_ERROR(CheckDomainIds(text.str(), "Cyclone DDS config " + path));
  }
  return Status::Ok();
}

// `config` with every file:// URI replaced by its file's contents, in place (for reading settings
// in order); false when a file cannot be read.
bool InlineConfigFiles(const std::string& config, std::string& text) {
  static const std::regex kFileUri(R"(file://([^,<\s]+))");
  text.clear();
  std::size_t from = 0;
  for (auto it = std::sregex_iterator(config.begin(), config.end(), kFileUri);
       it != std::sregex_iterator(); ++it) {
    text += config.substr(from, static_cast<std::size_t>(it->position()) - from);
    std::ifstream in((*it)[1].str());
    if (!in) return false;
    std::stringstream contents;
    contents << in.rdbuf();
    text += contents.str();
    from = static_cast<std::size_t>(it->position() + it->length());
  }
  text += config.substr(from);
  return true;
}

}  // namespace

int ParticipantCap(const std::string& config_xml_or_uri) {
  std::string text;
  if (!InlineConfigFiles(config_xml_or_uri, text)) return -1;
  // Comments may hold examples; only the settings count.
  static const std::regex kComment(R"(<!--[\s\S]*?-->)");
  text = std::regex_replace(text, kComment, "");
  static const std::regex kMax(
      R"(<MaxAutoParticipantIndex>\s*(\d{1,9})\s*</MaxAutoParticipantIndex>)");
  static const std::regex kIndex(R"(<ParticipantIndex>\s*([^<\s]*)\s*</ParticipantIndex>)");
  std::string index;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kIndex);
       it != std::sregex_iterator(); ++it) {
    index = (*it)[1].str();
  }
  if (index != "auto") return -1;
  int cap = 9;  // Cyclone's default MaxAutoParticipantIndex; it offers indices 0 .. max - 1
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kMax); it != std::sregex_iterator();
       ++it) {
    cap = std::stoi((*it)[1].str());
  }
  return cap;
}

std::string LocalConfigXml(const std::string& tag, int max_participants, Tuning tuning) {
  // Port numbers are 7400 + 250 * domain + 2 * index + 11 at most: beyond index 119 one domain's
  // ports run into the next one's.
  DFC_CHECK(max_participants >= 1 && max_participants <= kMaxParticipantsPerHost)
      << "max_participants " << max_participants << " outside 1 .. " << kMaxParticipantsPerHost;
  const bool tuned = tuning == Tuning::kLargeSamples;
  std::string xml =
      "<CycloneDDS><Domain id=\"any\">"
      "<General>"
      "<Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
      "<AllowMulticast>false</AllowMulticast>";
  if (tuned) xml += "<MaxMessageSize>65500B</MaxMessageSize><FragmentSize>65000B</FragmentSize>";
  xml +=
      "</General>"
      "<Discovery>"
      "<ParticipantIndex>auto</ParticipantIndex>"
      // Cyclone tries indices 0 .. MaxAutoParticipantIndex - 1 (measured: a maximum of 3 lets 3
      // participants start, the 4th finds no free index), so the maximum is the count.
      "<MaxAutoParticipantIndex>" +
      std::to_string(max_participants) +
      "</MaxAutoParticipantIndex>"
      "<Peers><Peer address=\"127.0.0.1\"/></Peers>"
      // More participants than the default on one host means many processes sharing its cores:
      // a lease of 10 s and announcements every 1 s (docs/multi-host.md, "Many processes per
      // host"; measured: with 2 s and Cyclone's 30 s, 9 of 64 actors on one 2-core host had not
      // found the replay after 250 s).
      "<LeaseDuration>" +
      std::string(max_participants > kDefaultMaxParticipants
                      ? "10s</LeaseDuration><SPDPInterval>1s</SPDPInterval>"
                      : "2s</LeaseDuration>") +
      // Topics announced on the wire too, so DDS tools (listtopics, the cyclonedds CLI's ls)
      // list dfc's topics; see docs/architecture.md, "Cyclone DDS settings".
      "<EnableTopicDiscoveryEndpoints>true</EnableTopicDiscoveryEndpoints>";
  if (!tag.empty()) xml += "<Tag>" + XmlEscape(tag) + "</Tag>";
  xml += "</Discovery>";
  if (tuned) {
    xml +=
        "<Internal>"
        "<SocketReceiveBufferSize max=\"4MiB\"/>"
        "<SocketSendBufferSize max=\"4MiB\"/>"
        "<Watermarks><WhcHigh>16MiB</WhcHigh></Watermarks>"
        "</Internal>";
  }
  xml += "</Domain></CycloneDDS>";
  return xml;
}

StatusOr<std::string> DomainConfig(const std::string& config_xml_or_uri, const std::string& tag,
                                   int domain_id) {
  // Ports 7400 + 250 * id + ... must stay below 65536.
  if (domain_id < 0 || domain_id > 232) {
    return Status::Error("DDS domain id " + std::to_string(domain_id) +
                         " outside 0 .. 232 (Cyclone maps ids to UDP ports 7400 + 250 * id)");
  }
  std::string base = config_xml_or_uri;
  if (base.empty()) {
    const char* env = std::getenv("CYCLONEDDS_URI");
    base = env != nullptr && *env != '\0' ? std::string(env)
                                          : LocalConfigXml(tag, kDefaultMaxParticipants);
  }
  DFC_RETURN_IF_ERROR(CheckDomainIds(base, "Cyclone DDS config"));
  DFC_RETURN_IF_ERROR(CheckConfigFiles(base));
  std::string config =
      base + ",<Discovery><ExternalDomainId>" + std::to_string(domain_id) + "</ExternalDomainId>";
  if (!tag.empty()) config += "<Tag>" + XmlEscape(tag) + "</Tag>";
  return config + "</Discovery>";
}

StatusOr<std::string> WithMulticast(const std::string& config_xml_or_uri) {
  std::string base = config_xml_or_uri;
  if (base.empty()) {
    const char* env = std::getenv("CYCLONEDDS_URI");
    if (env != nullptr) base = env;
  }
  if (base.empty()) {
    return Status::Error(
        "multicast needs a config for the network it is to use: the built-in one is loopback "
        "only, which has no multicast. Give --dds-config file:///path/to/cyclonedds-cluster.xml "
        "(edited as docs/multi-host.md says) or drop --dds-multicast");
  }
  // Later settings win in Cyclone's config lists, so this overrides the file's "false".
  return base + ",<General><AllowMulticast>true</AllowMulticast></General>";
}

}  // namespace dfc::dds
