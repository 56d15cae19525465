#include "common/scene/region_mesher.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "common/base/error.h"

namespace ca {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::uint32_t kSuper = 3;  // vertices 0..2 are the enclosing triangle's

// The snapping grid: the region's extent spans 2^27 units and the enclosing triangle reaches
// -L and 4L, so every coordinate difference stays below 2^30 and the in-circle determinant
// below 2^124: exact in 128-bit integers.
constexpr std::int64_t kGrid = std::int64_t{1} << 27;

using I128 = __int128;

struct IPt {
  std::int64_t x = 0, y = 0;
};

int sign(I128 v) { return (v > 0) - (v < 0); }

// > 0 when c is left of a→b.
int orient(const IPt& a, const IPt& b, const IPt& c) {
  const I128 abx = b.x - a.x, aby = b.y - a.y, acx = c.x - a.x, acy = c.y - a.y;
  return sign(abx * acy - aby * acx);
}

// > 0 when d is strictly inside the circle through the counter-clockwise a, b, c.
int in_circle(const IPt& a, const IPt& b, const IPt& c, const IPt& d) {
  const I128 adx = a.x - d.x, ady = a.y - d.y;
  const I128 bdx = b.x - d.x, bdy = b.y - d.y;
  const I128 cdx = c.x - d.x, cdy = c.y - d.y;
  const I128 alift = adx * adx + ady * ady;
  const I128 blift = bdx * bdx + bdy * bdy;
  const I128 clift = cdx * cdx + cdy * cdy;
  return sign(alift * (bdx * cdy - cdx * bdy) + blift * (cdx * ady - adx * cdy) +
              clift * (adx * bdy - bdx * ady));
}

double cross(const Vec2& a, const Vec2& b) { return a.x * b.y - a.y * b.x; }

int next(int i) { return i == 2 ? 0 : i + 1; }
int prev(int i) { return i == 0 ? 2 : i - 1; }

struct Tri {
  std::array<std::uint32_t, 3> v{};                      // counter-clockwise
  std::array<std::uint32_t, 3> nb{kNone, kNone, kNone};  // across the edge opposite v[i]
  std::array<bool, 3> fixed{};                           // that edge is a boundary segment
  bool inside = false;
};

struct Vtx {
  IPt q;                      // snapped: topology
  Vec2 p;                     // exact: geometry
  std::uint32_t tri = kNone;  // one triangle around it
};

enum class LocKind { InTriangle, OnEdge, OnVertex, Blocked };
struct Loc {
  LocKind kind = LocKind::Blocked;
  std::uint32_t tri = kNone;
  int index = -1;  // the edge (OnEdge) or the vertex (OnVertex)
};

struct Shape {
  double min_angle = 0;
  int min_corner = 0;
  double longest_free = 0;  // longest edge that is not a boundary segment
  int longest_free_edge = -1;
};

// Segments in a uniform grid, for "is this point too close to the boundary" queries.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<Vtx>& verts, const std::vector<std::array<std::uint32_t, 2>>& segs,
              Vec2 lo, Vec2 hi, double cell)
      : verts_(verts), segs_(segs), lo_(lo) {
    const double extent = std::max(hi.x - lo.x, hi.y - lo.y);
    cell_ = std::max(cell, extent / 512);
    nx_ = static_cast<int>((hi.x - lo.x) / cell_) + 1;
    ny_ = static_cast<int>((hi.y - lo.y) / cell_) + 1;
    offsets_.assign(static_cast<std::size_t>(nx_) * ny_ + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::uint32_t> fill(offsets_.begin(), offsets_.end() - 1);
      if (pass == 1) items_.resize(offsets_.back());
      for (std::uint32_t s = 0; s < segs_.size(); ++s) {
        for_cells(seg_lo(s), seg_hi(s), [&](std::size_t c) {
          if (pass == 0)
            ++offsets_[c + 1];
          else
            items_[fill[c]++] = s;
        });
      }
      if (pass == 0)
        for (std::size_t c = 1; c < offsets_.size(); ++c) offsets_[c] += offsets_[c - 1];
    }
  }

  // True when p is within `clearance` of a segment or inside a segment's diametral circle
  // (where a point would make a triangle that only splitting the segment could repair).
  bool too_close(const Vec2& p, double clearance) const {
    const double r = std::max(clearance, max_half_length_);
    bool hit = false;
    for_cells(p - Vec2(r, r), p + Vec2(r, r), [&](std::size_t c) {
      for (std::uint32_t k = offsets_[c]; k < offsets_[c + 1] && !hit; ++k) {
        const Vec2& a = verts_[segs_[items_[k]][0]].p;
        const Vec2& b = verts_[segs_[items_[k]][1]].p;
        if (glm::dot(a - p, b - p) < 0 || distance_to_segment(p, a, b) < clearance) hit = true;
      }
    });
    return hit;
  }

  void set_max_length(double len) { max_half_length_ = 0.5 * len; }

 private:
  static double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
    const Vec2 ab = b - a;
    const double t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0, 1.0);
    return glm::length(p - (a + t * ab));
  }
  Vec2 seg_lo(std::uint32_t s) const {
    return glm::min(verts_[segs_[s][0]].p, verts_[segs_[s][1]].p);
  }
  Vec2 seg_hi(std::uint32_t s) const {
    return glm::max(verts_[segs_[s][0]].p, verts_[segs_[s][1]].p);
  }
  template <class F>
  void for_cells(Vec2 a, Vec2 b, F&& f) const {
    const int x0 = std::clamp(static_cast<int>(std::floor((a.x - lo_.x) / cell_)), 0, nx_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((b.x - lo_.x) / cell_)), 0, nx_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((a.y - lo_.y) / cell_)), 0, ny_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((b.y - lo_.y) / cell_)), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) f(static_cast<std::size_t>(y) * nx_ + x);
  }

  const std::vector<Vtx>& verts_;
  const std::vector<std::array<std::uint32_t, 2>>& segs_;
  Vec2 lo_;
  double cell_ = 1;
  int nx_ = 1, ny_ = 1;
  double max_half_length_ = 0;
  std::vector<std::uint32_t> offsets_, items_;
};

class Mesher {
 public:
  Mesher(const PlanarRegion& region, const PlanarMeshOptions& options)
      : region_(region), options_(options), size_(region.size) {
    CA_CHECK_GT(size_, 0.0);
    CA_CHECK(!region.points.empty());
    lo_ = hi_ = region.points[0];
    for (const Vec2& p : region.points) {
      lo_ = glm::min(lo_, p);
      hi_ = glm::max(hi_, p);
    }
    const double extent = std::max(hi_.x - lo_.x, hi_.y - lo_.y);
    CA_CHECK_GT(extent, 0.0);
    scale_ = static_cast<double>(kGrid) / extent;
  }

  PlanarMesh run() {
    make_enclosing_triangle();
    insert_boundary_points();
    for (const auto& s : region_.segments) insert_segment(s[0] + kSuper, s[1] + kSuper, 0);
    make_delaunay();
    classify_inside();
    double longest = 0;
    for (const auto& s : segments_) longest = std::max(longest, glm::length(p(s[1]) - p(s[0])));
    grid_.emplace(verts_, segments_, lo_, hi_, size_);
    grid_->set_max_length(longest);
    fill_lattice();
    // Smoothing first lets the lattice settle against the boundary, which needs far fewer
    // refinement points than refining the raw lattice.
    for (int pass = 0; pass < options_.smoothing_passes; ++pass) smooth();
    make_delaunay();
    refine();
    for (int pass = 0; pass < options_.smoothing_passes; ++pass) smooth();
    return result();
  }

 private:
  // --- snapping ---
  IPt snap(const Vec2& p) const {
    return {std::llround((p.x - lo_.x) * scale_), std::llround((p.y - lo_.y) * scale_)};
  }
  bool in_grid(const Vec2& p) const {
    return p.x >= lo_.x && p.y >= lo_.y && p.x <= hi_.x && p.y <= hi_.y;
  }
  const IPt& q(std::uint32_t v) const { return verts_[v].q; }
  const Vec2& p(std::uint32_t v) const { return verts_[v].p; }

  std::uint32_t next_random() {
    rng_ = rng_ * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::uint32_t>(rng_ >> 33);
  }

  // --- triangle store ---
  std::uint32_t new_tri() {
    tris_.emplace_back();
    return static_cast<std::uint32_t>(tris_.size() - 1);
  }
  void replace_nb(std::uint32_t n, std::uint32_t old_t, std::uint32_t new_t) {
    if (n == kNone) return;
    for (int i = 0; i < 3; ++i) {
      if (tris_[n].nb[i] == old_t) {
        tris_[n].nb[i] = new_t;
        return;
      }
    }
    CA_CHECK(false);
  }
  int index_of(std::uint32_t t, std::uint32_t v) const {
    for (int i = 0; i < 3; ++i)
      if (tris_[t].v[i] == v) return i;
    return -1;
  }
  int nb_index(std::uint32_t t, std::uint32_t n) const {
    for (int i = 0; i < 3; ++i)
      if (tris_[t].nb[i] == n) return i;
    CA_CHECK(false);
    return -1;
  }
  void set(std::uint32_t t, std::array<std::uint32_t, 3> v, std::array<std::uint32_t, 3> nb,
           std::array<bool, 3> fixed, bool inside) {
    tris_[t].v = v;
    tris_[t].nb = nb;
    tris_[t].fixed = fixed;
    tris_[t].inside = inside;
    for (std::uint32_t x : v) verts_[x].tri = t;
  }

  std::uint32_t add_vertex(const IPt& qq, const Vec2& pp) {
    verts_.push_back({qq, pp, kNone});
    return static_cast<std::uint32_t>(verts_.size() - 1);
  }

  void make_enclosing_triangle() {
    add_vertex({-kGrid, -kGrid}, {});
    add_vertex({4 * kGrid, -kGrid}, {});
    add_vertex({-kGrid, 4 * kGrid}, {});
    const std::uint32_t t = new_tri();
    set(t, {0, 1, 2}, {kNone, kNone, kNone}, {}, false);
  }

  // --- point location: a stochastic visibility walk, which cannot cycle ---
  Loc locate(const IPt& target, std::uint32_t t, bool cross_fixed) {
    for (std::size_t steps = 0;; ++steps) {
      CA_CHECK_LT(steps, 4 * tris_.size() + 64);
      const Tri& tri = tris_[t];
      int o[3];
      for (int i = 0; i < 3; ++i) o[i] = orient(q(tri.v[next(i)]), q(tri.v[prev(i)]), target);
      const int start = static_cast<int>(next_random() % 3);
      int move = -1;
      for (int k = 0; k < 3 && move < 0; ++k)
        if (o[(start + k) % 3] < 0) move = (start + k) % 3;
      if (move >= 0) {
        if ((tri.fixed[move] && !cross_fixed) || tri.nb[move] == kNone)
          return {LocKind::Blocked, t, move};
        t = tri.nb[move];
        continue;
      }
      const int zeros = (o[0] == 0) + (o[1] == 0) + (o[2] == 0);
      if (zeros == 0) return {LocKind::InTriangle, t, -1};
      if (zeros == 1) return {LocKind::OnEdge, t, o[0] == 0 ? 0 : (o[1] == 0 ? 1 : 2)};
      return {LocKind::OnVertex, t, o[0] != 0 ? 0 : (o[1] != 0 ? 1 : 2)};
    }
  }

  // --- insertion ---
  std::uint32_t insert(const IPt& qq, const Vec2& pp, const Loc& loc) {
    const std::uint32_t v = add_vertex(qq, pp);
    std::vector<std::uint32_t> stack;
    if (loc.kind == LocKind::InTriangle)
      split_triangle(loc.tri, v, stack);
    else
      split_edge(loc.tri, loc.index, v, stack);
    legalize(stack);
    return v;
  }

  void split_triangle(std::uint32_t t, std::uint32_t v, std::vector<std::uint32_t>& stack) {
    const Tri old = tris_[t];
    const auto [v0, v1, v2] = old.v;
    const std::uint32_t a = t, b = new_tri(), c = new_tri();
    set(a, {v, v1, v2}, {old.nb[0], b, c}, {old.fixed[0], false, false}, old.inside);
    set(b, {v, v2, v0}, {old.nb[1], c, a}, {old.fixed[1], false, false}, old.inside);
    set(c, {v, v0, v1}, {old.nb[2], a, b}, {old.fixed[2], false, false}, old.inside);
    replace_nb(old.nb[1], t, b);
    replace_nb(old.nb[2], t, c);
    stack.insert(stack.end(), {a, b, c});
  }

  // Splits the edge opposite tris_[t].v[i] and both triangles beside it.
  void split_edge(std::uint32_t t, int i, std::uint32_t v, std::vector<std::uint32_t>& stack) {
    const Tri tt = tris_[t];
    const std::uint32_t u = tt.nb[i];
    CA_CHECK(u != kNone);
    CA_CHECK(!tt.fixed[i]);
    const Tri uu = tris_[u];
    const int j = nb_index(u, t);
    const std::uint32_t c = tt.v[i], a = tt.v[next(i)], b = tt.v[prev(i)], d = uu.v[j];
    const std::uint32_t t0 = t, t1 = new_tri(), u0 = u, u1 = new_tri();
    set(t0, {v, c, a}, {tt.nb[prev(i)], u1, t1}, {tt.fixed[prev(i)], false, false}, tt.inside);
    set(t1, {v, b, c}, {tt.nb[next(i)], t0, u0}, {tt.fixed[next(i)], false, false}, tt.inside);
    set(u0, {v, d, b}, {uu.nb[prev(j)], t1, u1}, {uu.fixed[prev(j)], false, false}, uu.inside);
    set(u1, {v, a, d}, {uu.nb[next(j)], u0, t0}, {uu.fixed[next(j)], false, false}, uu.inside);
    replace_nb(tt.nb[next(i)], t, t1);
    replace_nb(uu.nb[next(j)], u, u1);
    stack.insert(stack.end(), {t0, t1, u0, u1});
  }

  // Flips the edge opposite tris_[t].v[i]: (c, a, b) + (d, b, a) become (c, a, d) + (c, d, b),
  // stored in t and in the neighbour. c stays at index 0 of both.
  void flip(std::uint32_t t, int i) {
    const Tri tt = tris_[t];
    const std::uint32_t u = tt.nb[i];
    const Tri uu = tris_[u];
    const int j = nb_index(u, t);
    const std::uint32_t c = tt.v[i], a = tt.v[next(i)], b = tt.v[prev(i)], d = uu.v[j];
    set(t, {c, a, d}, {uu.nb[next(j)], u, tt.nb[prev(i)]},
        {uu.fixed[next(j)], false, tt.fixed[prev(i)]}, tt.inside);
    set(u, {c, d, b}, {uu.nb[prev(j)], tt.nb[next(i)], t},
        {uu.fixed[prev(j)], tt.fixed[next(i)], false}, uu.inside);
    replace_nb(uu.nb[next(j)], u, t);
    replace_nb(tt.nb[next(i)], t, u);
  }

  bool needs_flip(std::uint32_t t, int i) const {
    const Tri& tt = tris_[t];
    if (tt.fixed[i] || tt.nb[i] == kNone) return false;
    const std::uint32_t u = tt.nb[i];
    const std::uint32_t d = tris_[u].v[nb_index(u, t)];
    return in_circle(q(tt.v[0]), q(tt.v[1]), q(tt.v[2]), q(d)) > 0;
  }

  // Stack entries hold the new vertex at index 0; the edge opposite it is the one to check.
  void legalize(std::vector<std::uint32_t>& stack) {
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      if (!needs_flip(t, 0)) continue;
      const std::uint32_t u = tris_[t].nb[0];
      flip(t, 0);
      stack.push_back(t);
      stack.push_back(u);
    }
  }

  void make_delaunay() {
    std::vector<std::pair<std::uint32_t, int>> stack;
    for (std::uint32_t t = 0; t < tris_.size(); ++t)
      for (int i = 0; i < 3; ++i) stack.emplace_back(t, i);
    while (!stack.empty()) {
      const auto [t, i] = stack.back();
      stack.pop_back();
      if (!needs_flip(t, i)) continue;
      const std::uint32_t u = tris_[t].nb[i];
      flip(t, i);
      stack.insert(stack.end(), {{t, 0}, {t, 2}, {u, 0}, {u, 1}});
    }
  }

  void insert_boundary_points() {
    std::uint32_t hint = 0;
    for (const Vec2& pp : region_.points) {
      const IPt qq = snap(pp);
      const Loc loc = locate(qq, hint, true);
      if (loc.kind != LocKind::InTriangle && loc.kind != LocKind::OnEdge)
        throw InternalError("region mesher: two boundary points snap to the same place");
      hint = verts_[insert(qq, pp, loc)].tri;
    }
  }

  // --- segments ---
  // The triangle holding the directed edge a→b (its index: the edge opposite it), or kNone.
  std::pair<std::uint32_t, int> find_edge(std::uint32_t a, std::uint32_t b) const {
    if (a < kSuper) {
      const auto [t, i] = find_edge(b, a);
      if (t == kNone) return {kNone, -1};
      const std::uint32_t u = tris_[t].nb[i];
      return {u, u == kNone ? -1 : nb_index(u, t)};
    }
    const std::uint32_t start = verts_[a].tri;
    std::uint32_t t = start;
    for (std::size_t steps = 0; steps < tris_.size() + 1; ++steps) {
      const int k = index_of(t, a);
      CA_CHECK_GE(k, 0);
      if (tris_[t].v[next(k)] == b) return {t, prev(k)};
      t = tris_[t].nb[next(k)];
      CA_CHECK(t != kNone);
      if (t == start) break;
    }
    return {kNone, -1};
  }

  void set_fixed(std::uint32_t a, std::uint32_t b) {
    const auto [t, i] = find_edge(a, b);
    CA_CHECK(t != kNone);
    tris_[t].fixed[i] = true;
    const std::uint32_t u = tris_[t].nb[i];
    if (u != kNone) tris_[u].fixed[nb_index(u, t)] = true;
  }

  bool crosses(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t d) const {
    return orient(q(a), q(b), q(c)) * orient(q(a), q(b), q(d)) < 0 &&
           orient(q(c), q(d), q(a)) * orient(q(c), q(d), q(b)) < 0;
  }
  bool ahead(std::uint32_t a, std::uint32_t b, std::uint32_t x) const {
    const I128 dx = q(b).x - q(a).x, dy = q(b).y - q(a).y;
    return dx * (q(x).x - q(a).x) + dy * (q(x).y - q(a).y) > 0;
  }

  // Forces the segment a→b into the triangulation by flipping the edges that cross it (Sloan);
  // a vertex lying exactly on it splits it in two.
  void insert_segment(std::uint32_t a, std::uint32_t b, int depth) {
    CA_CHECK_LT(depth, 64);
    if (a == b) return;
    if (find_edge(a, b).first != kNone) {
      fix_segment(a, b);
      return;
    }
    // The triangle around a that the segment leaves a through.
    std::uint32_t t = verts_[a].tri, start = t, entry = kNone;
    std::uint32_t right = kNone, left = kNone;
    do {
      const int k = index_of(t, a);
      const std::uint32_t x = tris_[t].v[next(k)], y = tris_[t].v[prev(k)];
      const int sx = orient(q(a), q(b), q(x)), sy = orient(q(a), q(b), q(y));
      if (sx == 0 && ahead(a, b, x)) return split_segment(a, x, b, depth);
      if (sy == 0 && ahead(a, b, y)) return split_segment(a, y, b, depth);
      if (sx < 0 && sy > 0) {
        entry = t;
        right = x;
        left = y;
        break;
      }
      t = tris_[t].nb[next(k)];
    } while (t != start);
    CA_CHECK(entry != kNone);
    std::deque<std::pair<std::uint32_t, std::uint32_t>> crossing;
    t = entry;
    for (;;) {
      crossing.emplace_back(right, left);
      if (tris_[t].fixed[opposite_edge(t, right, left)])
        throw InternalError("region mesher: two boundary segments cross");
      const std::uint32_t u = tris_[t].nb[opposite_edge(t, right, left)];
      CA_CHECK(u != kNone);
      const std::uint32_t z = third_vertex(u, right, left);
      if (z == b) break;
      const int s = orient(q(a), q(b), q(z));
      if (s == 0) return split_segment(a, z, b, depth);
      if (s < 0)
        right = z;
      else
        left = z;
      t = u;
    }
    std::size_t guard = 0;
    while (!crossing.empty()) {
      CA_CHECK_LT(++guard, 100000 + 100 * tris_.size());
      const auto [e0, e1] = crossing.front();
      crossing.pop_front();
      const auto [tt, i] = find_edge(e0, e1);
      CA_CHECK(tt != kNone);
      const std::uint32_t u = tris_[tt].nb[i];
      const std::uint32_t c = tris_[tt].v[i], d = tris_[u].v[nb_index(u, tt)];
      if (orient(q(c), q(d), q(e0)) * orient(q(c), q(d), q(e1)) < 0) {
        flip(tt, i);
        if (crosses(a, b, c, d)) crossing.emplace_back(c, d);
      } else {
        crossing.emplace_back(e0, e1);
      }
    }
    fix_segment(a, b);
  }
  // The segment a→b is now an edge: constrain it, and remember it (region on its left).
  void fix_segment(std::uint32_t a, std::uint32_t b) {
    set_fixed(a, b);
    segments_.push_back({a, b});
  }
  void split_segment(std::uint32_t a, std::uint32_t mid, std::uint32_t b, int depth) {
    insert_segment(a, mid, depth + 1);
    insert_segment(mid, b, depth + 1);
  }
  int opposite_edge(std::uint32_t t, std::uint32_t e0, std::uint32_t e1) const {
    for (int i = 0; i < 3; ++i)
      if (tris_[t].v[i] != e0 && tris_[t].v[i] != e1) return i;
    CA_CHECK(false);
    return -1;
  }
  std::uint32_t third_vertex(std::uint32_t t, std::uint32_t e0, std::uint32_t e1) const {
    return tris_[t].v[opposite_edge(t, e0, e1)];
  }

  // Inside = reachable from the left side of a segment without crossing one.
  void classify_inside() {
    std::vector<std::uint32_t> stack;
    for (const auto& s : segments_) {
      const auto [t, i] = find_edge(s[0], s[1]);
      CA_CHECK(t != kNone);
      if (!tris_[t].inside) {
        tris_[t].inside = true;
        stack.push_back(t);
      }
    }
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t n = tris_[t].nb[i];
        if (tris_[t].fixed[i] || n == kNone || tris_[n].inside) continue;
        tris_[n].inside = true;
        stack.push_back(n);
      }
    }
    for (const Tri& t : tris_) {
      if (t.inside && (t.v[0] < kSuper || t.v[1] < kSuper || t.v[2] < kSuper))
        throw InternalError("region mesher: the boundary segments do not close into loops");
    }
  }

  // --- filling ---
  // Tries to add a point at p, seen from triangle `from` (no boundary segment crossed when
  // `through_walls` is false). Rejects points outside, on a segment, or too close to one.
  bool try_insert(const Vec2& pp, std::uint32_t from, bool through_walls, double clearance) {
    if (!in_grid(pp)) return false;
    const IPt qq = snap(pp);
    const Loc loc = locate(qq, from, through_walls);
    if (loc.kind == LocKind::Blocked || loc.kind == LocKind::OnVertex) return false;
    if (!tris_[loc.tri].inside) return false;
    if (loc.kind == LocKind::OnEdge && tris_[loc.tri].fixed[loc.index]) return false;
    if (clearance >= 0 && grid_->too_close(pp, clearance)) return false;
    const std::uint32_t v = insert(qq, pp, loc);
    last_ = verts_[v].tri;
    if (queue_active_) push_star(v);
    return true;
  }

  std::uint32_t any_inside() const {
    for (std::uint32_t t = 0; t < tris_.size(); ++t)
      if (tris_[t].inside) return t;
    CA_CHECK(false);
    return kNone;
  }

  // A triangular lattice fitted to the bounding box: rows evenly spaced over the height, as
  // close to equilateral as the size allows, so that rectangles come out regular.
  void fill_lattice() {
    const double w = hi_.x - lo_.x, h = hi_.y - lo_.y;
    const int nx = std::max(1, static_cast<int>(std::ceil(w / size_ - 1e-9)));
    const double dx = w / nx;
    const double dy_max = std::sqrt(std::max(size_ * size_ - 0.25 * dx * dx, 0.0));
    const int ny = std::max(1, static_cast<int>(std::ceil(h / dy_max - 1e-9)));
    const double dy = h / ny;
    const double clearance = 0.35 * std::min(dx, dy);
    last_ = any_inside();
    for (int row = 1; row < ny; ++row) {
      const double shift = (row % 2) ? 0.5 * dx : 0.0;
      for (int col = 0; col <= nx; ++col) {
        const Vec2 pp(lo_.x + shift + col * dx, lo_.y + row * dy);
        try_insert(pp, last_, true, clearance);
      }
    }
  }

  Shape shape(std::uint32_t t) const {
    Shape s;
    s.min_angle = 10;
    const Tri& tri = tris_[t];
    for (int i = 0; i < 3; ++i) {
      const Vec2 &a = p(tri.v[i]), &b = p(tri.v[next(i)]), &c = p(tri.v[prev(i)]);
      const double angle = std::atan2(std::abs(cross(b - a, c - a)), glm::dot(b - a, c - a));
      if (angle < s.min_angle) {
        s.min_angle = angle;
        s.min_corner = i;
      }
      const double len = glm::length(c - b);  // the edge opposite corner i
      if (!tri.fixed[i] && len > s.longest_free) {
        s.longest_free = len;
        s.longest_free_edge = i;
      }
    }
    return s;
  }

  void push_star(std::uint32_t v) {
    const std::uint32_t start = verts_[v].tri;
    std::uint32_t t = start;
    do {
      queue_.push_back(t);
      t = tris_[t].nb[next(index_of(t, v))];
    } while (t != start && t != kNone);
  }

  static Vec2 circumcenter(const Vec2& a, const Vec2& b, const Vec2& c) {
    const Vec2 ba = b - a, ca = c - a;
    const double d = 2 * cross(ba, ca);
    const double b2 = glm::dot(ba, ba), c2 = glm::dot(ca, ca);
    return a + Vec2(ca.y * b2 - ba.y * c2, ba.x * c2 - ca.x * b2) / d;
  }

  // Delaunay refinement without splitting boundary segments. A triangle that is only too long
  // gets the midpoint of its longest inner edge (circumcentres there, where a lattice meets a
  // boundary of another spacing, set off cascades: 30% more patches on a wall around a
  // window). A too sharp one gets its circumcentre unless that lies outside or encroaches on a
  // boundary segment, and then, if also too long, the midpoint.
  void refine() {
    const double limit = size_ * (1 + 1e-10);
    const double min_angle = options_.min_angle_deg * kDegree;
    double area = 0;
    for (const auto& s : region_.segments)
      area += 0.5 * cross(region_.points[s[0]], region_.points[s[1]]);
    const double expected = std::abs(area) / (0.4330127 * size_ * size_);
    const std::size_t budget = static_cast<std::size_t>(4 * expected) + 4 * verts_.size() + 64;
    for (std::uint32_t t = 0; t < tris_.size(); ++t)
      if (tris_[t].inside) queue_.push_back(t);
    queue_active_ = true;
    std::size_t added = 0;
    while (!queue_.empty() && added < budget) {
      const std::uint32_t t = queue_.front();
      queue_.pop_front();
      if (!tris_[t].inside) continue;
      const Shape s = shape(t);
      const bool too_long = s.longest_free > limit;
      const auto v = tris_[t].v;
      const auto fixed = tris_[t].fixed;
      const bool corner_fixed = fixed[next(s.min_corner)] && fixed[prev(s.min_corner)];
      const bool too_sharp = s.min_angle < min_angle && !corner_fixed;
      if (!too_long && !too_sharp) continue;
      const int e = s.longest_free_edge;
      const Vec2 mid = too_long ? 0.5 * (p(v[next(e)]) + p(v[prev(e)])) : Vec2(0);
      if (too_long && !too_sharp && try_insert(mid, t, false, -1)) {
        ++added;
        continue;
      }
      const Vec2 cc = circumcenter(p(v[0]), p(v[1]), p(v[2]));
      if (std::isfinite(cc.x) && std::isfinite(cc.y) && try_insert(cc, t, false, 0)) {
        ++added;
        continue;
      }
      if (too_long && too_sharp && try_insert(mid, t, false, -1)) ++added;
    }
    queue_active_ = false;
    queue_.clear();
  }

  // --- smoothing: move inner points towards their neighbours' mean where that improves the
  // worst angle around them and keeps every edge within the size ---
  void smooth() {
    const std::uint32_t first_inner = kSuper + static_cast<std::uint32_t>(region_.points.size());
    std::vector<std::uint32_t> offsets(verts_.size() + 1, 0), star;
    for (std::uint32_t t = 0; t < tris_.size(); ++t)
      if (tris_[t].inside)
        for (std::uint32_t v : tris_[t].v) ++offsets[v + 1];
    for (std::size_t i = 1; i < offsets.size(); ++i) offsets[i] += offsets[i - 1];
    star.resize(offsets.back());
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::uint32_t t = 0; t < tris_.size(); ++t)
      if (tris_[t].inside)
        for (std::uint32_t v : tris_[t].v) star[fill[v]++] = t;
    const double limit = size_ * (1 + 1e-10);
    for (std::uint32_t v = first_inner; v < verts_.size(); ++v) {
      const std::uint32_t* b = star.data() + offsets[v];
      const std::uint32_t* e = star.data() + offsets[v + 1];
      Vec2 mean(0, 0);
      for (const std::uint32_t* t = b; t != e; ++t) mean += p(tris_[*t].v[next(index_of(*t, v))]);
      mean /= static_cast<double>(e - b);
      const double before = star_quality(v, b, e, verts_[v].p, verts_[v].q, limit);
      const Vec2 old = verts_[v].p;
      for (const double step : {1.0, 0.5}) {
        const Vec2 cand = old + step * (mean - old);
        const IPt qc = snap(cand);
        const double after = star_quality(v, b, e, cand, qc, limit);
        if (after > before + 1e-12) {
          verts_[v].p = cand;
          verts_[v].q = qc;
          break;
        }
      }
    }
  }

  // How good v's star would be with v at (pp, qq): its smallest angle when every edge at v is
  // within the size, -1 when one is longer, -infinity when a triangle would fold.
  double star_quality(std::uint32_t v, const std::uint32_t* b, const std::uint32_t* e,
                      const Vec2& pp, const IPt& qq, double limit) const {
    double worst = 10, excess = 0;
    for (const std::uint32_t* t = b; t != e; ++t) {
      const int k = index_of(*t, v);
      const std::uint32_t n1 = tris_[*t].v[next(k)], n2 = tris_[*t].v[prev(k)];
      if (orient(qq, q(n1), q(n2)) <= 0) return -std::numeric_limits<double>::infinity();
      excess = std::max(excess, glm::length(p(n1) - pp) - limit);
      worst = std::min(worst, smallest_angle(pp, p(n1), p(n2)));
    }
    return excess > 0 ? -1 : worst;
  }

  PlanarMesh result() const {
    PlanarMesh out;
    out.points.reserve(verts_.size() - kSuper);
    for (std::size_t v = kSuper; v < verts_.size(); ++v) out.points.push_back(verts_[v].p);
    for (const Tri& t : tris_)
      if (t.inside) out.triangles.push_back({t.v[0] - kSuper, t.v[1] - kSuper, t.v[2] - kSuper});
    return out;
  }

  const PlanarRegion& region_;
  PlanarMeshOptions options_;
  double size_;
  Vec2 lo_, hi_;
  double scale_ = 1;
  std::vector<Vtx> verts_;
  std::vector<Tri> tris_;
  // The boundary as constrained: segments, or their pieces where a point lay on one; in vertex
  // numbering, region on the left.
  std::vector<std::array<std::uint32_t, 2>> segments_;
  std::optional<SegmentGrid> grid_;
  std::deque<std::uint32_t> queue_;
  bool queue_active_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t rng_ = 0x9e3779b97f4a7c15ULL;
};

}  // namespace

double smallest_angle(const Vec2& a, const Vec2& b, const Vec2& c) {
  const double twice_area = std::abs(cross(b - a, c - a));
  if (twice_area == 0) return 0;
  const double ab = glm::length(b - a), bc = glm::length(c - b), ca = glm::length(a - c);
  // The smallest angle is opposite the shortest edge: sin = 2A / (product of the other two).
  double angle;
  if (ab <= bc && ab <= ca)
    angle = std::asin(std::min(1.0, twice_area / (bc * ca)));
  else if (bc <= ca)
    angle = std::asin(std::min(1.0, twice_area / (ab * ca)));
  else
    angle = std::asin(std::min(1.0, twice_area / (ab * bc)));
  return angle;
}

PlanarMesh mesh_planar_region(const PlanarRegion& region, const PlanarMeshOptions& options) {
  return Mesher(region, options).run();
}

}  // namespace ca
