// Tests common/dds/config.{h,cc}'s ParticipantCap: how many participants a user's Cyclone config
// lets one host start, read from inline XML, file:// URIs and lists of them (the later wins),
// and "cannot say" where it cannot be read or does not apply.
#include "common/dds/config.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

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
  EXPECT_EQ(ParticipantCap("file://" + file), 6) << "a commented-out setting counted";
  EXPECT_EQ(ParticipantCap(LocalConfigXml("t", 50) + ",file://" + file), 6);
  EXPECT_EQ(ParticipantCap("file://" + file + "," + LocalConfigXml("t", 50)), 50);
}

TEST(ParticipantCapTest, CyclonesDefaultOfTenWhenAutoHasNoMaximum) {
  EXPECT_EQ(ParticipantCap("<Discovery><ParticipantIndex>auto</ParticipantIndex></Discovery>"), 10);
}

TEST(ParticipantCapTest, CannotSayWithoutAutoIndicesOrAReadableFile) {
  EXPECT_EQ(ParticipantCap(""), -1);
  EXPECT_EQ(ParticipantCap("<Discovery><ParticipantIndex>none</ParticipantIndex>"
                           "<MaxAutoParticipantIndex>3</MaxAutoParticipantIndex></Discovery>"),
            -1);
  EXPECT_EQ(ParticipantCap("file:///no/such/cyclonedds.xml"), -1);
}

}  // namespace
}  // namespace dfc::dds
