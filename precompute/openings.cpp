#include "precompute/openings.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <utility>

#include "common/base/error.h"

namespace ca {

namespace {

// The size of an opening's bounding spheres (m): a window is some hundreds of them. Smaller
// spheres hug the opening closer (fewer traced nodes around it) and cost more cone tests;
// 0.1 m was the fastest of 0.05, 0.1 and 0.25 m on the window room (docs/method.md).
constexpr double kSphereCell = 0.1;

using Edge = std::pair<std::uint32_t, std::uint32_t>;  // vertex ids, smaller first

// Every mesh edge with how many patches use it.
std::map<Edge, int> edge_uses(const PatchMesh& mesh,
                              const std::function<bool(PatchId)>& in_envelope) {
  std::map<Edge, int> uses;
  for (std::uint32_t i = 0; i < mesh.size(); ++i) {
    if (!in_envelope(PatchId(i))) continue;
    const Patch& p = mesh.patches[i];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = p.vertices[k].value, b = p.vertices[(k + 1) % 3].value;
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  return uses;
}

// The bounding sphere of points: the centre of their box, the largest distance to it.
Opening bounding_sphere(const std::vector<Vec3>& points, bool glazing) {
  CA_CHECK(!points.empty());
  Vec3 lo = points[0], hi = points[0];
  for (const Vec3& p : points) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  Opening o;
  o.centre = (lo + hi) * 0.5;
  for (const Vec3& p : points) o.radius = std::max(o.radius, glm::length(p - o.centre));
  o.glazing = glazing;
  return o;
}

using Triangle = std::array<Vec3, 3>;

// An opening's triangles as spheres of at most about `cell`: triangles are split until no edge
// is longer, then grouped by the grid cell of their centroid; each group's bounding sphere.
void add_spheres(std::vector<Triangle> triangles, double cell, bool glazing, Openings* out) {
  std::vector<Triangle> small;
  while (!triangles.empty()) {
    const Triangle t = triangles.back();
    triangles.pop_back();
    const double longest =
        std::max({glm::length(t[1] - t[0]), glm::length(t[2] - t[1]), glm::length(t[0] - t[2])});
    if (longest <= cell) {
      small.push_back(t);
      continue;
    }
    const Vec3 ab = (t[0] + t[1]) * 0.5, bc = (t[1] + t[2]) * 0.5, ca = (t[2] + t[0]) * 0.5;
    triangles.push_back({t[0], ab, ca});
    triangles.push_back({ab, t[1], bc});
    triangles.push_back({ca, bc, t[2]});
    triangles.push_back({ab, bc, ca});
  }
  std::map<std::array<long long, 3>, std::vector<Vec3>> cells;  // ordered: deterministic
  for (const Triangle& t : small) {
    const Vec3 c = (t[0] + t[1] + t[2]) / 3.0;
    const std::array<long long, 3> key{static_cast<long long>(std::floor(c.x / cell)),
                                       static_cast<long long>(std::floor(c.y / cell)),
                                       static_cast<long long>(std::floor(c.z / cell))};
    auto& pts = cells[key];
    pts.insert(pts.end(), t.begin(), t.end());
  }
  for (const auto& [key, pts] : cells) out->openings.push_back(bounding_sphere(pts, glazing));
}

// Union–find over patches.
struct Groups {
  std::vector<std::uint32_t> parent;
  explicit Groups(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t root(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(std::uint32_t a, std::uint32_t b) { parent[root(a)] = root(b); }
};

// Glazing patches that share a vertex form one opening.
void glazing_openings(const PatchMesh& mesh, const std::function<bool(PatchId)>& is_glazing,
                      Openings* out) {
  Groups groups(mesh.size());
  for (std::size_t v = 0; v + 1 < mesh.vertex_patch_offsets.size(); ++v) {
    std::uint32_t first = ~0u;
    for (std::uint32_t k = mesh.vertex_patch_offsets[v]; k < mesh.vertex_patch_offsets[v + 1];
         ++k) {
      const PatchId p = mesh.vertex_patches[k];
      if (!is_glazing(p)) continue;
      if (first == ~0u)
        first = p.value;
      else
        groups.join(first, p.value);
    }
  }
  std::map<std::uint32_t, std::vector<Triangle>> panes;  // by root: ordered, deterministic
  for (std::uint32_t i = 0; i < mesh.size(); ++i) {
    if (!is_glazing(PatchId(i))) continue;
    const auto& v = mesh.patches[i].vertices;
    panes[groups.root(i)].push_back(
        {mesh.vertices[v[0].value], mesh.vertices[v[1].value], mesh.vertices[v[2].value]});
  }
  for (auto& [root, triangles] : panes) add_spheres(std::move(triangles), kSphereCell, true, out);
  out->panes = panes.size();
}

// The boundary edges as closed loops (every vertex of the mod-2 boundary has an even degree),
// each capped by a fan.
void hole_openings(const PatchMesh& mesh, const std::function<bool(PatchId)>& in_envelope,
                   Openings* out) {
  std::map<std::uint32_t, std::vector<std::uint32_t>> next;  // vertex → boundary neighbours
  for (const auto& [edge, count] : edge_uses(mesh, in_envelope)) {
    if (count % 2 == 0) continue;
    ++out->boundary_edges;
    next[edge.first].push_back(edge.second);
    next[edge.second].push_back(edge.first);
  }
  for (auto& [v, list] : next) {
    CA_CHECK(list.size() % 2 == 0);  // a mod-2 boundary has no ends
    std::sort(list.begin(), list.end());
  }
  auto take = [&](std::uint32_t a, std::uint32_t b) {
    auto& la = next[a];
    la.erase(std::find(la.begin(), la.end(), b));
    auto& lb = next[b];
    lb.erase(std::find(lb.begin(), lb.end(), a));
  };
  for (auto& [start, list] : next) {
    while (!list.empty()) {
      std::vector<std::uint32_t> loop{start};
      std::uint32_t at = start;
      do {
        const std::uint32_t to = next[at].front();
        take(at, to);
        at = to;
        if (at != start) loop.push_back(at);
      } while (at != start);
      std::vector<Vec3> pts;
      for (const std::uint32_t v : loop) pts.push_back(mesh.vertices[v]);
      for (std::size_t k = 1; k + 1 < pts.size(); ++k)
        out->caps.push_back({pts[0], pts[k], pts[k + 1]});
      out->openings.push_back(bounding_sphere(pts, false));
      ++out->holes;
    }
  }
}

}  // namespace

Openings find_openings(const PatchMesh& mesh, const std::function<bool(PatchId)>& is_glazing,
                       const std::function<bool(PatchId)>& in_envelope) {
  Openings out;
  glazing_openings(
      mesh, [&](PatchId p) { return is_glazing(p) && in_envelope(p); }, &out);
  hole_openings(mesh, in_envelope, &out);
  return out;
}

}  // namespace ca
