#include "common/scene/patches.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/scene/region_mesher.h"

namespace ca {
namespace {

// A scene built by hand: materials by name with an optional own size, and quads split into
// two triangles (one face each).
class SceneBuilder {
 public:
  explicit SceneBuilder(double size) { scene_.patches.size = size; }

  MaterialId material(const std::string& name, std::optional<double> size = std::nullopt) {
    Material m;
    m.name = name;
    m.reflectance = Rgb::gray(0.5);
    m.patch_size = size;
    scene_.materials.push_back(m);
    return MaterialId(static_cast<MaterialId::Value>(scene_.materials.size() - 1));
  }

  std::uint32_t vertex(const Vec3& p) {
    scene_.mesh.positions.push_back(p);
    return static_cast<std::uint32_t>(scene_.mesh.positions.size() - 1);
  }

  // Counter-clockwise seen from the front. New vertices unless `shared` gives indices.
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, MaterialId m) {
    quad_indices({vertex(a), vertex(b), vertex(c), vertex(d)}, m);
  }
  void quad_indices(std::array<std::uint32_t, 4> v, MaterialId m) {
    const FaceId face(next_face_++);
    add({v[0], v[1], v[2]}, m, face);
    add({v[0], v[2], v[3]}, m, face);
  }
  void triangle(const Vec3& a, const Vec3& b, const Vec3& c, MaterialId m) {
    add({vertex(a), vertex(b), vertex(c)}, m, FaceId(next_face_++));
  }

  // An axis-aligned rectangle in the plane z = const, facing +z.
  void rectangle_xy(double x0, double y0, double x1, double y1, double z, MaterialId m) {
    quad({x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}, m);
  }

  const Scene& scene() const { return scene_; }
  Scene& scene() { return scene_; }

 private:
  void add(std::array<std::uint32_t, 3> v, MaterialId m, FaceId face) {
    Mesh::Triangle t;
    t.v = v;
    t.material = m;
    t.face = face;
    scene_.mesh.triangles.push_back(t);
  }
  Scene scene_;
  FaceId::Value next_face_ = 0;
};

double model_area(const Scene& s) {
  double a = 0;
  for (const auto& t : s.mesh.triangles) {
    const Vec3 &p = s.mesh.positions[t.v[0]], &q = s.mesh.positions[t.v[1]],
               &r = s.mesh.positions[t.v[2]];
    a += 0.5 * glm::length(glm::cross(q - p, r - p));
  }
  return a;
}

double patch_area(const PatchMesh& m) {
  double a = 0;
  for (const Patch& p : m.patches) a += p.area;
  return a;
}

const Vec3& corner(const PatchMesh& m, const Patch& p, int k) {
  return m.vertices[p.vertices[k].value];
}

double smallest_angle_deg(const PatchMesh& m, const Patch& p) {
  double worst = 180;
  for (int k = 0; k < 3; ++k) {
    const Vec3 o = corner(m, p, k), u = corner(m, p, (k + 1) % 3) - o,
               v = corner(m, p, (k + 2) % 3) - o;
    worst = std::min(worst, std::atan2(glm::length(glm::cross(u, v)), glm::dot(u, v)) / kDegree);
  }
  return worst;
}

double worst_angle_deg(const PatchMesh& m) {
  double worst = 180;
  for (const Patch& p : m.patches) worst = std::min(worst, smallest_angle_deg(m, p));
  return worst;
}

// The longest patch edge relative to its material's size.
double worst_length_ratio(const Scene& s, const PatchMesh& m) {
  double worst = 0;
  for (const Patch& p : m.patches) {
    const double size = s.patch_size(p.material);
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, glm::length(corner(m, p, (k + 1) % 3) - corner(m, p, k)) / size);
  }
  return worst;
}

struct MeshReport {
  std::size_t patches = 0;
  double worst_angle = 0;
};

MeshReport report(const std::string& what, const PatchMesh& m) {
  const MeshReport r{m.size(), worst_angle_deg(m)};
  std::printf("[ patches  ] %-36s %7zu patches, worst smallest angle %5.2f°\n", what.c_str(),
              r.patches, r.worst_angle);
  return r;
}

// Every directed patch edge has exactly one reversed twin, unless it lies on the model's
// open boundary (an edge of a single model triangle).
std::size_t count_unmatched_inner_edges(const Scene& s, const PatchMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (const Patch& p : m.patches)
    for (int k = 0; k < 3; ++k) ++directed[{p.vertices[k].value, p.vertices[(k + 1) % 3].value}];
  // Open model edges, by position (the builder may index coincident vertices separately).
  std::map<std::pair<std::array<double, 3>, std::array<double, 3>>, int> model_edges;
  auto key = [](const Vec3& v) { return std::array<double, 3>{v.x, v.y, v.z}; };
  for (const auto& t : s.mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      auto a = key(s.mesh.positions[t.v[k]]), b = key(s.mesh.positions[t.v[(k + 1) % 3]]);
      if (b < a) std::swap(a, b);
      ++model_edges[{a, b}];
    }
  }
  auto on_open_edge = [&](const Vec3& x) {
    for (const auto& [e, count] : model_edges) {
      if (count != 1) continue;
      const Vec3 a(e.first[0], e.first[1], e.first[2]), b(e.second[0], e.second[1], e.second[2]);
      const Vec3 ab = b - a;
      const double len2 = glm::dot(ab, ab);
      const double t = glm::dot(x - a, ab) / len2;
      if (t >= -1e-12 && t <= 1 + 1e-12 && glm::length(x - (a + t * ab)) <= 1e-12 * std::sqrt(len2))
        return true;
    }
    return false;
  };
  // A patch edge may run along several collinear model edges: test its ends and quarter points.
  auto on_open_boundary = [&](const Vec3& p, const Vec3& q) {
    for (const double t : {0.0, 0.25, 0.5, 0.75, 1.0})
      if (!on_open_edge(p + t * (q - p))) return false;
    return true;
  };
  std::size_t bad = 0;
  for (const auto& [e, count] : directed) {
    const auto twin = directed.find({e.second, e.first});
    const int twins = twin == directed.end() ? 0 : twin->second;
    if (count == 1 && twins == 1) continue;
    if (count == 1 && twins == 0 && on_open_boundary(m.vertices[e.first], m.vertices[e.second]))
      continue;
    ++bad;
  }
  return bad;
}

// A 0.3 m thick room-corner-like shape: a floor and a wall of different materials meeting at
// a right angle along a shared edge, each a quad.
Scene corner_scene(double size_a, double size_b) {
  SceneBuilder b(size_a);
  const MaterialId floor = b.material("floor");
  const MaterialId wall = b.material("wall", size_b);
  const std::uint32_t p0 = b.vertex({0, 0, 0}), p1 = b.vertex({4, 0, 0});
  const std::uint32_t p2 = b.vertex({4, 3, 0}), p3 = b.vertex({0, 3, 0});
  const std::uint32_t q2 = b.vertex({4, 0, 2.5}), q3 = b.vertex({0, 0, 2.5});
  b.quad_indices({p0, p1, p2, p3}, floor);  // faces +z
  b.quad_indices({p1, p0, q3, q2}, wall);   // faces +y (into the room)
  return b.scene();
}

TEST(Patches, RectangleAreaIsPreserved) {
  SceneBuilder b(0.25);
  b.rectangle_xy(0, 0, 4, 3, 0, b.material("wall"));
  const PatchMesh m = make_patches(b.scene());
  EXPECT_NEAR(patch_area(m), 12.0, 12.0 * 1e-9);
}

TEST(Patches, AreaIsPreservedOnSeveralShapes) {
  SceneBuilder b(0.25);
  const MaterialId m0 = b.material("a"), m1 = b.material("b", 0.1);
  b.triangle({0, 0, 0}, {3, 0.2, 0}, {1.3, 2.9, 0.4}, m0);                 // oblique triangle
  b.quad({10, 0, 0}, {10, 0, 2}, {10, 5, 2}, {10, 5, 0}, m1);              // facing +x
  b.triangle({0, 0, 5}, {5, 0, 5}, {5, 0.05, 5}, m0);                      // sliver triangle
  b.quad({2e5, 5e6, 100}, {2e5 + 3, 5e6, 100}, {2e5 + 3, 5e6 + 2, 100.5},  // far from origin
         {2e5, 5e6 + 2, 100.5}, m0);
  const PatchMesh m = make_patches(b.scene());
  const double expected = model_area(b.scene());
  EXPECT_NEAR(patch_area(m), expected, expected * 1e-9);
}

TEST(Patches, NoEdgeExceedsItsSize) {
  SceneBuilder b(0.25);
  const MaterialId wall = b.material("wall"), jamb = b.material("jamb", 0.07);
  b.rectangle_xy(0, 0, 4, 3, 0, wall);
  b.rectangle_xy(0, 0, 1.3, 0.9, 1, jamb);
  b.triangle({0, 0, 2}, {3, 0.2, 2}, {1.3, 2.9, 2.4}, wall);
  const PatchMesh m = make_patches(b.scene());
  EXPECT_LE(worst_length_ratio(b.scene(), m), 1 + 1e-9);
}

TEST(Patches, PerMaterialSizeIsHonoured) {
  SceneBuilder b(0.25);
  const MaterialId coarse = b.material("coarse"), fine = b.material("fine", 0.05);
  b.rectangle_xy(0, 0, 1, 1, 0, coarse);
  b.rectangle_xy(0, 0, 1, 1, 1, fine);
  const PatchMesh m = make_patches(b.scene());
  std::map<std::uint32_t, double> longest;
  std::map<std::uint32_t, int> count;
  for (const Patch& p : m.patches) {
    ++count[p.material.value];
    for (int k = 0; k < 3; ++k)
      longest[p.material.value] = std::max(
          longest[p.material.value], glm::length(corner(m, p, (k + 1) % 3) - corner(m, p, k)));
  }
  EXPECT_LE(longest[fine.value], 0.05 * (1 + 1e-9));
  EXPECT_GT(longest[coarse.value], 0.2);  // the coarse one is not cut to the fine size
  EXPECT_LE(longest[coarse.value], 0.25 * (1 + 1e-9));
  // Near-equilateral triangles of edge s cover about 0.433 s² each.
  EXPECT_GT(count[fine.value], 400);
  EXPECT_LT(count[coarse.value], 60);
}

struct RectangleCase {
  double width, height, size;
};

TEST(Patches, RectanglesKeepTheirSmallestAngleAbove25Degrees) {
  for (const RectangleCase& c :
       {RectangleCase{4, 3, 0.25}, RectangleCase{4, 3, 0.05}, RectangleCase{5, 0.3, 0.25},
        RectangleCase{5, 0.05, 0.25}, RectangleCase{1, 1, 0.25}, RectangleCase{2.0, 1.5, 0.1},
        RectangleCase{0.3, 1.5, 0.1}, RectangleCase{5, 0.26, 0.25}, RectangleCase{3.7, 2.2, 0.3},
        RectangleCase{0.2, 0.2, 0.25}}) {
    SceneBuilder b(c.size);
    b.rectangle_xy(0, 0, c.width, c.height, 0, b.material("wall"));
    const PatchMesh m = make_patches(b.scene());
    char what[96];
    std::snprintf(what, sizeof what, "rectangle %g x %g m at %g m", c.width, c.height, c.size);
    const MeshReport r = report(what, m);
    EXPECT_GT(r.worst_angle, 25.0) << what;
    EXPECT_LE(worst_length_ratio(b.scene(), m), 1 + 1e-9) << what;
  }
}

TEST(Patches, RotatedRectangleKeepsItsAngles) {
  // A wall facing an oblique direction, its two triangles given as separate faces.
  SceneBuilder b(0.25);
  const MaterialId wall = b.material("wall");
  const Vec3 o(3, -2, 1), u = glm::normalize(Vec3(1, 2, 0.5)) * 4.2,
                          v = glm::normalize(Vec3(-2, 1, 0)) * 2.7;
  b.triangle(o, o + u, o + u + v, wall);
  b.triangle(o, o + u + v, o + v, wall);
  const PatchMesh m = make_patches(b.scene());
  EXPECT_GT(report("rotated rectangle 4.2 x 2.7 at 0.25", m).worst_angle, 25.0);
}

TEST(Patches, WallWithAHoleIsMeshedWell) {
  // A 5 x 3 m wall around a 2 x 1.5 m window, as 8 rectangles, with a finer jamb beside it.
  SceneBuilder b(0.25);
  const MaterialId wall = b.material("wall"), jamb = b.material("jamb", 0.1);
  const double xs[4] = {0, 1.5, 3.5, 5}, ys[4] = {0, 0.9, 2.4, 3};
  std::map<std::pair<int, int>, std::uint32_t> grid;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) grid[{i, j}] = b.vertex({xs[i], ys[j], 0});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (i != 1 || j != 1)
        b.quad_indices({grid[{i, j}], grid[{i + 1, j}], grid[{i + 1, j + 1}], grid[{i, j + 1}]},
                       wall);
  // The sill: from the hole's lower edge into the wall's depth (-z), facing up.
  const std::uint32_t s0 = grid[{1, 1}], s1 = grid[{2, 1}];
  const std::uint32_t s2 = b.vertex({3.5, 0.9, -0.3}), s3 = b.vertex({1.5, 0.9, -0.3});
  b.quad_indices({s0, s1, s2, s3}, jamb);
  const PatchMesh m = make_patches(b.scene());
  EXPECT_EQ(count_unmatched_inner_edges(b.scene(), m), 0u);
  const double expected = model_area(b.scene());
  EXPECT_NEAR(patch_area(m), expected, expected * 1e-9);
  EXPECT_LE(worst_length_ratio(b.scene(), m), 1 + 1e-9);
  report("wall with window + sill at 0.25 / 0.1", m);
  // No patch lies in the hole.
  for (const Patch& p : m.patches) {
    if (p.material != wall) continue;
    const bool in_hole =
        p.centroid.x > 1.5 && p.centroid.x < 3.5 && p.centroid.y > 0.9 && p.centroid.y < 2.4;
    EXPECT_FALSE(in_hole);
  }
}

TEST(Patches, SharedEdgesConformAcrossMaterialsAndSizes) {
  SceneBuilder b(0.25);
  const MaterialId coarse = b.material("coarse"), fine = b.material("fine", 0.07);
  // Two coplanar rectangles sharing the edge x = 2, indexed separately (coincident vertices).
  b.rectangle_xy(0, 0, 2, 1.5, 0, coarse);
  b.rectangle_xy(2, 0, 3, 1.5, 0, fine);
  const PatchMesh m = make_patches(b.scene());
  EXPECT_EQ(count_unmatched_inner_edges(b.scene(), m), 0u);
  // The coarse side meets the shared edge at the fine side's split points.
  int on_shared = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    if (m.vertices[v].x == 2.0) ++on_shared;
  EXPECT_EQ(on_shared, 1 + static_cast<int>(std::ceil(1.5 / 0.07)));
}

TEST(Patches, CornerBetweenFacesConforms) {
  const Scene s = corner_scene(0.25, 0.1);
  const PatchMesh m = make_patches(s);
  EXPECT_EQ(count_unmatched_inner_edges(s, m), 0u);
  EXPECT_LE(worst_length_ratio(s, m), 1 + 1e-9);
}

TEST(Patches, ABrokenEdgeIsDetectedByTheConformityCheck) {
  // Guard against a tautological check: a T-junction made by hand must be reported.
  SceneBuilder b(10);
  const MaterialId m0 = b.material("a");
  b.triangle({0, 0, 0}, {2, 0, 0}, {1, 1, 0}, m0);
  b.triangle({0, 0, 0}, {1, -1, 0}, {2, 0, 0}, m0);
  PatchMesh hand;
  hand.vertices = {{0, 0, 0}, {2, 0, 0}, {1, 1, 0}, {1, -1, 0}, {1, 0, 0}};
  auto patch = [](std::uint32_t a, std::uint32_t c, std::uint32_t d) {
    Patch p;
    p.vertices = {VertexId(a), VertexId(c), VertexId(d)};
    return p;
  };
  hand.patches = {patch(0, 1, 2), patch(0, 3, 4), patch(4, 3, 1)};
  EXPECT_GT(count_unmatched_inner_edges(b.scene(), hand), 0u);
}

TEST(Patches, NormalsMatchTheModelAndWinding) {
  const Scene s = corner_scene(0.25, 0.25);
  const PatchMesh m = make_patches(s);
  ASSERT_GT(m.size(), 0u);
  for (const Patch& p : m.patches) {
    const Vec3 expected = p.material.value == 0 ? Vec3(0, 0, 1) : Vec3(0, 1, 0);
    EXPECT_NEAR(glm::length(p.normal - expected), 0, 1e-12);
    // Counter-clockwise seen from the normal side.
    const Vec3 n = glm::cross(corner(m, p, 1) - corner(m, p, 0), corner(m, p, 2) - corner(m, p, 0));
    EXPECT_GT(glm::dot(n, p.normal), 0);
    EXPECT_NEAR(0.5 * glm::length(n), p.area, 1e-12);
  }
}

TEST(Patches, FacesAndCentroidsComeFromTheModel) {
  SceneBuilder b(0.25);
  const MaterialId wall = b.material("wall");
  b.triangle({0, 0, 0}, {2, 0, 0}, {2, 1, 0}, wall);  // face 0: below the diagonal
  b.triangle({0, 0, 0}, {2, 1, 0}, {0, 1, 0}, wall);  // face 1: above it
  const PatchMesh m = make_patches(b.scene());
  for (const Patch& p : m.patches) {
    const bool below = p.centroid.y < 0.5 * p.centroid.x;
    EXPECT_EQ(p.face.value, below ? 0u : 1u);
    const Vec3 c = (corner(m, p, 0) + corner(m, p, 1) + corner(m, p, 2)) / 3.0;
    EXPECT_NEAR(glm::length(c - p.centroid), 0, 1e-12);
  }
}

TEST(Patches, InnerPointsLieOnTheModel) {
  SceneBuilder b(0.2);
  b.quad({0, 0, 0}, {3, 0, 1}, {3, 2, 1}, {0, 2, 0}, b.material("roof"));  // a sloped plane
  const PatchMesh m = make_patches(b.scene());
  for (const Vec3& v : m.vertices) {
    EXPECT_NEAR(v.z, v.x / 3.0, 1e-12);
    EXPECT_GE(v.x, -1e-12);
    EXPECT_LE(v.x, 3 + 1e-12);
    EXPECT_GE(v.y, -1e-12);
    EXPECT_LE(v.y, 2 + 1e-12);
  }
}

TEST(Patches, VertexPatchesListEveryPatchAroundAVertex) {
  const Scene s = corner_scene(0.25, 0.1);
  const PatchMesh m = make_patches(s);
  ASSERT_EQ(m.vertex_patch_offsets.size(), m.vertices.size() + 1);
  EXPECT_EQ(m.vertex_patches.size(), 3 * m.size());
  for (std::uint32_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_GT(m.vertex_patch_offsets[v + 1], m.vertex_patch_offsets[v]);  // no unused vertex
    for (std::uint32_t k = m.vertex_patch_offsets[v]; k < m.vertex_patch_offsets[v + 1]; ++k) {
      const auto& pv = m[m.vertex_patches[k]].vertices;
      EXPECT_TRUE(pv[0].value == v || pv[1].value == v || pv[2].value == v);
    }
  }
}

TEST(Patches, SameInputGivesTheSameOutput) {
  const Scene s = corner_scene(0.25, 0.1);
  const PatchMesh a = make_patches(s), b = make_patches(s);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertices[i], b.vertices[i]);
  for (std::size_t i = 0; i < a.size(); ++i)
    EXPECT_EQ(a.patches[i].vertices, b.patches[i].vertices);
}

TEST(Patches, TriangulatedInputIsMeshedAsOneSurface) {
  // The 4 x 3 m wall as an exporter might write it: a 8 x 6 grid of quads, each its own face.
  SceneBuilder grid(0.25), two(0.25);
  const MaterialId wall = grid.material("wall");
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 6; ++j)
      grid.rectangle_xy(0.5 * i, 0.5 * j, 0.5 * (i + 1), 0.5 * (j + 1), 0, wall);
  two.rectangle_xy(0, 0, 4, 3, 0, two.material("wall"));
  const PatchMesh m = make_patches(grid.scene());
  const std::size_t reference = make_patches(two.scene()).size();
  EXPECT_GT(report("4 x 3 m as 96 triangles at 0.25", m).worst_angle, 25.0);
  // The grid lines' vertices on the outline are dropped (nothing else needs them), so the
  // outline is split as evenly as the two-triangle wall's.
  EXPECT_LT(m.size(), reference * 21 / 20);
  EXPECT_EQ(count_unmatched_inner_edges(grid.scene(), m), 0u);
  EXPECT_NEAR(patch_area(m), 12.0, 12.0 * 1e-9);
}

TEST(Patches, LShapedFloorAndDiscAreMeshedWell) {
  SceneBuilder b(0.25);
  const MaterialId floor = b.material("floor"), disc = b.material("disc");
  // L: 3 x 1 plus 1 x 2 on top of its left end, as three quads.
  b.rectangle_xy(0, 0, 1, 1, 0, floor);
  b.rectangle_xy(1, 0, 3, 1, 0, floor);
  b.rectangle_xy(0, 1, 1, 3, 0, floor);
  // A disc of radius 1.2 as a fan of 48 triangles.
  const std::uint32_t centre = b.vertex({10, 0, 0});
  std::vector<std::uint32_t> rim;
  for (int k = 0; k < 48; ++k)
    rim.push_back(
        b.vertex({10 + 1.2 * std::cos(2 * kPi * k / 48), 1.2 * std::sin(2 * kPi * k / 48), 0}));
  for (int k = 0; k < 48; ++k) {
    Mesh::Triangle t;
    t.v = {centre, rim[k], rim[(k + 1) % 48]};
    t.material = disc;
    b.scene().mesh.triangles.push_back(t);
  }
  const PatchMesh m = make_patches(b.scene());
  EXPECT_GT(report("L-shaped floor + 48-triangle disc", m).worst_angle, 25.0);
  EXPECT_EQ(count_unmatched_inner_edges(b.scene(), m), 0u);
  const double expected = model_area(b.scene());
  EXPECT_NEAR(patch_area(m), expected, expected * 1e-9);
  EXPECT_LE(worst_length_ratio(b.scene(), m), 1 + 1e-9);
}

TEST(Patches, SharpTrianglesAndFoldsStayValid) {
  // A lone 5° triangle (its corner bounds the angle), and a roof ridge whose two slopes differ
  // by 1e-3 rad (not merged: each keeps its own normal).
  SceneBuilder b(0.25);
  const MaterialId m0 = b.material("a");
  b.triangle({0, 0, 0}, {3, 0, 0}, {3, 3 * std::tan(5 * kDegree), 0}, m0);
  const std::uint32_t r0 = b.vertex({0, 5, 0}), r1 = b.vertex({2, 5, 0});
  const std::uint32_t r2 = b.vertex({2, 6, 0}), r3 = b.vertex({0, 6, 0});
  const std::uint32_t r4 = b.vertex({2, 7, 1e-3}), r5 = b.vertex({0, 7, 1e-3});
  b.quad_indices({r0, r1, r2, r3}, m0);
  b.quad_indices({r3, r2, r4, r5}, m0);
  const PatchMesh m = make_patches(b.scene());
  EXPECT_EQ(count_unmatched_inner_edges(b.scene(), m), 0u);
  const double expected = model_area(b.scene());
  EXPECT_NEAR(patch_area(m), expected, expected * 1e-9);
  EXPECT_LE(worst_length_ratio(b.scene(), m), 1 + 1e-9);
  for (const Patch& p : m.patches) {
    EXPECT_GT(p.area, 0);
    if (p.centroid.y > 6) {
      EXPECT_GT(p.normal.z, 0.999999);
      EXPECT_LT(p.normal.y, 0);
    }
  }
}

TEST(Patches, SelfOverlappingSurfaceIsAnInputError) {
  // A flat fan of 8 triangles of 55° each winds 440° round its centre: it covers itself.
  SceneBuilder b(0.25);
  const MaterialId m0 = b.material("a");
  const std::uint32_t centre = b.vertex({0, 0, 0});
  std::vector<std::uint32_t> rim;
  for (int k = 0; k <= 8; ++k)
    rim.push_back(b.vertex({std::cos(55.0 * k * kDegree), std::sin(55.0 * k * kDegree), 0}));
  for (int k = 0; k < 8; ++k) {
    Mesh::Triangle t;
    t.v = {centre, rim[k], rim[k + 1]};
    t.material = m0;
    t.obj_line = 10 + k;
    b.scene().mesh.triangles.push_back(t);
  }
  try {
    make_patches(b.scene());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlaps itself"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("10, 11"), std::string::npos) << e.what();
  }
}

TEST(RegionMesher, SquareComesOutNearEquilateral) {
  PlanarRegion r;
  r.size = 0.1;
  for (int k = 0; k < 40; ++k) {
    const double t = (k % 10) / 10.0;
    const int side = k / 10;
    r.points.push_back(side == 0   ? Vec2(t, 0)
                       : side == 1 ? Vec2(1, t)
                       : side == 2 ? Vec2(1 - t, 1)
                                   : Vec2(0, 1 - t));
  }
  for (std::uint32_t k = 0; k < 40; ++k) r.segments.push_back({k, (k + 1) % 40});
  const PlanarMesh m = mesh_planar_region(r);
  double area = 0, worst = kPi;
  for (const auto& t : m.triangles) {
    const Vec2 &a = m.points[t[0]], &b = m.points[t[1]], &c = m.points[t[2]];
    const double twice = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
    EXPECT_GT(twice, 0);  // counter-clockwise
    area += 0.5 * twice;
    worst = std::min(worst, smallest_angle(a, b, c));
  }
  EXPECT_NEAR(area, 1.0, 1e-12);
  EXPECT_GT(worst / kDegree, 30.0);
}

}  // namespace
}  // namespace ca
