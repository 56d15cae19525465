#include "common/scene/example_scenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "common/scene/patches.h"
#include "common/scene/scene.h"

namespace ca {
namespace {

namespace fs = std::filesystem;

const fs::path kExamples = fs::path(CA_SOURCE_DIR) / "examples";

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

class TempDir {
 public:
  TempDir() {
    path_ =
        fs::temp_directory_path() /
        ("ca-examples-test-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
         "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

Vec3 newell_normal(const ExampleModel& m, const ExampleModel::Face& f) {
  Vec3 n(0);
  for (std::size_t k = 0; k < f.corners.size(); ++k) {
    const Vec3& a = m.positions[f.corners[k]];
    const Vec3& b = m.positions[f.corners[(k + 1) % f.corners.size()]];
    n += glm::cross(a, b);
  }
  return 0.5 * n;  // area-weighted
}

Vec3 centroid(const ExampleModel& m, const ExampleModel::Face& f) {
  Vec3 c(0);
  for (std::uint32_t v : f.corners) c += m.positions[v];
  return c / static_cast<double>(f.corners.size());
}

// Edges shared whole (no vertex strictly inside another face's edge) and wound consistently
// (no two faces run along an edge the same way; glazing excepted, whose edges are also the
// façade's and the reveals'). Returns the number of violations.
int edge_problems(const ExampleModel& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  int problems = 0;
  for (const auto& f : m.faces) {
    const bool glazing = m.materials[f.material].name == "glass";
    for (std::size_t k = 0; k < f.corners.size(); ++k) {
      const std::uint32_t a = f.corners[k], b = f.corners[(k + 1) % f.corners.size()];
      if (++directed[{a, b}] > 1 && !glazing) ++problems;
    }
  }
  for (const auto& [e, count] : directed) {
    const Vec3 a = m.positions[e.first], ab = m.positions[e.second] - a;
    for (std::uint32_t v = 0; v < m.positions.size(); ++v) {
      if (v == e.first || v == e.second) continue;
      const double t = glm::dot(m.positions[v] - a, ab) / glm::dot(ab, ab);
      if (t > 1e-9 && t < 1 - 1e-9 && glm::length(m.positions[v] - (a + t * ab)) < 1e-9) ++problems;
    }
  }
  return problems;
}

TEST(ExampleScenes, GeneratorReproducesTheCommittedFiles) {
  const TempDir tmp;
  for (const ExampleScene& s :
       {window_room_example(), furnace_example(), cornell_box_example(kExamples / "cornell-box")}) {
    for (const fs::path& written : write_example(s, tmp.path() / s.name)) {
      const fs::path committed = kExamples / s.name / written.filename();
      ASSERT_TRUE(fs::exists(committed)) << committed << " is missing: run ca-examples examples/";
      EXPECT_TRUE(read_file(written) == read_file(committed))
          << committed << " differs from a fresh generation: run ca-examples examples/";
    }
  }
}

TEST(ExampleScenes, WrittenFilesRoundTripTheModel) {
  // Every coordinate reads back as the same double.
  const ExampleScene s = window_room_example();
  const std::string obj = obj_text(*s.model, "x.mtl", "");
  std::istringstream in(obj);
  std::string line;
  std::size_t v = 0;
  while (std::getline(in, line)) {
    if (line.rfind("v ", 0) != 0) continue;
    std::istringstream fields(line.substr(2));
    Vec3 p;
    fields >> p.x >> p.y >> p.z;
    ASSERT_LT(v, s.model->positions.size());
    EXPECT_EQ(p, s.model->positions[v]);
    ++v;
  }
  EXPECT_EQ(v, s.model->positions.size());
}

TEST(ExampleScenes, ModelsShareEdgesWholeAndWindConsistently) {
  EXPECT_EQ(edge_problems(*window_room_example().model), 0);
  EXPECT_EQ(edge_problems(*furnace_example().model), 0);
  EXPECT_EQ(edge_problems(*storey_example(3).model), 0);
}

TEST(ExampleScenes, WindowRoomFacesPointTheRightWay) {
  const ExampleModel m = *window_room_example().model;
  const Vec3 room_centre(2.5, 1.5, 2.0);
  int checked = 0;
  for (const auto& f : m.faces) {
    const std::string& group = m.groups[f.group];
    const Vec3 n = newell_normal(m, f), c = centroid(m, f);
    ASSERT_GT(glm::length(n), 0) << group;
    if (group == "facade") {
      EXPECT_GT(glm::dot(c - room_centre, n), 0) << "outside faces outwards";
    } else if (group == "jamb") {
      const Vec3 axis(2.5, 1.65, c.z);  // the opening's centre line
      EXPECT_GT(glm::dot(axis - c, n), 0) << "reveals face into the opening";
    } else if (group == "glass") {
      EXPECT_GT(n.z, 0) << "glazing faces out (south)";
    } else {
      EXPECT_GT(glm::dot(room_centre - c, n), 0) << group << " faces into the room";
    }
    ++checked;
  }
  EXPECT_EQ(checked, static_cast<int>(m.faces.size()));
}

TEST(ExampleScenes, WindowRoomHasTheFigureOneProportions) {
  const ExampleModel m = *window_room_example().model;
  std::map<std::string, double> area;
  for (const auto& f : m.faces)
    area[m.materials[f.material].name] += glm::length(newell_normal(m, f));
  EXPECT_NEAR(area["floor"], 20.0, 1e-9);
  EXPECT_NEAR(area["ceiling"], 20.0, 1e-9);
  EXPECT_NEAR(area["wall"], 2 * 5 * 3 + 2 * 4 * 3 - 2.0 * 1.5, 1e-9);
  EXPECT_NEAR(area["glass"], 2.0 * 1.5, 1e-9);
  EXPECT_NEAR(area["jamb"], 0.3 * (2 * 2.0 + 2 * 1.5), 1e-9);
}

TEST(ExampleScenes, FurnaceIsClosedAndFacesInwards) {
  const ExampleModel m = *furnace_example().model;
  Vec3 sum(0);
  for (const auto& f : m.faces) {
    const Vec3 n = newell_normal(m, f);
    sum += n;
    EXPECT_GT(glm::dot(Vec3(1, 1, 1) - centroid(m, f), n), 0);
  }
  EXPECT_NEAR(glm::length(sum), 0, 1e-12);  // a closed surface's vector area vanishes
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const auto& f : m.faces)
    for (std::size_t k = 0; k < f.corners.size(); ++k)
      ++directed[{f.corners[k], f.corners[(k + 1) % f.corners.size()]}];
  for (const auto& [e, count] : directed) EXPECT_EQ(directed.count({e.second, e.first}), 1u);
}

TEST(ExampleScenes, StoreyScalesWithItsRooms) {
  const ExampleScene s = storey_example(5);
  int rooms = 0;
  for (const std::string& g : s.model->groups) rooms += g.rfind("room-", 0) == 0;
  EXPECT_EQ(rooms, 5);
  EXPECT_NE(s.scene_json.find("\"room-05\""), std::string::npos);  // one sensor per room
  EXPECT_THROW(storey_example(0), InputError);
}

TEST(ExampleScenes, BuildingStacksStoreysWithOneWallMaterialPerRoom) {
  const ExampleScene s = building_example(3, 4);
  EXPECT_EQ(edge_problems(*s.model), 0);
  int rooms = 0, own_walls = 0;
  for (const std::string& g : s.model->groups) rooms += g.rfind("room-", 0) == 0;
  for (const auto& m : s.model->materials) own_walls += m.name.rfind("room-", 0) == 0;
  EXPECT_EQ(rooms, 12);
  EXPECT_EQ(own_walls, 12);
  // Each storey's floor 3 m above the one below, the roof on top only.
  double top = 0;
  for (const Vec3& p : s.model->positions) top = std::max(top, p.y);
  EXPECT_NEAR(top, 3 * 3.0, 1e-12);
  const ExampleScene one = storey_example(4);
  std::size_t facade_faces_one = 0, facade_faces = 0;
  for (const auto& f : one.model->faces)
    facade_faces_one += one.model->materials[f.material].name == "facade";
  for (const auto& f : s.model->faces)
    facade_faces += s.model->materials[f.material].name == "facade";
  EXPECT_LT(facade_faces, 3 * facade_faces_one);                      // two roofs fewer
  EXPECT_NE(s.scene_json.find("\"room-03-04\""), std::string::npos);  // a sensor per room
  EXPECT_NE(s.scene_json.find("\"room-03-04-wall\""), std::string::npos);
  EXPECT_THROW(building_example(0, 4), InputError);
  EXPECT_THROW(building_example(11, 20), InputError);
}

TEST(ExampleScenes, CommittedExamplesLoadWithTheirMaterials) {
  const Scene room = load_scene(kExamples / "window-room" / "scene.json");
  const Material& jamb = room.materials[room.find_material("jamb")->value];
  EXPECT_TRUE(jamb.editable);
  EXPECT_EQ(room.patch_size(*room.find_material("jamb")), 0.1);
  const Material& glass = room.materials[room.find_material("glass")->value];
  EXPECT_EQ(glass.kind, MaterialKind::Glazing);
  EXPECT_EQ(glass.transmittance, 0.8);
  EXPECT_FALSE(room.materials[room.find_material("facade")->value].editable);
  ASSERT_EQ(room.sensors.size(), 2u);
  for (const Sensor& sensor : room.sensors) {
    EXPECT_NEAR(sensor.position.z, 0.85, 1e-12);  // world z is up
    EXPECT_NEAR(sensor.normal.z, 1, 1e-12);
  }
  EXPECT_EQ(room.site.latitude, 50.98);

  const Scene box = load_scene(kExamples / "cornell-box" / "scene.json");
  const Material& light = box.materials[box.find_material("light")->value];
  EXPECT_EQ(light.kind, MaterialKind::Emitter);
  EXPECT_NEAR(light.exitance.r, kPi * 17, 1e-9);

  const Scene furnace = load_scene(kExamples / "furnace" / "scene.json");
  ASSERT_EQ(furnace.materials.size(), 1u);
  EXPECT_EQ(furnace.materials[0].kind, MaterialKind::Emitter);
  EXPECT_EQ(furnace.materials[0].exitance, Rgb::gray(100));
  EXPECT_EQ(furnace.materials[0].reflectance, Rgb::gray(0.5));
}

TEST(ExampleScenes, PatchCountsAtTheDefaultSizes) {
  struct Case {
    const char* name;
    std::size_t min, max;
  };
  for (const Case& c : {Case{"window-room", 4000, 7000}, Case{"cornell-box", 2000, 5000},
                        Case{"furnace", 700, 1500}}) {
    const Scene s = load_scene(kExamples / c.name / "scene.json");
    const PatchMesh m = make_patches(s);
    std::printf("[ examples ] %-12s %6zu patches\n", c.name, m.size());
    EXPECT_GE(m.size(), c.min) << c.name;
    EXPECT_LE(m.size(), c.max) << c.name;
  }
}

}  // namespace
}  // namespace ca
