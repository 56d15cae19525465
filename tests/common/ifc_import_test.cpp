// IFC in (common/scene/ifc/, docs/ifc-import.md): the test building's elements, openings,
// materials, glazing, spaces, units, site and north; scenes naming an .ifc; grids per room;
// bad files with their line and entity id.
//
// tests/common/ifc/*.ifc are written by bench/make_ifc_building.py: a 12 x 5 m plan of three
// rooms per storey (inner walls at x = 4 and 8, 0.1 m; outer walls 0.2 m), storeys 3 m apart,
// walls 2.8 m high, five 1.2 x 1.4 m windows per storey (three south, two north; the north ones
// with VisibleLightTransmittance 0.6), one door, true north 30 degrees west of +y.
#include "common/scene/ifc/ifc_import.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "common/colour/colour.h"
#include "common/scene/scene.h"
#include "tests/input_error_message.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

const fs::path kData = fs::path(CA_SOURCE_DIR) / "tests/common/ifc";

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class IfcFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("ca_ifc_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  // The test building with one edit: `from` replaced by `to` (once).
  fs::path edited(const std::string& from, const std::string& to) const {
    std::string text = read(kData / "two-storey-mm.ifc");
    const std::size_t at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return write("edited.ifc", text);
  }

  fs::path dir_;
};

const ImportedMaterial* find(const IfcImport& im, const std::string& name) {
  for (const ImportedMaterial& m : im.materials)
    if (m.name == name) return &m;
  return nullptr;
}

// Area of the polygons of one material facing `normal`, at `offset` along it.
double facing_area(const IfcImport& im, const std::string& material, const Vec3& normal,
                   double offset) {
  double area = 0;
  for (const ObjPolygon& p : im.model.polygons) {
    if (im.model.materials[p.material] != material) continue;
    Vec3 n(0);
    const Vec3 o = im.model.positions[im.model.polygon_vertices[p.first]];
    for (std::uint32_t k = 1; k + 1 < p.count; ++k) {
      const Vec3 a = im.model.positions[im.model.polygon_vertices[p.first + k]] - o;
      const Vec3 b = im.model.positions[im.model.polygon_vertices[p.first + k + 1]] - o;
      n += 0.5 * glm::cross(a, b);
    }
    if (glm::length(n) > 0 && glm::dot(glm::normalize(n), normal) > 0.999 &&
        std::abs(glm::dot(o, normal) - offset) < 1e-6)
      area += glm::length(n);
  }
  return area;
}

TEST(IfcImport, TwoStoreyBuildingHasItsElementsSpacesAndWindows) {
  const IfcImport im = import_ifc(kData / "two-storey-mm.ifc");
  EXPECT_EQ(im.schema, "IFC4");
  EXPECT_EQ(im.imported.at("IfcWall"), 12);
  EXPECT_EQ(im.imported.at("IfcSlab"), 3);  // two floors and the roof's slab
  EXPECT_EQ(im.imported.at("IfcWindow"), 10);
  EXPECT_EQ(im.imported.at("IfcDoor"), 1);
  EXPECT_EQ(im.windows, 10);
  EXPECT_EQ(im.openings, 11);  // 10 windows and the door
  ASSERT_EQ(im.rooms.size(), 6u);
  EXPECT_EQ(im.storeys.size(), 2u);
  EXPECT_EQ(im.storeys.at("Storey 0"), 3);
  EXPECT_EQ(im.storeys.at("Storey 1"), 3);
  EXPECT_EQ(im.rooms[0].name, "0.01 West office");
  EXPECT_EQ(im.rooms[4].name, "1.02 Meeting room");
  EXPECT_EQ(im.rooms[4].storey, "Storey 1");
  EXPECT_NEAR(im.rooms[4].floor_height, 3.0, 1e-9);
  EXPECT_NEAR(im.rooms[4].height, 2.8, 1e-9);
  EXPECT_NEAR(std::abs(signed_area(im.rooms[0].footprint)), 3.75 * 4.6, 1e-9);
  EXPECT_NEAR(std::abs(signed_area(im.rooms[1].footprint)), 3.9 * 4.6, 1e-9);
  EXPECT_EQ(im.rooms[0].footprint.size(), 4u);
  EXPECT_GT(signed_area(im.rooms[0].footprint), 0);  // counter-clockwise
  // IfcSpace volumes are not geometry.
  EXPECT_EQ(im.not_geometry.at("IfcSpace"), 6);
  EXPECT_TRUE(im.not_imported.empty());
}

TEST(IfcImport, WallsHaveTheirOpeningsCut) {
  const IfcImport im = import_ifc(kData / "two-storey-mm.ifc");
  // The south walls' outer faces (y = 0, facing -y): 12 x 2.8 m less three 1.2 x 1.4 m
  // windows per storey.
  const double per_storey = 12 * 2.8 - 3 * 1.2 * 1.4;
  EXPECT_NEAR(facing_area(im, "Plaster", Vec3(0, -1, 0), 0), 2 * per_storey, 1e-6);
  // At x = 12: the east walls' outer faces and the south and north walls' ends, less the
  // door, 1.0 x 2.1 m, on the ground floor.
  EXPECT_NEAR(facing_area(im, "Plaster", Vec3(1, 0, 0), 12), 2 * (4.6 + 2 * 0.2) * 2.8 - 1.0 * 2.1,
              1e-6);
  // The reveals exist: faces of the openings facing up (sills) at 0.9 m above each floor.
  EXPECT_NEAR(facing_area(im, "Plaster", Vec3(0, 0, 1), 0.9), 5 * 1.2 * 0.2, 1e-6);
}

TEST(IfcImport, MaterialColoursAndDefaults) {
  const IfcImport im = import_ifc(kData / "two-storey-mm.ifc");
  // Plaster's colour through its material representation, sRGB-decoded.
  const ImportedMaterial* plaster = find(im, "Plaster");
  ASSERT_NE(plaster, nullptr);
  EXPECT_NEAR(plaster->reflectance.r, srgb_decode(0.8), 1e-12);
  EXPECT_NEAR(plaster->reflectance.b, srgb_decode(0.72), 1e-12);
  EXPECT_FALSE(plaster->glazing);
  EXPECT_EQ(plaster->elements, 12);
  // Concrete's through a styled item on the slab geometry.
  const ImportedMaterial* concrete = find(im, "Concrete");
  ASSERT_NE(concrete, nullptr);
  EXPECT_NEAR(concrete->reflectance.g, srgb_decode(0.5), 1e-12);
  EXPECT_NE(concrete->source.find("colour from IfcSurfaceStyle"), std::string::npos);
  // The door has neither: grey, and reported with its id.
  const ImportedMaterial* grey = find(im, "default");
  ASSERT_NE(grey, nullptr);
  EXPECT_TRUE(grey->colour_defaulted);
  EXPECT_DOUBLE_EQ(grey->reflectance.r, kDefaultImportGrey);
  ASSERT_EQ(im.without_material.size(), 1u);
  EXPECT_EQ(im.without_material[0].ifc_class, "IfcDoor");
}

TEST(IfcImport, WindowsAreGlazingWithTheirTransmittanceOrTheDefault) {
  const IfcImport im = import_ifc(kData / "two-storey-mm.ifc");
  int defaulted = 0, given = 0;
  for (const ImportedMaterial& m : im.materials) {
    if (!m.glazing) continue;
    EXPECT_EQ(m.reflectance.max_component(), 0);
    if (m.transmittance_defaulted) {
      EXPECT_DOUBLE_EQ(m.transmittance, kDefaultGlazingTransmittance);
      defaulted += m.elements;
    } else {
      EXPECT_DOUBLE_EQ(m.transmittance, 0.6);
      given += m.elements;
    }
  }
  EXPECT_EQ(defaulted, 6);  // the south windows
  EXPECT_EQ(given, 4);      // the north windows
  EXPECT_EQ(im.glazing_polygons, 10 * 12);
}

TEST(IfcImport, SiteAndNorthFromTheFile) {
  const IfcImport im = import_ifc(kData / "two-storey-mm.ifc");
  ASSERT_TRUE(im.latitude && im.longitude && im.elevation);
  EXPECT_NEAR(*im.latitude, 50 + 58 / 60.0 + 48 / 3600.0, 1e-12);
  EXPECT_NEAR(*im.longitude, 11 + 19 / 60.0 + 48 / 3600.0, 1e-12);
  EXPECT_NEAR(*im.elevation, 240, 1e-9);  // 240000 mm
  EXPECT_NEAR(im.north.x, -0.5, 1e-12);
  EXPECT_NEAR(im.north.y, std::sqrt(3.0) / 2, 1e-12);
}

TEST(IfcImport, LengthUnitsFromTheFile) {
  const IfcImport mm = import_ifc(kData / "two-storey-mm.ifc");
  EXPECT_DOUBLE_EQ(mm.metres_per_unit, 1e-3);
  EXPECT_NE(mm.length_unit.find("millimetre"), std::string::npos);
  const IfcImport ft = import_ifc(kData / "one-storey-ft.ifc");
  EXPECT_DOUBLE_EQ(ft.metres_per_unit, 0.3048);
  EXPECT_NE(ft.length_unit.find("FOOT"), std::string::npos);
  // Both in metres: the same 12 x 5 m plan.
  for (const IfcImport* im : {&mm, &ft}) {
    Vec3 lo(1e300), hi(-1e300);
    for (const Vec3& p : im->model.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
    EXPECT_NEAR(lo.x, 0, 1e-6);
    EXPECT_NEAR(hi.x, 12, 1e-6);
    EXPECT_NEAR(hi.y, 5, 1e-6);
    EXPECT_NEAR(lo.z, -0.2, 1e-6);
  }
  EXPECT_NEAR(ft.rooms[0].height, 2.8, 1e-6);
  EXPECT_NEAR(*ft.elevation, 240, 1e-3);
}

TEST_F(IfcFiles, WrittenSceneLoadsLikeTheIfc) {
  const IfcImport im = import_ifc(kData / "two-storey-mm.ifc");
  write_imported_scene(im, dir_ / "out");
  const Scene from_obj = load_scene(dir_ / "out/scene.json");
  const fs::path scene =
      write("scene.json", "{\"geometry\": \"" + (kData / "two-storey-mm.ifc").string() + "\"}");
  const Scene from_ifc = load_scene(scene);
  EXPECT_EQ(from_obj.mesh.triangles.size(), from_ifc.mesh.triangles.size());
  ASSERT_EQ(from_obj.materials.size(), from_ifc.materials.size());
  for (std::size_t m = 0; m < from_ifc.materials.size(); ++m) {
    EXPECT_EQ(from_obj.materials[m].name, from_ifc.materials[m].name);
    EXPECT_EQ(from_obj.materials[m].kind, from_ifc.materials[m].kind);
    EXPECT_DOUBLE_EQ(from_obj.materials[m].transmittance, from_ifc.materials[m].transmittance);
    EXPECT_NEAR(from_obj.materials[m].reflectance.g, from_ifc.materials[m].reflectance.g, 1e-15);
  }
  ASSERT_EQ(from_obj.rooms.size(), 6u);
  ASSERT_EQ(from_ifc.rooms.size(), 6u);
  EXPECT_NEAR(from_obj.rooms[5].floor_height, 3.0, 1e-9);
  EXPECT_NEAR(from_obj.site.latitude, from_ifc.site.latitude, 1e-12);
  EXPECT_EQ(from_obj.site.timezone, 1);
  // World frame: the model's +y is 30 degrees east of north.
  const Vec3 y = model_to_world_direction(from_ifc, Vec3(0, 1, 0));
  EXPECT_NEAR(y.x, 0.5, 1e-12);
  EXPECT_NEAR(y.y, std::sqrt(3.0) / 2, 1e-12);
  EXPECT_NEAR(from_ifc.rooms[0].footprint[0].x, from_obj.rooms[0].footprint[0].x, 1e-9);
}

TEST_F(IfcFiles, SceneJsonOverridesTheImport) {
  const fs::path scene =
      write("scene.json", "{\"geometry\": \"" + (kData / "two-storey-mm.ifc").string() +
                              "\", \"north\": [0, 1, 0], \"site\": {\"latitude\": 10},\n"
                              " \"materials\": {\"Glass\": {\"transmittance\": 0.5}, \"default\": "
                              "{\"hex\": \"#ffffff\"}}}");
  const Scene s = load_scene(scene);
  EXPECT_DOUBLE_EQ(s.site.latitude, 10);
  EXPECT_NEAR(s.site.longitude, 11.33, 1e-9);  // still the file's
  const Material& glass = s.materials[s.find_material("Glass")->value];
  EXPECT_EQ(glass.kind, MaterialKind::Glazing);
  EXPECT_DOUBLE_EQ(glass.transmittance, 0.5);
  EXPECT_DOUBLE_EQ(s.materials[s.find_material("default")->value].reflectance.r, 1.0);
  const Vec3 y = model_to_world_direction(s, Vec3(0, 1, 0));
  EXPECT_NEAR(y.y, 1, 1e-12);
  // What the import defaulted is among the warnings, with the file's line.
  bool door = false, tau = false;
  for (const std::string& w : s.warnings) {
    door = door || w.find("no material or surface style") != std::string::npos;
    tau = tau || w.find("no VisibleLightTransmittance") != std::string::npos;
  }
  EXPECT_TRUE(door);
  EXPECT_TRUE(tau);
}

TEST_F(IfcFiles, ScaleOrAnotherUpWithAnIfcIsAnError) {
  const std::string ifc = (kData / "two-storey-mm.ifc").string();
  EXPECT_NE(test::message_of([&] {
              load_scene(write("s.json", "{\"geometry\": \"" + ifc + "\",\n\"scale\": 0.001}"));
            }).find("s.json:2: \"scale\": an IFC geometry is read in metres"),
            std::string::npos);
  EXPECT_NE(test::message_of([&] {
              load_scene(write("s.json", "{\"geometry\": \"" + ifc + "\",\n\"up\": \"y\"}"));
            }).find("s.json:2: \"up\": an IFC geometry is z up"),
            std::string::npos);
}

TEST_F(IfcFiles, GridPerRoomNamedAfterIt) {
  const fs::path scene =
      write("scene.json", "{\"geometry\": \"" + (kData / "two-storey-mm.ifc").string() +
                              "\", \"grids\": \"rooms\"}");
  const Scene s = load_scene(scene);
  ASSERT_EQ(s.grids.size(), 6u);
  EXPECT_EQ(s.grids[0].name, "0.01 West office");
  // 3.75 x 4.6 m less 0.5 m each side: 2.75 x 3.6 m at 0.5 m -> 6 x 8 cells (either way round).
  EXPECT_EQ(s.grids[0].point_count(), 48u);
  EXPECT_NEAR(s.grids[0].origin.z, 0.8, 1e-9);
  EXPECT_NEAR(s.grids[3].origin.z, 3.8, 1e-9);
  EXPECT_NEAR(s.grids[0].normal.z, 1, 1e-12);
  // The points lie in the room's footprint, in the world frame.
  for (std::size_t k = 0; k < s.grids[0].point_count(); ++k) {
    const Sensor& p = s.sensors[s.grids[0].first_sensor + k];
    EXPECT_TRUE(contains(s.rooms[0].footprint, Vec2(p.position.x, p.position.y))) << p.name;
  }
  EXPECT_EQ(s.sensors[s.grids[1].first_sensor].name, "0.02 Meeting room[0,0]");
}

TEST_F(IfcFiles, GridPerRoomOptionsAndRoomsFromSceneJson) {
  // y up: footprint [x, z], floor on y. An L-shaped room warns (its grid covers the rectangle).
  write("room.obj", "mtllib room.mtl\nv 0 0 0\nv 4 0 0\nv 4 0 -3\nusemtl wall\nf 1 2 3\n");
  write("room.mtl", "newmtl wall\nKd 0.5 0.5 0.5\n");
  const Scene s = load_scene(
      write("scene.json",
            "{\"geometry\": \"room.obj\",\n"
            " \"rooms\": [{\"name\": \"A\", \"footprint\": [[0, 0], [4, 0], [4, -3], [0, -3]],\n"
            "              \"floor_height\": 1, \"height\": 2.5},\n"
            "            {\"name\": \"L\", \"footprint\": [[10, 0], [14, 0], [14, -2], [12, -2], "
            "[12, -4], [10, -4]], \"floor_height\": 0, \"height\": 3}],\n"
            " \"grids\": [{\"rooms\": true, \"height\": 0.75, \"spacing\": 1, \"border\": 0}]}"));
  ASSERT_EQ(s.rooms.size(), 2u);
  ASSERT_EQ(s.grids.size(), 2u);
  EXPECT_EQ(s.grids[0].point_count(), 12u);  // 4 x 3 m at 1 m
  EXPECT_NEAR(s.grids[0].origin.z, 1.75, 1e-12);
  // Model (x, y, z) -> world (x, -z, y): the room spans y 0..3 in the world.
  EXPECT_NEAR(s.rooms[0].footprint[0].y + s.rooms[0].footprint[2].y, 3, 1e-12);
  bool warned = false;
  for (const std::string& w : s.warnings)
    warned = warned || w.find("room \"L\" is not a rectangle") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST_F(IfcFiles, GridPerRoomWithoutRoomsIsAnError) {
  write("room.obj", "mtllib room.mtl\nv 0 0 0\nv 4 0 0\nv 4 0 -3\nusemtl wall\nf 1 2 3\n");
  write("room.mtl", "newmtl wall\nKd 0.5 0.5 0.5\n");
  EXPECT_EQ(
      test::message_of([&] {
        load_scene(write("scene.json", "{\"geometry\": \"room.obj\",\n\"grids\": \"rooms\"}"));
      }),
      (dir_ / "scene.json").string() +
          ":2: \"grids\": a grid per room needs rooms: list them under \"rooms\", or name "
          "an IFC geometry with spaces");
}

TEST_F(IfcFiles, BrokenFilesNameTheLineOrEntity) {
  const std::string f = (dir_ / "edited.ifc").string();
  // A syntax error: a record without its closing parenthesis.
  EXPECT_EQ(test::message_of([&] {
              import_ifc(edited("#8=IFCSIUNIT(*,.AREAUNIT.,$,.SQUARE_METRE.);",
                                "#8=IFCSIUNIT(*,.AREAUNIT.,$,.SQUARE_METRE.;"));
            }),
            f + ":15: #8=IFCSIUNIT: ';' before its parentheses are closed (1 still open)");
  // A reference to an entity the file does not define.
  EXPECT_EQ(test::message_of([&] {
              import_ifc(edited("IFCUNITASSIGNMENT((#7,", "IFCUNITASSIGNMENT((#99999,"));
            }),
            f + ":17: #10=IFCUNITASSIGNMENT refers to #99999, which the file does not define");
  // Another schema.
  EXPECT_NE(test::message_of([&] {
              import_ifc(edited("FILE_SCHEMA(('IFC4'));", "FILE_SCHEMA(('IFC2X3'));"));
            }).find(f + ":5: FILE_SCHEMA \"IFC2X3\" is not supported: only IFC4"),
            std::string::npos);
  // No length unit: coordinates of unknown size.
  EXPECT_NE(test::message_of([&] {
              import_ifc(edited("IFCUNITASSIGNMENT((#7,", "IFCUNITASSIGNMENT(("));
            }).find("assigns no length unit"),
            std::string::npos);
  // Not STEP at all.
  EXPECT_EQ(test::message_of([&] { import_ifc(write("x.ifc", "{\"json\": true}")); }),
            (dir_ / "x.ifc").string() +
                ":1: not an IFC (STEP, ISO 10303-21) file: it must start with \"ISO-10303-21;\"");
  // An id defined twice.
  EXPECT_EQ(test::message_of([&] { import_ifc(edited("#9=IFCSIUNIT(", "#8=IFCSIUNIT(")); }),
            f + ":16: #8 is defined twice (first at line 15)");
}

}  // namespace
}  // namespace ca
