#include "common/file/h5.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "tests/temp_files.h"

namespace ca::h5 {
namespace {

namespace fs = std::filesystem;

// A fresh directory per test, removed afterwards.
class H5 : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("ca_h5_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }

  fs::path dir_;
};

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

template <class T>
std::vector<T> extremes() {
  using L = std::numeric_limits<T>;
  return {L::lowest(), T(0), T(1), T(42), L::max()};
}

template <class T>
void expect_roundtrip(const Group& g, const std::string& name) {
  const std::vector<T> values = extremes<T>();
  g.write(name, values);
  EXPECT_EQ(g.read<T>(name), values) << name;
}

TEST_F(H5, EveryNumberTypeRoundtrips) {
  {
    File f = File::create(path("types.h5"));
    expect_roundtrip<float>(f, "f32");
    expect_roundtrip<double>(f, "f64");
    expect_roundtrip<std::int32_t>(f, "i32");
    expect_roundtrip<std::uint32_t>(f, "u32");
    expect_roundtrip<std::int64_t>(f, "i64");
    expect_roundtrip<std::uint64_t>(f, "u64");
    expect_roundtrip<std::uint8_t>(f, "u8");
  }
  File f = File::open(path("types.h5"));
  EXPECT_EQ(f.read<std::uint64_t>("u64"), extremes<std::uint64_t>());
  EXPECT_EQ(f.read<std::uint8_t>("u8"), extremes<std::uint8_t>());
  EXPECT_EQ(f.open_dataset("i64").shape(), (std::vector<hsize_t>{5}));
  EXPECT_EQ(type_name(f.open_dataset("u8").stored_type().id()), "uint8");
  EXPECT_EQ(type_name(f.open_dataset("f32").stored_type().id()), "float32");
}

TEST_F(H5, ReadsWidenButNeverNarrow) {
  File f = File::create(path("widen.h5"));
  f.write("f32", std::vector<float>{1.5f, -2.25f});
  f.write("u32", std::vector<std::uint32_t>{4000000000u});
  f.write("i64", std::vector<std::int64_t>{1});
  EXPECT_EQ(f.read<double>("f32"), (std::vector<double>{1.5, -2.25}));
  EXPECT_EQ(f.read<std::int64_t>("u32"), (std::vector<std::int64_t>{4000000000}));
  try {
    (void)f.read<std::int32_t>("i64");
    FAIL() << "narrowing read did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "stored as int64")) << e.what();
    EXPECT_TRUE(contains(e.what(), "/i64")) << e.what();
  }
  EXPECT_THROW((void)f.read<float>("u32"), Error);
}

TEST_F(H5, MatrixKeepsShapeAndRowOrder) {
  const std::vector<double> vertices = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 2.5};
  File f = File::create(path("matrix.h5"));
  Dataset d = f.write_matrix("geometry/vertices", vertices, 3);
  EXPECT_EQ(d.shape(), (std::vector<hsize_t>{4, 3}));
  EXPECT_EQ(d.rows(), 4u);
  EXPECT_EQ(d.row_width(), 3u);
  EXPECT_EQ(f.read<double>("geometry/vertices"), vertices);
  EXPECT_EQ(d.read_rows<double>(2, 2), (std::vector<double>{1, 1, 0, 0, 1, 2.5}));
}

TEST_F(H5, AttributesRoundtripOnFileGroupAndDataset) {
  {
    File f = File::create(path("attrs.h5"));
    f.set_attribute("format", "colored-architecture");
    f.set_attribute("version", std::int32_t{3});
    Group g = f.create_group("sky");
    g.set_attribute("turbidity", 2.5);
    g.set_attribute("levels", std::vector<std::uint32_t>{1, 4, 16});
    Dataset d = f.write("x", std::vector<float>{1, 2});
    d.set_attribute("unit", "W m-2 sr-1 \xc2\xb5m");  // UTF-8 survives
    d.set_attribute("unit", "cd/m2");                 // replaces
  }
  File f = File::open(path("attrs.h5"));
  EXPECT_EQ(f.string_attribute("format"), "colored-architecture");
  EXPECT_EQ(f.attribute<std::int32_t>("version"), 3);
  EXPECT_EQ(f.attribute<std::int64_t>("version"), 3);
  Group g = f.open_group("sky");
  EXPECT_DOUBLE_EQ(g.attribute<double>("turbidity"), 2.5);
  EXPECT_EQ(g.attribute_vector<std::uint32_t>("levels"), (std::vector<std::uint32_t>{1, 4, 16}));
  EXPECT_EQ(g.attribute_names(), (std::vector<std::string>{"levels", "turbidity"}));
  EXPECT_EQ(f.open_dataset("x").string_attribute("unit"), "cd/m2");
}

TEST_F(H5, MissingAttributeErrorNamesIt) {
  File f = File::create(path("noattr.h5"));
  Group g = f.create_group("equations");
  try {
    (void)g.attribute<std::int32_t>("term_count");
    FAIL() << "missing attribute did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "\"term_count\"")) << e.what();
    EXPECT_TRUE(contains(e.what(), "/equations in ")) << e.what();
    EXPECT_TRUE(contains(e.what(), "no such attribute")) << e.what();
  }
}

TEST_F(H5, StringDatasetsRoundtrip) {
  const std::vector<std::string> names = {"jamb", "B\xc3\xa9ton brut", "", "glass"};
  {
    File f = File::create(path("strings.h5"));
    f.write_strings("materials/names", names);
  }
  File f = File::open(path("strings.h5"));
  EXPECT_EQ(f.read_strings("materials/names"), names);
}

// Other tools (h5py, say) write variable-length strings; readers accept them.
TEST_F(H5, VariableLengthStringsAreReadToo) {
  File f = File::create(path("vlen.h5"));
  Handle type(check_id(H5Tcopy(H5T_C_S1), "copying"), H5Tclose);
  check(H5Tset_size(type.id(), H5T_VARIABLE), "sizing");
  const char* values[] = {"alpha", "", "gamma ray"};
  Dataset d = f.create_dataset("names", type.id(), {3});
  check(H5Dwrite(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values), "writing");
  Dataspace scalar = Dataspace::scalar();
  Handle attr(check_id(H5Acreate2(f.id(), "tool", type.id(), scalar.id(), H5P_DEFAULT, H5P_DEFAULT),
                       "creating"),
              H5Aclose);
  check(H5Awrite(attr.id(), type.id(), &values[2]), "writing");
  EXPECT_EQ(d.read_strings(), (std::vector<std::string>{"alpha", "", "gamma ray"}));
  EXPECT_EQ(f.string_attribute("tool"), "gamma ray");
}

TEST_F(H5, TextDatasetHoldsMoreThanAnAttributeCould) {
  std::string json = "{\"report\": [";
  while (json.size() < 200000) json += "{\"stage\": \"form factors\", \"seconds\": 1.25},";
  json += "{}]}";
  File f = File::create(path("text.h5"));
  f.write_text("report", json);
  EXPECT_EQ(f.read_text("report"), json);
}

TEST_F(H5, TooLongStringIsRefused) {
  File f = File::create(path("long.h5"));
  Dataset d = f.create_strings("names", 2, 4);
  const std::vector<std::string> values = {"ok", "toolong"};
  EXPECT_THROW(d.write_strings(values), Error);
}

TEST_F(H5, CompressedChunkedFileIsSmallerThanRaw) {
  std::vector<std::uint32_t> ramp(1 << 18);
  std::iota(ramp.begin(), ramp.end(), 0u);
  {
    File raw = File::create(path("raw.h5"));
    raw.write("ramp", ramp);
    File packed = File::create(path("packed.h5"));
    Dataset d = packed.write("ramp", ramp, {.chunk_rows = 1 << 14, .deflate_level = 4});
    EXPECT_TRUE(d.is_compressed());
    EXPECT_EQ(d.chunk_rows(), hsize_t{1} << 14);
    EXPECT_LT(d.storage_bytes(), ramp.size() * sizeof(std::uint32_t) / 4);
  }
  EXPECT_LT(fs::file_size(path("packed.h5")), fs::file_size(path("raw.h5")) / 4);
  EXPECT_EQ(File::open(path("packed.h5")).read<std::uint32_t>("ramp"), ramp);
}

TEST_F(H5, ChunkIsClampedToRowsOfFixedDataset) {
  File f = File::create(path("clamp.h5"));
  EXPECT_EQ(f.write("small", std::vector<double>(10, 1.0), {.chunk_rows = 1000}).chunk_rows(), 10u);
  EXPECT_EQ(f.write("empty", std::vector<double>{}, {.chunk_rows = 1000}).chunk_rows(), 0u);
  EXPECT_EQ(f.write("plain", std::vector<double>(10, 1.0)).chunk_rows(), 0u);
}

TEST_F(H5, ExtendibleDatasetAppendsChunkByChunk) {
  std::vector<std::uint32_t> all;
  {
    File f = File::create(path("append.h5"));
    Dataset d = f.create_dataset<std::uint32_t>(
        "terms", {0}, {.chunk_rows = 16, .deflate_level = 1, .extendible = true});
    for (std::uint32_t block = 0; block < 5; ++block) {
      std::vector<std::uint32_t> part;
      for (std::uint32_t i = 0; i < 7 * block + 3; ++i) part.push_back(1000 * block + i);
      d.append(part);
      all.insert(all.end(), part.begin(), part.end());
    }
    EXPECT_EQ(d.rows(), all.size());
  }
  File f = File::open(path("append.h5"));
  EXPECT_EQ(f.read<std::uint32_t>("terms"), all);
  EXPECT_EQ(f.open_dataset("terms").max_shape()[0], H5S_UNLIMITED);
}

TEST_F(H5, ExtendibleMatrixAppendsWholeRows) {
  File f = File::create(path("append2.h5"));
  Dataset d =
      f.create_dataset<std::int64_t>("pairs", {0, 2}, {.chunk_rows = 4, .extendible = true});
  d.append(std::vector<std::int64_t>{1, 2, 3, 4});
  d.append(std::vector<std::int64_t>{5, 6});
  EXPECT_EQ(d.shape(), (std::vector<hsize_t>{3, 2}));
  EXPECT_EQ(d.read_rows<std::int64_t>(1, 2), (std::vector<std::int64_t>{3, 4, 5, 6}));
}

TEST_F(H5, FixedDatasetRefusesAppend) {
  File f = File::create(path("fixed.h5"));
  Dataset d = f.write("x", std::vector<float>{1, 2, 3});
  try {
    d.append(std::vector<float>{4});
    FAIL() << "append to a fixed dataset did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "not extendible")) << e.what();
  }
}

TEST_F(H5, HyperslabReadsReturnTheRequestedRows) {
  std::vector<float> v(1000);
  std::iota(v.begin(), v.end(), 0.0f);
  File f = File::create(path("slab.h5"));
  Dataset d = f.write("v", v, {.chunk_rows = 64, .deflate_level = 1});
  EXPECT_EQ(d.read_rows<float>(130, 3), (std::vector<float>{130, 131, 132}));
  EXPECT_EQ(d.read_rows<float>(1000, 0), (std::vector<float>{}));
  std::vector<float> tail(10);
  d.read_rows_into(990, tail);
  EXPECT_EQ(tail, std::vector<float>(v.end() - 10, v.end()));
  try {
    (void)d.read_rows<float>(995, 10);
    FAIL() << "read past the end did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "rows [995, 1005)")) << e.what();
    EXPECT_TRUE(contains(e.what(), "has 1000 rows")) << e.what();
  }
}

// The viewer's access pattern: stream a large dataset through one chunk-sized buffer.
TEST_F(H5, TenMillionElementsStreamInMillionElementChunks) {
  constexpr hsize_t kTotal = 10'000'000;
  constexpr hsize_t kChunk = 1'000'000;
  auto value = [](hsize_t i) { return static_cast<std::uint32_t>(i * 2654435761u >> 7); };
  {
    File f = File::create(path("big.h5"));
    Dataset d = f.create_dataset<std::uint32_t>("terms", {kTotal}, {.chunk_rows = 1 << 18});
    std::vector<std::uint32_t> block(kChunk);
    for (hsize_t first = 0; first < kTotal; first += kChunk) {
      for (hsize_t i = 0; i < kChunk; ++i) block[i] = value(first + i);
      d.write_rows(first, block);
    }
  }
  File f = File::open(path("big.h5"));
  Dataset d = f.open_dataset("terms");
  ASSERT_EQ(d.rows(), kTotal);
  std::vector<std::uint32_t> buffer(kChunk);
  hsize_t mismatches = 0;
  for (hsize_t first = 0; first < kTotal; first += kChunk) {
    d.read_rows_into(first, buffer);
    for (hsize_t i = 0; i < kChunk; ++i) mismatches += buffer[i] != value(first + i);
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST_F(H5, LinksExistListAndKind) {
  File f = File::create(path("links.h5"));
  f.write("a/b/values", std::vector<double>{1});
  f.create_group("c");
  EXPECT_TRUE(f.exists("a/b/values"));
  EXPECT_TRUE(f.exists("/a/b"));
  EXPECT_FALSE(f.exists("a/missing"));
  EXPECT_FALSE(f.exists("missing/deeper"));
  EXPECT_FALSE(f.exists("a/b/values/below"));
  EXPECT_EQ(f.list(), (std::vector<std::string>{"a", "c"}));
  EXPECT_EQ(f.open_group("a").list(), (std::vector<std::string>{"b"}));
  EXPECT_EQ(f.kind("a/b"), Kind::Group);
  EXPECT_EQ(f.kind("a/b/values"), Kind::Dataset);
  EXPECT_EQ(f.kind("nope"), Kind::Missing);
  EXPECT_EQ(f.open_group("a").open_dataset("b/values").path(), "/a/b/values");
}

TEST_F(H5, MissingDatasetErrorNamesPathAndFile) {
  File f = File::create(path("room.h5"));
  f.create_group("equations");
  try {
    (void)f.open_group("equations").read<float>("coefficients");
    FAIL() << "missing dataset did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "/equations/coefficients in ")) << e.what();
    EXPECT_TRUE(contains(e.what(), "room.h5")) << e.what();
  }
}

TEST_F(H5, NonHdf5FileErrorNamesFileAndCarriesStack) {
  const fs::path text = path("notes.txt");
  std::ofstream(text) << "this is not an HDF5 file, just some text long enough to be read\n";
  try {
    (void)File::open(text);
    FAIL() << "opening a text file did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), text.string())) << e.what();
    EXPECT_TRUE(contains(e.what(), "H5Fopen()")) << e.what();
    EXPECT_TRUE(contains(e.what(), "signature")) << e.what();
  }
}

TEST_F(H5, MissingFileErrorNamesIt) {
  try {
    (void)File::open(path("absent.h5"));
    FAIL() << "opening a missing file did not throw";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), "absent.h5 for reading: no such file")) << e.what();
  }
}

TEST_F(H5, TruncatedFileIsRefused) {
  const fs::path file = path("cut.h5");
  {
    File f = File::create(file);
    f.write("v", std::vector<double>(100000, 0.5));
  }
  fs::resize_file(file, fs::file_size(file) / 2);
  try {
    File f = File::open(file);
    (void)f.read<double>("v");
    FAIL() << "truncated file read without error";
  } catch (const Error& e) {
    EXPECT_TRUE(contains(e.what(), file.string())) << e.what();
    EXPECT_TRUE(contains(e.what(), "truncated")) << e.what();
  }
}

TEST_F(H5, FailedCallMessageSaysWhatAndCarriesHdf5Stack) {
  File f = File::create(path("twice.h5"));
  f.write("x", std::vector<float>{1});
  try {
    f.write("x", std::vector<float>{2});
    FAIL() << "creating a dataset twice did not throw";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("creating dataset /x in " + path("twice.h5").string(), 0), 0u) << m;
    EXPECT_TRUE(contains(m, "\n  H5Dcreate2(): ")) << m;
    EXPECT_TRUE(contains(m, "already exists")) << m;
  }
}

TEST_F(H5, CloseRefusesWhileDatasetsAreOpen) {
  File f = File::create(path("open.h5"));
  Dataset d = f.write("x", std::vector<float>{1});
  EXPECT_THROW(f.close(), Error);
  d = f.open_dataset("x");  // replaces (and closes) the old handle; one still open
  EXPECT_THROW(f.close(), Error);
  { Dataset gone = std::move(d); }
  f.close();
  EXPECT_FALSE(f.is_open());
}

TEST_F(H5, AtomicFileWithoutCommitLeavesNothing) {
  const fs::path out = path("out.h5");
  {
    AtomicFile writer(out);
    writer.file().write("x", std::vector<double>{1, 2, 3});
    EXPECT_TRUE(fs::exists(writer.temp_path()));
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_TRUE(fs::is_empty(dir_)) << "temporary file left behind";
}

TEST_F(H5, AtomicFileCommitReplacesFinalPath) {
  const fs::path out = path("out.h5");
  std::ofstream(out) << "an older, incomplete result";
  {
    AtomicFile writer(out);
    writer.file().write("x", std::vector<double>{1, 2, 3});
    writer.commit();
    EXPECT_TRUE(writer.committed());
  }
  EXPECT_TRUE(test::leftover_temps(path("out.h5")).empty());
  EXPECT_EQ(File::open(out).read<double>("x"), (std::vector<double>{1, 2, 3}));
}

}  // namespace
}  // namespace ca::h5
