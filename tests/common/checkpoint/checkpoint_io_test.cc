// Checkpoint files: exact round trips (a 20M-float tensor included, past Protobuf's old 64 MB
// limit), pruning to keep_last, latest-by-step selection, and refusal of corrupt, truncated,
// foreign and missing files with errors that name the file.
#include "common/checkpoint/checkpoint_io.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace dfc::checkpoint {
namespace {

namespace fs = std::filesystem;

Checkpoint Sample(std::int64_t step) {
  Checkpoint ckpt;
  ckpt.set_step(step);
  ckpt.set_config_text("agent: \"dfc\"\nbatch_size: 256\n");
  ckpt.set_created_by("checkpoint_io_test");
  ckpt.set_rng_state(std::string("\x00\x01\xff\x7f rng", 8));
  const std::vector<float> w = {1.5f, -2.25f, 3.0f, 0.0f, 1e-30f, -7.0f};
  AddTensor(&ckpt, "critic/0/weight", w, {2, 3});
  AddTensor(&ckpt, "critic/0/bias", std::vector<float>{0.5f, -0.5f});
  SetCounter(&ckpt, "step", step);
  SetCounter(&ckpt, "updates", 2 * step);
  return ckpt;
}

std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(CheckpointIo, RoundTripKeepsEveryField) {
  testing::ScopedTempDir dir;
  const Checkpoint ckpt = Sample(1000);
  ASSERT_TRUE(WriteCheckpoint(ckpt, dir.path()).ok());
  const std::string path = dir.File("checkpoints/ckpt-0000001000.pb");
  EXPECT_EQ(CheckpointPath(dir.path(), 1000), path);
  ASSERT_TRUE(fs::exists(path));

  StatusOr<Checkpoint> read = ReadCheckpoint(path);
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->version(), kCheckpointVersion);  // stamped although Sample left it at 0
  EXPECT_EQ(read->step(), 1000);
  EXPECT_EQ(read->config_text(), ckpt.config_text());
  EXPECT_EQ(read->created_by(), "checkpoint_io_test");
  EXPECT_EQ(read->rng_state(), ckpt.rng_state());
  EXPECT_EQ(read->rng_state().size(), 8u);

  const Tensor* w = FindTensor(*read, "critic/0/weight");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(std::vector<std::int64_t>(w->shape().begin(), w->shape().end()),
            (std::vector<std::int64_t>{2, 3}));
  std::vector<float> weight(6);
  ASSERT_TRUE(ReadTensor(*read, "critic/0/weight", weight).ok());
  EXPECT_EQ(weight, (std::vector<float>{1.5f, -2.25f, 3.0f, 0.0f, 1e-30f, -7.0f}));
  std::vector<float> bias(2);
  ASSERT_TRUE(ReadTensor(*read, "critic/0/bias", bias).ok());
  EXPECT_EQ(bias, (std::vector<float>{0.5f, -0.5f}));
  EXPECT_EQ(FindTensor(*read, "critic/0/bias")->shape_size(), 1);
  EXPECT_EQ(FindTensor(*read, "critic/0/bias")->shape(0), 2);

  StatusOr<std::int64_t> updates = GetCounter(*read, "updates");
  ASSERT_TRUE(updates.ok());
  EXPECT_EQ(*updates, 2000);
  // Reading through the run directory gives the same message.
  StatusOr<Checkpoint> via_dir = ReadCheckpoint(dir.path());
  ASSERT_TRUE(via_dir.ok()) << via_dir.status().message();
  EXPECT_EQ(via_dir->SerializeAsString(), read->SerializeAsString());
}

TEST(CheckpointIo, LargeTensorPassesProtobufSizeLimit) {
  testing::ScopedTempDir dir;
  constexpr std::size_t kFloats = 20'000'000;  // 80 MB, past the historical 64 MB parse limit
  std::vector<float> big(kFloats);
  for (std::size_t i = 0; i < kFloats; ++i) big[i] = static_cast<float>(i % 100003) * 0.25f;
  Checkpoint ckpt;
  ckpt.set_step(5);
  AddTensor(&ckpt, "big", big);
  ASSERT_TRUE(WriteCheckpoint(ckpt, dir.path()).ok());
  EXPECT_GT(fs::file_size(CheckpointPath(dir.path(), 5)), 80'000'000u);
  ckpt.Clear();

  StatusOr<Checkpoint> read = ReadCheckpoint(dir.path());
  ASSERT_TRUE(read.ok()) << read.status().message();
  std::vector<float> out(kFloats);
  ASSERT_TRUE(ReadTensor(*read, "big", out).ok());
  EXPECT_TRUE(out == big);
}

TEST(CheckpointIo, KeepLastPrunesOldest) {
  testing::ScopedTempDir dir;
  for (std::int64_t step : {100, 200, 300, 400, 500}) {
    ASSERT_TRUE(WriteCheckpoint(Sample(step), dir.path(), /*keep_last=*/2).ok());
  }
  EXPECT_EQ(Names(dir.File("checkpoints")),
            (std::vector<std::string>{"ckpt-0000000400.pb", "ckpt-0000000500.pb"}));
  // keep_last <= 0 keeps everything.
  ASSERT_TRUE(WriteCheckpoint(Sample(600), dir.path(), 0).ok());
  ASSERT_TRUE(WriteCheckpoint(Sample(700), dir.path(), 0).ok());
  EXPECT_EQ(Names(dir.File("checkpoints")).size(), 4u);
}

TEST(CheckpointIo, KeepLastNeverDeletesTheCheckpointJustWritten) {
  // A run restarted from an older step writes below existing checkpoints.
  testing::ScopedTempDir dir;
  ASSERT_TRUE(WriteCheckpoint(Sample(1000), dir.path(), 1).ok());
  ASSERT_TRUE(WriteCheckpoint(Sample(500), dir.path(), 1).ok());
  EXPECT_EQ(Names(dir.File("checkpoints")), (std::vector<std::string>{"ckpt-0000000500.pb"}));
}

TEST(CheckpointIo, LatestIsByStepNotByName) {
  testing::ScopedTempDir dir;
  ASSERT_TRUE(WriteCheckpoint(Sample(900), dir.path(), 0).ok());
  ASSERT_TRUE(WriteCheckpoint(Sample(1000), dir.path(), 0).ok());
  StatusOr<std::string> latest = LatestCheckpointPath(dir.path());
  ASSERT_TRUE(latest.ok()) << latest.status().message();
  EXPECT_EQ(*latest, CheckpointPath(dir.path(), 1000));

  // Unpadded names (a hand copy) sort "ckpt-900.pb" after "ckpt-1000.pb" as strings; the step
  // parsed from the name must still win.
  testing::ScopedTempDir other;
  fs::create_directories(other.File("checkpoints"));
  fs::copy_file(CheckpointPath(dir.path(), 900), other.File("checkpoints/ckpt-900.pb"));
  fs::copy_file(CheckpointPath(dir.path(), 1000), other.File("checkpoints/ckpt-1000.pb"));
  WriteBytes(other.File("checkpoints/ckpt-9999.pb.bak"), "not a checkpoint name");
  WriteBytes(other.File("checkpoints/.ckpt-0000099999.pb.tmp.1"), "a crashed writer's temp");
  latest = LatestCheckpointPath(other.path());
  ASSERT_TRUE(latest.ok()) << latest.status().message();
  EXPECT_EQ(*latest, other.File("checkpoints/ckpt-1000.pb"));
  StatusOr<Checkpoint> read = ReadCheckpoint(other.path());
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->step(), 1000);
  // The checkpoints directory itself is accepted too.
  latest = LatestCheckpointPath(other.File("checkpoints"));
  ASSERT_TRUE(latest.ok());
  EXPECT_EQ(*latest, other.File("checkpoints/ckpt-1000.pb"));

  StatusOr<std::vector<std::string>> all = ListCheckpoints(other.path());
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(*all, (std::vector<std::string>{other.File("checkpoints/ckpt-900.pb"),
                                            other.File("checkpoints/ckpt-1000.pb")}));
}

TEST(CheckpointIo, FlippedByteIsCrcMismatch) {
  testing::ScopedTempDir dir;
  ASSERT_TRUE(WriteCheckpoint(Sample(7), dir.path()).ok());
  const std::string path = CheckpointPath(dir.path(), 7);
  std::string bytes = ReadBytes(path);
  bytes[bytes.size() - 3] ^= 0x10;
  WriteBytes(path, bytes);
  StatusOr<Checkpoint> read = ReadCheckpoint(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(path), std::string::npos) << read.status().message();
  EXPECT_NE(read.status().message().find("CRC mismatch"), std::string::npos)
      << read.status().message();
}

TEST(CheckpointIo, TruncatedFileIsReported) {
  testing::ScopedTempDir dir;
  ASSERT_TRUE(WriteCheckpoint(Sample(7), dir.path()).ok());
  const std::string path = CheckpointPath(dir.path(), 7);
  const std::string bytes = ReadBytes(path);
  for (std::size_t keep : {bytes.size() - 1, std::size_t{30}, std::size_t{12}}) {
    WriteBytes(path, bytes.substr(0, keep));
    StatusOr<Checkpoint> read = ReadCheckpoint(path);
    ASSERT_FALSE(read.ok()) << keep;
    EXPECT_NE(read.status().message().find(path), std::string::npos) << read.status().message();
    EXPECT_NE(read.status().message().find("truncated"), std::string::npos)
        << read.status().message();
  }
  // Extra bytes after the payload are corruption too.
  WriteBytes(path, bytes + "xx");
  StatusOr<Checkpoint> read = ReadCheckpoint(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("unexpected bytes"), std::string::npos)
      << read.status().message();
}

TEST(CheckpointIo, ForeignFileIsNotACheckpoint) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("config.yaml");
  WriteBytes(path, "agent: dfc\nbatch_size: 256\n");
  StatusOr<Checkpoint> read = ReadCheckpoint(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(path + ": not a dfc checkpoint"), std::string::npos)
      << read.status().message();

  WriteBytes(path, "");
  read = ReadCheckpoint(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("not a dfc checkpoint"), std::string::npos);

  read = ReadCheckpoint(dir.File("missing.pb"));
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(dir.File("missing.pb")), std::string::npos);
}

TEST(CheckpointIo, UnparsablePayloadWithValidCrcIsReported) {
  testing::ScopedTempDir dir;
  ASSERT_TRUE(WriteCheckpoint(Sample(3), dir.path()).ok());
  const std::string path = CheckpointPath(dir.path(), 3);
  std::string bytes = ReadBytes(path);
  // Replace the payload with bytes that are not a message (an unterminated varint, wire type 7),
  // with a matching length and CRC so only the parse can catch it.
  const std::string junk = "\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\x0f";
  bytes = bytes.substr(0, 8);
  const std::uint64_t length = junk.size();
  bytes.append(reinterpret_cast<const char*>(&length), 8);
  const std::uint32_t crc = static_cast<std::uint32_t>(
      crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(junk.data()), junk.size()));
  bytes.append(reinterpret_cast<const char*>(&crc), 4);
  bytes += junk;
  WriteBytes(path, bytes);
  StatusOr<Checkpoint> read = ReadCheckpoint(path);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find(path + ": checkpoint payload does not parse"),
            std::string::npos)
      << read.status().message();
}

TEST(CheckpointIo, EmptyOrMissingDirectoryIsReported) {
  testing::ScopedTempDir dir;
  fs::create_directories(dir.File("checkpoints"));
  StatusOr<Checkpoint> read = ReadCheckpoint(dir.path());
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("no checkpoints in " + dir.File("checkpoints")),
            std::string::npos)
      << read.status().message();

  StatusOr<std::string> latest = LatestCheckpointPath(dir.File("nowhere"));
  ASSERT_FALSE(latest.ok());
  EXPECT_NE(latest.status().message().find(dir.File("nowhere")), std::string::npos)
      << latest.status().message();
}

TEST(CheckpointIo, WritesLeaveNoTempFiles) {
  testing::ScopedTempDir dir;
  // A temp file a crashed writer left behind goes with the next write.
  fs::create_directories(dir.File("checkpoints"));
  WriteBytes(dir.File("checkpoints/.ckpt-0000000005.pb.tmp.99999"), "half a checkpoint");
  for (std::int64_t step : {10, 20, 20, 30}) {  // 20 twice: replacing in place
    ASSERT_TRUE(WriteCheckpoint(Sample(step), dir.path(), 5).ok());
  }
  EXPECT_EQ(Names(dir.path()), (std::vector<std::string>{"checkpoints"}));
  EXPECT_EQ(
      Names(dir.File("checkpoints")),
      (std::vector<std::string>{"ckpt-0000000010.pb", "ckpt-0000000020.pb", "ckpt-0000000030.pb"}));
}

TEST(CheckpointIo, RefusesNegativeStepAndUnknownVersion) {
  testing::ScopedTempDir dir;
  Checkpoint ckpt = Sample(-1);
  EXPECT_FALSE(WriteCheckpoint(ckpt, dir.path()).ok());
  ckpt.set_step(1);
  ckpt.set_version(kCheckpointVersion + 1);
  const Status s = WriteCheckpoint(ckpt, dir.path());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("version"), std::string::npos) << s.message();
  EXPECT_FALSE(fs::exists(dir.File("checkpoints/ckpt-0000000001.pb")));
}

TEST(CheckpointIo, TensorAndCounterErrorsNameThem) {
  Checkpoint ckpt = Sample(42);
  std::vector<float> wrong(5);
  Status s = ReadTensor(ckpt, "critic/0/weight", wrong);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'critic/0/weight'"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("holds 6 floats, expected 5"), std::string::npos) << s.message();

  s = ReadTensor(ckpt, "actor/0/weight", wrong);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("no tensor 'actor/0/weight'"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("critic/0/bias"), std::string::npos) << s.message();

  SetCounter(&ckpt, "updates", 7);  // replaces, does not duplicate
  EXPECT_EQ(ckpt.counters_size(), 2);
  EXPECT_EQ(*GetCounter(ckpt, "updates"), 7);
  StatusOr<std::int64_t> missing = GetCounter(ckpt, "episodes");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no counter 'episodes'"), std::string::npos);
}

}  // namespace
}  // namespace dfc::checkpoint
