// The checkpoint's blocks: what is saved is loaded exactly, a damaged or foreign block is not
// used, a checkpoint of other inputs is refused (precompute/checkpoint.h).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "common/base/error.h"
#include "precompute/checkpoint.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(CA_BINARY_DIR) / "test-output" / "checkpoint-unit" / name;
  fs::remove_all(dir);
  return dir;
}

nlohmann::json inputs(int rays) {
  return {{"scene_hash", "0123456789abcdef"}, {"settings", {{"rays", rays}, {"preset", "draft"}}}};
}

GlazingSymbol glazing(std::uint32_t material, std::uint32_t times) {
  GlazingSymbol g;
  g.add(MaterialId(material), times);
  return g;
}

std::vector<ReceiverDirectLight> direct_results() {
  ReceiverDirectLight a;
  a.sky.push_back({SkyNodeId(5), GlazingSymbol(), 0.25});
  a.sky.push_back({SkyNodeId(9), glazing(3, 2), 1.0 / 3.0});
  a.terms.push_back({DirectTerm::Source::Emitter, 4, glazing(1, 1), 0.125});
  a.terms.push_back({DirectTerm::Source::PointLight, 0, GlazingSymbol(), 2.5e-3});
  a.rays = 1234;
  a.rays_culled = 56;
  ReceiverDirectLight glazed;  // a glazing receiver: nothing
  return {a, glazed};
}

std::vector<FormFactorRow> row_results() {
  FormFactorRow r;
  r.entries.push_back({PatchId(7), GlazingSymbol(), 0.1});
  r.entries.push_back({PatchId(7), glazing(2, 1), 0.05});
  r.escapes.push_back({glazing(2, 3), 0.3});
  r.rays = 64;
  r.back_hits = 2;
  return {r, FormFactorRow{}, r};
}

void expect_same(const std::vector<ReceiverDirectLight>& a,
                 const std::vector<ReceiverDirectLight>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sky.size(), b[i].sky.size());
    for (std::size_t k = 0; k < a[i].sky.size(); ++k) {
      EXPECT_EQ(a[i].sky[k].node, b[i].sky[k].node);
      EXPECT_EQ(a[i].sky[k].glazing, b[i].sky[k].glazing);
      EXPECT_EQ(a[i].sky[k].fraction, b[i].sky[k].fraction);  // bit for bit
    }
    ASSERT_EQ(a[i].terms.size(), b[i].terms.size());
    for (std::size_t k = 0; k < a[i].terms.size(); ++k) {
      EXPECT_EQ(a[i].terms[k].source, b[i].terms[k].source);
      EXPECT_EQ(a[i].terms[k].index, b[i].terms[k].index);
      EXPECT_EQ(a[i].terms[k].glazing, b[i].terms[k].glazing);
      EXPECT_EQ(a[i].terms[k].coefficient, b[i].terms[k].coefficient);
    }
    EXPECT_EQ(a[i].rays, b[i].rays);
    EXPECT_EQ(a[i].rays_culled, b[i].rays_culled);
  }
}

TEST(Checkpoint, DirectLightBlockRoundTripsExactly) {
  const Checkpoint c = Checkpoint::open(fresh_dir("direct"), inputs(64), true);
  c.save("direct-patches", 16, direct_results());
  std::vector<ReceiverDirectLight> loaded;
  ASSERT_EQ(c.load("direct-patches", 16, 18, &loaded), BlockState::Loaded);
  expect_same(direct_results(), loaded);
  // Another range or stage is another block.
  EXPECT_EQ(c.load("direct-patches", 16, 17, &loaded), BlockState::Missing);
  EXPECT_EQ(c.load("direct-sensors", 16, 18, &loaded), BlockState::Missing);
}

TEST(Checkpoint, FormFactorBlockRoundTripsExactly) {
  const Checkpoint c = Checkpoint::open(fresh_dir("rows"), inputs(64), true);
  c.save("rows-patches", 0, row_results());
  std::vector<FormFactorRow> loaded;
  ASSERT_EQ(c.load("rows-patches", 0, 3, &loaded), BlockState::Loaded);
  EXPECT_EQ(loaded, row_results());
}

TEST(Checkpoint, BounceBlockRoundTripsExactly) {
  const Checkpoint c = Checkpoint::open(fresh_dir("bounce"), inputs(64), true);
  ExchangeBounce b;
  b.patches = {{{3, Monomial::from_key(0x0201), {0.1, 1.0 / 3.0, 1e-300}}}, {}};
  b.sensors = {{{0, Monomial(), {2, 3, 4}}, {7, Monomial::from_key(1), {5, 6, 7}}}};
  b.patch_totals = {0.5, 0.25, 1.0 / 7.0, 0};
  b.sensor_totals = {9, 1e-9};
  b.energy = 0.125;
  b.total = 1.0 / 3.0;
  b.pruned_energy = 1e-6;
  b.terms_pruned = 11;
  b.terms_over_degree = 2;
  c.save("bounce-2-sensors-0-1", 40, b);
  ExchangeBounce loaded;
  ASSERT_EQ(c.load("bounce-2-sensors-0-1", 40, 42, 1, &loaded), BlockState::Loaded);
  ASSERT_EQ(loaded.patches.size(), 2u);
  ASSERT_EQ(loaded.patches[0].size(), 1u);
  EXPECT_EQ(loaded.patches[0][0].light, 3u);
  EXPECT_EQ(loaded.patches[0][0].monomial, Monomial::from_key(0x0201));
  EXPECT_EQ(loaded.patches[0][0].coefficient, b.patches[0][0].coefficient);
  EXPECT_TRUE(loaded.patches[1].empty());
  ASSERT_EQ(loaded.sensors.size(), 1u);
  EXPECT_EQ(loaded.sensors[0][1].coefficient, b.sensors[0][1].coefficient);
  EXPECT_EQ(loaded.patch_totals, b.patch_totals);
  EXPECT_EQ(loaded.sensor_totals, b.sensor_totals);
  EXPECT_EQ(loaded.energy, b.energy);
  EXPECT_EQ(loaded.total, b.total);
  EXPECT_EQ(loaded.pruned_energy, b.pruned_energy);
  EXPECT_EQ(loaded.terms_pruned, 11u);
  EXPECT_EQ(loaded.terms_over_degree, 2u);
  // Other receiver counts do not match.
  EXPECT_EQ(c.load("bounce-2-sensors-0-1", 40, 42, 2, &loaded), BlockState::Damaged);
  EXPECT_EQ(c.load("bounce-2-sensors-0-1", 40, 41, 1, &loaded), BlockState::Missing);
}

TEST(Checkpoint, DamagedBlockIsNotUsed) {
  const Checkpoint c = Checkpoint::open(fresh_dir("damaged"), inputs(64), true);
  c.save("rows-patches", 0, row_results());
  const fs::path path = c.block_path("rows-patches", 0, 3);
  const auto size = fs::file_size(path);
  for (std::uintmax_t offset : {std::uintmax_t{0}, size / 2, size - 1}) {
    c.save("rows-patches", 0, row_results());
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(offset));
    const char byte = static_cast<char>(f.get());
    f.seekp(static_cast<std::streamoff>(offset));
    f.put(static_cast<char>(byte ^ 0x10));
    f.close();
    std::vector<FormFactorRow> loaded;
    EXPECT_EQ(c.load("rows-patches", 0, 3, &loaded), BlockState::Damaged) << "offset " << offset;
  }
  fs::resize_file(path, size / 2);
  std::vector<FormFactorRow> loaded;
  EXPECT_EQ(c.load("rows-patches", 0, 3, &loaded), BlockState::Damaged);
}

TEST(Checkpoint, BlockOfOtherInputsIsNotUsed) {
  const fs::path dir = fresh_dir("foreign");
  Checkpoint::open(dir, inputs(64), true).save("rows-patches", 0, row_results());
  // A process that did not check the marker (a rank other than 0) with other inputs.
  const Checkpoint other = Checkpoint::open(dir, inputs(128), false);
  std::vector<FormFactorRow> loaded;
  EXPECT_EQ(other.load("rows-patches", 0, 3, &loaded), BlockState::Damaged);
}

TEST(Checkpoint, OtherInputsAreRefusedNamingWhatDiffers) {
  const fs::path dir = fresh_dir("refused");
  Checkpoint::open(dir, inputs(64), true);
  try {
    Checkpoint::open(dir, inputs(128), true);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rays 64 kept, 128 now"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Checkpoint::open(dir, inputs(64), true));
}

TEST(Checkpoint, RemoveLeavesNothing) {
  const fs::path dir = fresh_dir("remove");
  const Checkpoint c = Checkpoint::open(dir, inputs(64), true);
  c.save("rows-patches", 0, row_results());
  c.save("direct-sensors", 0, direct_results());
  c.remove();
  EXPECT_FALSE(fs::exists(dir));
}

}  // namespace
}  // namespace ca
