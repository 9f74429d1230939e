// WriteFileAtomically: replaces a file with new contents so that readers, and a crash at any
// moment, see either the previous file or the complete new one, never a torn mix
// (docs/architecture.md section 11: temp file, fsync, rename).
//
// The bytes go to a dot-prefixed temp file in the same directory as `path` (a rename is atomic
// only within one file system), which is fsynced, renamed over `path`, and then the directory is
// fsynced so that the rename itself survives a power cut. On failure the temp file is removed and
// any previous file at `path` is left untouched.
//
// Thread-safety: safe to call concurrently; each call uses its own temp name (pid + counter). Two
// concurrent writers of the same `path` each succeed and the last rename wins.
#pragma once

#include <string>
#include <string_view>

#include "common/status.h"

namespace dfc {

// Errors (missing directory, no permission, disk full) name the path and the failing step.
Status WriteFileAtomically(const std::string& path, std::string_view bytes);

}  // namespace dfc
