// Tests common/dds/config.{h,cc}'s ParticipantCap: how many participants a user's Cyclone config
// lets one host start, read from inline XML, file:// URIs and lists of them (the later wins),
// and "cannot say" where it cannot be read or does not apply.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/config.h"
#include "common/dds/dds_bus.h"
#include "tests/support/temp_dir.h"

namespace dfc::dds {
namespace {

TEST(ParticipantCapTest, ReadsTheBuiltInConfigsSize) {
  EXPECT_EQ(ParticipantCap(LocalConfigXml("t", 4)), 4);
  EXPECT_EQ(ParticipantCap(LocalConfigXml("t", kMaxParticipantsPerHost)), 120);
}

TEST(ParticipantCapTest, TheLastDocumentOfAListWinsAndFilesAreRead) {
  testing::ScopedTempDir dir;
  const std::string file = dir.File("cyclonedds.xml");
  std::ofstream(file) << "<CycloneDDS><Domain id=\"any\"><Discovery>"
                         "<!-- <MaxAutoParticipantIndex>99</MaxAutoParticipantIndex> -->"
                         "<ParticipantIndex>auto</ParticipantIndex>"
                         "<MaxAutoParticipantIndex>5</MaxAutoParticipantIndex>"
                         "</Discovery></Domain></CycloneDDS>";
  EXPECT_EQ(ParticipantCap("file://" + file), 5) << "a commented-out setting counted";
  EXPECT_EQ(ParticipantCap(LocalConfigXml("t", 50) + ",file://" + file), 5);
  EXPECT_EQ(ParticipantCap("file://" + file + "," + LocalConfigXml("t", 50)), 50);
}

TEST(ParticipantCapTest, CyclonesDefaultOfNineWhenAutoHasNoMaximum) {
  EXPECT_EQ(ParticipantCap("<Discovery><ParticipantIndex>auto</ParticipantIndex></Discovery>"), 9);
}

TEST(ParticipantCapTest, CannotSayWithoutAutoIndicesOrAReadableFile) {
  EXPECT_EQ(ParticipantCap(""), -1);
  EXPECT_EQ(ParticipantCap("<Discovery><ParticipantIndex>none</ParticipantIndex>"
                           "<MaxAutoParticipantIndex>3</MaxAutoParticipantIndex></Discovery>"),
            -1);
  EXPECT_EQ(ParticipantCap("file:///no/such/cyclonedds.xml"), -1);
}

// The size is what Cyclone lets start: LocalConfigXml(tag, n) gives exactly n participants of one
// host and domain an index, the (n + 1)-th fails with "Failed to find a free participant index".
// Real Cyclone on loopback; each bus is its own domain instance and takes its own index.
TEST(LocalConfigXmlTest, LetsExactlyItsNumberOfParticipantsStartOnOneHost) {
  const std::string tag = "config-size-" + std::to_string(getpid());
  const int domain = 20 + static_cast<int>(getpid()) % 200;
  // The larger size first: a failed creation keeps index n's ports bound in this process (seen
  // with Cyclone 0.10), which would take one of the next, larger round's indices.
  for (const int n : {5, 3}) {
    std::vector<std::unique_ptr<DdsBus>> buses;
    for (int i = 0; i < n; ++i) {
      auto bus = DdsBus::Create(
          {.domain_id = domain, .config_xml_or_uri = LocalConfigXml(tag, n), .tag = tag});
      ASSERT_TRUE(bus.ok()) << "participant " << i + 1 << " of " << n << ": "
                            << bus.status().message();
      buses.push_back(std::move(bus).value());
    }
    EXPECT_FALSE(DdsBus::Create(
                     {.domain_id = domain, .config_xml_or_uri = LocalConfigXml(tag, n), .tag = tag})
                     .ok())
        << "participant " << n + 1 << " started under a config of " << n;
  }
  // The largest size Cyclone takes (the port arithmetic's 120 indices) starts a participant.
  EXPECT_TRUE(DdsBus::Create({.domain_id = domain,
                              .config_xml_or_uri = LocalConfigXml(tag, kMaxParticipantsPerHost),
                              .tag = tag})
                  .ok());
}

}  // namespace
}  // namespace dfc::dds
