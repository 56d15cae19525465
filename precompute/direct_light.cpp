#include "precompute/direct_light.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "common/base/error.h"
#include "common/light/cie_sky.h"

namespace ca {

namespace {

std::uint64_t hash64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Two numbers in [0, 1) from a key.
std::pair<double, double> random_pair(std::uint64_t key) {
  const std::uint64_t h = hash64(key);
  constexpr double scale = 1.0 / 4294967296.0;
  return {static_cast<double>(h >> 32) * scale, static_cast<double>(h & 0xffffffffu) * scale};
}

std::uint64_t sample_key(std::uint64_t seed, std::uint64_t receiver, std::uint64_t node,
                         std::uint64_t sample) {
  return hash64(seed ^ hash64(receiver * 0x100000001b3ull ^ hash64(node * 0x9e37u + sample)));
}

// A direction inside the spherical triangle: a random barycentric point, normalised.
Vec3 direction_in(const std::array<Vec3, 3>& corners, std::pair<double, double> uv) {
  double u = uv.first, v = uv.second;
  if (u + v > 1) {
    u = 1 - u;
    v = 1 - v;
  }
  return glm::normalize(corners[0] * (1 - u - v) + corners[1] * u + corners[2] * v);
}

std::array<Vec3, 3> mirrored(const std::array<Vec3, 3>& c) {
  return {Vec3(c[0].x, c[0].y, -c[0].z), Vec3(c[1].x, c[1].y, -c[1].z),
          Vec3(c[2].x, c[2].y, -c[2].z)};
}

// How many corners lie in front of the receiver's plane.
int corners_in_front(const std::array<Vec3, 3>& c, const Vec3& n) {
  int k = 0;
  for (const Vec3& v : c) k += glm::dot(n, v) > 0 ? 1 : 0;
  return k;
}

// Visible-ray counts of one dome node, per glazing symbol.
struct Counts {
  std::vector<std::pair<GlazingSymbol, int>> visible;
  int rays = 0;

  void add(const GlazingSymbol& g) {
    for (auto& [symbol, count] : visible)
      if (symbol == g) {
        ++count;
        return;
      }
    visible.emplace_back(g, 1);
  }
};

// The openings a ray must cross to escape, for a culled receiver: the culling and the
// opening cones a node's cone meets (ReceiverCulling::misses); none for the other paths.
struct RayFilter {
  const ReceiverCulling* cull = nullptr;
  std::span<const std::uint32_t> candidates;
};

// The visibility of one node: rays from every point of the receiver, jittered in the node. A
// ray that the filter proves blocked is counted in `culled` instead of being cast.
Counts cast_node(const RayScene& scene, const Receiver& r, const std::array<Vec3, 3>& corners,
                 std::uint64_t seed, std::uint64_t id, std::uint64_t node, const RayFilter& filter,
                 std::uint64_t* ray_count, std::uint64_t* culled) {
  Counts counts;
  int sample = 0;
  for (const Vec3& p : r.points) {
    for (int k = 0; k < r.rays_per_point; ++k, ++sample) {
      ++counts.rays;
      const Vec3 d = direction_in(corners, random_pair(sample_key(seed, id, node, sample)));
      if (glm::dot(d, r.normal) <= 0) continue;  // below the receiver's horizon
      const Ray ray = scene.spawn_ray(p, r.normal, d);
      if (filter.cull && filter.cull->misses(ray.origin, d, filter.candidates)) {
        ++*culled;
        continue;
      }
      ++*ray_count;
      const TracedRay t = scene.trace_through_glazing(ray);
      if (t.hit.escaped()) counts.add(t.glazing);
    }
  }
  std::sort(counts.visible.begin(), counts.visible.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  return counts;
}

// The rays cast_node would cast into a node, without casting them.
std::uint64_t node_rays(const Receiver& r, const std::array<Vec3, 3>& corners, std::uint64_t seed,
                        std::uint64_t id, std::uint64_t node) {
  const std::uint64_t samples = r.points.size() * static_cast<std::uint64_t>(r.rays_per_point);
  bool all_in_front = true;
  for (const Vec3& c : corners) all_in_front = all_in_front && glm::dot(c, r.normal) > 1e-6;
  if (all_in_front) return samples;  // every direction in the node is in front
  std::uint64_t n = 0;
  for (std::uint64_t sample = 0; sample < samples; ++sample) {
    const Vec3 d = direction_in(corners, random_pair(sample_key(seed, id, node, sample)));
    if (glm::dot(d, r.normal) > 0) ++n;
  }
  return n;
}

// What cast_node counts for a receiver with nothing in front of it: every ray in front
// escapes through no glazing. Adds those rays to `unoccluded`.
Counts unoccluded_counts(const Receiver& r, const std::array<Vec3, 3>& corners, std::uint64_t seed,
                         std::uint64_t id, std::uint64_t node, std::uint64_t* unoccluded) {
  Counts c;
  c.rays = static_cast<int>(r.points.size()) * r.rays_per_point;
  const std::uint64_t n = node_rays(r, corners, seed, id, node);
  *unoccluded += n;
  if (n > 0) c.visible.emplace_back(GlazingSymbol{}, static_cast<int>(n));
  return c;
}

// Whether every direction of a node lies in front of the receiver's plane with a margin, so
// that node_rays and cast_node count every sample of every leaf below it.
bool wholly_in_front(const std::array<Vec3, 3>& corners, const Vec3& normal) {
  for (const Vec3& c : corners)
    if (glm::dot(c, normal) <= 1e-6) return false;
  return true;
}

// The samples of every leaf below a node of `level`.
std::uint64_t subtree_samples(const SkyDome& dome, int level, const Receiver& r) {
  const std::uint64_t leaves = std::uint64_t{1} << (2 * (dome.leaf_level() - level));
  return leaves * r.points.size() * static_cast<std::uint64_t>(r.rays_per_point);
}

// The culling tests of one dome walk: the opening cones still met at each level
// (ReceiverCulling::culled with candidates), so that a node is tested only against the
// openings its parent's cone meets.
class ConeFilter {
 public:
  ConeFilter(const ReceiverCulling& cull, const std::vector<ReceiverCulling::NodeCone>& node_cones,
             int levels)
      : cull_(cull), node_cones_(node_cones), lists_(levels + 1) {
    all_.resize(cull.cones());
    for (std::uint32_t k = 0; k < all_.size(); ++k) all_[k] = k;
  }

  // Whether the node (of `level`) is culled given its parent's list (`level` 0: all cones);
  // on false, its own list is kept for its children.
  bool culled(SkyNodeId node, int level) {
    if (!cull_.active()) return false;
    const std::span<const std::uint32_t> parent =
        level == 0 ? std::span<const std::uint32_t>(all_) : lists_[level - 1];
    return cull_.culled(node_cones_[node.value], parent, &lists_[level]);
  }

  // After culled() said false for a node of `level`: the per-ray test within it.
  RayFilter rays_of(int level) const {
    if (!cull_.active()) return {};
    return {&cull_, lists_[level]};
  }

 private:
  const ReceiverCulling& cull_;
  const std::vector<ReceiverCulling::NodeCone>& node_cones_;  // the sky's or the ground's
  std::vector<std::uint32_t> all_;
  std::vector<std::vector<std::uint32_t>> lists_;  // per level: the cones the node meets
};

// The visibility tree below one node. Returns whether the node is uniformly visible through
// one glazing symbol (then the parent decides whether to stop above it) and otherwise emits
// its own entries.
struct TreeWalk {
  const RayScene& scene;
  const SkyDome& dome;
  const Receiver& receiver;
  std::uint64_t seed;
  std::uint64_t id;
  ConeFilter& cones;
  // Nothing lies in front of the receiver (HalfSpaceClearance): every ray escapes unglazed.
  bool open;
  ReceiverDirectLight* out;

  enum class State { Blocked, Uniform, Mixed };
  struct Result {
    State state = State::Blocked;
    GlazingSymbol glazing;  // for Uniform
  };

  Result visit(SkyNodeId node_id) {
    const SkyNode& node = dome.node(node_id);
    const int in_front = corners_in_front(node.corners, receiver.normal);
    // A spherical triangle whose corners are all behind a plane through its centre lies
    // behind it entirely (positive combinations of such vectors stay behind).
    if (in_front == 0 && glm::dot(node.centre, receiver.normal) <= 0) return {};
    // Blocked with no ray: the rays it would have cast all meet an opaque surface.
    if (cones.culled(node_id, node.level)) {
      out->rays_culled += node_samples(node_id);
      return {};
    }
    const bool straddles = in_front < 3;
    // Visible with no ray: the leaves below all come out uniform and unglazed.
    if (open && wholly_in_front(node.corners, receiver.normal)) {
      out->rays_unoccluded += subtree_samples(dome, node.level, receiver);
      return {State::Uniform, {}};
    }
    if (dome.is_leaf(node_id)) {
      const Counts c = open ? unoccluded_counts(receiver, node.corners, seed, id, node_id.value,
                                                &out->rays_unoccluded)
                            : cast_node(scene, receiver, node.corners, seed, id, node_id.value,
                                        cones.rays_of(node.level), &out->rays, &out->rays_culled);
      if (c.visible.empty()) return {};
      if (!straddles && c.visible.size() == 1 && c.visible[0].second == c.rays)
        return {State::Uniform, c.visible[0].first};
      for (const auto& [symbol, count] : c.visible)
        out->sky.push_back({node_id, symbol, static_cast<double>(count) / c.rays});
      return {State::Mixed, {}};
    }
    const auto children = dome.children(node_id);
    std::array<Result, 4> results;
    for (int k = 0; k < 4; ++k) results[k] = visit(children[k]);
    bool all_blocked = true, all_same_uniform = !straddles;
    for (const Result& r : results) {
      all_blocked = all_blocked && r.state == State::Blocked;
      all_same_uniform =
          all_same_uniform && r.state == State::Uniform && r.glazing == results[0].glazing;
    }
    if (all_blocked) return {};
    if (all_same_uniform) return {State::Uniform, results[0].glazing};
    for (int k = 0; k < 4; ++k)
      if (results[k].state == State::Uniform)
        out->sky.push_back({children[k], results[k].glazing, 1.0});
    return {State::Mixed, {}};
  }

  // The rays visit() would cast below a node (a culled one).
  std::uint64_t node_samples(SkyNodeId node_id) const {
    const SkyNode& node = dome.node(node_id);
    if (corners_in_front(node.corners, receiver.normal) == 0 &&
        glm::dot(node.centre, receiver.normal) <= 0)
      return 0;
    if (wholly_in_front(node.corners, receiver.normal))
      return subtree_samples(dome, node.level, receiver);
    if (dome.is_leaf(node_id)) return node_rays(receiver, node.corners, seed, id, node_id.value);
    std::uint64_t n = 0;
    for (const SkyNodeId child : dome.children(node_id)) n += node_samples(child);
    return n;
  }
};

// The ground's leaves to trace, each with the opening cones its cone meets (for the per-ray
// test of a culled receiver; empty otherwise).
struct GroundLeaves {
  std::vector<SkyNodeId> nodes;
  std::vector<std::uint32_t> candidates;
  std::vector<std::size_t> begin{0};  // leaf k's candidates: [begin[k], begin[k + 1])

  void add(SkyNodeId node, const RayFilter& filter) {
    nodes.push_back(node);
    candidates.insert(candidates.end(), filter.candidates.begin(), filter.candidates.end());
    begin.push_back(candidates.size());
  }
  RayFilter filter(std::size_t k, const ReceiverCulling& cull) const {
    if (!cull.active()) return {};
    return {&cull,
            std::span<const std::uint32_t>(candidates).subspan(begin[k], begin[k + 1] - begin[k])};
  }
};

// The ground's leaves a receiver may see, in increasing order: the mirrored tree without the
// subtrees behind the receiver or culled (their rays are added to `rays_culled`).
struct GroundWalk {
  const SkyDome& dome;
  const Receiver& receiver;
  ConeFilter& cones;
  const std::vector<Vec3>& g1;
  std::uint64_t seed;
  std::uint64_t id;
  GroundLeaves* leaves;
  std::uint64_t* rays_culled;

  void visit(SkyNodeId node_id, bool culled) {
    const SkyNode& node = dome.node(node_id);
    const auto corners = mirrored(node.corners);
    bool behind = true;  // strictly, so that no leaf below has a corner in front
    for (const Vec3& c : corners) behind = behind && glm::dot(c, receiver.normal) < -1e-9;
    if (behind) return;
    culled = culled || cones.culled(node_id, node.level);
    if (culled && wholly_in_front(corners, receiver.normal)) {
      // Every leaf below has its corners and its moment in front: all its samples count.
      *rays_culled += subtree_samples(dome, node.level, receiver);
      return;
    }
    if (!dome.is_leaf(node_id)) {
      for (const SkyNodeId child : dome.children(node_id)) visit(child, culled);
      return;
    }
    if (!culled) {
      leaves->add(node_id, cones.rays_of(node.level));
      return;
    }
    // What ground() would have cast into the leaf.
    const Vec3& m = g1[node_id.value];
    if (corners_in_front(corners, receiver.normal) == 0 ||
        glm::dot(receiver.normal, Vec3(m.x, m.y, -m.z)) <= 0)
      return;
    *rays_culled += node_rays(receiver, corners, seed, id, node_id.value);
  }
};

// Sutherland–Hodgman: the part of a polygon with n·(x − p) ≥ 0.
std::vector<Vec3> clip_to_front(const std::vector<Vec3>& poly, const Vec3& p, const Vec3& n) {
  std::vector<Vec3> out;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec3& a = poly[k];
    const Vec3& b = poly[(k + 1) % poly.size()];
    const double da = glm::dot(n, a - p), db = glm::dot(n, b - p);
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (db >= 0)) out.push_back(a + (b - a) * (da / (da - db)));
  }
  return out;
}

}  // namespace

double point_to_triangle_form_factor(const Vec3& point, const Vec3& normal, const Vec3& a,
                                     const Vec3& b, const Vec3& c) {
  const std::vector<Vec3> poly = clip_to_front({a, b, c}, point, normal);
  if (poly.size() < 3) return 0;
  double sum = 0;
  for (std::size_t k = 0; k < poly.size(); ++k) {
    const Vec3 r0 = poly[k] - point;
    const Vec3 r1 = poly[(k + 1) % poly.size()] - point;
    const Vec3 cross = glm::cross(r0, r1);
    const double cross_len = glm::length(cross);
    if (cross_len <= 0) continue;
    const double angle = std::atan2(cross_len, glm::dot(r0, r1));
    sum += angle * glm::dot(normal, cross) / cross_len;
  }
  return std::abs(sum) / (2 * kPi);
}

Receiver patch_receiver(const PatchMesh& mesh, PatchId patch, int count) {
  const Patch& p = mesh[patch];
  std::vector<std::array<Vec3, 3>> tris{{mesh.vertices[p.vertices[0].value],
                                         mesh.vertices[p.vertices[1].value],
                                         mesh.vertices[p.vertices[2].value]}};
  for (int n = 4; n <= count; n *= 4) {
    std::vector<std::array<Vec3, 3>> finer;
    for (const auto& t : tris) {
      const Vec3 ab = (t[0] + t[1]) * 0.5, bc = (t[1] + t[2]) * 0.5, ca = (t[2] + t[0]) * 0.5;
      finer.push_back({t[0], ab, ca});
      finer.push_back({ab, t[1], bc});
      finer.push_back({ca, bc, t[2]});
      finer.push_back({ab, bc, ca});
    }
    tris = std::move(finer);
  }
  Receiver r;
  r.normal = p.normal;
  for (const auto& t : tris) r.points.push_back((t[0] + t[1] + t[2]) / 3.0);
  return r;
}

DirectLight::DirectLight(const RayScene& scene, const PatchMesh& mesh, const SkyDome& dome,
                         std::vector<PointLightSource> point_lights,
                         const std::function<MaterialId(PatchId)>& emitter_material,
                         const DirectLightSettings& settings)
    : scene_(scene),
      mesh_(mesh),
      dome_(dome),
      lights_(std::move(point_lights)),
      settings_(settings) {
  for (std::uint32_t i = 0; i < mesh.size(); ++i) {
    const MaterialId m = emitter_material(PatchId(i));
    if (m.valid()) emitter_patches_.emplace_back(PatchId(i), m);
  }
  // A uniform sky of unit luminance has m1 = ∫ ω dω.
  const CieSky uniform(5, Vec3(0, 0, 1), SkyScale::zenith_luminance(1.0));
  g1_ = sky_moments(dome, uniform).m1;
  sky_cones_ = node_cones(dome, false);
  ground_cones_ = node_cones(dome, true);
  if (settings.cull_openings) {
    culling_ = PortalCulling(scene, mesh);
    clearance_ = HalfSpaceClearance(mesh);
  }
}

ReceiverDirectLight DirectLight::compute(const Receiver& receiver, std::uint64_t id) const {
  CA_CHECK(!receiver.points.empty());
  ReceiverDirectLight out;
  const bool open = front_is_clear(receiver);
  // An open receiver needs no culling (and no parity rays to decide it).
  const ReceiverCulling cull = open ? ReceiverCulling() : culling_.for_receiver(receiver);
  out.path = open            ? ReceiverDirectLight::Path::Open
             : cull.active() ? ReceiverDirectLight::Path::Culled
                             : ReceiverDirectLight::Path::Traced;
  sky_tree(receiver, id, cull, open, &out);
  ground(receiver, id, cull, open, &out);
  emitters(receiver, &out);
  point_lights(receiver, &out);
  std::sort(out.sky.begin(), out.sky.end(), [](const SkyVisibility& a, const SkyVisibility& b) {
    return a.node != b.node ? a.node < b.node : a.glazing < b.glazing;
  });
  std::sort(out.terms.begin(), out.terms.end(), [](const DirectTerm& a, const DirectTerm& b) {
    if (a.source != b.source) return a.source < b.source;
    if (a.index != b.index) return a.index < b.index;
    return a.glazing < b.glazing;
  });
  return out;
}

bool DirectLight::front_is_clear(const Receiver& r) const {
  if (!settings_.cull_openings) return false;
  double eps = std::numeric_limits<double>::infinity();
  for (const Vec3& p : r.points) eps = std::min(eps, scene_.ray_epsilon(p));
  // A quarter of the smallest ray offset (precompute/half_space_clearance.h says why).
  return clearance_.clear(r.points[0], r.normal, 0.25 * eps);
}

void DirectLight::sky_tree(const Receiver& r, std::uint64_t id, const ReceiverCulling& cull,
                           bool open, ReceiverDirectLight* out) const {
  ConeFilter cones(cull, sky_cones_, dome_.leaf_level());
  TreeWalk walk{scene_, dome_, r, settings_.seed, id, cones, open, out};
  for (std::uint32_t k = 0; k < SkyDome::level_size(0); ++k) {
    const SkyNodeId root(SkyDome::first_id(0).value + k);
    const TreeWalk::Result result = walk.visit(root);
    if (result.state == TreeWalk::State::Uniform) out->sky.push_back({root, result.glazing, 1.0});
  }
}

void DirectLight::ground(const Receiver& r, std::uint64_t id, const ReceiverCulling& cull,
                         bool open, ReceiverDirectLight* out) const {
  // The ground's nodes are numbered after the sky's so that their rays differ.
  const std::uint64_t seed = settings_.seed ^ 0x6a09e667f3bcc909ull;
  GroundLeaves leaves;
  ConeFilter cones(cull, ground_cones_, dome_.leaf_level());
  GroundWalk walk{dome_, r, cones, g1_, seed, id, &leaves, &out->rays_culled};
  for (std::uint32_t k = 0; k < SkyDome::level_size(0); ++k)
    walk.visit(SkyNodeId(SkyDome::first_id(0).value + k), false);
  std::vector<std::pair<GlazingSymbol, double>> sums;
  for (std::size_t k = 0; k < leaves.nodes.size(); ++k) {
    const SkyNodeId leaf = leaves.nodes[k];
    const SkyNode& node = dome_.node(leaf);
    const auto corners = mirrored(node.corners);
    const Vec3& m = g1_[leaf.value];
    const double cosine = glm::dot(r.normal, Vec3(m.x, m.y, -m.z));
    if (corners_in_front(corners, r.normal) == 0 || cosine <= 0) continue;
    const Counts c =
        open ? unoccluded_counts(r, corners, seed, id, leaf.value, &out->rays_unoccluded)
             : cast_node(scene_, r, corners, seed, id, leaf.value, leaves.filter(k, cull),
                         &out->rays, &out->rays_culled);
    for (const auto& [symbol, count] : c.visible) {
      const double add = cosine * count / c.rays;
      auto it =
          std::find_if(sums.begin(), sums.end(), [&](const auto& s) { return s.first == symbol; });
      if (it == sums.end())
        sums.emplace_back(symbol, add);
      else
        it->second += add;
    }
  }
  for (auto& [symbol, value] : sums)
    out->terms.push_back({DirectTerm::Source::Ground, 0, symbol, value});
}

void DirectLight::emitters(const Receiver& r, ReceiverDirectLight* out) const {
  const double per_point = 1.0 / static_cast<double>(r.points.size());
  std::vector<DirectTerm> terms;
  for (const auto& [patch, material] : emitter_patches_) {
    const Patch& e = mesh_[patch];
    const Vec3& a = mesh_.vertices[e.vertices[0].value];
    const Vec3& b = mesh_.vertices[e.vertices[1].value];
    const Vec3& c = mesh_.vertices[e.vertices[2].value];
    for (const Vec3& p : r.points) {
      if (glm::dot(e.normal, p - e.centroid) <= 0) continue;  // the emitter faces away
      const double ff = point_to_triangle_form_factor(p, r.normal, a, b, c);
      if (ff <= 0) continue;
      const TracedRay t = scene_.trace_through_glazing(scene_.shadow_ray(p, r.normal, e.centroid));
      if (!t.hit.escaped()) continue;
      ++out->rays;
      terms.push_back({DirectTerm::Source::Emitter, material.value, t.glazing, ff * per_point});
    }
  }
  // Sum per (emitter material, glazing).
  std::sort(terms.begin(), terms.end(), [](const DirectTerm& x, const DirectTerm& y) {
    return x.index != y.index ? x.index < y.index : x.glazing < y.glazing;
  });
  for (const DirectTerm& t : terms) {
    if (!out->terms.empty() && out->terms.back().source == t.source &&
        out->terms.back().index == t.index && out->terms.back().glazing == t.glazing) {
      out->terms.back().coefficient += t.coefficient;
    } else {
      out->terms.push_back(t);
    }
  }
}

void DirectLight::point_lights(const Receiver& r, ReceiverDirectLight* out) const {
  const double per_point = 1.0 / static_cast<double>(r.points.size());
  for (std::uint32_t l = 0; l < lights_.size(); ++l) {
    std::vector<std::pair<GlazingSymbol, double>> sums;
    for (const Vec3& p : r.points) {
      const Vec3 to = lights_[l].position - p;
      const double distance = glm::length(to);
      if (distance <= 0) continue;
      const double cosine = glm::dot(r.normal, to) / distance;
      if (cosine <= 0) continue;
      ++out->rays;
      const TracedRay t =
          scene_.trace_through_glazing(scene_.shadow_ray(p, r.normal, lights_[l].position));
      if (!t.hit.escaped()) continue;
      const PointLightSource& light = lights_[l];
      const double shape = light.distribution ? light.distribution->relative(-to / distance) : 1.0;
      const double add = shape * cosine / (distance * distance) * per_point;
      auto it = std::find_if(sums.begin(), sums.end(),
                             [&](const auto& s) { return s.first == t.glazing; });
      if (it == sums.end())
        sums.emplace_back(t.glazing, add);
      else
        it->second += add;
    }
    std::sort(sums.begin(), sums.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    for (auto& [symbol, value] : sums)
      out->terms.push_back({DirectTerm::Source::PointLight, l, symbol, value});
  }
}

}  // namespace ca
