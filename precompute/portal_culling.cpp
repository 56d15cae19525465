#include "precompute/portal_culling.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "precompute/direct_light.h"

namespace ca {

namespace {

// Margin on every cone (radians): rounding of directions, corners and distances.
constexpr double kMarginRadians = 1e-3;
// Parity rays: two fixed directions off every axis and every diagonal of a model.
const Vec3 kParityDirections[2] = {glm::normalize(Vec3(0.2871, 0.8139, 0.5051)),
                                   glm::normalize(Vec3(-0.6113, -0.3187, 0.7243))};

// Möller–Trumbore in double: whether the ray o + t d, t > 0, meets the triangle.
bool ray_meets_triangle(const Vec3& o, const Vec3& d, const std::array<Vec3, 3>& t) {
  const Vec3 e1 = t[1] - t[0], e2 = t[2] - t[0];
  const Vec3 p = glm::cross(d, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-300) return false;
  const Vec3 s = o - t[0];
  const double u = glm::dot(s, p) / det;
  if (u < 0 || u > 1) return false;
  const Vec3 q = glm::cross(s, e1);
  const double v = glm::dot(d, q) / det;
  if (v < 0 || u + v > 1) return false;
  return glm::dot(e2, q) / det > 0;
}

// Whether most of 16 probe rays from the patch's centroid (the normal and rings at 30°, 60° and
// 80° from it) escape through nothing at all: the outside of a building, not a room's wall
// that sees the sky through a hole.
bool exterior(const RayScene& scene, const Patch& p) {
  const Vec3 n = p.normal;
  const Vec3 helper = std::abs(n.x) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  const Vec3 u = glm::normalize(glm::cross(n, helper)), v = glm::cross(n, u);
  int escaped = 0, probes = 0;
  auto probe = [&](const Vec3& d) {
    ++probes;
    if (scene.closest_hit(scene.spawn_ray(p.centroid, n, glm::normalize(d))).escaped()) ++escaped;
  };
  probe(n);
  const double tilts[3] = {30 * kDegree, 60 * kDegree, 80 * kDegree};
  for (int ring = 0; ring < 3; ++ring)
    for (int k = 0; k < 5; ++k) {
      const double phi = 2 * kPi * (k + 0.5 * ring) / 5;
      probe(std::cos(tilts[ring]) * n +
            std::sin(tilts[ring]) * (std::cos(phi) * u + std::sin(phi) * v));
    }
  return 2 * escaped > probes;
}

}  // namespace

ReceiverCulling::ReceiverCulling(const std::vector<Cone>& cones) : active_(true) {
  for (const Cone& c : cones) {
    CA_CHECK(c.everywhere || (c.half_angle >= 0 && c.half_angle <= kPi / 2));
    CA_CHECK(c.reach > 0);
    axes_.push_back(c.axis);
    cos_.push_back(c.everywhere ? -1.0 : std::cos(c.half_angle));
    sin_.push_back(c.everywhere ? 0.0 : std::sin(c.half_angle));
    centres_.push_back(c.centre);
    reach2_.push_back(c.reach * c.reach);
    everywhere_.push_back(c.everywhere);
  }
}

bool ReceiverCulling::culled(const Vec3& axis, double half_angle) const {
  if (!active_) return false;
  if (half_angle > kPi / 2) return false;
  const double ca = std::cos(half_angle), sa = std::sin(half_angle);
  for (std::size_t k = 0; k < axes_.size(); ++k) {
    // The cones meet when the angle between the axes is at most a + b (both ≤ π/2, so
    // cos is decreasing on [0, a + b] ⊂ [0, π]).
    if (everywhere_[k] || glm::dot(axis, axes_[k]) >= ca * cos_[k] - sa * sin_[k]) return false;
  }
  return true;
}

bool ReceiverCulling::culled(const NodeCone& node, std::span<const std::uint32_t> candidates,
                             std::vector<std::uint32_t>* overlapping) const {
  overlapping->clear();
  if (!active_ || node.cos < 0) {
    overlapping->assign(candidates.begin(), candidates.end());
    return false;
  }
  for (const std::uint32_t k : candidates)
    if (everywhere_[k] || glm::dot(node.axis, axes_[k]) >= node.cos * cos_[k] - node.sin * sin_[k])
      overlapping->push_back(k);
  return overlapping->empty();
}

bool ReceiverCulling::misses(const Vec3& origin, const Vec3& direction,
                             std::span<const std::uint32_t> candidates) const {
  if (!active_) return false;
  for (const std::uint32_t k : candidates) {
    const Vec3 to = centres_[k] - origin;
    const double distance2 = glm::dot(to, to);
    if (distance2 <= reach2_[k]) return false;  // the origin is within its reach
    // The ray meets the ball when the sphere lies ahead and the line passes within reach of
    // its centre (the cross product: no cancellation for a far sphere).
    if (glm::dot(to, direction) <= 0) continue;
    const Vec3 off = glm::cross(to, direction);
    if (glm::dot(off, off) <= reach2_[k]) return false;
  }
  return true;
}

PortalCulling::PortalCulling(const RayScene& scene, const PatchMesh& mesh)
    : scene_(&scene), envelope_(mesh.size()), enabled_(true) {
  for (std::uint32_t i = 0; i < mesh.size(); ++i)
    envelope_[i] = scene.is_glazing(PatchId(i)) || !exterior(scene, mesh.patches[i]);
  openings_ = find_openings(
      mesh, [&](PatchId p) { return scene.is_glazing(p); },
      [&](PatchId p) { return envelope_[p.value]; });
}

int PortalCulling::crossings(const Vec3& origin, const Vec3& direction) const {
  int count = 0;
  for (const auto& cap : openings_.caps)
    count += ray_meets_triangle(origin, direction, cap) ? 1 : 0;
  Ray ray{origin, direction};
  for (std::size_t pass = 0; pass <= scene_->size(); ++pass) {
    const RayHit hit = scene_->closest_hit(ray);
    if (hit.escaped()) return count;
    count += envelope_[hit.patch.value] ? 1 : 0;
    const Vec3 at = origin + hit.distance * direction;
    // Past this surface; coplanar neighbours at the same distance count once.
    ray.tnear = hit.distance + 4 * scene_->ray_epsilon(at);
  }
  throw InternalError("PortalCulling: more crossings than patches");
}

bool PortalCulling::inside(const Vec3& origin) const {
  if (!enabled_) return false;
  for (const Vec3& d : kParityDirections)
    if (crossings(origin, d) % 2 == 0) return false;
  return true;
}

ReceiverCulling PortalCulling::for_receiver(const Receiver& r) const {
  if (!enabled_) return {};
  // The ray origins, as cast_node spawns them towards the front.
  std::vector<Vec3> origins;
  for (const Vec3& p : r.points) origins.push_back(scene_->spawn_ray(p, r.normal, r.normal).origin);
  for (const Vec3& o : origins)
    if (!inside(o)) return {};
  Vec3 centre(0);
  for (const Vec3& o : origins) centre += o;
  centre /= static_cast<double>(origins.size());
  double rho = 0;
  for (const Vec3& o : origins) rho = std::max(rho, glm::length(o - centre));
  rho = rho * (1 + 1e-9) + scene_->ray_epsilon(centre);
  std::vector<ReceiverCulling::Cone> cones;
  for (const Opening& op : openings_.openings) {
    const Vec3 to = op.centre - centre;
    const double radius = op.radius * (1 + 1e-9) + scene_->ray_epsilon(op.centre);
    const double reach = rho + radius;
    // For single rays: the sphere grown by the cones' angular margin at the farthest origin.
    const double ray_reach = radius + kMarginRadians * (glm::length(to) + rho);
    // Wholly behind the receiver's plane: no ray in front of it gets there.
    if (glm::dot(r.normal, to) < -reach) continue;
    const double distance = glm::length(to);
    const double half = distance <= reach ? kPi : std::asin(reach / distance) + kMarginRadians;
    // Near or within it, seen over a hemisphere or more: it keeps every node.
    if (half > kPi / 2)
      cones.push_back({r.normal, 0, op.centre, ray_reach, true});
    else
      cones.push_back({to / distance, half, op.centre, ray_reach});
  }
  return ReceiverCulling(cones);
}

std::vector<ReceiverCulling::NodeCone> node_cones(const SkyDome& dome, bool ground) {
  std::vector<ReceiverCulling::NodeCone> out;
  out.reserve(dome.size());
  const std::vector<double> half = node_half_angles(dome);
  for (const SkyNode& n : dome.nodes()) {
    const double a = half[out.size()];
    const Vec3 axis = ground ? Vec3(n.centre.x, n.centre.y, -n.centre.z) : n.centre;
    if (a > kPi / 2)
      out.push_back({axis, -1, 0});
    else
      out.push_back({axis, std::cos(a), std::sin(a)});
  }
  return out;
}

std::vector<double> node_half_angles(const SkyDome& dome) {
  std::vector<double> out;
  out.reserve(dome.size());
  for (const SkyNode& n : dome.nodes()) {
    double a = 0;
    for (const Vec3& c : n.corners)
      a = std::max(a, std::acos(std::clamp(glm::dot(n.centre, c), -1.0, 1.0)));
    out.push_back(a);
  }
  return out;
}

}  // namespace ca
