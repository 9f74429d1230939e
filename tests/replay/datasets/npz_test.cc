#include "replay/datasets/npz.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <zip.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/replay/datasets/npz_fixtures.h"

namespace dfc::replay {
namespace {

using testing::ErrorMentions;
using testing::ReadBytes;
using testing::ScopedTempDir;
using testing::WriteBytes;
using testing::WriteZipMembers;

std::vector<std::pair<std::string, NpyArray>> SomeArrays() {
  std::vector<float> big(3000);
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<float>(i % 7);
  return {
      {"observations", MakeNpyF32(big, {1000, 3})},
      {"terminals", MakeNpyBool({true, false, false, true}, {4})},
      {"qpos", MakeNpyF64({1.0, 2.0}, {1, 2})},
  };
}

// The compression method libzip reports for `member`.
int CompressionOf(const std::string& path, const std::string& member) {
  int code = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &code);
  EXPECT_NE(archive, nullptr);
  if (archive == nullptr) return -1;
  zip_stat_t st;
  zip_stat_init(&st);
  const int rc = zip_stat(archive, member.c_str(), 0, &st);
  zip_discard(archive);
  EXPECT_EQ(rc, 0) << member;
  return rc == 0 ? st.comp_method : -1;
}

void ExpectSameArrays(NpzReader& reader,
                      const std::vector<std::pair<std::string, NpyArray>>& want) {
  std::vector<std::string> keys;
  for (const auto& entry : want) keys.push_back(entry.first);
  EXPECT_EQ(reader.keys(), keys);
  for (const auto& [key, array] : want) {
    EXPECT_TRUE(reader.Has(key));
    StatusOr<NpyArray> got = reader.Read(key);
    ASSERT_TRUE(got.ok()) << got.status().message();
    EXPECT_EQ(got->dtype, array.dtype) << key;
    EXPECT_EQ(got->shape, array.shape) << key;
    EXPECT_EQ(got->data, array.data) << key;
  }
}

TEST(NpzTest, RoundTripsDeflatedMembersLikeSavezCompressed) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/a.npz";
  const auto arrays = SomeArrays();
  ASSERT_TRUE(WriteNpz(path, arrays, /*compress=*/true).ok());
  EXPECT_EQ(CompressionOf(path, "observations.npy"), ZIP_CM_DEFLATE);
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ(reader->path(), path);
  ExpectSameArrays(*reader, arrays);
  EXPECT_FALSE(reader->Has("rewards"));
  // Compression did something: 12 kB of floats with a period of 7 shrink a lot.
  EXPECT_LT(std::filesystem::file_size(path), 4000u);
}

TEST(NpzTest, RoundTripsStoredMembersLikeSavez) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/b.npz";
  const auto arrays = SomeArrays();
  ASSERT_TRUE(WriteNpz(path, arrays, /*compress=*/false).ok());
  EXPECT_EQ(CompressionOf(path, "observations.npy"), ZIP_CM_STORE);
  EXPECT_EQ(CompressionOf(path, "terminals.npy"), ZIP_CM_STORE);
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ExpectSameArrays(*reader, arrays);
}

TEST(NpzTest, ReadsAZipWrittenByAnotherWriter) {
  const ScopedTempDir tmp;
  // Members written by libzip directly, as numpy's zipfile would: the bytes are plain npy.
  const std::string path = tmp.path() + "/other.npz";
  const NpyArray a = MakeNpyF32({1, 2, 3}, {3});
  WriteZipMembers(path, {{"x.npy", SerializeNpy(a)}, {"notes.txt", {'h', 'i'}}});
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_EQ(reader->keys(), (std::vector<std::string>{"x", "notes.txt"}));
  StatusOr<NpyArray> x = reader->Read("x");
  ASSERT_TRUE(x.ok()) << x.status().message();
  EXPECT_EQ(x->data, a.data);
  // A member that is not npy data: the error names the file and the key.
  EXPECT_TRUE(ErrorMentions(reader->Read("notes.txt").status(), {path, "'notes.txt'", "magic"}));
}

TEST(NpzTest, WriteIsAtomicAndLeavesNoTemporary) {
  const ScopedTempDir tmp;
  const std::string dir = tmp.path();
  const std::string path = dir + "/c.npz";
  ASSERT_TRUE(WriteNpz(path, SomeArrays(), true).ok());
  ASSERT_TRUE(WriteNpz(path, {{"only", MakeNpyF32({5}, {1})}}, true).ok());  // over the old one
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ(reader->keys(), (std::vector<std::string>{"only"}));
  std::vector<std::string> names;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    names.push_back(entry.path().filename());
  }
  EXPECT_EQ(names, (std::vector<std::string>{"c.npz"}));

  // A directory that does not exist: an error naming the path, and nothing left behind.
  const std::string missing = dir + "/no/such/dir/d.npz";
  EXPECT_TRUE(ErrorMentions(WriteNpz(missing, SomeArrays(), true), {missing}));
  EXPECT_FALSE(std::filesystem::exists(dir + "/no"));
}

TEST(NpzTest, WritesAndReadsAnEmptyArchive) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/empty.npz";
  ASSERT_TRUE(WriteNpz(path, {}, true).ok());
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_TRUE(reader->keys().empty());
  EXPECT_TRUE(ErrorMentions(reader->Read("x").status(), {path, "'x'", "nothing"}));
}

TEST(NpzTest, MissingKeyListsTheKeysThereAre) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/e.npz";
  ASSERT_TRUE(WriteNpz(path, SomeArrays(), true).ok());
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(ErrorMentions(reader->Read("actions").status(),
                            {path, "'actions'", "observations, terminals, qpos"}));
}

TEST(NpzTest, RefusesFilesThatAreNotNpz) {
  const ScopedTempDir tmp;
  const std::string dir = tmp.path();
  EXPECT_TRUE(ErrorMentions(NpzReader::Open(dir + "/absent.npz").status(), {"absent.npz"}));
  WriteBytes(dir + "/text.npz", std::string("observations,actions\n1,2\n"));
  EXPECT_TRUE(ErrorMentions(NpzReader::Open(dir + "/text.npz").status(),
                            {dir + "/text.npz", "zip archive"}));
  WriteBytes(dir + "/empty.npz", std::string());
  EXPECT_TRUE(ErrorMentions(NpzReader::Open(dir + "/empty.npz").status(), {"empty.npz", "empty"}));
  EXPECT_TRUE(ErrorMentions(NpzReader::Open(dir).status(), {dir, "not a regular file"}));
}

TEST(NpzTest, RefusesATruncatedZip) {
  const ScopedTempDir tmp;
  const std::string dir = tmp.path();
  const std::string path = dir + "/full.npz";
  ASSERT_TRUE(WriteNpz(path, SomeArrays(), true).ok());
  const std::vector<char> bytes = ReadBytes(path);
  for (std::size_t keep : {bytes.size() / 2, bytes.size() - 10, std::size_t{30}}) {
    const std::string cut = dir + "/cut" + std::to_string(keep) + ".npz";
    WriteBytes(cut, std::vector<char>(bytes.begin(), bytes.begin() + keep));
    EXPECT_TRUE(ErrorMentions(NpzReader::Open(cut).status(), {cut, "not a readable .npz"}));
  }
}

TEST(NpzTest, ACorruptMemberFailsItsReadNamingTheKey) {
  const ScopedTempDir tmp;
  // A stored member with one data byte flipped: the zip directory is intact, the CRC is not.
  const std::string path = tmp.path() + "/crc.npz";
  const NpyArray a = MakeNpyF32(std::vector<float>(256, 1.0f), {256});
  ASSERT_TRUE(WriteNpz(path, {{"rewards", a}}, /*compress=*/false).ok());
  std::vector<char> bytes = ReadBytes(path);
  const std::string magic = "\x93NUMPY";
  const auto at = std::search(bytes.begin(), bytes.end(), magic.begin(), magic.end());
  ASSERT_NE(at, bytes.end());
  at[128 + 100] ^= 0x55;
  WriteBytes(path, bytes);
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  EXPECT_TRUE(ErrorMentions(reader->Read("rewards").status(), {path, "'rewards'", "CRC"}));
}

TEST(NpzTest, AMemberWithABadNpyHeaderNamesTheKey) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/hdr.npz";
  std::vector<char> npy = SerializeNpy(MakeNpyF32({1, 2}, {2}));
  const std::string header(npy.begin(), npy.begin() + 64);
  const std::size_t descr = header.find("<f4");
  ASSERT_NE(descr, std::string::npos);
  npy[descr] = '>';  // now big-endian
  WriteZipMembers(path, {{"actions.npy", npy}});
  StatusOr<NpzReader> reader = NpzReader::Open(path);
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE(ErrorMentions(reader->Read("actions").status(), {path, "'actions'", "big-endian"}));
}

}  // namespace
}  // namespace dfc::replay
