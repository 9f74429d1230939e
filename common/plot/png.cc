#include "common/plot/png.h"

#include <zlib.h>

#include <cstdint>
#include <string_view>

#include "common/atomic_file.h"
#include "common/check.h"
#include "common/crc32.h"

namespace dfc::plot {
namespace {

// PNG stores every integer big-endian.
void AppendU32(std::string* out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out->push_back(static_cast<char>(v >> shift));
}

// length, type, data, CRC-32 of type + data.
void AppendChunk(std::string* out, std::string_view type, std::string_view data) {
  AppendU32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t crc_from = out->size();
  out->append(type);
  out->append(data);
  AppendU32(out, Crc32(out->data() + crc_from, out->size() - crc_from));
}

}  // namespace

StatusOr<std::string> EncodePng(const Image& image) {
  DFC_CHECK(image.width >= 1 && image.height >= 1 &&
            image.rgb.size() == static_cast<std::size_t>(image.width) * image.height * 3)
      << "image " << image.width << "x" << image.height << " with " << image.rgb.size() << " bytes";

  // Scanlines, each led by its filter type (0: bytes stored as they are).
  const std::size_t row_bytes = static_cast<std::size_t>(image.width) * 3;
  std::string raw;
  raw.reserve((row_bytes + 1) * image.height);
  for (int y = 0; y < image.height; ++y) {
    raw.push_back('\0');
    raw.append(reinterpret_cast<const char*>(image.rgb.data()) + y * row_bytes, row_bytes);
  }

  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::string packed(packed_size, '\0');
  const int rc = compress2(reinterpret_cast<Bytef*>(packed.data()), &packed_size,
                           reinterpret_cast<const Bytef*>(raw.data()),
                           static_cast<uLong>(raw.size()), Z_DEFAULT_COMPRESSION);
  if (rc != Z_OK) {
    return Status::Error("PNG encoding: zlib compress2 failed with code " + std::to_string(rc) +
                         " (" + zError(rc) + ")");
  }
  packed.resize(packed_size);

  std::string ihdr;
  AppendU32(&ihdr, static_cast<std::uint32_t>(image.width));
  AppendU32(&ihdr, static_cast<std::uint32_t>(image.height));
  ihdr += '\x08';  // bit depth
  ihdr += '\x02';  // colour type: RGB
  ihdr += '\x00';  // compression: deflate (the only one)
  ihdr += '\x00';  // filter method: adaptive (the only one)
  ihdr += '\x00';  // interlace: none

  std::string png("\x89PNG\r\n\x1a\n", 8);
  AppendChunk(&png, "IHDR", ihdr);
  AppendChunk(&png, "IDAT", packed);
  AppendChunk(&png, "IEND", {});
  return png;
}

Status WritePng(const std::string& path, const Image& image) {
  StatusOr<std::string> png = EncodePng(image);
  if (!png.ok()) return png.status().WithContext(path);
  return WriteFileAtomically(path, *png);
}

}  // namespace dfc::plot
