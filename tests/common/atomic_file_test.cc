// Atomic writes (common/atomic_file.h): a complete write replaces the file and leaves no temp file,
// an aborted one (AtomicFile destroyed uncommitted) leaves the old file and no temp file, and a
// writer process SIGKILLed between its write and its rename leaves exactly the old bytes under the
// name (its leftover is a hidden temp file that no reader takes for the file, and that the
// checkpoint writer cleans up). Errors name the path.
#include "common/atomic_file.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "common/checkpoint/checkpoint_io.h"
#include "tests/support/kill_before_rename.h"
#include "tests/support/temp_dir.h"

namespace dfc {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<std::string> Names(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// 4 MiB that differ from `seed`'s: large enough that a torn write would show.
std::string Pattern(char seed) {
  std::string bytes(std::size_t{4} << 20, '\0');
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>(seed + i * 7);
  return bytes;
}

TEST(AtomicFileTest, WriteReplacesTheFileAndLeavesNoTemp) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("data.bin");
  ASSERT_TRUE(WriteFileAtomically(path, "old").ok());
  ASSERT_TRUE(WriteFileAtomically(path, Pattern('n')).ok());
  EXPECT_EQ(ReadBytes(path), Pattern('n'));
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"data.bin"});
}

TEST(AtomicFileTest, StreamedWriteCommitsAHiddenTempBesideTheFile) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("stream.bin");
  StatusOr<AtomicFile> file = AtomicFile::Begin(path);
  ASSERT_TRUE(file.ok()) << file.status().message();
  const fs::path tmp(file->path_for_writing());
  EXPECT_EQ(tmp.parent_path(), fs::path(path).parent_path());  // one file system: rename works
  EXPECT_EQ(tmp.filename().string().front(), '.');             // hidden from globs and patterns
  EXPECT_NE(tmp.filename(), fs::path(path).filename());
  {
    std::ofstream out(tmp, std::ios::binary);
    out << "part one, "
        << "part two";
  }
  EXPECT_FALSE(fs::exists(path));  // nothing under the name before Commit
  ASSERT_TRUE(file->Commit().ok());
  EXPECT_EQ(ReadBytes(path), "part one, part two");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"stream.bin"});
}

TEST(AtomicFileTest, DestroyedUncommittedLeavesTheOldFileAndNoTemp) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("keep.bin");
  ASSERT_TRUE(WriteFileAtomically(path, "old bytes").ok());
  {
    StatusOr<AtomicFile> file = AtomicFile::Begin(path);
    ASSERT_TRUE(file.ok());
    std::ofstream(file->path_for_writing(), std::ios::binary) << "half of the new";
    ASSERT_TRUE(fs::exists(file->path_for_writing()));
  }  // the writer failed: no Commit
  EXPECT_EQ(ReadBytes(path), "old bytes");
  EXPECT_EQ(Names(dir.path()), std::vector<std::string>{"keep.bin"});
}

TEST(AtomicFileTest, FailedCommitNamesThePathAndKeepsTheOldFile) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("keep.bin");
  ASSERT_TRUE(WriteFileAtomically(path, "old bytes").ok());
  StatusOr<AtomicFile> file = AtomicFile::Begin(path);
  ASSERT_TRUE(file.ok());
  const Status s = file->Commit();  // the writer never created the temp file
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(path), std::string::npos) << s.message();
  EXPECT_EQ(ReadBytes(path), "old bytes");

  const Status no_dir = WriteFileAtomically(dir.File("no/such/dir/x.bin"), "x");
  ASSERT_FALSE(no_dir.ok());
  EXPECT_NE(no_dir.message().find("no/such/dir/x.bin"), std::string::npos) << no_dir.message();
  const Status is_dir = WriteFileAtomically(dir.path() + "/", "x");
  ASSERT_FALSE(is_dir.ok());
  EXPECT_NE(is_dir.message().find("names a directory"), std::string::npos) << is_dir.message();
}

TEST(AtomicFileTest, FsyncHelpersNameThePath) {
  testing::ScopedTempDir dir;
  const std::string file = dir.File("f.bin");
  ASSERT_TRUE(WriteFileAtomically(file, "x").ok());
  EXPECT_TRUE(FsyncFile(file).ok());
  EXPECT_TRUE(FsyncDirectory(dir.path()).ok());
  const Status missing = FsyncFile(dir.File("missing.bin"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("missing.bin"), std::string::npos) << missing.message();
  const Status not_dir = FsyncDirectory(file);  // a file is not a directory
  ASSERT_FALSE(not_dir.ok());
  EXPECT_NE(not_dir.message().find("f.bin"), std::string::npos) << not_dir.message();
  EXPECT_EQ(DirectoryOf("bare.bin"), ".");
  EXPECT_EQ(DirectoryOf("/a/b/c.bin"), "/a/b");
}

// The hook only fires for the destination it names; the writer returns normally otherwise.
TEST(AtomicFileTest, KillHookFiresOnlyForTheNamedDestination) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("other.bin");
  EXPECT_EQ(testing::RunKilledBeforeRename("not-this-one.bin",
                                           [&] { return WriteFileAtomically(path, "new"); }),
            "returned ok");
  EXPECT_EQ(ReadBytes(path), "new");
}

TEST(AtomicFileTest, WriterKilledBeforeRenameLeavesTheOldBytes) {
  testing::ScopedTempDir dir;
  const std::string path = dir.File("target.bin");
  ASSERT_TRUE(WriteFileAtomically(path, Pattern('o')).ok());

  ASSERT_EQ(
      testing::RunKilledBeforeRename(path, [&] { return WriteFileAtomically(path, Pattern('n')); }),
      "killed");
  EXPECT_TRUE(ReadBytes(path) == Pattern('o')) << "the file under the name is not the old one";
  // The killed writer's temp file holds its complete bytes (it died after the write, before the
  // rename) under a hidden name that is not the file's.
  std::vector<std::string> names = Names(dir.path());
  ASSERT_EQ(names.size(), 2u);
  const std::string leftover = names[0] == "target.bin" ? names[1] : names[0];
  EXPECT_EQ(leftover.front(), '.');
  EXPECT_TRUE(ReadBytes(dir.File(leftover)) == Pattern('n'));

  // A complete write afterwards gives the new bytes under the name.
  ASSERT_TRUE(WriteFileAtomically(path, Pattern('n')).ok());
  EXPECT_TRUE(ReadBytes(path) == Pattern('n'));

  // Streamed writers die at the same point.
  ASSERT_EQ(testing::RunKilledBeforeRename(path,
                                           [&]() -> Status {
                                             DFC_ASSIGN_OR_RETURN(AtomicFile f,
                                                                  AtomicFile::Begin(path));
                                             std::ofstream(f.path_for_writing()) << "torn";
                                             return f.Commit();
                                           }),
            "killed");
  EXPECT_TRUE(ReadBytes(path) == Pattern('n'));
}

// A checkpoint writer killed before its rename: the previous checkpoint stays the latest and
// reads back whole; the leftover is never listed, and the next write removes it.
TEST(AtomicFileTest, CheckpointWriterKilledBeforeRenameLeavesThePreviousOne) {
  testing::ScopedTempDir dir;
  checkpoint::Checkpoint first;
  first.set_step(1);
  first.set_config_text("first");
  ASSERT_TRUE(checkpoint::WriteCheckpoint(first, dir.path()).ok());
  checkpoint::Checkpoint second = first;
  second.set_step(2);
  second.set_config_text(std::string(1 << 20, 's'));
  ASSERT_EQ(
      testing::RunKilledBeforeRename(
          "ckpt-0000000002.pb", [&] { return checkpoint::WriteCheckpoint(second, dir.path()); }),
      "killed");

  StatusOr<std::string> latest = checkpoint::LatestCheckpointPath(dir.path());
  ASSERT_TRUE(latest.ok()) << latest.status().message();
  EXPECT_EQ(fs::path(*latest).filename(), "ckpt-0000000001.pb");
  StatusOr<std::vector<std::string>> listed = checkpoint::ListCheckpoints(dir.path());
  ASSERT_TRUE(listed.ok());
  EXPECT_EQ(listed->size(), 1u);
  StatusOr<checkpoint::Checkpoint> read = checkpoint::ReadCheckpoint(dir.path());
  ASSERT_TRUE(read.ok()) << read.status().message();
  EXPECT_EQ(read->config_text(), "first");
  const std::string ckpt_dir = dir.File("checkpoints");
  EXPECT_EQ(Names(ckpt_dir).size(), 2u);  // the checkpoint and the killed writer's leftover

  ASSERT_TRUE(checkpoint::WriteCheckpoint(second, dir.path()).ok());
  EXPECT_EQ(Names(ckpt_dir),
            (std::vector<std::string>{"ckpt-0000000001.pb", "ckpt-0000000002.pb"}));
}

}  // namespace
}  // namespace dfc
