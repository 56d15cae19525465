#include "common/scene/patches.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <vector>

#include "common/base/error.h"
#include "common/scene/region_mesher.h"

// How the model is cut:
// 1. Vertices at identical positions are merged, so separately indexed copies conform.
// 2. Edge-adjacent triangles that are coplanar, of one material and consistently wound form a
//    region (a rectangle's two triangles, a wall cut around a window): regions are meshed as
//    a whole, so a long thin rectangle is not forced into the slivers its diagonal would give.
// 3. Region boundaries are split once, as straight chains of edges, into segments no longer
//    than the smallest size of the triangles that share them and no longer than the region's
//    width there (graded up from a finer neighbour's size at their ends); every side uses the
//    same split points, so there are no cracks and no T-junctions.
// 4. Each region is meshed in its plane (common/scene/region_mesher.h); inner points are lifted
// back
//    onto the triangle of the model they fall in.

namespace ca {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
// Normals closer than this (sine of the angle) count as parallel when merging regions.
constexpr double kCoplanarSine = 1e-6;

struct InputTriangle {
  std::array<std::uint32_t, 3> v{};  // merged vertex ids
  Vec3 normal;
  double area = 0;
  MaterialId material;
  FaceId face;
  int obj_line = 0;
};

struct EdgeUse {
  std::uint32_t tri = 0;
  int local = 0;  // edge local -> local+1 of the triangle
};

struct Edge {
  std::uint32_t a = 0, b = 0;  // merged vertex ids, a < b
  std::vector<EdgeUse> uses;
  bool interior = false;        // inside one region: not split, not a boundary
  std::uint32_t chain = kNone;  // the straight run of boundary edges it belongs to
  bool along = true;            // a -> b runs in the chain's direction
};

// A straight run of boundary edges whose inner vertices nothing else needs (the grid lines of
// a wall exported as many quads, the corner of a box whose other side has a window): split
// as one edge, so that its spacing is even.
struct Chain {
  std::uint32_t start = 0, end = 0;  // merged vertex ids
  double size = std::numeric_limits<double>::infinity();
  std::uint32_t first_point = kNone;  // output id of the first split point from `start`
  std::uint32_t segments = 1;
};

struct Region {
  std::vector<std::uint32_t> tris;
  std::vector<std::uint32_t> boundary_edges;  // edge ids, ascending
  std::vector<std::uint32_t> chains;          // chain ids, ascending
  MaterialId material;
  double size = 0;
  Vec3 origin, normal, e1, e2;
};

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::uint32_t> parent_;
};

// Merged ids in order of first appearance; remap[i] is input vertex i's merged id.
void merge_vertices(const std::vector<Vec3>& positions, std::vector<Vec3>* merged,
                    std::vector<std::uint32_t>* remap) {
  std::vector<std::uint32_t> order(positions.size());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](std::uint32_t i) {
    return std::make_tuple(positions[i].x, positions[i].y, positions[i].z);
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t l, std::uint32_t r) { return key(l) < key(r); });
  std::vector<std::uint32_t> canonical(positions.size());
  for (std::size_t k = 0; k < order.size(); ++k) {
    const bool same = k > 0 && key(order[k]) == key(order[k - 1]);
    canonical[order[k]] = same ? canonical[order[k - 1]] : order[k];
  }
  remap->assign(positions.size(), kNone);
  merged->clear();
  for (std::uint32_t i = 0; i < positions.size(); ++i) {
    if (canonical[i] == i) {
      (*remap)[i] = static_cast<std::uint32_t>(merged->size());
      merged->push_back(positions[i]);
    } else {
      (*remap)[i] = (*remap)[canonical[i]];
    }
  }
}

std::vector<InputTriangle> input_triangles(const Scene& scene, const std::vector<Vec3>& pos,
                                           const std::vector<std::uint32_t>& remap) {
  std::vector<InputTriangle> out;
  out.reserve(scene.mesh.triangles.size());
  for (const Mesh::Triangle& t : scene.mesh.triangles) {
    InputTriangle it;
    for (int k = 0; k < 3; ++k) {
      CA_CHECK_LT(t.v[k], remap.size());
      it.v[k] = remap[t.v[k]];
    }
    const Vec3 n = glm::cross(pos[it.v[1]] - pos[it.v[0]], pos[it.v[2]] - pos[it.v[0]]);
    const double len = glm::length(n);
    if (!(len > 0) || !std::isfinite(len)) continue;  // degenerate: no surface to cut
    it.normal = n / len;
    it.area = 0.5 * len;
    it.material = t.material;
    it.face = t.face;
    it.obj_line = t.obj_line;
    CA_CHECK_LT(t.material.value, scene.materials.size());
    out.push_back(it);
  }
  return out;
}

std::vector<Edge> build_edges(const std::vector<InputTriangle>& tris) {
  struct Entry {
    std::uint32_t a, b, tri;
    int local;
  };
  std::vector<Entry> entries;
  entries.reserve(3 * tris.size());
  for (std::uint32_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = tris[t].v[k], w = tris[t].v[(k + 1) % 3];
      entries.push_back({std::min(u, w), std::max(u, w), t, k});
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& l, const Entry& r) {
    return std::tie(l.a, l.b, l.tri, l.local) < std::tie(r.a, r.b, r.tri, r.local);
  });
  std::vector<Edge> edges;
  for (std::size_t k = 0; k < entries.size(); ++k) {
    if (k == 0 || entries[k].a != entries[k - 1].a || entries[k].b != entries[k - 1].b) {
      edges.emplace_back();
      edges.back().a = entries[k].a;
      edges.back().b = entries[k].b;
    }
    edges.back().uses.push_back({entries[k].tri, entries[k].local});
  }
  return edges;
}

bool forward(const InputTriangle& t, int local, const Edge& e) { return t.v[local] == e.a; }

// Two triangles that meet along an edge continue one flat surface.
bool same_surface(const std::vector<InputTriangle>& tris, const Edge& e) {
  if (e.uses.size() != 2) return false;
  const InputTriangle& t0 = tris[e.uses[0].tri];
  const InputTriangle& t1 = tris[e.uses[1].tri];
  return t0.material == t1.material &&
         forward(t0, e.uses[0].local, e) != forward(t1, e.uses[1].local, e) &&
         glm::dot(t0.normal, t1.normal) > 0 &&
         glm::length(glm::cross(t0.normal, t1.normal)) < kCoplanarSine;
}

std::vector<Region> build_regions(const Scene& scene, const std::vector<InputTriangle>& tris,
                                  std::vector<Edge>& edges, std::vector<std::uint32_t>* region_of) {
  UnionFind uf(tris.size());
  for (Edge& e : edges) {
    e.interior = same_surface(tris, e);
    if (e.interior) uf.unite(e.uses[0].tri, e.uses[1].tri);
  }
  std::vector<Region> regions;
  std::vector<std::uint32_t> index_of_root(tris.size(), kNone);
  region_of->assign(tris.size(), kNone);
  for (std::uint32_t t = 0; t < tris.size(); ++t) {
    const std::uint32_t root = uf.find(t);
    if (index_of_root[root] == kNone) {
      index_of_root[root] = static_cast<std::uint32_t>(regions.size());
      regions.emplace_back();
      regions.back().material = tris[t].material;
      regions.back().size = scene.patch_size(tris[t].material);
      if (!(regions.back().size > 0) || !std::isfinite(regions.back().size))
        throw InputError(scene.materials[tris[t].material.value].defined_at,
                         "material \"" + scene.materials[tris[t].material.value].name +
                             "\": patch size must be positive");
    }
    (*region_of)[t] = index_of_root[root];
    regions[index_of_root[root]].tris.push_back(t);
  }
  for (std::uint32_t e = 0; e < edges.size(); ++e) {
    if (edges[e].interior) continue;
    std::uint32_t last = kNone;
    for (const EdgeUse& u : edges[e].uses) {
      const std::uint32_t r = (*region_of)[u.tri];
      if (r != last) regions[r].boundary_edges.push_back(e);
      last = r;
    }
  }
  for (Region& r : regions) {
    std::sort(r.boundary_edges.begin(), r.boundary_edges.end());
    r.boundary_edges.erase(std::unique(r.boundary_edges.begin(), r.boundary_edges.end()),
                           r.boundary_edges.end());
  }
  return regions;
}

// The region's plane: area-weighted normal, first axis along its longest boundary chain (so
// rectangles line up with the lattice), origin at one of its vertices (small coordinates
// even far from the world origin).
void set_frame(Region& r, const std::vector<InputTriangle>& tris, const std::vector<Chain>& chains,
               const std::vector<Vec3>& pos) {
  Vec3 n(0);
  for (std::uint32_t t : r.tris) n += tris[t].area * tris[t].normal;
  r.normal = glm::normalize(n);
  r.origin = pos[tris[r.tris[0]].v[0]];
  double longest = -1;
  Vec3 dir(0);
  for (std::uint32_t c : r.chains) {
    const Vec3 d = pos[chains[c].end] - pos[chains[c].start];
    const Vec3 in_plane = d - glm::dot(d, r.normal) * r.normal;
    const double len = glm::length(in_plane);
    if (len > longest * (1 + 1e-9)) {
      longest = len;
      dir = in_plane / len;
    }
  }
  CA_CHECK_GT(longest, 0.0);
  r.e1 = dir;
  r.e2 = glm::cross(r.normal, r.e1);
}

Vec2 to_plane(const Region& r, const Vec3& p) {
  const Vec3 d = p - r.origin;
  return {glm::dot(d, r.e1), glm::dot(d, r.e2)};
}

double segment_distance(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  auto point_segment = [](const Vec2& p, const Vec2& s0, const Vec2& s1) {
    const Vec2 s = s1 - s0;
    const double t = std::clamp(glm::dot(p - s0, s) / glm::dot(s, s), 0.0, 1.0);
    return glm::length(p - (s0 + t * s));
  };
  auto side = [](const Vec2& p, const Vec2& q, const Vec2& x) {
    const Vec2 u = q - p, v = x - p;
    return u.x * v.y - u.y * v.x;
  };
  const bool crossing = side(a, b, c) * side(a, b, d) < 0 && side(c, d, a) * side(c, d, b) < 0;
  if (crossing) return 0;
  return std::min({point_segment(a, c, d), point_segment(b, c, d), point_segment(c, a, b),
                   point_segment(d, a, b)});
}

// The region is filled with a triangular lattice of rows along e1. Boundary edges along a
// lattice direction (0°, 60°, 120°) meet it at the full size; edges across the rows (90°,
// ±30°) at the row spacing, √3/2 of it, so that the lattice meets them without leftover
// slivers to refine (a 4 x 3 m wall at 0.25 m: 460 patches instead of 590).
double lattice_fit(const Region& r, const Vec3& edge) {
  const double x = glm::dot(edge, r.e1), y = glm::dot(edge, r.e2);
  const double len = std::hypot(x, y);
  if (!(len > 0)) return 1;
  const double sine = y / len;
  const double sin3 = std::abs(3 * sine - 4 * sine * sine * sine);
  return 1 - (1 - std::sqrt(3.0) / 2) * sin3;
}

// Boundary chains closer to another part of their region's boundary than the patch size get
// split at that distance, so narrow strips come out as well-shaped triangles, not slivers.
void limit_by_width(const Region& r, const std::vector<Vec3>& pos, std::vector<Chain>& chains) {
  const double floor = r.size / 32;
  const std::size_t n = r.chains.size();
  std::vector<Vec2> a(n), b(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = to_plane(r, pos[chains[r.chains[i]].start]);
    b[i] = to_plane(r, pos[chains[r.chains[i]].end]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Chain& ci = chains[r.chains[i]];
    double width = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      const Chain& cj = chains[r.chains[j]];
      if (ci.start == cj.start || ci.start == cj.end || ci.end == cj.start || ci.end == cj.end)
        continue;
      width = std::min(width, segment_distance(a[i], b[i], a[j], b[j]));
    }
    Chain& target = chains[r.chains[i]];
    target.size = std::min(target.size, std::max(width, floor));
  }
}

// Split points of an edge of length `len` (fractions from its first end), no segment longer
// than `size`: even where its ends' sizes are close to it, else graded from each end's size
// up to `size` by kGrading metres per metre, so that a 0.05 m edge meeting a 0.4 m one at a
// corner does not leave a 7° triangle between them.
constexpr double kGrading = 0.5;
constexpr double kGradeBelow = 0.75;  // end sizes above this fraction of `size` count as even

std::vector<double> split_fractions(double len, double size, double size_a, double size_b) {
  std::vector<double> cuts;
  const double sa = size_a < kGradeBelow * size ? size_a : size;
  const double sb = size_b < kGradeBelow * size ? size_b : size;
  if (sa == size && sb == size) {
    const auto n = std::max(1u, static_cast<std::uint32_t>(std::ceil(len / size - 1e-9)));
    for (std::uint32_t k = 1; k < n; ++k) cuts.push_back(static_cast<double>(k) / n);
    return cuts;
  }
  // Cumulative ∫ dt / s(t) on a fine table, s(t) = min(size, sa + g t, sb + g (len - t)).
  constexpr int kSteps = 1024;
  std::vector<double> cumulative(kSteps + 1, 0.0);
  auto local = [&](double t) {
    return std::min({size, sa + kGrading * t, sb + kGrading * (len - t)});
  };
  const double dt = len / kSteps;
  for (int i = 0; i < kSteps; ++i) {
    // Simpson on each step: exact enough for 1/(linear), exact for constants.
    const double t = i * dt;
    cumulative[i + 1] =
        cumulative[i] + dt / 6 * (1 / local(t) + 4 / local(t + 0.5 * dt) + 1 / local(t + dt));
  }
  for (auto n = static_cast<std::uint32_t>(std::ceil(cumulative.back() - 1e-9));; ++n) {
    cuts.clear();
    n = std::max(n, 1u);
    int i = 0;
    for (std::uint32_t k = 1; k < n; ++k) {
      const double target = cumulative.back() * k / n;
      while (cumulative[i + 1] < target) ++i;
      const double w = (target - cumulative[i]) / (cumulative[i + 1] - cumulative[i]);
      cuts.push_back((i + w) / kSteps);
    }
    double longest = 0, last = 0;
    for (double f : cuts) {
      longest = std::max(longest, f - last);
      last = f;
    }
    longest = std::max(longest, 1 - last);
    if (longest * len <= size) return cuts;
  }
}

// Finds the model triangle of a region that holds a point of its plane.
class RegionLocator {
 public:
  RegionLocator(const Region& r, const std::vector<InputTriangle>& tris,
                const std::vector<Vec3>& pos)
      : tris_(r.tris) {
    corners_.reserve(tris_.size());
    for (std::uint32_t t : tris_) {
      corners_.push_back({to_plane(r, pos[tris[t].v[0]]), to_plane(r, pos[tris[t].v[1]]),
                          to_plane(r, pos[tris[t].v[2]])});
    }
    lo_ = hi_ = corners_[0][0];
    for (const auto& c : corners_)
      for (const Vec2& p : c) {
        lo_ = glm::min(lo_, p);
        hi_ = glm::max(hi_, p);
      }
    cells_ = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(tris_.size()))));
    const Vec2 ext = glm::max(hi_ - lo_, Vec2(1e-300));
    cell_ = ext / static_cast<double>(cells_);
    buckets_.resize(static_cast<std::size_t>(cells_) * cells_);
    for (std::uint32_t k = 0; k < corners_.size(); ++k) {
      const auto& c = corners_[k];
      const auto [x0, y0] = cell(glm::min(c[0], glm::min(c[1], c[2])));
      const auto [x1, y1] = cell(glm::max(c[0], glm::max(c[1], c[2])));
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x)
          buckets_[static_cast<std::size_t>(y) * cells_ + x].push_back(k);
    }
  }

  // The triangle (index into the model's triangles) and barycentric weights; the triangle the
  // point is most inside when rounding puts it in none.
  std::pair<std::uint32_t, Vec3> locate(const Vec2& p) const {
    const auto [x, y] = cell(p);
    double best = -std::numeric_limits<double>::infinity();
    std::pair<std::uint32_t, Vec3> found{kNone, Vec3(0)};
    auto consider = [&](std::uint32_t k) {
      const auto& c = corners_[k];
      const Vec2 u = c[1] - c[0], v = c[2] - c[0], w = p - c[0];
      const double det = u.x * v.y - u.y * v.x;
      const double l1 = (w.x * v.y - w.y * v.x) / det, l2 = (u.x * w.y - u.y * w.x) / det;
      const Vec3 l(1 - l1 - l2, l1, l2);
      const double inside = std::min({l.x, l.y, l.z});
      if (inside > best) {
        best = inside;
        found = {tris_[k], l};
      }
    };
    for (std::uint32_t k : buckets_[static_cast<std::size_t>(y) * cells_ + x]) consider(k);
    if (best < -1e-9)
      for (std::uint32_t k = 0; k < corners_.size(); ++k) consider(k);
    return found;
  }

 private:
  std::pair<int, int> cell(const Vec2& p) const {
    const int x = std::clamp(static_cast<int>((p.x - lo_.x) / cell_.x), 0, cells_ - 1);
    const int y = std::clamp(static_cast<int>((p.y - lo_.y) / cell_.y), 0, cells_ - 1);
    return {x, y};
  }

  const std::vector<std::uint32_t>& tris_;
  std::vector<std::array<Vec2, 3>> corners_;
  Vec2 lo_, hi_, cell_;
  int cells_ = 1;
  std::vector<std::vector<std::uint32_t>> buckets_;
};

class PatchBuilder {
 public:
  explicit PatchBuilder(const Scene& scene) : geometry_file_(scene.geometry_file.string()) {
    for (const Material& m : scene.materials) material_names_.push_back(m.name);
    merge_vertices(scene.mesh.positions, &pos_, &remap_);
    tris_ = input_triangles(scene, pos_, remap_);
    edges_ = build_edges(tris_);
    regions_ = build_regions(scene, tris_, edges_, &region_of_);
  }

  PatchMesh run() {
    build_chains();
    for (Region& r : regions_) set_frame(r, tris_, chains_, pos_);
    split_chains();
    local_of_.assign(out_.vertices.size(), kNone);
    for (const Region& r : regions_) mesh_region(r);
    build_vertex_patches();
    return std::move(out_);
  }

 private:
  std::uint32_t other_end(std::uint32_t e, std::uint32_t v) const {
    return edges_[e].a == v ? edges_[e].b : edges_[e].a;
  }

  std::vector<std::uint32_t> regions_using(std::uint32_t e) const {
    std::vector<std::uint32_t> r;
    for (const EdgeUse& u : edges_[e].uses) r.push_back(region_of_[u.tri]);
    std::sort(r.begin(), r.end());
    return r;
  }

  // A vertex that only continues one straight boundary line, the same regions on both sides.
  bool pass_through(std::uint32_t v, const std::vector<std::uint32_t>& at) const {
    if (at.size() != 2) return false;
    const Vec3 u = pos_[other_end(at[0], v)] - pos_[v], w = pos_[other_end(at[1], v)] - pos_[v];
    const bool straight = glm::dot(u, w) < 0 &&
                          glm::length(glm::cross(u, w)) <= 1e-12 * glm::length(u) * glm::length(w);
    return straight && regions_using(at[0]) == regions_using(at[1]);
  }

  void build_chains() {
    std::vector<std::vector<std::uint32_t>> at(pos_.size());
    for (std::uint32_t e = 0; e < edges_.size(); ++e) {
      if (edges_[e].interior) continue;
      at[edges_[e].a].push_back(e);
      at[edges_[e].b].push_back(e);
    }
    std::vector<bool> inner(pos_.size());
    for (std::uint32_t v = 0; v < pos_.size(); ++v) inner[v] = pass_through(v, at[v]);
    auto next_edge = [&](std::uint32_t v, std::uint32_t e) {
      return at[v][0] == e ? at[v][1] : at[v][0];
    };
    for (std::uint32_t e0 = 0; e0 < edges_.size(); ++e0) {
      if (edges_[e0].interior || edges_[e0].chain != kNone) continue;
      // Back to the chain's start, then forward along it.
      std::uint32_t e = e0, v = edges_[e0].a;
      for (std::size_t guard = 0; inner[v]; ++guard) {
        CA_CHECK_LT(guard, edges_.size());
        e = next_edge(v, e);
        v = other_end(e, v);
      }
      Chain c;
      c.start = v;
      const auto id = static_cast<std::uint32_t>(chains_.size());
      for (std::size_t guard = 0;; ++guard) {
        CA_CHECK_LT(guard, edges_.size());
        edges_[e].chain = id;
        edges_[e].along = edges_[e].a == v;
        v = other_end(e, v);
        if (!inner[v]) break;
        e = next_edge(v, e);
      }
      c.end = v;
      for (const EdgeUse& u : edges_[e0].uses)
        c.size = std::min(c.size, regions_[region_of_[u.tri]].size);
      chains_.push_back(c);
    }
    for (Region& r : regions_) {
      for (std::uint32_t e : r.boundary_edges) r.chains.push_back(edges_[e].chain);
      std::sort(r.chains.begin(), r.chains.end());
      r.chains.erase(std::unique(r.chains.begin(), r.chains.end()), r.chains.end());
    }
  }

  void split_chains() {
    for (const Region& r : regions_) {
      for (std::uint32_t c : r.chains) {
        Chain& chain = chains_[c];
        chain.size =
            std::min(chain.size, r.size * lattice_fit(r, pos_[chain.end] - pos_[chain.start]));
      }
      limit_by_width(r, pos_, chains_);
    }
    // Output vertices: the chains' ends (model vertices), then the split points.
    out_id_.assign(pos_.size(), kNone);
    for (const Chain& c : chains_) out_id_[c.start] = out_id_[c.end] = 0;
    for (std::uint32_t v = 0; v < pos_.size(); ++v) {
      if (out_id_[v] == kNone) continue;
      out_id_[v] = static_cast<std::uint32_t>(out_.vertices.size());
      out_.vertices.push_back(pos_[v]);
    }
    // Where a fine chain meets a coarse one at a vertex, the coarse one starts at the fine size
    // and grows along it: else the corner triangle between them is a sliver.
    std::vector<double> vertex_size(pos_.size(), std::numeric_limits<double>::infinity());
    for (const Chain& c : chains_) {
      vertex_size[c.start] = std::min(vertex_size[c.start], c.size);
      vertex_size[c.end] = std::min(vertex_size[c.end], c.size);
    }
    for (Chain& c : chains_) {
      const Vec3 a = pos_[c.start], b = pos_[c.end];
      const std::vector<double> cuts =
          split_fractions(glm::length(b - a), c.size, vertex_size[c.start], vertex_size[c.end]);
      c.segments = static_cast<std::uint32_t>(cuts.size() + 1);
      c.first_point = static_cast<std::uint32_t>(out_.vertices.size());
      for (double f : cuts) out_.vertices.push_back(a + (b - a) * f);
    }
  }

  // Output ids along a chain, from its start (or from its end when not `forward`).
  void chain_points(const Chain& c, bool forward, std::vector<std::uint32_t>* ids) const {
    ids->clear();
    ids->push_back(out_id_[c.start]);
    for (std::uint32_t k = 1; k < c.segments; ++k) ids->push_back(c.first_point + k - 1);
    ids->push_back(out_id_[c.end]);
    if (!forward) std::reverse(ids->begin(), ids->end());
  }

  std::uint32_t edge_of(std::uint32_t u, std::uint32_t w) const {
    const std::uint32_t a = std::min(u, w), b = std::max(u, w);
    const auto it =
        std::lower_bound(edges_.begin(), edges_.end(), std::make_pair(a, b),
                         [](const Edge& e, const std::pair<std::uint32_t, std::uint32_t>& k) {
                           return std::make_pair(e.a, e.b) < k;
                         });
    CA_CHECK(it != edges_.end() && it->a == a && it->b == b);
    return static_cast<std::uint32_t>(it - edges_.begin());
  }

  void mesh_region(const Region& r) {
    PlanarRegion plane;
    plane.size = r.size;
    // The chains around the region, in the direction its triangles run along them.
    std::vector<std::pair<std::uint32_t, bool>> runs;
    for (std::uint32_t t : r.tris) {
      for (int k = 0; k < 3; ++k) {
        const Edge& e = edges_[edge_of(tris_[t].v[k], tris_[t].v[(k + 1) % 3])];
        if (!e.interior) runs.emplace_back(e.chain, forward(tris_[t], k, e) == e.along);
      }
    }
    std::sort(runs.begin(), runs.end());
    runs.erase(std::unique(runs.begin(), runs.end()), runs.end());
    std::vector<std::uint32_t> ids, point_ids;  // point_ids: local point -> output id
    for (const auto& [c, dir] : runs) {
      chain_points(chains_[c], dir, &ids);
      for (std::uint32_t id : ids) {
        if (local_of_[id] != kNone) continue;
        local_of_[id] = static_cast<std::uint32_t>(point_ids.size());
        point_ids.push_back(id);
        plane.points.push_back(to_plane(r, out_.vertices[id]));
      }
      for (std::size_t s = 0; s + 1 < ids.size(); ++s)
        plane.segments.push_back({local_of_[ids[s]], local_of_[ids[s + 1]]});
    }
    for (std::uint32_t id : point_ids) local_of_[id] = kNone;

    const PlanarMesh mesh = mesh_region_plane(r, plane);
    const RegionLocator locator(r, tris_, pos_);
    for (std::size_t i = point_ids.size(); i < mesh.points.size(); ++i) {
      const auto [t, l] = locator.locate(mesh.points[i]);
      const auto& v = tris_[t].v;
      point_ids.push_back(static_cast<std::uint32_t>(out_.vertices.size()));
      out_.vertices.push_back(l.x * pos_[v[0]] + l.y * pos_[v[1]] + l.z * pos_[v[2]]);
    }
    for (const auto& tri : mesh.triangles) {
      Patch patch;
      for (int k = 0; k < 3; ++k) patch.vertices[k] = VertexId(point_ids[tri[k]]);
      const Vec3& a = out_.vertices[patch.vertices[0].value];
      const Vec3& b = out_.vertices[patch.vertices[1].value];
      const Vec3& c = out_.vertices[patch.vertices[2].value];
      const Vec2 centre = (mesh.points[tri[0]] + mesh.points[tri[1]] + mesh.points[tri[2]]) / 3.0;
      const std::uint32_t source = locator.locate(centre).first;
      patch.material = r.material;
      patch.face = tris_[source].face;
      patch.normal = tris_[source].normal;
      patch.area = 0.5 * glm::length(glm::cross(b - a, c - a));
      patch.centroid = (a + b + c) / 3.0;
      out_.patches.push_back(patch);
    }
  }

  // A region whose outline crosses itself (coplanar faces of one material overlapping) can't
  // be cut: say which faces.
  PlanarMesh mesh_region_plane(const Region& r, const PlanarRegion& plane) const {
    try {
      return mesh_planar_region(plane);
    } catch (const InternalError& e) {
      std::string lines;
      for (std::size_t k = 0; k < r.tris.size() && k < 8; ++k)
        lines += (k ? ", " : "") + std::to_string(tris_[r.tris[k]].obj_line);
      if (r.tris.size() > 8) lines += ", ...";
      throw InputError(FileLoc{geometry_file_, tris_[r.tris[0]].obj_line},
                       "the flat surface of material \"" + material_name(r.material) +
                           "\" made of the faces at lines " + lines +
                           " overlaps itself and can't be cut into patches (" + e.what() + ")");
    }
  }

  std::string material_name(MaterialId m) const { return material_names_[m.value]; }

  void build_vertex_patches() {
    out_.vertex_patch_offsets.assign(out_.vertices.size() + 1, 0);
    for (const Patch& p : out_.patches)
      for (VertexId v : p.vertices) ++out_.vertex_patch_offsets[v.value + 1];
    for (std::size_t i = 1; i < out_.vertex_patch_offsets.size(); ++i)
      out_.vertex_patch_offsets[i] += out_.vertex_patch_offsets[i - 1];
    out_.vertex_patches.resize(out_.vertex_patch_offsets.back());
    std::vector<std::uint32_t> fill(out_.vertex_patch_offsets.begin(),
                                    out_.vertex_patch_offsets.end() - 1);
    for (std::uint32_t p = 0; p < out_.patches.size(); ++p)
      for (VertexId v : out_.patches[p].vertices) out_.vertex_patches[fill[v.value]++] = PatchId(p);
  }

  std::string geometry_file_;
  std::vector<std::string> material_names_;
  std::vector<Vec3> pos_;
  std::vector<std::uint32_t> remap_;
  std::vector<InputTriangle> tris_;
  std::vector<Edge> edges_;
  std::vector<Chain> chains_;
  std::vector<Region> regions_;
  std::vector<std::uint32_t> region_of_;
  std::vector<std::uint32_t> out_id_;    // merged vertex -> output vertex
  std::vector<std::uint32_t> local_of_;  // output vertex -> point of the region being meshed
  PatchMesh out_;
};

}  // namespace

PatchMesh make_patches(const Scene& scene) { return PatchBuilder(scene).run(); }

}  // namespace ca
