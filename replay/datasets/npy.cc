#include "replay/datasets/npy.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

#include "replay/datasets/shape_string.h"

namespace dfc::replay {
namespace {

static_assert(std::endian::native == std::endian::little,
              "npy data is read and written by memcpy, which assumes a little-endian host");

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicSize = 6;
constexpr std::size_t kAlignment = 64;  // numpy's ARRAY_ALIGN: data starts on this boundary

// A supported element type, decoded from a descr.
struct Dtype {
  char kind = 0;  // 'b' bool, 'i' signed, 'u' unsigned, 'f' float
  int size = 0;
  std::string Canonical() const {
    return std::string(size == 1 ? "|" : "<") + kind + std::to_string(size);
  }
};

// Decodes a descr, or explains why it is refused.
StatusOr<Dtype> DecodeDtype(const std::string& descr) {
  auto unsupported = [&descr](const std::string& why) {
    return Status::Error("unsupported dtype '" + descr + "': " + why);
  };
  if (descr.size() < 2) return unsupported("not a numpy type string");
  const char order = descr[0];
  const char kind = descr[1];
  if (kind == 'O') {
    return unsupported(
        "object arrays are pickled Python objects, which dfc does not read; save a numeric array "
        "(e.g. np.asarray(x, dtype=np.float32))");
  }
  if (order != '<' && order != '>' && order != '|' && order != '=') {
    return unsupported("expected a byte-order character '<', '>', '|' or '=' first");
  }
  Dtype d;
  d.kind = kind;
  const std::string digits = descr.substr(2);
  if (digits.empty() || digits.size() > 1 || digits[0] < '1' || digits[0] > '8') {
    return unsupported("expected bool, integer or float of 1, 2, 4 or 8 bytes");
  }
  d.size = digits[0] - '0';
  const bool size_ok =
      (kind == 'b' && d.size == 1) ||
      ((kind == 'i' || kind == 'u') && std::has_single_bit(static_cast<unsigned>(d.size))) ||
      (kind == 'f' && (d.size == 2 || d.size == 4 || d.size == 8));
  if (!size_ok) {
    return unsupported(
        "expected one of <f2 <f4 <f8 |b1 |i1 |u1 <i2 <u2 <i4 <u4 <i8 <u8 (complex, string, "
        "datetime and void types are not read)");
  }
  if (d.size > 1 && order == '>') {
    return unsupported("big-endian data is not read; re-save it little-endian (arr.astype('<" +
                       std::string(1, kind) + std::to_string(d.size) + "'))");
  }
  if (d.size > 1 && order == '|') return unsupported("'|' is only valid for 1-byte types");
  return d;
}

// A cursor over the header's Python dict literal. numpy writes it with repr(), so only string,
// bool and tuple-of-int literals occur; anything else is refused rather than guessed at.
class HeaderParser {
 public:
  explicit HeaderParser(std::string_view text) : text_(text) {}

  void SkipSpace() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool Consume(char c) {
    SkipSpace();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool ConsumeWord(std::string_view word) {
    SkipSpace();
    if (text_.substr(pos_, word.size()) == word) {
      pos_ += word.size();
      return true;
    }
    return false;
  }
  char Peek() {
    SkipSpace();
    return pos_ < text_.size() ? text_[pos_] : '\0';
  }
  bool AtEnd() {
    SkipSpace();
    return pos_ == text_.size();
  }
  std::size_t pos() const { return pos_; }

  // A quoted string without escapes (numpy's keys and descrs never have any).
  std::optional<std::string> String() {
    SkipSpace();
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"')) return std::nullopt;
    const char quote = text_[pos_];
    const std::size_t end = text_.find(quote, pos_ + 1);
    if (end == std::string_view::npos) return std::nullopt;
    std::string s(text_.substr(pos_ + 1, end - pos_ - 1));
    if (s.find('\\') != std::string::npos) return std::nullopt;
    pos_ = end + 1;
    return s;
  }

  // A non-negative integer; Python 2 era files may carry an 'L' suffix.
  std::optional<std::int64_t> Int() {
    SkipSpace();
    std::int64_t value = 0;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
      const int digit = text_[pos_] - '0';
      if (value > (std::numeric_limits<std::int64_t>::max() - digit) / 10) return std::nullopt;
      value = value * 10 + digit;
      ++pos_;
    }
    if (pos_ == start) return std::nullopt;
    if (pos_ < text_.size() && text_[pos_] == 'L') ++pos_;
    return value;
  }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
};

struct Header {
  std::string descr;
  bool fortran_order = false;
  std::vector<std::int64_t> shape;
};

StatusOr<Header> ParseHeader(std::string_view text) {
  HeaderParser p(text);
  auto bad = [&p, text](const std::string& what) {
    std::string shown(text.substr(0, 200));
    while (!shown.empty() && (shown.back() == ' ' || shown.back() == '\n')) shown.pop_back();
    return Status::Error("bad npy header (" + what + " at character " + std::to_string(p.pos()) +
                         "): " + shown);
  };
  if (!p.Consume('{')) return bad("expected '{'");
  Header h;
  bool have_descr = false, have_order = false, have_shape = false;
  while (!p.Consume('}')) {
    std::optional<std::string> key = p.String();
    if (!key) return bad("expected a quoted key");
    if (!p.Consume(':')) return bad("expected ':' after '" + *key + "'");
    if (*key == "descr") {
      if (p.Peek() == '[') {
        return Status::Error(
            "unsupported dtype: structured (record) arrays are not read; save each field as its "
            "own array");
      }
      std::optional<std::string> descr = p.String();
      if (!descr) return bad("expected a quoted dtype for 'descr'");
      h.descr = *descr;
      have_descr = true;
    } else if (*key == "fortran_order") {
      if (p.ConsumeWord("True")) {
        h.fortran_order = true;
      } else if (p.ConsumeWord("False")) {
        h.fortran_order = false;
      } else {
        return bad("expected True or False for 'fortran_order'");
      }
      have_order = true;
    } else if (*key == "shape") {
      if (!p.Consume('(')) return bad("expected a tuple for 'shape'");
      while (!p.Consume(')')) {
        std::optional<std::int64_t> dim = p.Int();
        if (!dim) return bad("expected a non-negative integer in 'shape'");
        h.shape.push_back(*dim);
        if (!p.Consume(',') && p.Peek() != ')') return bad("expected ',' or ')' in 'shape'");
      }
      have_shape = true;
    } else {
      return bad("unexpected key '" + *key + "'");
    }
    if (!p.Consume(',') && p.Peek() != '}') return bad("expected ',' or '}'");
  }
  if (!p.AtEnd()) return bad("unexpected text after '}'");
  if (!have_descr || !have_order || !have_shape) {
    return bad("the header must have the keys 'descr', 'fortran_order' and 'shape'");
  }
  return h;
}

std::uint32_t ReadLittleEndian(const char* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

float HalfToFloat(std::uint16_t h) {
  const int sign = h >> 15;
  const int exponent = (h >> 10) & 0x1f;
  const int mantissa = h & 0x3ff;
  float value;
  if (exponent == 0) {
    value = std::ldexp(static_cast<float>(mantissa), -24);  // subnormal (or zero)
  } else if (exponent == 31) {
    value = mantissa == 0 ? std::numeric_limits<float>::infinity()
                          : std::numeric_limits<float>::quiet_NaN();
  } else {
    value = std::ldexp(static_cast<float>(mantissa | 0x400), exponent - 25);
  }
  return sign ? -value : value;
}

template <typename T>
void Convert(const NpyArray& a, std::vector<float>& out) {
  const std::size_t n = out.size();
  for (std::size_t i = 0; i < n; ++i) {
    T v;
    std::memcpy(&v, a.data.data() + i * sizeof(T), sizeof(T));
    out[i] = static_cast<float>(v);
  }
}

template <typename T>
NpyArray Make(const std::string& dtype, const std::vector<T>& values,
              std::vector<std::int64_t> shape) {
  NpyArray a;
  a.dtype = dtype;
  a.shape = std::move(shape);
  DFC_CHECK(a.NumElements() == static_cast<std::int64_t>(values.size()))
      << "shape " << ShapeString(a.shape) << " needs " << a.NumElements() << " values, got "
      << values.size();
  a.data.resize(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(a.data.data(), values.data(), a.data.size());
  return a;
}

}  // namespace

std::int64_t NpyArray::NumElements() const {
  std::int64_t n = 1;
  for (std::int64_t d : shape) n *= d;
  return n;
}

int NpyArray::ItemSize() const { return NpyItemSize(dtype); }

int NpyItemSize(const std::string& dtype) {
  StatusOr<Dtype> d = DecodeDtype(dtype);
  return d.ok() ? d->size : 0;
}

StatusOr<NpyArray> ParseNpy(const char* bytes, std::size_t size, const std::string& context) {
  auto fail = [&context](const std::string& message) {
    return Status::Error(context + ": " + message);
  };
  if (size < kMagicSize + 2 || std::memcmp(bytes, kMagic, kMagicSize) != 0) {
    return fail("not a .npy array (it does not start with numpy's magic \"\\x93NUMPY\")");
  }
  const int major = static_cast<unsigned char>(bytes[6]);
  const int minor = static_cast<unsigned char>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0) {
    return fail("unsupported .npy version " + std::to_string(major) + "." + std::to_string(minor) +
                " (expected 1.0, 2.0 or 3.0)");
  }
  const int length_bytes = major == 1 ? 2 : 4;
  const std::size_t prefix = kMagicSize + 2 + length_bytes;
  if (size < prefix)
    return fail("truncated .npy header (file has " + std::to_string(size) + " bytes)");
  const std::size_t header_length = ReadLittleEndian(bytes + kMagicSize + 2, length_bytes);
  if (size - prefix < header_length) {
    return fail("truncated .npy header: it claims " + std::to_string(header_length) +
                " bytes but only " + std::to_string(size - prefix) + " follow");
  }
  DFC_ASSIGN_OR_RETURN_CTX(Header header,
                           ParseHeader(std::string_view(bytes + prefix, header_length)), context);
  DFC_ASSIGN_OR_RETURN_CTX(Dtype dtype, DecodeDtype(header.descr), context);
  NpyArray array;
  array.dtype = dtype.Canonical();
  array.shape = header.shape;
  // Element count with an overflow check: a corrupt shape must not wrap into a small size.
  std::int64_t elements = 1;
  for (std::int64_t d : array.shape) {
    if (d != 0 && elements > std::numeric_limits<std::int64_t>::max() / dtype.size / d) {
      return fail("shape " + ShapeString(array.shape) + " is too large");
    }
    elements *= d;
  }
  if (header.fortran_order) {
    return fail(
        "Fortran-order (column-major) arrays are not read; re-save with np.ascontiguousarray(x)");
  }
  const std::size_t expected = static_cast<std::size_t>(elements) * dtype.size;
  const std::size_t available = size - prefix - header_length;
  if (available != expected) {
    std::ostringstream msg;
    msg << (available < expected ? "truncated .npy data" : "trailing bytes after the .npy data")
        << ": shape " << ShapeString(array.shape) << " of " << array.dtype << " needs " << expected
        << " bytes, the file has " << available;
    return fail(msg.str());
  }
  array.data.assign(bytes + prefix + header_length, bytes + size);
  return array;
}

std::vector<char> SerializeNpy(const NpyArray& array) {
  const int item = array.ItemSize();
  DFC_CHECK(item > 0) << "unsupported dtype '" << array.dtype << "'";
  DFC_CHECK(static_cast<std::int64_t>(array.data.size()) == array.NumElements() * item)
      << "data has " << array.data.size() << " bytes, shape " << ShapeString(array.shape)
      << " needs " << array.NumElements() * item;
  std::string header = "{'descr': '" + array.dtype +
                       "', 'fortran_order': False, 'shape': " + ShapeString(array.shape) + ", }";
  // Version 1.0 unless the header needs more than its 16-bit length can say.
  int major = 1;
  std::size_t prefix = kMagicSize + 2 + 2;
  if (header.size() + 1 + kAlignment + prefix > 0xffff) {
    major = 2;
    prefix = kMagicSize + 2 + 4;
  }
  // Pad with spaces and end with '\n' so the data starts on a kAlignment boundary.
  const std::size_t unpadded = prefix + header.size() + 1;
  header.append((kAlignment - unpadded % kAlignment) % kAlignment, ' ');
  header.push_back('\n');
  // Filled by memcpy into a presized buffer (GCC 12 warns falsely on chained vector inserts).
  std::vector<char> out(prefix + header.size() + array.data.size());
  std::memcpy(out.data(), kMagic, kMagicSize);
  out[kMagicSize] = static_cast<char>(major);
  out[kMagicSize + 1] = 0;
  const std::uint32_t length = static_cast<std::uint32_t>(header.size());
  for (std::size_t i = 0; i < prefix - kMagicSize - 2; ++i) {
    out[kMagicSize + 2 + i] = static_cast<char>((length >> (8 * i)) & 0xff);
  }
  std::memcpy(out.data() + prefix, header.data(), header.size());
  if (!array.data.empty()) {
    std::memcpy(out.data() + prefix + header.size(), array.data.data(), array.data.size());
  }
  return out;
}

StatusOr<std::vector<float>> ToFloat32(const NpyArray& array, const std::string& context) {
  DFC_ASSIGN_OR_RETURN_CTX(Dtype dtype, DecodeDtype(array.dtype), context);
  const std::int64_t n = array.NumElements();
  if (static_cast<std::int64_t>(array.data.size()) != n * dtype.size) {
    return Status::Error(context + ": array data has " + std::to_string(array.data.size()) +
                         " bytes, its shape needs " + std::to_string(n * dtype.size));
  }
  std::vector<float> out(static_cast<std::size_t>(n));
  switch (dtype.kind) {
    case 'b':
      for (std::int64_t i = 0; i < n; ++i) out[i] = array.data[i] != 0 ? 1.0f : 0.0f;
      break;
    case 'f':
      if (dtype.size == 2) {
        for (std::int64_t i = 0; i < n; ++i) {
          std::uint16_t h;
          std::memcpy(&h, array.data.data() + 2 * i, 2);
          out[i] = HalfToFloat(h);
        }
      } else if (dtype.size == 4) {
        if (n > 0) std::memcpy(out.data(), array.data.data(), 4 * n);
      } else {
        Convert<double>(array, out);
      }
      break;
    case 'i':
      if (dtype.size == 1) Convert<std::int8_t>(array, out);
      if (dtype.size == 2) Convert<std::int16_t>(array, out);
      if (dtype.size == 4) Convert<std::int32_t>(array, out);
      if (dtype.size == 8) Convert<std::int64_t>(array, out);
      break;
    case 'u':
      if (dtype.size == 1) Convert<std::uint8_t>(array, out);
      if (dtype.size == 2) Convert<std::uint16_t>(array, out);
      if (dtype.size == 4) Convert<std::uint32_t>(array, out);
      if (dtype.size == 8) Convert<std::uint64_t>(array, out);
      break;
  }
  return out;
}

NpyArray MakeNpyF32(const std::vector<float>& values, std::vector<std::int64_t> shape) {
  return Make("<f4", values, std::move(shape));
}

NpyArray MakeNpyF64(const std::vector<double>& values, std::vector<std::int64_t> shape) {
  return Make("<f8", values, std::move(shape));
}

NpyArray MakeNpyBool(const std::vector<bool>& values, std::vector<std::int64_t> shape) {
  std::vector<std::uint8_t> bytes(values.begin(), values.end());
  NpyArray a = Make("|u1", bytes, std::move(shape));
  a.dtype = "|b1";
  return a;
}

NpyArray MakeNpyI64(const std::vector<std::int64_t>& values, std::vector<std::int64_t> shape) {
  return Make("<i8", values, std::move(shape));
}

}  // namespace dfc::replay
