// EncodePng / WritePng: our own PNG encoder for the rasteriser's images. The file is the 8-byte
// signature, IHDR (8-bit RGB: colour type 2, no interlace), one IDAT holding the zlib-compressed
// scanlines (each prefixed with filter byte 0, "none"), and IEND; every chunk carries the CRC-32
// of its type and data. Plots are mostly flat colour, which deflate compresses well without
// PNG's prediction filters.
//
// Thread-safety: pure functions; WritePng is as safe as WriteFileAtomically (common/atomic_file.h).
#pragma once

#include <string>

#include "common/plot/raster.h"
#include "common/status.h"

namespace dfc::plot {

// The PNG file's bytes. Errors only if zlib fails (out of memory). The image must be at least
// 1x1 and its buffer width * height * 3 bytes (a DFC_CHECK).
StatusOr<std::string> EncodePng(const Image& image);

// Encodes `image` and writes it to `path` atomically (temp file, fsync, rename): a reader never
// sees half a PNG. Errors (missing directory, no permission, disk full) name the path.
Status WritePng(const std::string& path, const Image& image);

}  // namespace dfc::plot
