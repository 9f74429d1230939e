#include "replay/datasets/hdf5_file.h"

#include <gtest/gtest.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "tests/support/temp_dir.h"

namespace dfc::replay {
namespace {

std::string TempPath(const std::string& name) { return dfc::testing::ProcessTempDir().File(name); }

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(Hdf5FileTest, WritesAndReadsEveryStoredTypeAsFloat) {
  const std::string path = TempPath("types.h5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok()) << f.status().message();
    ASSERT_TRUE(f->Write("f32", {2, 3}, {1, 2, 3, 4, 5, 6}).ok());
    ASSERT_TRUE(f->Write("f64", {3}, {0.5f, -1.5f, 2}, Hdf5StoredType::kFloat64).ok());
    ASSERT_TRUE(f->Write("flags", {4}, {0, 1, 2, 0}, Hdf5StoredType::kBool).ok());
    ASSERT_TRUE(f->Write("ints", {2}, {-7, 9}, Hdf5StoredType::kInt64).ok());
    ASSERT_TRUE(f->Write("scalar", {}, {3.25f}).ok());
    ASSERT_TRUE(f->Write("empty", {0, 4}, {}).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok()) << f.status().message();

  StatusOr<Hdf5Array> a = f->ReadFloat("f32");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->shape, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(a->rows(), 2);
  EXPECT_EQ(a->width(), 3);
  EXPECT_EQ(a->values, (std::vector<float>{1, 2, 3, 4, 5, 6}));

  a = f->ReadFloat("/f64");  // a leading slash is accepted
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->values, (std::vector<float>{0.5f, -1.5f, 2}));

  a = f->ReadFloat("flags");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->values, (std::vector<float>{0, 1, 1, 0}));

  a = f->ReadFloat("ints");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->values, (std::vector<float>{-7, 9}));

  a = f->ReadFloat("scalar");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_TRUE(a->shape.empty());
  EXPECT_EQ(a->rows(), 1);
  EXPECT_EQ(a->values, (std::vector<float>{3.25f}));

  a = f->ReadFloat("empty");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->shape, (std::vector<std::int64_t>{0, 4}));
  EXPECT_TRUE(a->values.empty());
}

TEST(Hdf5FileTest, BoolIsStoredAsH5pyEnumOverInt8) {
  const std::string path = TempPath("bool_enum.h5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("b", {2}, {1, 0}, Hdf5StoredType::kBool).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  // Inspect with the raw C API: h5py maps exactly this type to numpy bool.
  hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  hid_t ds = H5Dopen2(file, "b", H5P_DEFAULT);
  hid_t type = H5Dget_type(ds);
  EXPECT_EQ(H5Tget_class(type), H5T_ENUM);
  EXPECT_EQ(H5Tget_nmembers(type), 2);
  hid_t super = H5Tget_super(type);
  EXPECT_EQ(H5Tget_class(super), H5T_INTEGER);
  EXPECT_EQ(H5Tget_size(super), 1u);
  char* name0 = H5Tget_member_name(type, 0);
  char* name1 = H5Tget_member_name(type, 1);
  EXPECT_STREQ(name0, "FALSE");
  EXPECT_STREQ(name1, "TRUE");
  H5free_memory(name0);
  H5free_memory(name1);
  H5Tclose(super);
  H5Tclose(type);
  H5Dclose(ds);
  H5Fclose(file);

  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok());
  StatusOr<Hdf5Entry> e = f->Describe("b");
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->kind, Hdf5Kind::kBool);
}

TEST(Hdf5FileTest, ReadsAnEnumWrittenWithTheRawApi) {
  // An enum over a signed 16-bit base with non-0/1 codes: read as the integer codes.
  const std::string path = TempPath("enum16.h5");
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  hid_t type = H5Tenum_create(H5T_STD_I16BE);  // big-endian on disk: the read must convert
  std::int16_t lo = -2;
  std::int16_t hi = 300;
  // H5Tenum_insert takes values in the enum's own (big-endian) representation.
  std::int16_t lo_be = lo;
  std::int16_t hi_be = hi;
  ASSERT_GE(H5Tconvert(H5T_NATIVE_INT16, H5T_STD_I16BE, 1, &lo_be, nullptr, H5P_DEFAULT), 0);
  ASSERT_GE(H5Tconvert(H5T_NATIVE_INT16, H5T_STD_I16BE, 1, &hi_be, nullptr, H5P_DEFAULT), 0);
  H5Tenum_insert(type, "LO", &lo_be);
  H5Tenum_insert(type, "HI", &hi_be);
  hsize_t dims[1] = {3};
  hid_t space = H5Screate_simple(1, dims, nullptr);
  hid_t ds = H5Dcreate2(file, "codes", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  hid_t mem = H5Tenum_create(H5T_NATIVE_INT16);
  H5Tenum_insert(mem, "LO", &lo);
  H5Tenum_insert(mem, "HI", &hi);
  std::int16_t values[3] = {hi, lo, hi};
  ASSERT_GE(H5Dwrite(ds, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), 0);
  H5Tclose(mem);
  H5Dclose(ds);
  H5Sclose(space);
  H5Tclose(type);
  H5Fclose(file);

  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok());
  StatusOr<Hdf5Array> a = f->ReadFloat("codes");
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->values, (std::vector<float>{300, -2, 300}));
}

TEST(Hdf5FileTest, ListsDatasetsRecursivelyAndDetectsStrings) {
  const std::string path = TempPath("tree.h5");
  {
    StatusOr<Hdf5File> f = Hdf5File::Create(path);
    ASSERT_TRUE(f.ok());
    ASSERT_TRUE(f->Write("observations", {2, 1}, {1, 2}).ok());
    ASSERT_TRUE(f->Write("infos/qpos", {2, 2}, {1, 2, 3, 4}).ok());
    ASSERT_TRUE(f->Write("metadata/policy/fc0/weight", {2, 2}, {1, 2, 3, 4}).ok());
    ASSERT_TRUE(f->WriteString("metadata/algorithm", "DAPG").ok());
    ASSERT_TRUE(f->WriteString("metadata/policy/nonlinearity", "tanh").ok());
    ASSERT_TRUE(f->CreateGroup("episode_3").ok());
    ASSERT_TRUE(f->CreateGroup("episode_3").ok());  // idempotent
    ASSERT_TRUE(f->WriteIntAttribute("episode_3", "total_steps", 42).ok());
    ASSERT_TRUE(f->Close().ok());
  }
  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok());
  StatusOr<std::vector<Hdf5Entry>> entries = f->ListDatasets();
  ASSERT_TRUE(entries.ok()) << entries.status().message();
  std::vector<std::string> paths;
  for (const Hdf5Entry& e : *entries) paths.push_back(e.path);
  EXPECT_EQ(paths, (std::vector<std::string>{"infos/qpos", "metadata/algorithm",
                                             "metadata/policy/fc0/weight",
                                             "metadata/policy/nonlinearity", "observations"}));
  EXPECT_EQ((*entries)[1].kind, Hdf5Kind::kString);
  EXPECT_TRUE((*entries)[1].shape.empty());
  EXPECT_EQ((*entries)[0].kind, Hdf5Kind::kFloat);
  EXPECT_EQ((*entries)[0].shape, (std::vector<std::int64_t>{2, 2}));

  StatusOr<std::vector<Hdf5Entry>> under = f->ListDatasets("metadata/policy");
  ASSERT_TRUE(under.ok());
  ASSERT_EQ(under->size(), 2u);
  EXPECT_EQ((*under)[0].path, "metadata/policy/fc0/weight");

  StatusOr<std::vector<std::string>> groups = f->ListGroups();
  ASSERT_TRUE(groups.ok());
  EXPECT_EQ(*groups, (std::vector<std::string>{"episode_3", "infos", "metadata"}));

  EXPECT_TRUE(f->HasDataset("infos/qpos"));
  EXPECT_FALSE(f->HasDataset("infos"));
  EXPECT_TRUE(f->HasGroup("infos"));
  EXPECT_FALSE(f->HasGroup("nope/deeper"));
  EXPECT_FALSE(f->HasDataset("nope/deeper"));

  StatusOr<std::optional<std::int64_t>> attr = f->ReadIntAttribute("episode_3", "total_steps");
  ASSERT_TRUE(attr.ok()) << attr.status().message();
  ASSERT_TRUE(attr->has_value());
  EXPECT_EQ(**attr, 42);
  attr = f->ReadIntAttribute("episode_3", "seed");
  ASSERT_TRUE(attr.ok());
  EXPECT_FALSE(attr->has_value());

  // A string where numbers are expected: the message names the file, the key and the kind.
  StatusOr<Hdf5Array> s = f->ReadFloat("metadata/algorithm");
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.status().message(), path));
  EXPECT_TRUE(Contains(s.status().message(), "'metadata/algorithm'"));
  EXPECT_TRUE(Contains(s.status().message(), "string"));

  StatusOr<Hdf5Array> missing = f->ReadFloat("infos/qvel");
  ASSERT_FALSE(missing.ok());
  EXPECT_TRUE(Contains(missing.status().message(), "'infos/qvel'"));
  EXPECT_TRUE(Contains(missing.status().message(), "missing"));

  StatusOr<Hdf5Array> group = f->ReadFloat("infos");
  ASSERT_FALSE(group.ok());
  EXPECT_TRUE(Contains(group.status().message(), "group"));
}

TEST(Hdf5FileTest, RejectsNonHdf5AndTruncatedFilesWithDistinctMessages) {
  const std::string text = TempPath("not_hdf5.h5");
  std::ofstream(text) << "observations,actions\n1,2\n";
  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(text);
  ASSERT_FALSE(f.ok());
  EXPECT_TRUE(Contains(f.status().message(), text));
  EXPECT_TRUE(Contains(f.status().message(), "not an HDF5 file"));

  const std::string good = TempPath("to_truncate.h5");
  {
    StatusOr<Hdf5File> w = Hdf5File::Create(good);
    ASSERT_TRUE(w.ok());
    ASSERT_TRUE(w->Write("observations", {1000, 4}, std::vector<float>(4000, 1.0f)).ok());
    ASSERT_TRUE(w->Close().ok());
  }
  const std::string cut = TempPath("truncated.h5");
  std::filesystem::copy_file(good, cut, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(cut, std::filesystem::file_size(good) / 2);
  f = Hdf5File::OpenReadOnly(cut);
  ASSERT_FALSE(f.ok());
  EXPECT_TRUE(Contains(f.status().message(), cut));
  EXPECT_TRUE(Contains(f.status().message(), "truncated"));

  f = Hdf5File::OpenReadOnly(TempPath("does_not_exist.h5"));
  ASSERT_FALSE(f.ok());
  EXPECT_TRUE(Contains(f.status().message(), "no such file"));
}

TEST(Hdf5FileTest, WriteErrorsNameTheKey) {
  const std::string path = TempPath("write_errors.h5");
  StatusOr<Hdf5File> f = Hdf5File::Create(path);
  ASSERT_TRUE(f.ok());
  Status s = f->Write("x", {2, 2}, {1, 2, 3});
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.message(), "'x'"));
  ASSERT_TRUE(f->Write("x", {1}, {1}).ok());
  s = f->Write("x", {1}, {1});
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.message(), "'x'"));
  ASSERT_TRUE(f->Close().ok());
  EXPECT_TRUE(f->Close().ok());  // twice is fine
  s = f->Write("y", {1}, {1});
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.message(), "closed"));

  StatusOr<Hdf5File> r = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(r.ok());
  s = r->Write("z", {1}, {1});
  ASSERT_FALSE(s.ok());
  EXPECT_TRUE(Contains(s.message(), "read-only"));
}

TEST(Hdf5FileTest, Float64OutsideFloat32RangeIsAnErrorNotInf) {
  const std::string path = TempPath("huge.h5");
  hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  hsize_t dims[1] = {2};
  hid_t space = H5Screate_simple(1, dims, nullptr);
  hid_t ds =
      H5Dcreate2(file, "rewards", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  double values[2] = {1.0, 1e300};
  ASSERT_GE(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values), 0);
  H5Dclose(ds);
  H5Sclose(space);
  H5Fclose(file);

  StatusOr<Hdf5File> f = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(f.ok());
  StatusOr<Hdf5Array> a = f->ReadFloat("rewards");
  ASSERT_FALSE(a.ok());
  EXPECT_TRUE(Contains(a.status().message(), "'rewards'"));
  EXPECT_TRUE(Contains(a.status().message(), "float32 range"));
}

TEST(Hdf5FileTest, MovedFromFileIsClosedAndTheTargetWorks) {
  const std::string path = TempPath("move.h5");
  StatusOr<Hdf5File> f = Hdf5File::Create(path);
  ASSERT_TRUE(f.ok());
  Hdf5File moved = std::move(f).value();
  ASSERT_TRUE(moved.Write("a", {1}, {5}).ok());
  ASSERT_TRUE(moved.Close().ok());
  StatusOr<Hdf5File> r = Hdf5File::OpenReadOnly(path);
  ASSERT_TRUE(r.ok());
  StatusOr<Hdf5Array> a = r->ReadFloat("a");
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->values, (std::vector<float>{5}));
}

}  // namespace
}  // namespace dfc::replay
