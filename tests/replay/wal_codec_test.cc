// replay/wal_codec.h: a TransitionBatch through the write-ahead log's payload and back, every
// column of DFC_TRANSITION_COLUMNS (the test-only extra column too when it is compiled in), and
// payloads whose sizes do not add up refused with the problem named.
#include "replay/wal_codec.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "common/columns.h"
#include "common/rng.h"
#include "tests/support/alloc_counter.h"

namespace dfc::replay {
namespace {

transport::TransitionBatch RandomBatch(int rows, int obs, int action, std::uint64_t seed) {
  transport::TransitionBatch b;
  b.actor_id = 99;  // the key travels in the record header, not the payload
  b.policy_version = 1234567890123;
  b.obs_dim = obs;
  b.action_dim = action;
  b.rows = rows;
  const ColumnDims dims{.obs = static_cast<std::size_t>(obs),
                        .action = static_cast<std::size_t>(action)};
  Rng rng(seed);
#define DFC_FILL(name, width)                                 \
  b.name.resize(static_cast<std::size_t>(rows) * dims.width); \
  for (float& v : b.name) v = static_cast<float>(rng.Uniform(-10, 10));
  DFC_TRANSITION_COLUMNS(DFC_FILL)
#undef DFC_FILL
  // transport::Validate wants masks and terminals in {0, 1}.
  for (float& v : b.masks) v = v > 0 ? 1.0f : 0.0f;
  for (float& v : b.terminals) v = v > 5 ? 1.0f : 0.0f;
  transport::Seal(b);
  return b;
}

TEST(WalCodecTest, EveryColumnRoundTrips) {
  for (const auto& [rows, obs, action] :
       std::vector<std::tuple<int, int, int>>{{64, 29, 8}, {64, 4, 2}, {1, 1, 1}, {0, 3, 2}}) {
    SCOPED_TRACE(std::to_string(rows) + " rows, obs " + std::to_string(obs));
    const transport::TransitionBatch in = RandomBatch(rows, obs, action, 7 + rows);
    std::vector<std::uint8_t> payload;
    EncodeWalPayload(in, payload);
    const WalKey key{.actor_id = 3, .incarnation = 5, .seq = 77};
    transport::TransitionBatch out;
    const Status s = DecodeWalPayload(key, payload.data(), payload.size(), out);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(out.actor_id, 3u);
    EXPECT_EQ(out.incarnation, 5u);
    EXPECT_EQ(out.seq, 77u);
    EXPECT_EQ(out.policy_version, in.policy_version);
    EXPECT_EQ(out.obs_dim, obs);
    EXPECT_EQ(out.action_dim, action);
    EXPECT_EQ(out.rows, rows);
    EXPECT_EQ(out.checksum, in.checksum);
#define DFC_SAME(name, width) EXPECT_EQ(out.name, in.name) << #name;
    DFC_TRANSITION_COLUMNS(DFC_SAME)
#undef DFC_SAME
    if (rows > 0) {
      const Status valid = transport::Validate(out, obs, action);
      EXPECT_TRUE(valid.ok()) << valid.message();
    }
  }
}

TEST(WalCodecTest, EncodeAndDecodeReuseTheirBuffersOnceWarm) {
  const transport::TransitionBatch in = RandomBatch(64, 29, 8, 1);
  std::vector<std::uint8_t> payload;
  transport::TransitionBatch out;
  EncodeWalPayload(in, payload);
  ASSERT_TRUE(DecodeWalPayload({}, payload.data(), payload.size(), out).ok());
  testing::ScopedAllocCounter counter;
  for (int i = 0; i < 10; ++i) {
    EncodeWalPayload(in, payload);
    ASSERT_TRUE(DecodeWalPayload({}, payload.data(), payload.size(), out).ok());
  }
  EXPECT_EQ(counter.count(), 0);
}

TEST(WalCodecTest, SizesThatDoNotAddUpAreErrorsNamingTheProblem) {
  const transport::TransitionBatch in = RandomBatch(8, 5, 3, 2);
  std::vector<std::uint8_t> payload;
  EncodeWalPayload(in, payload);
  const WalKey key{.actor_id = 4, .incarnation = 2, .seq = 9};
  transport::TransitionBatch out;

  // One float short, one float over.
  for (const std::ptrdiff_t delta : {-4, 4}) {
    std::vector<std::uint8_t> p = payload;
    p.resize(static_cast<std::size_t>(static_cast<std::ptrdiff_t>(p.size()) + delta));
    const Status s = DecodeWalPayload(key, p.data(), p.size(), out);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("do not add up"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find("actor 4 incarnation 2 seq 9"), std::string::npos) << s.message();
    EXPECT_NE(s.message().find(std::to_string(p.size()) + " bytes"), std::string::npos);
  }
  // Rows that promise far more than the payload holds (no overflow, no allocation of them).
  {
    std::vector<std::uint8_t> p = payload;
    const std::int32_t rows = 0x7fffffff;
    std::memcpy(p.data() + 16, &rows, 4);
    const Status s = DecodeWalPayload(key, p.data(), p.size(), out);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("need more"), std::string::npos) << s.message();
  }
  // Shorter than the fixed part.
  {
    const Status s = DecodeWalPayload(key, payload.data(), 10, out);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("shorter than its"), std::string::npos) << s.message();
  }
  // Another build's column list.
  {
    std::vector<std::uint8_t> p = payload;
    const std::uint32_t columns = kNumTransitionColumns + 1;
    std::memcpy(p.data() + 24, &columns, 4);
    const Status s = DecodeWalPayload(key, p.data(), p.size(), out);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("transition columns, this build has"), std::string::npos)
        << s.message();
  }
  // Dims that cannot be.
  {
    std::vector<std::uint8_t> p = payload;
    const std::int32_t obs = 0;
    std::memcpy(p.data() + 8, &obs, 4);
    const Status s = DecodeWalPayload(key, p.data(), p.size(), out);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.message().find("dims must be positive"), std::string::npos) << s.message();
  }
}

}  // namespace
}  // namespace dfc::replay
