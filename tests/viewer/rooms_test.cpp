#include "viewer/rooms.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/file/model_file.h"
#include "common/scene/room_outline.h"
#include "tests/viewer/viewer_test_support.h"

namespace ca {
namespace {

struct WindowRoom {
  ModelFile file{test::window_room_model()};
  const Model& m = file.tables();
  std::vector<Room> rooms = find_rooms(m, seen_from_transport(file));

  std::uint32_t material(const std::string& name) const {
    for (std::uint32_t k = 0; k < m.materials.size(); ++k)
      if (m.materials[k].name == name) return k;
    ADD_FAILURE() << "no material " << name;
    return 0;
  }
};

TEST(Rooms, WindowRoomIsOneRoomWithItsInteriorAndNoFacade) {
  const WindowRoom w;
  ASSERT_EQ(w.rooms.size(), 1u);
  const Room& r = w.rooms[0];
  EXPECT_NEAR(r.floor_area_m2, 20.0, 0.05);
  EXPECT_NEAR(r.height, 3.0, 0.05);
  std::vector<double> area(w.m.materials.size());
  for (std::uint32_t p : r.patches) area[w.m.patch_material[p]] += w.m.patch_area[p];
  for (const char* name : {"floor", "ceiling", "wall", "jamb", "glass"}) {
    const std::uint32_t k = w.material(name);
    EXPECT_NEAR(area[k], w.m.materials[k].area_m2, 1e-6 * w.m.materials[k].area_m2) << name << " fully in the room";
  }
  EXPECT_EQ(area[w.material("facade")], 0) << "the outer face is not part of the interior";
}

// Area of a layout triangle in plan.
double plan_area(const std::array<Vec3, 3>& c) {
  return 0.5 * std::abs((c[1].x - c[0].x) * (c[2].y - c[0].y) - (c[2].x - c[0].x) * (c[1].y - c[0].y));
}

TEST(Rooms, UnfoldingKeepsEveryPatchsShapeAndLaysItFlat) {
  const WindowRoom w;
  const UnfoldedRoom u = unfold_room(w.m, w.rooms[0]);
  EXPECT_EQ(u.planes_dropped, 0u);
  for (std::uint32_t p : w.rooms[0].patches) {
    ASSERT_TRUE(u.shown[p]);
    EXPECT_NEAR(plan_area(u.corners[p]), w.m.patch_area[p], 1e-6 + 1e-5 * w.m.patch_area[p]) << "patch " << p;
    for (const Vec3& c : u.corners[p]) EXPECT_NEAR(c.z, w.rooms[0].floor_z, 0.05);
  }
  const std::uint32_t facade = w.material("facade");
  for (std::uint32_t p = 0; p < w.m.patch_count(); ++p)
    EXPECT_FALSE(w.m.patch_material[p] == facade && u.shown[p]) << "facade patch " << p;
}

TEST(Rooms, FloorStaysInPlaceAndWallsFoldOutwardByTheirHeight) {
  const WindowRoom w;
  const Room& r = w.rooms[0];
  const UnfoldedRoom u = unfold_room(w.m, r);
  const std::uint32_t floor = w.material("floor"), wall = w.material("wall");
  for (std::uint32_t p : r.patches) {
    const auto& tri = w.m.patch_vertices[p];
    if (w.m.patch_material[p] == floor) {
      for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(u.corners[p][k].x, w.m.vertices[tri[k]].x, 1e-9);
        EXPECT_NEAR(u.corners[p][k].y, w.m.vertices[tri[k]].y, 1e-9);
      }
    } else if (w.m.patch_material[p] == wall) {
      // A corner at height h on a wall with inward normal n lands at its foot − n·h.
      const Vec3 n = w.m.patch_normal[p];
      for (int k = 0; k < 3; ++k) {
        const Vec3 v = w.m.vertices[tri[k]];
        const double h = v.z - r.floor_z;
        EXPECT_NEAR(u.corners[p][k].x, v.x - n.x * h, 1e-6);
        EXPECT_NEAR(u.corners[p][k].y, v.y - n.y * h, 1e-6);
      }
    }
  }
}

TEST(Rooms, RevealsLieOverTheGlassTheyFrame) {
  // Folded reveals sit higher than the glass (drawn over it) and inside the opening.
  const WindowRoom w;
  const UnfoldedRoom u = unfold_room(w.m, w.rooms[0]);
  const std::uint32_t glass = w.material("glass"), jamb = w.material("jamb");
  Vec3 lo(1e300), hi(-1e300);
  double glass_z = 0, jamb_z = 1e300;
  for (std::uint32_t p : w.rooms[0].patches)
    for (const Vec3& c : u.corners[p]) {
      if (w.m.patch_material[p] == glass) lo = glm::min(lo, c), hi = glm::max(hi, c), glass_z = std::max(glass_z, c.z);
      if (w.m.patch_material[p] == jamb) jamb_z = std::min(jamb_z, c.z);
    }
  EXPECT_GT(jamb_z, glass_z);
  for (std::uint32_t p : w.rooms[0].patches) {
    if (w.m.patch_material[p] != jamb) continue;
    for (const Vec3& c : u.corners[p]) {
      EXPECT_GE(c.x, lo.x - 1e-6);
      EXPECT_LE(c.x, hi.x + 1e-6);
      EXPECT_GE(c.y, lo.y - 1e-6);
      EXPECT_LE(c.y, hi.y + 1e-6);
    }
  }
}

}  // namespace
}  // namespace ca

namespace ca {
namespace {

// Rooms the scene names (an IFC file's spaces, scene.json "rooms"), kept in the model file's
// report, are the viewer's rooms: over the window room's floor outline, the same patches as
// the room found in the geometry.
TEST(Rooms, StoredRoomsComeBeforeFoundOnes) {
  const WindowRoom w;
  ASSERT_EQ(w.rooms.size(), 1u);
  const Room& found = w.rooms[0];
  Vec2 lo(1e300), hi(-1e300);
  for (std::uint32_t p : found.patches) {
    if (w.m.patch_normal[p].z < 0.95 || std::abs(w.m.patch_centroid[p].z - found.floor_z) > 0.01)
      continue;
    for (std::uint32_t v : w.m.patch_vertices[p])
      lo = glm::min(lo, Vec2(w.m.vertices[v])), hi = glm::max(hi, Vec2(w.m.vertices[v]));
  }
  RoomOutline office{"office",      "ground",     {lo, {hi.x, lo.y}, hi, {lo.x, hi.y}},
                     found.floor_z, found.height, {}};
  RoomOutline elsewhere{"elsewhere", "", {{100, 100}, {101, 100}, {101, 101}}, 0, 2.5, {}};
  Model m = w.m;
  m.report_json = "{\"rooms\": " + rooms_json({office, elsewhere}) + "}";
  const std::vector<Room> stored = find_rooms(m, seen_from_transport(w.file));
  ASSERT_EQ(stored.size(), 2u);
  EXPECT_EQ(stored[0].name, "office (ground, 20.0 m²)");
  EXPECT_EQ(stored[0].patches, found.patches);
  EXPECT_EQ(stored[1].name, "elsewhere (0.5 m²)");
  EXPECT_TRUE(stored[1].patches.empty());
}

}  // namespace
}  // namespace ca
