// Atomic file replacement, the one implementation every writer of dfc uses: readers, and a crash
// at any moment, see either the previous file or the complete new one, never a torn mix
// (docs/architecture.md, "Files that survive a crash": temp file, fsync, rename, fsync of the
// directory).
//
// The bytes go to a dot-prefixed temp file ".<name>.tmp.<pid>.<n>" in the same directory as the
// destination (a rename is atomic only within one file system; the dot keeps a crashed writer's
// leftover out of globs and name patterns such as ckpt-<step>.pb). Commit fsyncs the temp file,
// renames it over the destination and fsyncs the directory, so that the rename itself survives a
// power cut. On any failure the temp file is removed and a previous file at the destination is
// left untouched.
//
//   WriteFileAtomically(path, bytes)   a whole buffer at once.
//   AtomicFile                         for writers that stream or need a path of their own (libzip,
//                                      HDF5, O_DIRECT snapshots): they write path_for_writing(),
//                                      close it, then Commit(). Destroying an uncommitted
//                                      AtomicFile unlinks the temp file (the abort path).
//   FsyncFile / FsyncDirectory         the single helpers that make a file's data or a directory's
//                                      entries durable.
//
// Test hook: when the environment variable DFC_TEST_KILL_BEFORE_RENAME is set to a non-empty
// string that occurs in the destination path, Commit SIGKILLs its own process after the temp file
// is written and fsynced and before the rename, so tests can check what a writer killed at the
// worst moment leaves behind (tests/common/atomic_file_test.cc). Unset, it costs one getenv.
//
// Thread-safety: free functions are safe to call concurrently; each AtomicFile has its own temp
// name (pid + process-wide counter), so two writers of one destination each succeed and the last
// rename wins. One AtomicFile is used by one thread.
#pragma once

#include <string>
#include <string_view>

#include "common/status.h"

namespace dfc {

class AtomicFile {
 public:
  // Reserves a temp name beside `path`; creates no file (the writer creates it). Refuses a path
  // that names a directory ("out/").
  static StatusOr<AtomicFile> Begin(const std::string& path);

  AtomicFile(AtomicFile&& other) noexcept;
  AtomicFile& operator=(AtomicFile&&) = delete;
  AtomicFile(const AtomicFile&) = delete;
  ~AtomicFile();  // unlinks the temp file unless committed

  // Where the writer writes; the writer must have closed it before Commit.
  const std::string& path_for_writing() const { return tmp_; }
  const std::string& path() const { return path_; }

  // fsync of the temp file, rename over path(), fsync of the directory. Call at most once. On
  // error the temp file is gone and path() holds what it held before.
  Status Commit();

 private:
  AtomicFile(std::string path, std::string tmp);

  std::string path_;
  std::string tmp_;
  bool done_ = false;  // committed, or moved from: nothing to unlink
};

// `bytes` as the new content of `path`, through an AtomicFile. Errors (missing directory, no
// permission, disk full) name the path and the failing step.
Status WriteFileAtomically(const std::string& path, std::string_view bytes);

// fsync of a regular file's data, or of a directory's entries (after a create, rename or unlink
// in it). Errors name the path.
Status FsyncFile(const std::string& path);
Status FsyncDirectory(const std::string& path);

// The directory holding `path` ("." for a bare name), whose fsync makes a rename to it durable.
std::string DirectoryOf(const std::string& path);

}  // namespace dfc
