#include "viewer/rooms.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <map>
#include <numeric>
#include <unordered_map>

#include "common/base/error.h"
#include "common/scene/room_outline.h"
#include "common/scene/triangulate.h"

namespace ca {

namespace {

constexpr double kFloorNormalZ = 0.95;  // cos 18°
constexpr double kMinFloorArea = 1.0;   // m²; sills and shelves are not rooms
constexpr double kRevealReach = 0.6;    // m: reveals within a wall's thickness
constexpr double kInset = 0.05;         // m: a wall's centroid moved into the room

bool is_floor_patch(const Model& m, std::uint32_t p) {
  return m.patch_normal[p].z > kFloorNormalZ &&
         m.materials[m.patch_material[p]].kind == MaterialKind::Diffuse;
}

struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void join(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// The floor's triangles in plan, for inside and distance tests.
struct PlanRegion {
  std::vector<std::array<glm::dvec2, 3>> triangles;
  glm::dvec2 lo{1e300}, hi{-1e300};

  static double cross(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

  static double segment_distance(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b) {
    const glm::dvec2 ab = b - a;
    const double len2 = glm::dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(glm::dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    return glm::length(p - (a + t * ab));
  }

  // 0 inside, else the distance to the nearest triangle.
  double distance(glm::dvec2 p) const {
    if (p.x < lo.x - kRevealReach || p.y < lo.y - kRevealReach || p.x > hi.x + kRevealReach ||
        p.y > hi.y + kRevealReach)
      return 1e300;
    double best = 1e300;
    for (const auto& t : triangles) {
      const double d0 = cross(t[1] - t[0], p - t[0]), d1 = cross(t[2] - t[1], p - t[1]),
                   d2 = cross(t[0] - t[2], p - t[2]);
      const bool neg = d0 < 0 || d1 < 0 || d2<0, pos = d0> 0 || d1 > 0 || d2 > 0;
      if (!(neg && pos)) return 0;
      best = std::min({best, segment_distance(p, t[0], t[1]), segment_distance(p, t[1], t[2]),
                       segment_distance(p, t[2], t[0])});
    }
    return best;
  }
};

glm::dvec2 plan(const Vec3& v) { return {v.x, v.y}; }

}  // namespace

SeenFrom seen_from_transport(const ModelFile& file) {
  if (!file.has_transport()) return {};
  return [&file](const std::vector<std::uint32_t>& receivers) {
    const std::uint64_t n = file.receiver_count(Receivers::Patches);
    std::vector<std::vector<std::uint32_t>> seen(receivers.size());
    std::size_t k = 0;
    while (k < receivers.size()) {
      // Consecutive receivers are read as one range.
      std::size_t e = k + 1;
      while (e < receivers.size() && receivers[e] == receivers[e - 1] + 1) ++e;
      const std::uint64_t first = receivers[k], count = e - k;
      CA_CHECK(first + count <= n);
      std::vector<std::uint64_t> offsets(count + 1);
      file.read_transport_offsets(Receivers::Patches, first, offsets);
      std::vector<TransportEntry> entries(offsets.back() - offsets.front());
      if (!entries.empty()) file.read_transport(Receivers::Patches, offsets.front(), entries);
      for (std::size_t r = 0; r < count; ++r)
        for (std::uint64_t x = offsets[r]; x < offsets[r + 1]; ++x)
          seen[k + r].push_back(entries[x - offsets.front()].target);
      k = e;
    }
    return seen;
  };
}

namespace {

// The patches of a room over a floor region: every patch between floor and ceiling facing into
// the space over the floor, and within kRevealReach of its edge (in the wall's thickness) the
// glazing and the reveals, sills and soffits that see the inside (the wall's outer face sees
// only the outside). `other_floor` marks floor patches of other rooms.
std::vector<std::uint32_t> room_patches(const Model& m, const PlanRegion& region, const Room& room,
                                        const SeenFrom& seen_from,
                                        const std::function<bool(std::uint32_t)>& other_floor) {
  const auto n = static_cast<std::uint32_t>(m.patch_count());
  const double floor_z = room.floor_z, height = room.height;
  std::vector<std::uint32_t> patches, near;
  for (std::uint32_t p = 0; p < n; ++p) {
    const Vec3& c = m.patch_centroid[p];
    if (other_floor(p) && std::abs(c.z - floor_z) < 0.05) continue;
    if (c.z < floor_z - 0.05 || c.z > floor_z + height + 0.05) continue;
    const double d = region.distance(plan(c + kInset * m.patch_normal[p]));
    if (d == 0 && glm::dot(m.patch_normal[p], room.centre - c) > 0) {
      patches.push_back(p);
    } else if (d < kRevealReach) {
      near.push_back(p);
    }
  }
  const std::vector<std::uint32_t> inside = patches;
  const std::vector<std::vector<std::uint32_t>> seen =
      seen_from ? seen_from(near) : std::vector<std::vector<std::uint32_t>>(near.size());
  for (std::size_t k = 0; k < near.size(); ++k) {
    const bool sees_inside = std::any_of(seen[k].begin(), seen[k].end(), [&](std::uint32_t q) {
      return std::binary_search(inside.begin(), inside.end(), q);
    });
    if (sees_inside || m.materials[m.patch_material[near[k]]].kind == MaterialKind::Glazing)
      patches.push_back(near[k]);
  }
  std::sort(patches.begin(), patches.end());
  return patches;
}

// Rooms the scene named (its "rooms", or an IFC file's spaces), kept in the model file's report:
// each footprint is the floor region, its floor and height given.
std::vector<Room> stored_rooms(const Model& m, const std::vector<RoomOutline>& outlines,
                               const SeenFrom& seen_from) {
  std::vector<Room> rooms;
  for (const RoomOutline& outline : outlines) {
    PlanRegion region;
    std::vector<Vec3> corners;
    for (const Vec2& p : outline.footprint) corners.emplace_back(p.x, p.y, 0.0);
    std::vector<std::uint32_t> order(corners.size());
    std::iota(order.begin(), order.end(), 0u);
    std::vector<TriangleIndices> triangles;
    triangulate_polygon(corners, order, &triangles);
    for (const TriangleIndices& t : triangles) {
      region.triangles.push_back({plan(corners[t[0]]), plan(corners[t[1]]), plan(corners[t[2]])});
      for (const auto& v : region.triangles.back())
        region.lo = glm::min(region.lo, v), region.hi = glm::max(region.hi, v);
    }
    Room room;
    room.floor_z = outline.floor_height;
    room.height = outline.height;
    room.floor_area_m2 = std::abs(signed_area(outline.footprint));
    Vec2 centre(0);
    for (const Vec2& p : outline.footprint) centre += p;
    centre /= double(outline.footprint.size());
    if (!contains(outline.footprint, centre))
      centre =
          region.triangles.empty()
              ? centre
              : (region.triangles[0][0] + region.triangles[0][1] + region.triangles[0][2]) / 3.0;
    room.centre = {centre.x, centre.y, room.floor_z + 0.5 * room.height};
    room.patches = room_patches(m, region, room, seen_from, [&](std::uint32_t p) {
      return is_floor_patch(m, p) && region.distance(plan(m.patch_centroid[p])) > 0;
    });
    char area[32];
    std::snprintf(area, sizeof area, "%.1f m²", room.floor_area_m2);
    room.name =
        outline.name + " (" + (outline.storey.empty() ? "" : outline.storey + ", ") + area + ")";
    rooms.push_back(std::move(room));
  }
  return rooms;
}

}  // namespace

std::vector<Room> find_rooms(const Model& m, const SeenFrom& seen_from) {
  const std::vector<RoomOutline> outlines = rooms_from_report(m.report_json);
  if (!outlines.empty()) return stored_rooms(m, outlines, seen_from);
  const auto n = static_cast<std::uint32_t>(m.patch_count());
  // Floors: upward-facing patches joined through shared vertices.
  UnionFind sets(n);
  std::unordered_map<std::uint32_t, std::uint32_t> floor_at_vertex;
  for (std::uint32_t p = 0; p < n; ++p) {
    if (!is_floor_patch(m, p)) continue;
    for (std::uint32_t v : m.patch_vertices[p]) {
      const auto [it, fresh] = floor_at_vertex.emplace(v, p);
      if (!fresh && std::abs(m.patch_centroid[it->second].z - m.patch_centroid[p].z) < 0.02)
        sets.join(p, it->second);
    }
  }
  std::map<std::uint32_t, std::vector<std::uint32_t>> floors;
  for (std::uint32_t p = 0; p < n; ++p)
    if (is_floor_patch(m, p)) floors[sets.find(p)].push_back(p);
  std::vector<std::uint32_t> floor_of(n, ~0u);
  for (const auto& [root, members] : floors)
    for (std::uint32_t p : members) floor_of[p] = root;

  std::vector<Room> rooms;
  for (const auto& [root, members] : floors) {
    PlanRegion region;
    double area = 0, z_sum = 0;
    Vec3 centre(0);
    for (std::uint32_t p : members) {
      const auto& tri = m.patch_vertices[p];
      region.triangles.push_back(
          {plan(m.vertices[tri[0]]), plan(m.vertices[tri[1]]), plan(m.vertices[tri[2]])});
      for (const auto& v : region.triangles.back())
        region.lo = glm::min(region.lo, v), region.hi = glm::max(region.hi, v);
      area += m.patch_area[p];
      z_sum += m.patch_area[p] * m.patch_centroid[p].z;
      centre += m.patch_area[p] * m.patch_centroid[p];
    }
    if (area < kMinFloorArea) continue;
    const double floor_z = z_sum / area;
    centre /= area;

    // The ceiling: the lowest level of downward-facing patches over the floor that covers
    // at least half of it (a soffit or a table's underside does not).
    std::map<long, double> down_area;  // 5 cm levels
    for (std::uint32_t p = 0; p < n; ++p) {
      const Vec3& c = m.patch_centroid[p];
      if (m.patch_normal[p].z < -0.5 && c.z > floor_z + 0.5 && region.distance(plan(c)) == 0)
        down_area[std::lround((c.z - floor_z) / 0.05)] += m.patch_area[p] * -m.patch_normal[p].z;
    }
    double height = 0, covered = 0;
    for (const auto& [level, a] : down_area) {
      covered += a;
      if (covered >= 0.5 * area) {
        height = (double(level) + 0.5) * 0.05;
        break;
      }
    }
    if (height == 0) continue;  // a roof or open ground, not a room

    Room room;
    room.floor_z = floor_z;
    room.height = height;
    room.floor_area_m2 = area;
    room.centre = {centre.x, centre.y, floor_z + 0.5 * height};
    // Another floor at this level (seen through a door) belongs to another room; a sill or
    // a table top above it is part of this one.
    room.patches = room_patches(m, region, room, seen_from, [&](std::uint32_t p) {
      return floor_of[p] != ~0u && floor_of[p] != root;
    });
    rooms.push_back(std::move(room));
  }
  std::sort(rooms.begin(), rooms.end(), [](const Room& a, const Room& b) {
    if (std::abs(a.floor_z - b.floor_z) > 0.1) return a.floor_z < b.floor_z;
    if (std::abs(a.centre.x - b.centre.x) > 1e-6) return a.centre.x < b.centre.x;
    return a.centre.y < b.centre.y;
  });
  for (std::size_t i = 0; i < rooms.size(); ++i) {
    Room& r = rooms[i];
    const std::uint32_t floor_patch = *std::find_if(
        r.patches.begin(), r.patches.end(), [&](std::uint32_t p) { return is_floor_patch(m, p); });
    char text[200];
    std::snprintf(text, sizeof text, "room %zu (floor: %s, %.1f m²)", i + 1,
                  m.materials[m.patch_material[floor_patch]].name.c_str(), r.floor_area_m2);
    r.name = text;
  }
  return rooms;
}

namespace {

struct Plane {
  Vec3 normal;
  double offset = 0;  // normal · x
  double area = 0;
  std::vector<std::uint32_t> patches;
  Vec3 lo{1e300}, hi{-1e300};  // bounds of its corners
  bool glazing = true;         // every patch is glazing (seen from both sides)
  // The fold into the layout: x → rotation · x + shift.
  glm::dmat3 rotation{1.0};
  Vec3 shift{0};
  int depth = -1;  // -1: not in the tree yet
};

// Rotation about unit axis a by angle t (Rodrigues).
glm::dmat3 rotation_about(const Vec3& a, double t) {
  const double c = std::cos(t), s = std::sin(t);
  const glm::dmat3 k(0, a.z, -a.y, -a.z, 0, a.x, a.y, -a.x, 0);  // columns: cross-product matrix
  return glm::dmat3(1.0) + s * k + (1 - c) * (k * k);
}

bool boxes_overlap_across(const Plane& a, const Plane& b) {
  // Bounds compared in the two directions across the common normal.
  const Vec3 n = a.normal;
  const Vec3 u = glm::normalize(std::abs(n.z) < 0.9 ? glm::cross(n, Vec3(0, 0, 1))
                                                    : glm::cross(n, Vec3(1, 0, 0)));
  const Vec3 v = glm::cross(n, u);
  auto range = [](const Plane& p, const Vec3& dir) {
    double lo = 1e300, hi = -1e300;
    for (int i = 0; i < 8; ++i) {
      const Vec3 c((i & 1) ? p.hi.x : p.lo.x, (i & 2) ? p.hi.y : p.lo.y, (i & 4) ? p.hi.z : p.lo.z);
      lo = std::min(lo, glm::dot(c, dir));
      hi = std::max(hi, glm::dot(c, dir));
    }
    return std::pair{lo, hi};
  };
  for (const Vec3& dir : {u, v}) {
    const auto [alo, ahi] = range(a, dir);
    const auto [blo, bhi] = range(b, dir);
    if (ahi < blo + 0.01 || bhi < alo + 0.01) return false;
  }
  return true;
}

}  // namespace

UnfoldedRoom unfold_room(const Model& m, const Room& room) {
  const double kSameNormal = std::cos(2 * kDegree), kFoldable = std::cos(10 * kDegree);
  // Planes of coplanar patches, in patch order (deterministic).
  std::vector<Plane> planes;
  std::vector<std::size_t> plane_of(m.patch_count(), ~std::size_t{0});
  for (std::uint32_t p : room.patches) {
    const Vec3 n = m.patch_normal[p];
    const double d = glm::dot(n, m.patch_centroid[p]);
    std::size_t k = 0;
    while (k < planes.size() &&
           !(glm::dot(planes[k].normal, n) > kSameNormal && std::abs(planes[k].offset - d) < 0.01))
      ++k;
    if (k == planes.size()) {
      planes.emplace_back();
      planes.back().normal = n;
      planes.back().offset = d;
    }
    Plane& plane = planes[k];
    plane.patches.push_back(p);
    plane.area += m.patch_area[p];
    plane.glazing = plane.glazing && m.materials[m.patch_material[p]].kind == MaterialKind::Glazing;
    for (std::uint32_t v : m.patch_vertices[p])
      plane.lo = glm::min(plane.lo, m.vertices[v]), plane.hi = glm::max(plane.hi, m.vertices[v]);
    plane_of[p] = k;
  }
  // Adjacency through shared corners (by index, and by position for unwelded meshes).
  std::map<std::array<long long, 3>, std::vector<std::size_t>> at_corner;
  for (std::uint32_t p : room.patches)
    for (std::uint32_t v : m.patch_vertices[p]) {
      const Vec3& x = m.vertices[v];
      auto& list =
          at_corner[{std::llround(x.x * 1e3), std::llround(x.y * 1e3), std::llround(x.z * 1e3)}];
      if (std::find(list.begin(), list.end(), plane_of[p]) == list.end())
        list.push_back(plane_of[p]);
    }
  std::vector<std::vector<std::size_t>> adjacent(planes.size());
  for (const auto& [key, list] : at_corner)
    for (std::size_t a : list)
      for (std::size_t b : list)
        if (a != b && std::find(adjacent[a].begin(), adjacent[a].end(), b) == adjacent[a].end())
          adjacent[a].push_back(b);

  // The root: the largest upward plane at the floor.
  std::size_t root = planes.size();
  for (std::size_t k = 0; k < planes.size(); ++k)
    if (planes[k].normal.z > kFloorNormalZ &&
        std::abs(planes[k].offset / planes[k].normal.z - room.floor_z) < 0.05 &&
        (root == planes.size() || planes[k].area > planes[root].area))
      root = k;
  CA_CHECK(root < planes.size());
  planes[root].depth = 0;

  // Grow the tree level by level; within a level, larger planes first.
  auto attach = [&](std::size_t c) {
    Plane& child = planes[c];
    // Parallel, same facing, overlapping across: moved onto it along the normal.
    std::size_t best = planes.size();
    for (std::size_t q = 0; q < planes.size(); ++q) {
      const Plane& t = planes[q];
      // Glazing may face either way (outwards, like a window's outer pane).
      const double facing = glm::dot(t.normal, child.normal);
      if (q == c || t.depth < 0 ||
          !(facing > kSameNormal || (child.glazing && facing < -kSameNormal)))
        continue;
      if (std::abs(glm::dot(t.normal, child.normal) * child.offset - t.offset) > 1.0 ||
          !boxes_overlap_across(t, child))
        continue;
      if (best == planes.size() || t.depth < planes[best].depth) best = q;
    }
    if (best < planes.size()) {
      const Plane& t = planes[best];
      // Along t's normal onto t's plane: x + (d_t − n_t·x) n_t, with n_t·x = ±d_c.
      const double along = t.offset - glm::dot(t.normal, child.normal) * child.offset;
      child.rotation = t.rotation;
      child.shift = t.rotation * (along * t.normal) + t.shift;
      child.depth = t.depth + 1;
      return true;
    }
    // Adjacent and at an angle: folded about the common line.
    for (std::size_t q : adjacent[c]) {
      const Plane& t = planes[q];
      if (t.depth < 0 || std::abs(glm::dot(t.normal, child.normal)) > kFoldable) continue;
      if (best == planes.size() || t.depth < planes[best].depth ||
          (t.depth == planes[best].depth && t.area > planes[best].area))
        best = q;
    }
    if (best == planes.size()) return false;
    const Plane& t = planes[best];
    const Vec3 axis = glm::normalize(glm::cross(child.normal, t.normal));
    const double angle = std::acos(std::clamp(glm::dot(child.normal, t.normal), -1.0, 1.0));
    // A point on both planes: α·n_c + β·n_t.
    const double g = glm::dot(child.normal, t.normal), det = 1 - g * g;
    const Vec3 on_line = ((child.offset - g * t.offset) / det) * child.normal +
                         ((t.offset - g * child.offset) / det) * t.normal;
    const glm::dmat3 fold = rotation_about(axis, angle);
    child.rotation = t.rotation * fold;
    child.shift = t.rotation * (on_line - fold * on_line) + t.shift;
    child.depth = t.depth + 2;
    return true;
  };
  std::vector<std::size_t> frontier{root};
  while (!frontier.empty()) {
    std::vector<std::size_t> next;
    for (std::size_t f : frontier)
      for (std::size_t a : adjacent[f])
        if (planes[a].depth < 0 && std::find(next.begin(), next.end(), a) == next.end())
          next.push_back(a);
    std::sort(next.begin(), next.end(), [&](std::size_t a, std::size_t b) {
      return planes[a].area != planes[b].area ? planes[a].area > planes[b].area : a < b;
    });
    frontier.clear();
    for (std::size_t c : next)
      if (attach(c)) frontier.push_back(c);
  }
  // Planes touching nothing of the tree: parallel attachment only.
  for (std::size_t c = 0; c < planes.size(); ++c)
    if (planes[c].depth < 0) attach(c);

  UnfoldedRoom out;
  out.corners.assign(m.patch_count(), {room.centre, room.centre, room.centre});
  out.shown.assign(m.patch_count(), false);
  out.planes = planes.size();
  out.lo = Vec3(1e300);
  out.hi = Vec3(-1e300);
  for (const Plane& plane : planes) {
    if (plane.depth < 0) {
      ++out.planes_dropped;
      continue;
    }
    const double lift = 0.002 * plane.depth;
    for (std::uint32_t p : plane.patches) {
      for (int k = 0; k < 3; ++k) {
        Vec3 x = plane.rotation * m.vertices[m.patch_vertices[p][k]] + plane.shift;
        x.z = room.floor_z + lift;  // the rotation already puts it there, up to rounding
        out.corners[p][k] = x;
        out.lo = glm::min(out.lo, x);
        out.hi = glm::max(out.hi, x);
      }
      out.shown[p] = true;
    }
  }
  return out;
}

}  // namespace ca
