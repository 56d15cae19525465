// glTF models as scene geometry (common/scene/gltf_reader.h): triangles of every primitive with
// the node transforms, materials from baseColorFactor, glTF's +Y up into the world frame, and
// bad files named with what is wrong.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/scene/scene.h"
#include "tests/input_error_message.h"

namespace ca {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A unit square in glTF's ground plane (y = 0), two indexed triangles facing +Y, material
// "wall" (0.6, 0.5, 0.4); written as m.gltf + m.bin (floats, then uint16 indices).
struct GltfFile {
  std::vector<float> positions = {0, 0, 0, 0, 0, 1, 1, 0, 1, 1, 0, 0};
  std::vector<std::uint16_t> indices = {0, 1, 2, 0, 2, 3};
  json doc;

  GltfFile() {
    const std::size_t pos_bytes = positions.size() * 4, idx_bytes = indices.size() * 2;
    doc = {{"asset", {{"version", "2.0"}}},
           {"scene", 0},
           {"scenes", {{{"nodes", {0}}}}},
           {"nodes", {{{"mesh", 0}}}},
           {"meshes",
            {{{"name", "floor"},
              {"primitives",
               {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"material", 0}}}}}}},
           {"materials",
            {{{"name", "wall"},
              {"pbrMetallicRoughness", {{"baseColorFactor", {0.6, 0.5, 0.4, 1.0}}}}}}},
           {"accessors",
            {{{"bufferView", 0},
              {"componentType", 5126},
              {"count", 4},
              {"type", "VEC3"},
              {"min", {0, 0, 0}},
              {"max", {1, 0, 1}}},
             {{"bufferView", 1}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
           {"bufferViews",
            {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", pos_bytes}},
             {{"buffer", 0}, {"byteOffset", pos_bytes}, {"byteLength", idx_bytes}}}},
           {"buffers", {{{"uri", "m.bin"}, {"byteLength", pos_bytes + idx_bytes}}}}};
  }

  void write(const fs::path& dir) const {
    std::ofstream(dir / "m.gltf") << doc.dump(1);
    std::ofstream bin(dir / "m.bin", std::ios::binary);
    bin.write(reinterpret_cast<const char*>(positions.data()),
              std::streamsize(positions.size() * 4));
    bin.write(reinterpret_cast<const char*>(indices.data()), std::streamsize(indices.size() * 2));
  }
};

class GltfReader : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ca_gltf_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Scene load(const GltfFile& file, const std::string& extra = "") const {
    file.write(dir_);
    std::ofstream(dir_ / "scene.json") << "{\n\"geometry\": \"m.gltf\"" << extra << "\n}\n";
    return load_scene(dir_ / "scene.json");
  }
  std::string error(const GltfFile& file, const std::string& extra = "") const {
    return test::message_of([&] { load(file, extra); });
  }

  fs::path dir_;
};

Vec3 triangle_normal(const Scene& s, std::size_t t) {
  const auto& v = s.mesh.triangles[t].v;
  return glm::normalize(glm::cross(s.mesh.positions[v[1]] - s.mesh.positions[v[0]],
                                   s.mesh.positions[v[2]] - s.mesh.positions[v[0]]));
}

TEST_F(GltfReader, TrianglesAndMaterialFromBaseColorFactorInTheWorldFrame) {
  const Scene s = load(GltfFile());
  ASSERT_EQ(s.mesh.triangles.size(), 2u);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "wall");
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance.r, 0.6);
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance.g, 0.5);
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance.b, 0.4);
  // glTF +Y up is world +z; glTF +Z (the asset's front) is world south (-y).
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(triangle_normal(s, t).z, 1.0, 1e-12);
  double min_y = 1e9;
  for (const Vec3& p : s.mesh.positions) min_y = std::min(min_y, p.y);
  EXPECT_NEAR(min_y, -1.0, 1e-12);
}

TEST_F(GltfReader, NodeTransformsComposeDownTheTree) {
  GltfFile f;
  // Parent: translate by (10, 2, 0); child: rotate 90 degrees about glTF +X (the floor turns
  // into a wall facing glTF -Z, world north) and scale 3.
  const double h = std::sqrt(0.5);
  f.doc["nodes"] = {{{"translation", {10, 2, 0}}, {"children", {1}}},
                    {{"mesh", 0}, {"rotation", {-h, 0, 0, h}}, {"scale", {3, 3, 3}}}};
  const Scene s = load(f);
  ASSERT_EQ(s.mesh.triangles.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(triangle_normal(s, t).y, 1.0, 1e-12);
  Vec3 lo(1e9), hi(-1e9);
  for (const Vec3& p : s.mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  // glTF x in [10, 13], y (up) in [2, 5], z 0 -> world x [10, 13], y 0, z [2, 5].
  EXPECT_NEAR(lo.x, 10, 1e-12);
  EXPECT_NEAR(hi.x, 13, 1e-12);
  EXPECT_NEAR(lo.z, 2, 1e-12);
  EXPECT_NEAR(hi.z, 5, 1e-12);
  EXPECT_NEAR(hi.y - lo.y, 0, 1e-12);
}

TEST_F(GltfReader, NodeTranslationKeepsMillimetresFarFromTheOrigin) {
  GltfFile f;
  f.doc["nodes"] = {{{"mesh", 0}, {"translation", {500000.123, 10, -5600000.456}}}};
  const Scene s = load(f);
  // glTF (x, y, z) is world (x, -z, y): the corner (1, 0, 1) at (500001.123, 5599999.456, 10).
  bool found = false;
  for (const Vec3& p : s.mesh.positions)
    found = found || (std::abs(p.x - 500001.123) < 1e-6 && std::abs(p.y - 5599999.456) < 1e-6 &&
                      std::abs(p.z - 10) < 1e-9);
  EXPECT_TRUE(found);
}

TEST_F(GltfReader, MirroringTransformKeepsTheFrontFace) {
  GltfFile f;
  f.doc["nodes"] = {{{"mesh", 0}, {"scale", {-1, 1, 1}}}};
  const Scene s = load(f);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(triangle_normal(s, t).z, 1.0, 1e-12);
}

TEST_F(GltfReader, StripAndFanBecomeTriangles) {
  GltfFile f;
  f.indices = {0, 1, 3, 2};  // strip: (0 1 3), (3 1 2) reordered to keep the winding
  f.doc["accessors"][1]["count"] = 4;
  f.doc["bufferViews"][1]["byteLength"] = 8;
  f.doc["buffers"][0]["byteLength"] = 48 + 8;
  f.doc["meshes"][0]["primitives"][0]["mode"] = 5;
  Scene s = load(f);
  ASSERT_EQ(s.mesh.triangles.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(triangle_normal(s, t).z, 1.0, 1e-12);
  f.indices = {0, 1, 2, 3};
  f.doc["meshes"][0]["primitives"][0]["mode"] = 6;
  s = load(f);
  ASSERT_EQ(s.mesh.triangles.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) EXPECT_NEAR(triangle_normal(s, t).z, 1.0, 1e-12);
}

TEST_F(GltfReader, PrimitiveWithoutMaterialIsDefaultGrey) {
  GltfFile f;
  f.doc["meshes"][0]["primitives"][0].erase("material");
  const Scene s = load(f);
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "default");
  EXPECT_DOUBLE_EQ(s.materials[0].reflectance.g, 0.5);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("primitives without a material get material \"default\", grey 0.5"),
            std::string::npos)
      << s.warnings[0];
}

TEST_F(GltfReader, BrokenJsonNamesFileAndLine) {
  GltfFile().write(dir_);
  std::ofstream(dir_ / "m.gltf") << "{\n\"asset\": {\"version\": \"2.0\"},\n\"nodes\": [,]\n}\n";
  std::ofstream(dir_ / "scene.json") << "{\"geometry\": \"m.gltf\"}\n";
  const std::string e = test::message_of([&] { load_scene(dir_ / "scene.json"); });
  EXPECT_NE(e.find("m.gltf: "), std::string::npos) << e;
  EXPECT_NE(e.find("line 3, column 11"), std::string::npos) << e;
}

TEST_F(GltfReader, AccessorPastItsBufferViewIsAnError) {
  GltfFile f;
  f.doc["accessors"][0]["count"] = 5;
  const std::string e = error(f);
  EXPECT_NE(e.find("m.gltf: "), std::string::npos) << e;
  EXPECT_NE(e.find("POSITION accessor 0"), std::string::npos) << e;
  EXPECT_NE(e.find("reaches byte 60 of buffer view 0, which has 48"), std::string::npos) << e;
  // A count whose byte size would overflow is refused before any arithmetic on it.
  f.doc["accessors"][0]["count"] = 1000000000000000000ull;
  const std::string huge = error(f);
  EXPECT_NE(huge.find("POSITION accessor 0 reaches past buffer view 0, which has 48 bytes"),
            std::string::npos)
      << huge;
}

TEST_F(GltfReader, IndexNamingNoVertexIsAnError) {
  GltfFile f;
  f.indices[4] = 7;
  const std::string e = error(f);
  EXPECT_NE(e.find("indices accessor 1 names vertex 7 at element 4, but POSITION has 4"),
            std::string::npos)
      << e;
}

TEST_F(GltfReader, LinesAreRefused) {
  GltfFile f;
  f.doc["meshes"][0]["primitives"][0]["mode"] = 1;
  const std::string e = error(f);
  EXPECT_NE(e.find("mesh \"floor\" (0), primitive 0: mode 1 (LINES) has no area"),
            std::string::npos)
      << e;
}

TEST_F(GltfReader, MissingBufferIsAnError) {
  GltfFile f;
  f.doc["buffers"][0]["uri"] = "nothere.bin";
  const std::string e = error(f);
  EXPECT_NE(e.find("m.gltf: cannot read the glTF file"), std::string::npos) << e;
  EXPECT_NE(e.find("nothere.bin"), std::string::npos) << e;
}

TEST_F(GltfReader, UpZIsRefused) {
  const std::string e = error(GltfFile(), ",\n\"up\": \"z\"");
  EXPECT_NE(e.find("scene.json:3: "), std::string::npos) << e;
  EXPECT_NE(e.find("\"up\" must be \"y\" for a glTF model"), std::string::npos) << e;
}

}  // namespace
}  // namespace ca
