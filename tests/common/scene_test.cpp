#include "common/scene/scene.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>

#include "tests/common/photometry_files.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

// A unit square floor (y up, in the x/-z quadrant) of material "wall".
constexpr const char* kSquareObj =
    "mtllib room.mtl\n"
    "v 0 0 0\n"
    "v 1 0 0\n"
    "v 1 0 -1\n"
    "v 0 0 -1\n"
    "usemtl wall\n"
    "f 1 2 3 4\n";
constexpr const char* kWallMtl =
    "newmtl wall\n"
    "Kd 0.5 0.4 0.3\n";

// Each test writes its files into its own temporary folder.
class SceneTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ca_scene_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  void write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
  }
  // scene.json with `body` after the geometry line (line 2), plus the square model.
  void write_scene(const std::string& body, const std::string& obj = kSquareObj,
                   const std::string& mtl = kWallMtl) const {
    write("scene.json",
          "{\n\"geometry\": \"room.obj\"" + (body.empty() ? "" : ",\n" + body) + "\n}\n");
    write("room.obj", obj);
    write("room.mtl", mtl);
  }
  Scene load(const SceneLoadOptions& options = {}) const {
    return load_scene(dir_ / "scene.json", options);
  }

  // The load fails with a message that contains every one of `parts`.
  void expect_error(std::initializer_list<std::string> parts,
                    const SceneLoadOptions& options = {}) const {
    try {
      load(options);
      ADD_FAILURE() << "loaded without an error";
    } catch (const InputError& e) {
      for (const std::string& p : parts)
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    }
  }

  fs::path dir_;
};

bool has_position(const Scene& s, const Vec3& p) {
  for (const Vec3& q : s.mesh.positions) {
    if (glm::length(q - p) < 1e-12) return true;
  }
  return false;
}

bool has_warning(const Scene& s, std::initializer_list<std::string> parts) {
  for (const std::string& w : s.warnings) {
    bool all = true;
    for (const std::string& p : parts) all = all && w.find(p) != std::string::npos;
    if (all) return true;
  }
  return false;
}

double srgb_to_linear(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

// ---- valid scenes ----

TEST_F(SceneTest, MinimalSceneTakesDefaultsAndMtlKd) {
  write_scene("");
  const Scene s = load();
  EXPECT_EQ(s.up, "y");
  EXPECT_EQ(s.scale, 1.0);
  EXPECT_EQ(s.north_model, Vec3(0, 0, -1));
  EXPECT_EQ(s.ground_reflectance, 0.2);
  EXPECT_EQ(s.patches.size, 0.25);
  ASSERT_EQ(s.materials.size(), 1u);
  const Material& m = s.materials[0];
  EXPECT_EQ(m.name, "wall");
  EXPECT_EQ(m.kind, MaterialKind::Diffuse);
  EXPECT_TRUE(m.editable);
  EXPECT_EQ(m.reflectance, Rgb(0.5, 0.4, 0.3));
  EXPECT_EQ(m.defined_at.line, 1);
  EXPECT_NE(m.defined_at.file.find("room.mtl"), std::string::npos);
  EXPECT_EQ(s.mesh.triangles.size(), 2u);
  EXPECT_EQ(s.mesh.positions.size(), 4u);
  EXPECT_EQ(s.mesh.triangles[0].obj_line, 7);
  EXPECT_EQ(s.mesh.triangles[0].face, s.mesh.triangles[1].face);
  EXPECT_EQ(s.dropped.total(), 0);
}

TEST_F(SceneTest, HexIsSrgbEncoded) {
  write_scene("\"materials\": {\"wall\": {\"hex\": \"#80ff00\"}}");
  const Rgb c = load().materials[0].reflectance;
  EXPECT_NEAR(c.r, srgb_to_linear(128 / 255.0), 1e-12);
  EXPECT_NEAR(c.g, 1.0, 1e-12);
  EXPECT_NEAR(c.b, 0.0, 1e-12);
}

TEST_F(SceneTest, RgbIsLinearReflectanceAsWritten) {
  write_scene("\"materials\": {\"wall\": {\"rgb\": [0.6, 0.08, 0.05], \"editable\": false}}");
  const Material m = load().materials[0];
  EXPECT_EQ(m.reflectance, Rgb(0.6, 0.08, 0.05));
  EXPECT_FALSE(m.editable);
}

TEST_F(SceneTest, LabNeutralGreyHasCieLightness) {
  write_scene("\"materials\": {\"wall\": {\"lab\": [50, 0, 0]}}");
  const Rgb c = load().materials[0].reflectance;
  const double y = std::pow((50 + 16) / 116.0, 3);  // CIE L* = 50 inverted, above epsilon
  EXPECT_NEAR(c.r, y, 1e-9);
  EXPECT_NEAR(c.g, y, 1e-9);
  EXPECT_NEAR(c.b, y, 1e-9);
}

TEST_F(SceneTest, UpYMapsModelMinusZToNorth) {
  write_scene("", "v 1 2 3\nv 4 2 3\nv 1 2 -5\nf 1 2 3\n");
  const Scene s = load();
  EXPECT_TRUE(has_position(s, {1, -3, 2}));
  EXPECT_TRUE(has_position(s, {4, -3, 2}));
  EXPECT_TRUE(has_position(s, {1, 5, 2}));
}

TEST_F(SceneTest, UpZKeepsCoordinates) {
  write_scene("\"up\": \"z\"", "v 1 2 3\nv 4 2 3\nv 1 7 3\nf 1 2 3\n");
  const Scene s = load();
  EXPECT_EQ(s.north_model, Vec3(0, 1, 0));
  EXPECT_TRUE(has_position(s, {1, 2, 3}));
  EXPECT_TRUE(has_position(s, {1, 7, 3}));
}

TEST_F(SceneTest, NorthAlongModelXPutsModelXOnWorldNorth) {
  write_scene("\"north\": [1, 0, 0]", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 3\n");
  const Scene s = load();
  EXPECT_TRUE(has_position(s, {0, 1, 0}));
  // east = north x up = x x y = +z of the model
  EXPECT_TRUE(has_position(s, {1, 0, 0}));
  const Vec3 n = model_to_world_direction(s, {0, 1, 0});
  EXPECT_NEAR(glm::length(n - Vec3(0, 0, 1)), 0, 1e-12);
}

TEST_F(SceneTest, ScaleConvertsModelUnitsToMetres) {
  write_scene("\"up\": \"z\", \"scale\": 0.001", "v 0 0 0\nv 2000 0 0\nv 0 1000 0\nf 1 2 3\n");
  const Scene s = load();
  EXPECT_TRUE(has_position(s, {2, 0, 0}));
  EXPECT_TRUE(has_position(s, {0, 1, 0}));
}

TEST_F(SceneTest, UtmSizedCoordinatesKeepTheirMillimetres) {
  write_scene("\"up\": \"z\"",
              "v 500000.123 5600000.456 200.001\n"
              "v 500010.123 5600000.456 200.001\n"
              "v 500000.123 5600010.456 200.001\n"
              "f 1 2 3\n");
  const Scene s = load();
  EXPECT_TRUE(has_position(s, {500000.123, 5600000.456, 200.001}));
  EXPECT_TRUE(has_position(s, {500010.123, 5600010.456 - 10, 200.001}));
}

TEST_F(SceneTest, LightsAndSensorsGetTheModelTransform) {
  write_scene(
      "\"scale\": 2,\n"
      "\"lights\": [{\"name\": \"pendant\", \"kind\": \"point\", \"position\": [1, 2, 3],\n"
      "  \"flux_lm\": 2000, \"rgb\": [1.0, 0.9, 0.8]}],\n"
      "\"sensors\": [{\"name\": \"A\", \"position\": [1, 2, 3], \"normal\": [0, 0, -4]},\n"
      "  {\"name\": \"B\", \"position\": [0, 0, 0]}]");
  const Scene s = load();
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].name, "pendant");
  EXPECT_EQ(s.lights[0].position, Vec3(2, -6, 4));
  EXPECT_EQ(s.lights[0].flux_lm, 2000);
  EXPECT_EQ(s.lights[0].colour, Rgb(1.0, 0.9, 0.8));
  ASSERT_EQ(s.sensors.size(), 2u);
  EXPECT_EQ(s.sensors[0].position, Vec3(2, -6, 4));
  EXPECT_NEAR(glm::length(s.sensors[0].normal - Vec3(0, 1, 0)), 0, 1e-12);
  EXPECT_NEAR(glm::length(s.sensors[1].normal - Vec3(0, 0, 1)), 0, 1e-12);  // default: up
}

TEST_F(SceneTest, SiteGroundAndPatchSizesAreRead) {
  write_scene(
      "\"site\": {\"latitude\": 50.98, \"longitude\": 11.33, \"timezone\": 1.0, \"elevation\": "
      "200},\n"
      "\"ground\": {\"reflectance\": 0.3},\n"
      "\"patches\": {\"size\": 0.5, \"per_material\": {\"wall\": 0.05}}");
  const Scene s = load();
  EXPECT_EQ(s.site.latitude, 50.98);
  EXPECT_EQ(s.site.longitude, 11.33);
  EXPECT_EQ(s.site.timezone, 1.0);
  EXPECT_EQ(s.site.elevation, 200);
  EXPECT_EQ(s.ground_reflectance, 0.3);
  EXPECT_EQ(s.patches.size, 0.5);
  EXPECT_EQ(s.patch_size(MaterialId(0)), 0.05);
}

TEST_F(SceneTest, MaterialPatchSizeOverridesGlobal) {
  write_scene("\"materials\": {\"wall\": {\"patch_size\": 0.1}}");
  const Scene s = load();
  EXPECT_EQ(s.patch_size(MaterialId(0)), 0.1);
  EXPECT_EQ(s.find_material("wall"), MaterialId(0));
  EXPECT_FALSE(s.find_material("floor").has_value());
}

TEST_F(SceneTest, MtlKeMakesAnEmitterOfPiTimesKe) {
  write_scene("", kSquareObj, "newmtl wall\nKd 0.7 0.7 0.7\nKe 1 2 3\n");
  const Scene s = load();
  const Material& m = s.materials[0];
  EXPECT_EQ(m.kind, MaterialKind::Emitter);
  EXPECT_NEAR(m.exitance.r, kPi, 1e-12);
  EXPECT_NEAR(m.exitance.b, 3 * kPi, 1e-12);
  EXPECT_EQ(m.reflectance, Rgb::gray(0.7));
  EXPECT_TRUE(has_warning(s, {"room.mtl:3", "wall", "exitance"}));
}

TEST_F(SceneTest, SceneExitanceOverridesMtlKe) {
  write_scene("\"materials\": {\"wall\": {\"exitance\": [1000, 1000, 900]}}", kSquareObj,
              "newmtl wall\nKd 0.7 0.7 0.7\nKe 1 2 3\n");
  const Material m = load().materials[0];
  EXPECT_EQ(m.kind, MaterialKind::Emitter);
  EXPECT_EQ(m.exitance, Rgb(1000, 1000, 900));
}

TEST_F(SceneTest, GlazingHasTransmittanceAndNoMtlReflectance) {
  write_scene("\"materials\": {\"wall\": {\"kind\": \"glazing\", \"transmittance\": 0.8}}");
  const Material m = load().materials[0];
  EXPECT_EQ(m.kind, MaterialKind::Glazing);
  EXPECT_EQ(m.transmittance, 0.8);
  EXPECT_EQ(m.reflectance, Rgb());
}

TEST_F(SceneTest, MaterialIdsFollowFirstUseAndListOnlyUsedMaterials) {
  write_scene("",
              "mtllib room.mtl\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nv 1 0 -1\n"
              "usemtl unused\nusemtl b\nf 1 2 3\nusemtl a\nf 2 4 3\n",
              "newmtl a\nKd 0.1 0.1 0.1\nnewmtl b\nKd 0.2 0.2 0.2\nnewmtl unused\nKd 0 0 0\n");
  const Scene s = load();
  ASSERT_EQ(s.materials.size(), 2u);
  EXPECT_EQ(s.materials[0].name, "b");
  EXPECT_EQ(s.materials[1].name, "a");
  EXPECT_EQ(s.mesh.triangles[0].material, MaterialId(0));
  EXPECT_EQ(s.mesh.triangles[1].material, MaterialId(1));
}

TEST_F(SceneTest, FacesWithoutUsemtlGetTheDefaultMaterial) {
  write_scene("", "v 0 0 0\nv 1 0 0\nv 0 0 -1\nf 1 2 3\n");
  const Scene s = load();
  ASSERT_EQ(s.materials.size(), 1u);
  EXPECT_EQ(s.materials[0].name, "default");
  EXPECT_EQ(s.materials[0].reflectance, Rgb::gray(0.5));
  EXPECT_TRUE(has_warning(s, {"room.obj:4", "default"}));
}

TEST_F(SceneTest, MaterialTheModelDoesNotUseIsAWarning) {
  write_scene(
      "\"materials\": {\n\"wal\": {\"hex\": \"#ffffff\"}},\n"
      "\"patches\": {\"per_material\": {\n\"jamb\": 0.05}}");
  const Scene s = load();
  EXPECT_TRUE(
      has_warning(s, {"scene.json:4", "\"wal\"", "not used", "did you mean \"wall\"", "wall"}));
  EXPECT_TRUE(has_warning(s, {"scene.json:6", "\"jamb\"", "not used"}));
}

TEST_F(SceneTest, ConcavePolygonIsEarClipped) {
  // An L-shaped floor of 3 m²; a fan from its first (reflex) vertex would cover 4 m².
  write_scene("\"up\": \"z\"",
              "v 1 1 0\nv 2 1 0\nv 2 2 0\nv 0 2 0\nv 0 0 0\nv 1 0 0\nf 1 2 3 4 5 6\n");
  const Scene s = load();
  double area = 0;
  for (const Mesh::Triangle& t : s.mesh.triangles) {
    const Vec3 &a = s.mesh.positions[t.v[0]], &b = s.mesh.positions[t.v[1]],
               &c = s.mesh.positions[t.v[2]];
    const Vec3 n = glm::cross(b - a, c - a);
    EXPECT_GT(n.z, 0);  // winding kept
    area += 0.5 * glm::length(n);
  }
  EXPECT_NEAR(area, 3.0, 1e-12);
}

TEST_F(SceneTest, DegenerateTrianglesAreDroppedWithTheirObjLine) {
  write_scene("\"up\": \"z\"",
              "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nv 0 1e-7 0\n"
              "f 1 2 3\n"
              "f 1 2 4\n"    // collinear: zero area
              "f 1 4 5\n");  // 2 m long, 1e-7 m high: 3e-6 degrees
  const Scene s = load();
  EXPECT_EQ(s.mesh.triangles.size(), 1u);
  EXPECT_EQ(s.dropped.zero_area, 1);
  EXPECT_EQ(s.dropped.sliver, 1);
  ASSERT_EQ(s.dropped.messages.size(), 2u);
  EXPECT_NE(s.dropped.messages[0].find("room.obj:7: dropped a zero-area triangle"),
            std::string::npos)
      << s.dropped.messages[0];
  EXPECT_NE(s.dropped.messages[1].find("room.obj:8: dropped a sliver triangle"), std::string::npos)
      << s.dropped.messages[1];
  EXPECT_TRUE(has_warning(s, {"dropped 2 degenerate triangles"}));
}

TEST_F(SceneTest, ThinButRealTrianglesAreKept) {
  // A 5 mm strip along 10 m (0.03 degrees) is a real surface.
  write_scene("\"up\": \"z\"", "v 0 0 0\nv 10 0 0\nv 10 0.005 0\nf 1 2 3\n");
  EXPECT_EQ(load().dropped.total(), 0);
}

TEST_F(SceneTest, StrictModeRejectsDegenerateTriangles) {
  write_scene("\"up\": \"z\"", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 2 0 0\nf 1 2 3\nf 1 2 4\n");
  SceneLoadOptions strict;
  strict.strict = true;
  expect_error({"room.obj:6:", "zero-area triangle", "strict"}, strict);
}

TEST_F(SceneTest, CornellBoxLoadsWithItsEightMaterials) {
  write("scene.json",
        "{\"geometry\": \"" CA_SOURCE_DIR "/examples/cornell-box/CornellBox-Original.obj\"}");
  const Scene s = load();
  ASSERT_EQ(s.materials.size(), 8u);
  const std::optional<MaterialId> light = s.find_material("light");
  ASSERT_TRUE(light.has_value());
  EXPECT_EQ(s.materials[light->value].kind, MaterialKind::Emitter);
  EXPECT_NEAR(s.materials[light->value].exitance.r, 17 * kPi, 1e-9);
  const std::optional<MaterialId> left = s.find_material("leftWall");
  ASSERT_TRUE(left.has_value());
  EXPECT_EQ(s.materials[left->value].reflectance, Rgb(0.63, 0.065, 0.05));
  EXPECT_EQ(s.dropped.total(), 0);
  EXPECT_GE(s.mesh.triangles.size(), 36u);
}

// ---- bad input: each message names the file, the line and what is wrong ----

TEST_F(SceneTest, MissingSceneFileIsNamed) {
  try {
    load_scene(dir_ / "nope.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.json: cannot read the file: No such file"),
              std::string::npos)
        << e.what();
  }
}

TEST_F(SceneTest, MissingModelNamesSceneLineAndModel) {
  write_scene("");
  fs::remove(dir_ / "room.obj");
  expect_error({"scene.json:2:", "cannot read the model", "room.obj", "No such file"});
}

TEST_F(SceneTest, MissingMtlNamesObjLine) {
  write_scene("", "v 0 0 0\nmtllib nothere.mtl\n");
  expect_error({"room.obj:2:", "cannot read the material library", "nothere.mtl"});
}

TEST_F(SceneTest, MalformedJsonGivesLineAndColumn) {
  write("scene.json", "{\n\"geometry\": \"room.obj\",\n\"scale\": 1.0,,\n}\n");
  expect_error({"scene.json:3:", "malformed JSON at column 14"});
}

TEST_F(SceneTest, WrongTypeIsNamed) {
  write_scene("\"scale\": \"1.0\"");
  expect_error({"scene.json:3: \"scale\" must be a number, got a string"});
}

TEST_F(SceneTest, UnknownTopLevelFieldSuggestsTheRightOne) {
  write_scene("\"up\": \"y\",\n\"scael\": 1");
  expect_error({"scene.json:4:", "unknown field \"scael\" in the scene", "did you mean \"scale\"",
                "known fields"});
}

TEST_F(SceneTest, UnknownMaterialFieldNamesTheMaterial) {
  write_scene("\"materials\": {\n\"wall\": {\n\"colour\": \"#ffffff\"}}");
  expect_error({"scene.json:5:", "unknown field \"colour\" in material \"wall\"", "hex"});
}

TEST_F(SceneTest, UnknownSiteFieldIsNamed) {
  write_scene("\"site\": {\"lattitude\": 50}");
  expect_error({"scene.json:3:", "\"lattitude\"", "did you mean \"latitude\""});
}

TEST_F(SceneTest, DuplicateKeyIsAnError) {
  write_scene("\"scale\": 1,\n\"scale\": 2");
  expect_error({"scene.json:4:", "\"scale\" appears twice", "line 3"});
}

TEST_F(SceneTest, RootMustBeAnObject) {
  write("scene.json", "[1, 2]");
  expect_error({"scene.json:1:", "must be a JSON object"});
}

TEST_F(SceneTest, MissingGeometryIsNamed) {
  write("scene.json", "{\"up\": \"y\"}");
  expect_error({"scene.json:1:", "missing required field \"geometry\""});
}

TEST_F(SceneTest, GeometryMustBeObj) {
  write("scene.json", "{\n\"geometry\": \"room.fbx\"}");
  expect_error({"scene.json:2:", "must be an OBJ (.obj), glTF (.gltf, .glb) or IFC (.ifc) file",
                "room.fbx"});
}

TEST_F(SceneTest, ReflectanceAboveOneNamesMaterialAndChannel) {
  write_scene("\"materials\": {\n\"wall\": {\"rgb\": [0.5, 1.3, 0.2]}}");
  expect_error({"scene.json:4: material \"wall\": reflectance 1.3 (green) is above 1"});
}

TEST_F(SceneTest, NegativeReflectanceIsAnError) {
  write_scene("\"materials\": {\n\"wall\": {\"rgb\": [-0.1, 0.3, 0.2]}}");
  expect_error({"scene.json:4: material \"wall\": reflectance -0.1 (red) is below 0"});
}

TEST_F(SceneTest, LabOutOfGamutExplainsWhy) {
  write_scene("\"materials\": {\n\"wall\": {\"lab\": [50, 100, 0]}}");
  expect_error({"scene.json:4:", "material \"wall\"", "outside the sRGB gamut", "0..1"});
}

TEST_F(SceneTest, LabLightnessOutOfRangeIsAnError) {
  write_scene("\"materials\": {\n\"wall\": {\"lab\": [120, 0, 0]}}");
  expect_error({"scene.json:4:", "material \"wall\"", "L must be in 0..100, got 120"});
}

TEST_F(SceneTest, MalformedHexNamesTheMaterial) {
  write_scene("\"materials\": {\n\"wall\": {\"hex\": \"#12345g\"}}");
  expect_error({"scene.json:4:", "material \"wall\": \"hex\""});
}

TEST_F(SceneTest, TwoColoursForOneMaterialIsAnError) {
  write_scene("\"materials\": {\n\"wall\": {\"hex\": \"#ffffff\",\n\"rgb\": [1, 1, 1]}}");
  expect_error({"scene.json:5:", "material \"wall\": give one colour", "\"hex\" and \"rgb\""});
}

TEST_F(SceneTest, TransmittanceAboveOneIsAnError) {
  write_scene("\"materials\": {\n\"wall\": {\"kind\": \"glazing\",\n\"transmittance\": 1.2}}");
  expect_error({"scene.json:5: material \"wall\": transmittance 1.2 is above 1"});
}

TEST_F(SceneTest, GlazingReflectancePlusTransmittanceAboveOneIsAnError) {
  write_scene(
      "\"materials\": {\n\"wall\": {\"kind\": \"glazing\", \"rgb\": [0.3, 0.3, 0.3],\n"
      "\"transmittance\": 0.8}}");
  expect_error({"scene.json:5:", "material \"wall\"", "exceed 1"});
}

TEST_F(SceneTest, GlazingNeedsTransmittance) {
  write_scene("\"materials\": {\n\"wall\": {\"kind\": \"glazing\"}}");
  expect_error({"scene.json:4:", "material \"wall\"", "glazing needs \"transmittance\""});
}

TEST_F(SceneTest, TransmittanceOnDiffuseMaterialIsAnError) {
  write_scene("\"materials\": {\n\"wall\": {\"transmittance\": 0.5}}");
  expect_error({"scene.json:4:", "material \"wall\"", "needs \"kind\": \"glazing\""});
}

TEST_F(SceneTest, NegativeExitanceIsAnError) {
  write_scene("\"materials\": {\n\"wall\": {\"kind\": \"emitter\",\n\"exitance\": [10, -1, 10]}}");
  expect_error({"scene.json:5: material \"wall\": exitance -1 (green) is negative"});
}

TEST_F(SceneTest, EmitterNeedsExitance) {
  write_scene("\"materials\": {\n\"wall\": {\"kind\": \"emitter\"}}");
  expect_error({"scene.json:4:", "material \"wall\"", "needs \"exitance\""});
}

TEST_F(SceneTest, UnknownKindSuggestsOne) {
  write_scene("\"materials\": {\n\"wall\": {\"kind\": \"glazin\"}}");
  expect_error({"scene.json:4:", "\"kind\" must be \"diffuse\", \"glazing\" or \"emitter\"",
                "did you mean \"glazing\""});
}

TEST_F(SceneTest, EditableMustBeABoolean) {
  write_scene("\"materials\": {\n\"wall\": {\"editable\": \"yes\"}}");
  expect_error(
      {"scene.json:4:", "material \"wall\": \"editable\" must be true or false, got a string"});
}

TEST_F(SceneTest, PatchSizeGivenTwiceIsAnError) {
  write_scene(
      "\"patches\": {\"per_material\": {\"wall\": 0.1}},\n"
      "\"materials\": {\"wall\": {\"patch_size\": 0.2}}");
  expect_error({"scene.json:4:", "material \"wall\"", "patch size given twice", "line 3"});
}

TEST_F(SceneTest, ScaleMustBePositive) {
  write_scene("\"scale\": 0");
  expect_error({"scene.json:3: \"scale\" must be greater than 0, got 0"});
}

TEST_F(SceneTest, UpMustBeYOrZ) {
  write_scene("\"up\": \"x\"");
  expect_error({"scene.json:3: \"up\" must be \"y\" or \"z\", got \"x\""});
}

TEST_F(SceneTest, NorthMustBeHorizontal) {
  write_scene("\"north\": [0, 1, -1]");
  expect_error({"scene.json:3:", "\"north\"", "must be horizontal"});
}

TEST_F(SceneTest, NorthMustNotBeZero) {
  write_scene("\"north\": [0, 0, 0]");
  expect_error({"scene.json:3:", "\"north\" must not be zero"});
}

TEST_F(SceneTest, NorthNeedsThreeNumbers) {
  write_scene("\"north\": [0, 1]");
  expect_error({"scene.json:3:", "\"north\" must be an array of 3 numbers, got 2 elements"});
}

TEST_F(SceneTest, LatitudeOutOfRangeIsAnError) {
  write_scene("\"site\": {\n\"latitude\": 95}");
  expect_error({"scene.json:4: \"site.latitude\" must be in -90..90, got 95"});
}

TEST_F(SceneTest, LongitudeOutOfRangeIsAnError) {
  write_scene("\"site\": {\"longitude\": -181}");
  expect_error({"scene.json:3: \"site.longitude\" must be in -180..180, got -181"});
}

TEST_F(SceneTest, TimezoneOutOfRangeIsAnError) {
  write_scene("\"site\": {\"timezone\": 15}");
  expect_error({"scene.json:3: \"site.timezone\" must be in -12..14, got 15"});
}

TEST_F(SceneTest, GroundReflectanceOutOfRangeIsAnError) {
  write_scene("\"ground\": {\"reflectance\": 1.5}");
  expect_error({"scene.json:3: \"ground.reflectance\" must be in 0..1, got 1.5"});
}

TEST_F(SceneTest, PhotometricLightReadsItsFileAndOrientation) {
  write("lamp.ies",
        test::ies_text({0}, test::steps(0, 90, 10), test::cosine_downlight(500, 0), 2000));
  // Model y up, north −z: model (1, 0, 0) is world east, model (0, −1, 0) is down.
  write_scene(
      "\"lights\": [{\"name\": \"down\", \"position\": [1, 3, 1], \"photometry\": \"lamp.ies\"},\n"
      "  {\"name\": \"wallwash\", \"position\": [1, 3, 1], \"photometry\": \"lamp.ies\",\n"
      "   \"aim\": [1, 0, 0], \"c0\": [0, 1, 0], \"flux_lm\": 400},\n"
      "  {\"name\": \"bulb\", \"position\": [1, 3, 1], \"flux_lm\": 100}]");
  const Scene s = load();
  ASSERT_EQ(s.lights.size(), 3u);
  ASSERT_TRUE(s.lights[0].distribution);
  // The file's luminaire flux: π I0, less 0.25 % as the 10° table's chords lie under cos γ.
  EXPECT_NEAR(s.lights[0].flux_lm, kPi * 500, 5e-3 * kPi * 500);
  EXPECT_NEAR(glm::length(s.lights[0].distribution->nadir() - Vec3(0, 0, -1)), 0, 1e-12);
  EXPECT_EQ(s.lights[1].flux_lm, 400);
  EXPECT_NEAR(glm::length(s.lights[1].distribution->nadir() - Vec3(1, 0, 0)), 0, 1e-12);
  EXPECT_NEAR(glm::length(s.lights[1].distribution->c0() - Vec3(0, 0, 1)), 0, 1e-12);
  // 4π I / Φ: 4 cos γ (to the same 0.25 %) below the nadir, 0 behind; isotropic 1.
  EXPECT_NEAR(s.lights[0].relative_intensity(Vec3(0, 0, -1)), 4, 0.02);
  EXPECT_NEAR(s.lights[1].relative_intensity(Vec3(1, 0, 0)), 4, 0.02);
  EXPECT_EQ(s.lights[1].relative_intensity(Vec3(-1, 0, 0)), 0);
  EXPECT_FALSE(s.lights[2].distribution);
  EXPECT_EQ(s.lights[2].relative_intensity(Vec3(0, 0, 1)), 1);
}

TEST_F(SceneTest, PhotometryErrorsNameTheFileAndTheLight) {
  write_scene(
      "\"lights\": [{\"name\": \"a\", \"position\": [0, 0, 0],\n\"photometry\": \"none.ies\"}]");
  expect_error(
      {"none.ies: cannot read the photometry file", "light \"a\": \"photometry\"", "scene.json:4"});
  write("bad.ies", "IESNA:LM-63-2002\nTILT=NONE\n1 1000 1 2 1 1 2 0 0 0\n1 1 0\n0 x\n0\n1 1\n");
  write_scene(
      "\"lights\": [{\"name\": \"a\", \"position\": [0, 0, 0],\n\"photometry\": \"bad.ies\"}]");
  expect_error({"bad.ies:5: vertical angle 2 must be a number, got \"x\"", "scene.json:4"});
  write_scene(
      "\"lights\": [{\"name\": \"a\", \"position\": [0, 0, 0], \"flux_lm\": 1,\n\"aim\": [0, 0, "
      "1]}]");
  expect_error({"scene.json:4: light \"a\": \"aim\" needs \"photometry\""});
  write("lamp.ies",
        test::ies_text({0}, test::steps(0, 90, 10), test::cosine_downlight(500, 0), -1));
  write_scene(
      "\"lights\": [{\"name\": \"a\", \"position\": [0, 0, 0], \"photometry\": \"lamp.ies\",\n"
      "\"aim\": [0, 1, 0], \"c0\": [0, 3, 0]}]");
  expect_error({"scene.json:4: light \"a\": \"c0\" must not be parallel to \"aim\""});
}

TEST_F(SceneTest, PatchSizeMustBePositive) {
  write_scene("\"patches\": {\"per_material\": {\n\"wall\": -1}}");
  expect_error({"scene.json:4: \"patches.per_material.wall\" must be greater than 0, got -1"});
}

TEST_F(SceneTest, LightNeedsPosition) {
  write_scene("\"lights\": [\n{\"name\": \"pendant\", \"flux_lm\": 100}]");
  expect_error({"scene.json:4:", "light \"pendant\": missing required field \"position\""});
}

TEST_F(SceneTest, LightNamesMustBeUnique) {
  write_scene(
      "\"lights\": [{\"name\": \"a\", \"position\": [0, 0, 0], \"flux_lm\": 1},\n"
      "{\"name\": \"a\", \"position\": [0, 0, 0], \"flux_lm\": 1}]");
  expect_error({"scene.json:4:", "light \"a\" is named twice", "line 3"});
}

TEST_F(SceneTest, NegativeFluxIsAnError) {
  write_scene("\"lights\": [{\"name\": \"a\", \"position\": [0, 0, 0],\n\"flux_lm\": -5}]");
  expect_error({"scene.json:4: light \"a\": \"flux_lm\" must be 0 or more, got -5"});
}

TEST_F(SceneTest, SensorNormalMustNotBeZero) {
  write_scene("\"sensors\": [{\"name\": \"A\", \"position\": [0, 0, 0],\n\"normal\": [0, 0, 0]}]");
  expect_error({"scene.json:4: sensor \"A\": \"normal\" must not be zero"});
}

TEST_F(SceneTest, NonFiniteVertexNamesObjLine) {
  write_scene("", "v 0 0 0\nv 1 0 0\nv nan 0 1\nf 1 2 3\n");
  expect_error({"room.obj:3: vertex has a non-finite coordinate"});
}

TEST_F(SceneTest, MalformedVertexNamesObjLine) {
  write_scene("", "v 0 0 0\nv 1 0 0x\nv 0 0 1\nf 1 2 3\n");
  expect_error({"room.obj:2: vertex coordinate \"0x\" is not a number"});
}

TEST_F(SceneTest, ModelWithoutFacesIsAnError) {
  write_scene("", "v 0 0 0\nv 1 0 0\nv 0 0 1\n");
  expect_error({"room.obj: the model has no faces"});
}

TEST_F(SceneTest, FaceReferencingMissingVertexNamesObjLine) {
  write_scene("", "v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 9\n");
  expect_error({"room.obj:4: face refers to vertex 9, but the file has only 3 vertices"});
}

TEST_F(SceneTest, RelativeIndexBeforeFirstVertexIsAnError) {
  write_scene("", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n");
  expect_error({"room.obj:3: face refers to vertex -3, but only 2 vertices precede it"});
}

// The most negative 64-bit index: its negation overflows, so it must not be negated.
TEST_F(SceneTest, MostNegativeRelativeIndexIsAnErrorNotAnOverflow) {
  for (const char* index : {"-9223372036854775808", "-9223372036854775807", "-4294967296"}) {
    write_scene("", std::string("v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 2 ") + index + "\n");
    expect_error({std::string("room.obj:4: face refers to vertex ") + index +
                  ", but only 3 vertices precede it"});
  }
  write_scene("", "v 0 0 0\nv 1 0 0\nf 1 2 -9223372036854775809\n");  // beyond 64 bits
  expect_error({"room.obj:3: face vertex \"-9223372036854775809\" is not a vertex index"});
}

TEST_F(SceneTest, FaceWithTwoVerticesIsAnError) {
  write_scene("", "v 0 0 0\nv 1 0 0\nf 1 2\n");
  expect_error({"room.obj:3: face has 2 vertices; a face needs at least 3"});
}

TEST_F(SceneTest, UsemtlDefinedNowhereIsAnError) {
  write_scene("", "mtllib room.mtl\nv 0 0 0\nv 1 0 0\nv 0 0 1\nusemtl wal\nf 1 2 3\n");
  expect_error({"room.obj:6: usemtl \"wal\": no material library defines it"});
}

TEST_F(SceneTest, MtlKdAboveOneNamesMtlLine) {
  write_scene("", kSquareObj, "newmtl wall\nKd 1.2 0.5 0.5\n");
  expect_error({"room.mtl:2: material \"wall\": Kd 1.2 (red) is above 1"});
}

TEST_F(SceneTest, SceneColourOverridesBadMtlKd) {
  write_scene("\"materials\": {\"wall\": {\"rgb\": [0.5, 0.5, 0.5]}}", kSquareObj,
              "newmtl wall\nKd 1.2 0.5 0.5\n");
  EXPECT_EQ(load().materials[0].reflectance, Rgb::gray(0.5));
}

TEST_F(SceneTest, AllTrianglesDegenerateIsAnError) {
  write_scene("", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  expect_error({"room.obj: all 1 triangles of the model are degenerate"});
}

}  // namespace
}  // namespace ca
