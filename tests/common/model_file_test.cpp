#include "common/file/model_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "tests/temp_files.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

// A small model that uses every part of the file: three materials of the three kinds, two
// variables, four monomials, one light of each kind, a point light, two sensors, two bounce
// groups, transport rows.
Model small_model() {
  Model m;
  m.scene_file = "room/scene.json";
  m.scene_hash = "sha256:0123abcd";
  m.settings_json = R"({"preset": "draft", "bounces": 1})";
  m.report_json = R"({"patches": 2, "terms": {"min": 1, "max": 2}})";
  m.site = {47.37, 8.54, 1.0, 408.0};
  m.ground_reflectance = 0.18;
  m.ground_editable = false;

  m.vertices = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 2.5e6}};
  m.patch_vertices = {{{0, 1, 2}}, {{0, 2, 3}}};
  m.patch_material = {0, 1};
  m.patch_area = {0.5, 0.75};
  m.patch_normal = {{0, 0, 1}, {0.6, 0, 0.8}};
  m.patch_centroid = {{2.0 / 3, 1.0 / 3, 0}, {1.0 / 3, 2.0 / 3, 1e6 / 1.2}};

  ModelMaterial wall{"wall", MaterialKind::Diffuse, true, Rgb(0.8, 0.7, 0.6), 0, Rgb(), 0, -1, 0.5,
                     1};
  ModelMaterial glass{"glass (clear, 6 mm)",
                      MaterialKind::Glazing,
                      true,
                      Rgb(0.08, 0.08, 0.08),
                      0.81,
                      Rgb(),
                      -1,
                      1,
                      0.75,
                      1};
  ModelMaterial lamp{
      "lamp", MaterialKind::Emitter, false, Rgb(0.9, 0.9, 0.9), 0, Rgb(1200, 1100, 900), -1, -1, 0,
      0};
  m.materials = {wall, glass, lamp};
  m.point_lights = {{"desk lamp", {0.5, 0.5, 0.8}, 800, Rgb(1.1, 1.0, 0.8)}};
  m.sensors = {{"S1", {0.2, 0.3, 0.85}, {0, 0, 1}}, {"S2", {0.7, 0.3, 0.85}, {0, 0, -1}}};

  Equations& eq = m.equations;
  eq.sky_leaf_level = 2;  // 84 nodes; transfer level 1 is nodes 4..19
  eq.transfer_level = 1;
  eq.variables = {{MaterialId(0), VariableKind::Reflectance},
                  {MaterialId(1), VariableKind::Transmittance}};
  Monomial rho, tau, rho2;
  EXPECT_TRUE(Monomial().times(0, &rho));
  EXPECT_TRUE(Monomial().times(1, &tau));
  EXPECT_TRUE(rho.times(0, &rho2));
  eq.monomials = {Monomial(), rho, tau, rho2};
  eq.lights = {{LightKind::SkyNode, 5},
               {LightKind::Ground, 0},
               {LightKind::Emitter, 2},
               {LightKind::PointLight, 0}};

  ReceiverEquations& p = eq.patches;
  p.sky_offsets = {0, 2, 3};
  p.sky_entries = {{SkyNodeId(4), 0, 1.0f}, {SkyNodeId(83), 2, 0.25f}, {SkyNodeId(20), 2, 0.5f}};
  p.bounce_groups = 2;
  p.term_offsets = {0, 1, 3, 3, 4};
  p.terms = {{1, 0, {0.1f, 0.2f, 0.3f}},
             {0, 1, {1e-7f, 2e-7f, 3e-7f}},
             {3, 3, {0.5f, 0.5f, 0.5f}},
             {2, 2, {12.f, 11.f, 10.f}}};
  ReceiverEquations& s = eq.sensors;
  s.sky_offsets = {0, 1, 1};
  s.sky_entries = {{SkyNodeId(7), 0, 0.75f}};
  s.bounce_groups = 2;
  s.term_offsets = {0, 1, 1, 1, 2};
  s.terms = {{0, 0, {3.f, 2.f, 1.f}}, {2, 3, {0.25f, 0.125f, 0.0625f}}};

  m.patch_transport.offsets = {0, 1, 2};
  m.patch_transport.entries = {{1, 0, {0.2f, 0.2f, 0.2f}}, {0, 2, {0.1f, 0.3f, 0.5f}}};
  m.sensor_transport.offsets = {0, 2, 2};
  m.sensor_transport.entries = {{0, 0, {0.4f, 0.4f, 0.4f}}, {1, 2, {0.05f, 0.05f, 0.05f}}};
  return m;
}

// A model whose patches have many rows, so ranges cross chunk boundaries.
Model big_model(std::uint32_t patches) {
  Model m = small_model();
  m.patch_vertices.assign(patches, {0, 1, 2});
  m.patch_material.assign(patches, 0);
  m.patch_area.assign(patches, 0.5);
  m.patch_normal.assign(patches, {0, 0, 1});
  m.patch_centroid.assign(patches, {0.3, 0.3, 0});
  ReceiverEquations& p = m.equations.patches;
  p = {};
  p.bounce_groups = 2;
  p.sky_offsets = {0};
  p.term_offsets = {0};
  for (std::uint32_t i = 0; i < patches; ++i) {
    for (std::uint32_t k = 0; k < i % 5; ++k)
      p.sky_entries.push_back({SkyNodeId((i + k) % 84), k % 4, 0.125f * static_cast<float>(k + 1)});
    p.sky_offsets.push_back(p.sky_entries.size());
    for (int d = 0; d < 2; ++d) {
      for (std::uint32_t k = 0; k < (i + static_cast<std::uint32_t>(d)) % 7; ++k) {
        const float c = static_cast<float>(i) + 0.001f * static_cast<float>(k);
        p.terms.push_back({(i + k) % 4, (i * 3 + k) % 4, {c, -c, 0.5f * c}});
      }
      p.term_offsets.push_back(p.terms.size());
    }
  }
  m.patch_transport.offsets.assign(patches + 1, 0);
  m.patch_transport.entries.clear();
  return m;
}

// --- comparison -----------------------------------------------------------------------------

auto fields(const ModelMaterial& m) {
  return std::tie(m.name, m.kind, m.editable, m.reflectance, m.transmittance, m.exitance,
                  m.reflectance_variable, m.transmittance_variable, m.area_m2, m.patch_count);
}
auto fields(const ModelPointLight& p) { return std::tie(p.name, p.position, p.flux_lm, p.colour); }
auto fields(const ModelSensor& s) { return std::tie(s.name, s.position, s.normal); }
auto fields(const Variable& v) { return std::tie(v.material, v.kind); }
auto fields(const LightVariable& l) { return std::tie(l.kind, l.ref); }
auto fields(const SkyTreeEntry& e) { return std::tie(e.node, e.monomial, e.fraction); }
auto fields(const Term& t) { return std::tie(t.light, t.monomial, t.coefficient); }
auto fields(const TransportEntry& e) { return std::tie(e.target, e.glazing, e.factor); }

template <class T>
void expect_same_items(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_TRUE(fields(a[i]) == fields(b[i])) << what << " " << i;
}

void expect_same(const ReceiverEquations& a, const ReceiverEquations& b) {
  EXPECT_EQ(a.sky_offsets, b.sky_offsets);
  expect_same_items(a.sky_entries, b.sky_entries, "sky entry");
  EXPECT_EQ(a.bounce_groups, b.bounce_groups);
  EXPECT_EQ(a.term_offsets, b.term_offsets);
  expect_same_items(a.terms, b.terms, "term");
}

void expect_same(const TransportRows& a, const TransportRows& b) {
  EXPECT_EQ(a.offsets, b.offsets);
  expect_same_items(a.entries, b.entries, "transport entry");
}

void expect_same(const Model& a, const Model& b) {
  EXPECT_EQ(a.scene_file, b.scene_file);
  EXPECT_EQ(a.scene_hash, b.scene_hash);
  EXPECT_EQ(a.settings_json, b.settings_json);
  EXPECT_EQ(a.report_json, b.report_json);
  EXPECT_EQ(std::tie(a.site.latitude, a.site.longitude, a.site.timezone, a.site.elevation),
            std::tie(b.site.latitude, b.site.longitude, b.site.timezone, b.site.elevation));
  EXPECT_EQ(a.ground_reflectance, b.ground_reflectance);
  EXPECT_EQ(a.ground_editable, b.ground_editable);
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.patch_vertices, b.patch_vertices);
  EXPECT_EQ(a.patch_material, b.patch_material);
  EXPECT_EQ(a.patch_area, b.patch_area);
  EXPECT_EQ(a.patch_normal, b.patch_normal);
  EXPECT_EQ(a.patch_centroid, b.patch_centroid);
  expect_same_items(a.materials, b.materials, "material");
  expect_same_items(a.point_lights, b.point_lights, "point light");
  expect_same_items(a.sensors, b.sensors, "sensor");
  EXPECT_EQ(a.equations.sky_leaf_level, b.equations.sky_leaf_level);
  EXPECT_EQ(a.equations.transfer_level, b.equations.transfer_level);
  expect_same_items(a.equations.variables, b.equations.variables, "variable");
  EXPECT_EQ(a.equations.monomials, b.equations.monomials);
  expect_same_items(a.equations.lights, b.equations.lights, "light");
  expect_same(a.equations.patches, b.equations.patches);
  expect_same(a.equations.sensors, b.equations.sensors);
  expect_same(a.patch_transport, b.patch_transport);
  expect_same(a.sensor_transport, b.sensor_transport);
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

class ModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ca_model_file_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }

  // The InputError message of reading `file`; fails the test if it reads.
  static std::string refusal(const fs::path& file) {
    try {
      read_model(file);
    } catch (const InputError& e) {
      return e.what();
    }
    ADD_FAILURE() << file << " was read";
    return {};
  }

  fs::path written(const Model& model, const std::string& name,
                   const ModelWriteOptions& options = {}) const {
    const fs::path p = path(name);
    write_model(model, p, options);
    return p;
  }

  fs::path dir_;
};

// --- round trip -----------------------------------------------------------------------------

TEST_F(ModelFileTest, RoundTripKeepsEveryField) {
  const Model model = small_model();
  expect_same(read_model(written(model, "room.h5")), model);
}

TEST_F(ModelFileTest, RoundTripOfEmptyModel) {
  Model model;
  model.equations.sky_leaf_level = 0;
  model.equations.transfer_level = 0;
  expect_same(read_model(written(model, "empty.h5")), model);
}

TEST_F(ModelFileTest, UncompressedRoundTripKeepsEveryField) {
  const Model model = small_model();
  expect_same(read_model(written(model, "plain.h5", {.chunk_rows = 0, .deflate_level = -1})),
              model);
}

TEST_F(ModelFileTest, WithoutTransportHasNoTransportRows) {
  const Model model = small_model();
  const fs::path p = written(model, "room.h5", {.store_transport = false});
  EXPECT_FALSE(ModelFile(p).has_transport());
  const Model back = read_model(p);
  EXPECT_EQ(back.patch_transport.offsets, std::vector<std::uint64_t>{0});
  EXPECT_TRUE(back.patch_transport.entries.empty());
  expect_same(back.equations.patches, model.equations.patches);
}

TEST_F(ModelFileTest, BigArraysAreChunkedAndCompressed) {
  const fs::path p = written(big_model(300), "big.h5", {.chunk_rows = 128});
  const ModelFile file(p);
  const h5::Dataset terms = file.file().open_dataset(
      ModelFile::equations_dataset(Receivers::Patches, "term_coefficient"));
  EXPECT_EQ(terms.chunk_rows(), 128u);
  EXPECT_TRUE(terms.is_compressed());
  EXPECT_FALSE(file.file().open_dataset("/materials/kind").is_compressed());
}

// --- streaming ------------------------------------------------------------------------------

TEST_F(ModelFileTest, StreamedTermRangeEqualsMemory) {
  const Model model = big_model(500);
  const ModelFile file(written(model, "big.h5", {.chunk_rows = 256}));
  const auto& terms = model.equations.patches.terms;
  ASSERT_EQ(file.term_count(Receivers::Patches), terms.size());
  ASSERT_GT(terms.size(), 1500u);
  std::vector<Term> range(1000);
  file.read_terms(Receivers::Patches, 333, range);
  expect_same_items(range, std::vector<Term>(terms.begin() + 333, terms.begin() + 1333), "term");
}

TEST_F(ModelFileTest, StreamedSkyEntriesAndOffsetsEqualMemory) {
  const Model model = big_model(500);
  const ModelFile file(written(model, "big.h5", {.chunk_rows = 100}));
  const ReceiverEquations& p = model.equations.patches;
  std::vector<SkyTreeEntry> sky(400);
  file.read_sky_entries(Receivers::Patches, 150, sky);
  expect_same_items(
      sky, std::vector<SkyTreeEntry>(p.sky_entries.begin() + 150, p.sky_entries.begin() + 550),
      "sky entry");
  std::vector<std::uint64_t> offsets(200);
  file.read_term_offsets(Receivers::Patches, 801, offsets);
  EXPECT_EQ(offsets, std::vector<std::uint64_t>(p.term_offsets.begin() + 801,
                                                p.term_offsets.begin() + 1001));
}

TEST_F(ModelFileTest, TablesArePresentWithoutRows) {
  const Model model = small_model();
  const ModelFile file(written(model, "room.h5"));
  expect_same_items(file.tables().materials, model.materials, "material");
  EXPECT_EQ(file.tables().equations.monomials, model.equations.monomials);
  EXPECT_TRUE(file.tables().equations.patches.terms.empty());
  EXPECT_EQ(file.receiver_count(Receivers::Sensors), 2u);
  EXPECT_EQ(file.bounce_groups(Receivers::Patches), 2);
}

TEST_F(ModelFileTest, ReadingPastTheEndNamesTheDataset) {
  const ModelFile file(written(small_model(), "room.h5"));
  std::vector<Term> terms(3);
  try {
    file.read_terms(Receivers::Patches, 2, terms);
    FAIL() << "read past the end";
  } catch (const InputError& e) {
    EXPECT_TRUE(contains(e.what(), "room.h5")) << e.what();
    EXPECT_TRUE(contains(e.what(), "/equations/patches/term_light")) << e.what();
  }
}

// --- range writing (the parallel writer's pieces) -------------------------------------------

TEST_F(ModelFileTest, RangesWrittenSeparatelyEqualOneRange) {
  const Model model = big_model(40);
  const ReceiverEquations& all = model.equations.patches;
  const int g = all.bounce_groups;
  // Two "ranks": patches [0, 17) and [17, 40), each with local offsets.
  auto part = [&](std::size_t begin, std::size_t end) {
    ReceiverEquations r;
    r.bounce_groups = g;
    r.sky_offsets = {0};
    r.term_offsets = {0};
    for (std::size_t i = begin; i < end; ++i) {
      r.sky_offsets.push_back(all.sky_offsets[i + 1] - all.sky_offsets[begin]);
      for (int d = 0; d < g; ++d)
        r.term_offsets.push_back(all.term_offsets[all.group(i, d) + 1] - all.terms_begin(begin, 0));
    }
    r.sky_entries.assign(
        all.sky_entries.begin() + static_cast<std::ptrdiff_t>(all.sky_offsets[begin]),
        all.sky_entries.begin() + static_cast<std::ptrdiff_t>(all.sky_offsets[end]));
    r.terms.assign(all.terms.begin() + static_cast<std::ptrdiff_t>(all.terms_begin(begin, 0)),
                   all.terms.begin() + static_cast<std::ptrdiff_t>(all.terms_begin(end, 0)));
    return r;
  };
  const fs::path p = path("ranges.h5");
  {
    const ModelLayout layout = model_layout(model);
    h5::AtomicFile out(p, h5::checksummed_file_access());
    create_model_layout(out.file(), layout, {.chunk_rows = 16});
    write_model_tables(out.file(), layout, model);
    const RowWriteOptions blocks{.block_rows = 5};
    // The second range first: ranges are independent.
    write_equation_rows(out.file(), layout, Receivers::Patches, part(17, 40),
                        {17, all.sky_offsets[17], all.terms_begin(17, 0), true}, blocks);
    write_equation_rows(out.file(), layout, Receivers::Patches, part(0, 17), {0, 0, 0, false},
                        blocks);
    write_equation_rows(out.file(), layout, Receivers::Sensors, model.equations.sensors);
    for (Receivers which : {Receivers::Patches, Receivers::Sensors})
      write_transport_rows(
          out.file(), layout, which,
          which == Receivers::Patches ? model.patch_transport : model.sensor_transport);
    mark_model_complete(out.file());
    out.commit();
  }
  expect_same(read_model(p), model);
}

// --- refusals -------------------------------------------------------------------------------

TEST_F(ModelFileTest, RefusesFileWithoutComplete) {
  const fs::path p = written(small_model(), "room.h5");
  {
    h5::File f = h5::File::open(p, h5::Access::ReadWrite);
    ASSERT_GE(H5Adelete(f.id(), "complete"), 0);
  }
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, p.string())) << message;
  EXPECT_TRUE(contains(message, "complete")) << message;
}

TEST_F(ModelFileTest, RefusesOtherVersionNamingBoth) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File::open(p, h5::Access::ReadWrite).set_attribute("format_version", std::int32_t{3});
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "version 3")) << message;
  EXPECT_TRUE(contains(message, "version 2")) << message;
}

TEST_F(ModelFileTest, RefusesNonHdf5File) {
  const fs::path p = path("notes.h5");
  std::ofstream(p) << "these are not the equations you are looking for\n";
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "not an HDF5 file")) << message;
  EXPECT_TRUE(contains(message, p.string())) << message;
}

TEST_F(ModelFileTest, RefusesHdf5FileOfAnotherKind) {
  const fs::path p = path("other.h5");
  {
    h5::File f = h5::File::create(p);
    f.write("values", std::vector<double>{1, 2, 3});
    f.set_attribute("format", std::string_view("someone-elses-format"));
  }
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "not a Colored Architecture radiosity file")) << message;
  EXPECT_TRUE(contains(message, "someone-elses-format")) << message;
}

TEST_F(ModelFileTest, RefusesTruncatedFile) {
  const fs::path p = written(big_model(200), "big.h5");
  fs::resize_file(p, fs::file_size(p) / 2);
  EXPECT_THROW(read_model(p), InputError);
}

TEST_F(ModelFileTest, RefusesMissingFile) {
  EXPECT_TRUE(contains(refusal(path("nowhere.h5")), "no such file"));
}

TEST_F(ModelFileTest, RefusesDecreasingOffsetsNamingTheDataset) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File::open(p, h5::Access::ReadWrite)
      .open_dataset("/equations/patches/term_offsets")
      .write_rows(2, std::vector<std::uint64_t>{0});
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "/equations/patches/term_offsets")) << message;
  EXPECT_TRUE(contains(message, "must not decrease")) << message;
}

TEST_F(ModelFileTest, RefusesOffsetsNotEndingAtTheRowCount) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File::open(p, h5::Access::ReadWrite)
      .open_dataset("/equations/sensors/sky_offsets")
      .write_rows(1, std::vector<std::uint64_t>{0, 0});
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "/equations/sensors/sky_offsets")) << message;
  EXPECT_TRUE(contains(message, "last offset")) << message;
}

TEST_F(ModelFileTest, RefusesMonomialOutOfRangeNamingTheDataset) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File::open(p, h5::Access::ReadWrite)
      .open_dataset("/equations/patches/term_monomial")
      .write_rows(1, std::vector<std::uint32_t>{4});
  const std::string message = refusal(p);
  EXPECT_TRUE(
      contains(message, "/equations/patches/term_monomial: row 1 is 4, but there are 4 monomials"))
      << message;
  // The streaming accessor opens it (rows are checked as they are read) and refuses the row.
  const ModelFile file(p);
  std::vector<Term> terms(2);
  EXPECT_THROW(file.read_terms(Receivers::Patches, 0, terms), InputError);
}

TEST_F(ModelFileTest, RefusesSkyNodeOutsideTheDome) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File::open(p, h5::Access::ReadWrite)
      .open_dataset("/equations/patches/sky_node")
      .write_rows(1, std::vector<std::uint32_t>{84});
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "/equations/patches/sky_node")) << message;
  EXPECT_TRUE(contains(message, "84 sky nodes in a dome of leaf level 2")) << message;
}

TEST_F(ModelFileTest, RefusesMaterialIndexOutOfRange) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File::open(p, h5::Access::ReadWrite)
      .open_dataset("/geometry/patch_material")
      .write_rows(1, std::vector<std::uint32_t>{3});
  EXPECT_TRUE(
      contains(refusal(p), "/geometry/patch_material: row 1 is 3, but there are 3 materials"));
}

TEST_F(ModelFileTest, RefusesShapeMismatch) {
  const fs::path p = written(small_model(), "room.h5");
  {
    h5::File f = h5::File::open(p, h5::Access::ReadWrite);
    ASSERT_GE(H5Ldelete(f.id(), "/geometry/patch_normal", H5P_DEFAULT), 0);
    f.write_matrix("/geometry/patch_normal", std::vector<double>{0, 0, 1, 0}, 2);
  }
  const std::string message = refusal(p);
  EXPECT_TRUE(contains(message, "/geometry/patch_normal: shape 2 x 2, expected 2 x 3")) << message;
}

TEST_F(ModelFileTest, RefusesMissingDatasetNamingIt) {
  const fs::path p = written(small_model(), "room.h5");
  {
    h5::File f = h5::File::open(p, h5::Access::ReadWrite);
    ASSERT_GE(H5Ldelete(f.id(), "/materials/exitance", H5P_DEFAULT), 0);
  }
  EXPECT_TRUE(contains(refusal(p), "/materials/exitance"));
}

// --- writing safely -------------------------------------------------------------------------

TEST_F(ModelFileTest, FailedWriteLeavesNoFile) {
  Model model = small_model();
  model.equations.patches.terms[2].monomial = 9;  // fails a check after the layout exists
  const fs::path p = path("room.h5");
  try {
    write_model(model, p);
    FAIL() << "an inconsistent model was written";
  } catch (const InternalError& e) {
    EXPECT_TRUE(contains(e.what(), "/equations/patches/term_monomial")) << e.what();
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(test::leftover_temps(path("room.h5")).empty());
}

TEST_F(ModelFileTest, FailedWriteKeepsTheOlderFile) {
  const Model good = small_model();
  const fs::path p = written(good, "room.h5");
  Model bad = good;
  bad.equations.sensors.sky_entries[0].node = SkyNodeId(1000);
  EXPECT_THROW(write_model(bad, p), InternalError);
  expect_same(read_model(p), good);
}

TEST_F(ModelFileTest, WriterDestroyedBeforeCommitLeavesNoFile) {
  const Model model = small_model();
  const fs::path p = path("room.h5");
  {
    const ModelLayout layout = model_layout(model);
    h5::AtomicFile out(p, h5::checksummed_file_access());
    create_model_layout(out.file(), layout);
    write_model_tables(out.file(), layout, model);
    mark_model_complete(out.file());
  }
  EXPECT_FALSE(fs::exists(p));
  EXPECT_TRUE(test::leftover_temps(path("room.h5")).empty());
}

TEST_F(ModelFileTest, SameModelGivesIdenticalBytes) {
  const Model model = big_model(100);
  const std::string a = read_bytes(written(model, "a.h5"));
  const std::string b = read_bytes(written(model, "b.h5"));
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
}

// The same model written twice a second apart: HDF5's timestamps (the root group's among them)
// would differ.
TEST_F(ModelFileTest, WritesASecondApartGiveIdenticalBytes) {
  const Model model = small_model();
  const std::string a = read_bytes(written(model, "a.h5"));
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const std::string b = read_bytes(written(model, "b.h5"));
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b);
}

// Timestamps are what would make two writes differ a second apart; none are stored, the root
// group's included (HDF5 stamps it unless the file is created without; under ASan, slow
// enough to cross a second between two writes, that made them differ).
TEST_F(ModelFileTest, ObjectsCarryNoTimestamps) {
  const fs::path p = written(small_model(), "room.h5");
  h5::File f = h5::File::open(p);
  int objects = 0;
  int timed = 0;
  std::pair<int*, int*> counts{&objects, &timed};
  auto visit = [](hid_t, const char*, const H5O_info_t* info, void* data) -> herr_t {
    auto* c = static_cast<std::pair<int*, int*>*>(data);
    ++*c->first;  // the root group (".") too: it is created with the file
    if (info->ctime != 0 || info->mtime != 0) ++*c->second;
    return 0;
  };
  ASSERT_GE(H5Ovisit2(f.id(), H5_INDEX_NAME, H5_ITER_INC, visit, &counts, H5O_INFO_TIME), 0);
  EXPECT_GT(objects, 50);
  EXPECT_EQ(timed, 0);
}

// --- untrusted files: damaged values, sizes and bytes ---------------------------------------

// A float dataset, its row width, and values it must refuse besides NaN and infinity.
struct FloatField {
  const char* dataset;
  std::size_t width;
  std::vector<double> out_of_range;
};

const std::vector<FloatField>& float_fields() {
  static const std::vector<FloatField> fields = {
      {"/geometry/vertices", 3, {1e9, -2e7}},
      {"/geometry/patch_area", 1, {0, -0.5}},
      {"/geometry/patch_normal", 3, {2, -1.5}},
      {"/geometry/patch_centroid", 3, {3e7}},
      {"/materials/reflectance", 3, {1.5, -0.01}},
      {"/materials/transmittance", 1, {1.01, -1}},
      {"/materials/exitance", 3, {-1}},
      {"/materials/area_m2", 1, {-2}},
      {"/point_lights/position", 3, {-1e8}},
      {"/point_lights/flux_lm", 1, {-800}},
      {"/point_lights/colour", 3, {-0.5}},
      {"/sensors/position", 3, {5e7}},
      {"/sensors/normal", 3, {0.5, 3}},
      {"/equations/patches/sky_fraction", 1, {0, 1.25, -0.5}},
      {"/equations/sensors/sky_fraction", 1, {0, 2}},
      {"/equations/patches/term_coefficient", 3, {}},
      {"/equations/sensors/term_coefficient", 3, {}},
      {"/transport/patches/factor", 3, {1.5, -0.1}},
      {"/transport/sensors/factor", 3, {-1}},
  };
  return fields;
}

// Overwrites row 0 of `dataset` with `value` in every column.
void poke(const fs::path& p, const FloatField& field, double value) {
  h5::File f = h5::File::open(p, h5::Access::ReadWrite);
  h5::Dataset d = f.open_dataset(field.dataset);
  const std::string type = h5::type_name(d.stored_type().id());
  if (type == "float32")
    d.write_rows(0, std::vector<float>(field.width, static_cast<float>(value)));
  else
    d.write_rows(0, std::vector<double>(field.width, value));
}

TEST_F(ModelFileTest, NotFiniteFloatsAreRefusedNamingTheDataset) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  const double kInf = std::numeric_limits<double>::infinity();
  for (const FloatField& field : float_fields()) {
    for (const double bad : {kNaN, kInf, -kInf}) {
      const fs::path p = written(small_model(), "room.h5");
      poke(p, field, bad);
      const std::string message = refusal(p);
      EXPECT_TRUE(contains(message, std::string(field.dataset) + ": row 0")) << message;
      EXPECT_TRUE(contains(message, "finite")) << message;
    }
  }
}

TEST_F(ModelFileTest, FloatsOutsideTheirRangeAreRefusedNamingTheDataset) {
  int cases = 0;
  for (const FloatField& field : float_fields()) {
    for (const double bad : field.out_of_range) {
      const fs::path p = written(small_model(), "room.h5");
      poke(p, field, bad);
      const std::string message = refusal(p);
      EXPECT_TRUE(contains(message, std::string(field.dataset) + ": row 0")) << message;
      ++cases;
    }
  }
  EXPECT_GT(cases, 25);
}

TEST_F(ModelFileTest, StreamedRowsWithNaNAreRefused) {
  const fs::path p = written(small_model(), "room.h5");
  poke(p, {"/equations/patches/term_coefficient", 3, {}}, std::numeric_limits<double>::quiet_NaN());
  const ModelFile file(p);  // the tables are fine; the row is refused when it is read
  std::vector<Term> terms(2);
  EXPECT_THROW(file.read_terms(Receivers::Patches, 0, terms), InputError);
  std::vector<std::uint32_t> light(1), monomial(1);
  std::vector<float> coefficient(3);
  EXPECT_THROW(file.read_term_fields(Receivers::Patches, 0, light, monomial, coefficient),
               InputError);
  terms.resize(1);
  EXPECT_NO_THROW(file.read_terms(Receivers::Patches, 1, terms));
}

TEST_F(ModelFileTest, SiteValuesOutsideTheirRangeAreRefused) {
  const std::vector<std::pair<const char*, double>> cases = {
      {"latitude", 91},
      {"longitude", std::numeric_limits<double>::quiet_NaN()},
      {"timezone", 30},
      {"ground_reflectance", 1.2},
      {"elevation", std::numeric_limits<double>::infinity()}};
  for (const auto& [name, value] : cases) {
    const fs::path p = written(small_model(), "room.h5");
    h5::File::open(p, h5::Access::ReadWrite).open_group("/site").set_attribute(name, value);
    const std::string message = refusal(p);
    EXPECT_TRUE(contains(message, std::string("/site ") + name)) << message;
  }
}

// Replaces `dataset` by a chunked one of `rows` rows (same type and row width) that stores
// nothing: a file whose dimensions claim data it does not hold.
void replace_with_unstored(const h5::File& f, const std::string& dataset, hsize_t rows) {
  std::vector<hsize_t> dims;
  hid_t type = H5I_INVALID_HID;
  {
    const h5::Dataset old = f.open_dataset(dataset);
    dims = old.shape();
    type = H5Tcopy(old.stored_type().id());
  }
  dims[0] = rows;
  std::vector<hsize_t> chunk = dims;
  chunk[0] = 1024;
  ASSERT_GE(H5Ldelete(f.id(), dataset.c_str(), H5P_DEFAULT), 0);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  ASSERT_GE(H5Pset_chunk(dcpl, static_cast<int>(chunk.size()), chunk.data()), 0);
  ASSERT_GE(H5Pset_deflate(dcpl, 4), 0);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f.id(), dataset.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
  ASSERT_GE(d, 0);
  H5Dclose(d);
  H5Tclose(type);
  H5Sclose(space);
  H5Pclose(dcpl);
}

// Dimensions that claim far more data than the file stores are refused before reading.
TEST_F(ModelFileTest, HugeDimensionsAreRefusedBeforeAllocating) {
  for (const hsize_t rows : {hsize_t(1) << 24, hsize_t(1) << 34}) {
    const fs::path p = written(big_model(300), "big.h5");
    {
      const h5::File f = h5::File::open(p, h5::Access::ReadWrite);
      for (const char* field : {"term_light", "term_monomial", "term_coefficient"})
        replace_with_unstored(f, std::string("/equations/patches/") + field, rows);
    }
    const std::string message = refusal(p);
    EXPECT_TRUE(contains(message, "/equations/patches/term_")) << message;
    EXPECT_TRUE(contains(message, "MiB")) << message;
  }
}

// Every byte position of a small file, flipped: the reader either refuses the file with
// InputError or reads values that pass every check; it never crashes or throws anything else.
TEST_F(ModelFileTest, FlippedBytesAreRefusedOrHarmless) {
  for (const bool compressed : {true, false}) {
    ModelWriteOptions options;
    if (!compressed) options.deflate_level = -1;
    const fs::path original = written(big_model(60), "clean.h5", options);
    const std::string bytes = read_bytes(original);
    ASSERT_GT(bytes.size(), 1000u);
    const fs::path p = path("damaged.h5");
    int refused = 0, read = 0;
    const std::size_t step = std::max<std::size_t>(1, bytes.size() / 700);
    for (std::size_t at = 0; at < bytes.size(); at += step) {
      for (const int mask : {0x01, 0x80, 0xff}) {
        std::string damaged = bytes;
        damaged[at] = static_cast<char>(damaged[at] ^ mask);
        std::ofstream(p, std::ios::binary) << damaged;
        try {
          const Model m = read_model(p);
          for (const Term& t : m.equations.patches.terms)
            for (const float c : t.coefficient) ASSERT_TRUE(std::isfinite(c)) << "byte " << at;
          ++read;
        } catch (const InputError& e) {
          EXPECT_TRUE(contains(e.what(), p.string())) << e.what();
          ++refused;
        } catch (const std::exception& e) {
          ADD_FAILURE() << "byte " << at << " mask " << int(mask)
                        << ": not an InputError: " << e.what();
        }
      }
    }
    EXPECT_GT(refused, 0);
    std::printf("%s: %d refused, %d read with every check passed\n",
                compressed ? "compressed" : "uncompressed", refused, read);
  }
}

}  // namespace
}  // namespace ca
