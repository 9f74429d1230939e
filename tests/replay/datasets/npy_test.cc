#include "replay/datasets/npy.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "tests/replay/datasets/npz_fixtures.h"

namespace dfc::replay {
namespace {

using testing::ErrorMentions;

std::vector<char> Bytes(const std::string& s) { return std::vector<char>(s.begin(), s.end()); }

// An .npy file as numpy lays it out: magic, version, little-endian header length, the dict padded
// with spaces and a '\n' so the data is 64-byte aligned, then `data`.
std::vector<char> NumpyFile(int major, const std::string& dict, const std::vector<char>& data) {
  const std::size_t prefix = major == 1 ? 10 : 12;
  std::string header = dict;
  header.append((64 - (prefix + dict.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string out = "\x93NUMPY";
  out += static_cast<char>(major);
  out += '\0';
  for (std::size_t i = 0; i < prefix - 8; ++i) out += static_cast<char>(header.size() >> (8 * i));
  out += header;
  std::vector<char> bytes = Bytes(out);
  bytes.insert(bytes.end(), data.begin(), data.end());
  return bytes;
}

template <typename T>
std::vector<char> Raw(const std::vector<T>& values) {
  std::vector<char> bytes(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

TEST(NpyTest, SerialisesExactlyTheBytesNumpyWrites) {
  // np.save of np.arange(6, dtype='<f4').reshape(3, 2): a 10-byte prefix, a 118-byte header
  // (the 59-character dict, 58 spaces, '\n'), then 24 bytes of data at offset 128.
  const std::string numpy_header = std::string("\x93NUMPY\x01\x00\x76\x00", 10) +
                                   "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }" +
                                   std::string(58, ' ') + "\n";
  ASSERT_EQ(numpy_header.size(), 128u);
  const std::vector<float> values = {0, 1, 2, 3, 4, 5};
  const std::vector<char> bytes = SerializeNpy(MakeNpyF32(values, {3, 2}));
  ASSERT_EQ(bytes.size(), 128u + 24u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 128), numpy_header);
  EXPECT_EQ(std::memcmp(bytes.data() + 128, values.data(), 24), 0);
}

TEST(NpyTest, ParsesRealNumpyHeaders) {
  // 1.0, 2-d float32.
  StatusOr<NpyArray> a =
      ParseNpy(NumpyFile(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }",
                         Raw<float>({1, 2, 3, 4, 5, 6})),
               "a.npy");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->dtype, "<f4");
  EXPECT_EQ(a->shape, (std::vector<std::int64_t>{3, 2}));
  EXPECT_EQ(a->data.size(), 24u);

  // 1-d bool as numpy writes it: "(5,)".
  StatusOr<NpyArray> b =
      ParseNpy(NumpyFile(1, "{'descr': '|b1', 'fortran_order': False, 'shape': (5,), }",
                         Bytes(std::string("\x01\x00\x01\x01\x00", 5))),
               "b.npy");
  ASSERT_TRUE(b.ok()) << b.status().message();
  EXPECT_EQ(b->shape, (std::vector<std::int64_t>{5}));

  // A 0-d scalar: "()".
  StatusOr<NpyArray> c = ParseNpy(
      NumpyFile(1, "{'descr': '<f8', 'fortran_order': False, 'shape': (), }", Raw<double>({2.5})),
      "c.npy");
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_TRUE(c->shape.empty());
  EXPECT_EQ(c->NumElements(), 1);

  // Version 2.0 (4-byte header length) and 3.0, numpy >= 1.24's extra growth spaces inside the
  // dict, and Python 2's long suffix.
  StatusOr<NpyArray> d = ParseNpy(
      NumpyFile(2, "{'descr': '<i8', 'fortran_order': False, 'shape': (2,),                    }",
                Raw<std::int64_t>({-1, 7})),
      "d.npy");
  ASSERT_TRUE(d.ok()) << d.status().message();
  EXPECT_EQ(d->dtype, "<i8");
  StatusOr<NpyArray> e =
      ParseNpy(NumpyFile(3, "{'descr': '|u1', 'fortran_order': False, 'shape': (2L, 1L), }",
                         Bytes("\x05\x06")),
               "e.npy");
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->shape, (std::vector<std::int64_t>{2, 1}));

  // Keys in another order and an empty array.
  StatusOr<NpyArray> f = ParseNpy(
      NumpyFile(1, "{'shape': (0, 4), 'fortran_order': False, 'descr': '<f4'}", {}), "f.npy");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->NumElements(), 0);
}

TEST(NpyTest, RoundTripsEveryDtype) {
  const std::vector<NpyArray> arrays = {
      MakeNpyF32({1.5f, -2.0f, 3.25f, 0.0f, 1e-30f, 7.0f}, {2, 3}),
      MakeNpyF64({1.0 / 3.0, -1e300, 0.0}, {3}),
      MakeNpyBool({true, false, true, true}, {4, 1}),
      MakeNpyI64({-5, 0, std::numeric_limits<std::int64_t>::max()}, {3}),
      MakeNpyF32({42.0f}, {}),
      MakeNpyF32({}, {0, 5}),
  };
  std::vector<NpyArray> raw_types;
  for (const char* dtype : {"<i4", "|u1", "|i1", "<f2"}) {
    NpyArray a;
    a.dtype = dtype;
    a.shape = {2, 2};
    a.data.assign(4 * NpyItemSize(dtype), 0);
    for (std::size_t i = 0; i < a.data.size(); ++i) a.data[i] = static_cast<char>(i * 17 + 3);
    raw_types.push_back(a);
  }
  for (const NpyArray& a : arrays) raw_types.push_back(a);
  for (const NpyArray& a : raw_types) {
    const std::vector<char> bytes = SerializeNpy(a);
    StatusOr<NpyArray> back = ParseNpy(bytes, "round.npy");
    ASSERT_TRUE(back.ok()) << a.dtype << ": " << back.status().message();
    EXPECT_EQ(back->dtype, a.dtype);
    EXPECT_EQ(back->shape, a.shape);
    EXPECT_EQ(back->data, a.data) << a.dtype;
    EXPECT_EQ((bytes.size() - a.data.size()) % 64, 0u) << "data must start 64-byte aligned";
  }
}

TEST(NpyTest, UsesVersion2WhenTheHeaderIsTooLongForVersion1) {
  const std::vector<std::int64_t> shape(25000, 1);  // "(1, 1, ...)" is ~75000 characters
  NpyArray a = MakeNpyF32({3.0f}, shape);
  const std::vector<char> bytes = SerializeNpy(a);
  EXPECT_EQ(bytes[6], 2);
  StatusOr<NpyArray> back = ParseNpy(bytes, "long.npy");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->shape.size(), 25000u);
  EXPECT_EQ((bytes.size() - 4) % 64, 0u);
}

TEST(NpyTest, ConvertsEveryDtypeToFloat32) {
  StatusOr<std::vector<float>> f64 = ToFloat32(MakeNpyF64({0.5, -1e10, 3.0}, {3}), "f64");
  ASSERT_TRUE(f64.ok());
  EXPECT_EQ(*f64, (std::vector<float>{0.5f, -1e10f, 3.0f}));

  StatusOr<std::vector<float>> b = ToFloat32(MakeNpyBool({true, false, true}, {3}), "bool");
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, (std::vector<float>{1, 0, 1}));

  StatusOr<std::vector<float>> i64 = ToFloat32(MakeNpyI64({-3, 0, 1 << 20}, {3}), "i64");
  ASSERT_TRUE(i64.ok());
  EXPECT_EQ(*i64, (std::vector<float>{-3, 0, 1 << 20}));

  NpyArray i4{"<i4", {2}, Raw<std::int32_t>({-7, 100000})};
  NpyArray u1{"|u1", {2}, Raw<std::uint8_t>({0, 255})};
  NpyArray i1{"|i1", {2}, Raw<std::int8_t>({-128, 127})};
  // Half floats: 1.0, -2.0, the largest (65504), the smallest subnormal (2^-24), +inf.
  NpyArray f2{"<f2", {5}, Raw<std::uint16_t>({0x3c00, 0xc000, 0x7bff, 0x0001, 0x7c00})};
  EXPECT_EQ(*ToFloat32(i4, "i4"), (std::vector<float>{-7, 100000}));
  EXPECT_EQ(*ToFloat32(u1, "u1"), (std::vector<float>{0, 255}));
  EXPECT_EQ(*ToFloat32(i1, "i1"), (std::vector<float>{-128, 127}));
  const std::vector<float> half = *ToFloat32(f2, "f2");
  EXPECT_EQ(half[0], 1.0f);
  EXPECT_EQ(half[1], -2.0f);
  EXPECT_EQ(half[2], 65504.0f);
  EXPECT_EQ(half[3], std::ldexp(1.0f, -24));
  EXPECT_TRUE(std::isinf(half[4]));

  NpyArray bad{"<c8", {1}, std::vector<char>(8)};
  EXPECT_TRUE(ErrorMentions(ToFloat32(bad, "ctx").status(), {"ctx", "<c8"}));
}

TEST(NpyTest, RefusesWhatItCannotReadWithAClearMessage) {
  const auto parse = [](const std::string& dict, const std::vector<char>& data) {
    return ParseNpy(NumpyFile(1, dict, data), "x.npz: key 'obs'").status();
  };
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '>f4', 'fortran_order': False, 'shape': (1,), }", Raw<float>({1})),
      {"x.npz: key 'obs'", "big-endian", "'>f4'"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", Raw<float>({1, 2, 3, 4})),
      {"x.npz: key 'obs'", "Fortran"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '|O', 'fortran_order': False, 'shape': (1,), }", Raw<std::int64_t>({0})),
      {"x.npz: key 'obs'", "object"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (1,), }", Raw<float>({1})),
      {"x.npz: key 'obs'", "structured"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<U4', 'fortran_order': False, 'shape': (1,), }", std::vector<char>(16)),
      {"x.npz: key 'obs'", "'<U4'"}));
  // Data shorter and longer than the shape implies.
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", Raw<float>({1, 2, 3})),
      {"x.npz: key 'obs'", "truncated", "24 bytes", "12"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), }", Raw<float>({1, 2})),
      {"x.npz: key 'obs'", "trailing"}));
  // Malformed headers.
  EXPECT_TRUE(ErrorMentions(parse("{'descr': '<f4', 'shape': (1,), }", Raw<float>({1})),
                            {"x.npz: key 'obs'", "bad npy header", "fortran_order"}));
  EXPECT_TRUE(ErrorMentions(parse("not a dict", {}), {"x.npz: key 'obs'", "bad npy header"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<f4', 'fortran_order': False, 'shape': (-1,), }", Raw<float>({1})),
      {"x.npz: key 'obs'", "bad npy header", "shape"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<f4', 'fortran_order': False, 'shape': (1,), 'extra': 1}", Raw<float>({1})),
      {"x.npz: key 'obs'", "extra"}));
  EXPECT_TRUE(ErrorMentions(
      parse("{'descr': '<f4', 'fortran_order': maybe, 'shape': (1,), }", Raw<float>({1})),
      {"fortran_order"}));
  // Not npy at all, a wrong version, a header length beyond the file.
  EXPECT_TRUE(
      ErrorMentions(ParseNpy(Bytes("PK\x03\x04 zip data"), "y.npy").status(), {"y.npy", "magic"}));
  std::vector<char> v9 =
      NumpyFile(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (), }", Raw<float>({1}));
  v9[6] = 9;
  EXPECT_TRUE(ErrorMentions(ParseNpy(v9, "y.npy").status(), {"y.npy", "version 9.0"}));
  std::vector<char> cut =
      NumpyFile(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (), }", Raw<float>({1}));
  cut.resize(40);
  EXPECT_TRUE(ErrorMentions(ParseNpy(cut, "y.npy").status(), {"y.npy", "truncated .npy header"}));
}

TEST(NpyTest, RejectsAShapeWhoseSizeOverflows) {
  EXPECT_TRUE(ErrorMentions(ParseNpy(NumpyFile(1,
                                               "{'descr': '<f8', 'fortran_order': False, 'shape': "
                                               "(4294967296, 4294967296), }",
                                               {}),
                                     "big.npy")
                                .status(),
                            {"big.npy", "too large"}));
}

}  // namespace
}  // namespace dfc::replay
