// Which dome directions a receiver can see the sky or the ground through (docs/method.md,
// "Direct light"): only those that meet an opening of the envelope (precompute/openings.h),
// and only when the receiver is inside the envelope. Everything else is blocked with no ray.
//
// The envelope: every patch but the exterior ones, those from which most of 16 probe rays
// escape through nothing at all; glazing always belongs to it. So a
// thick wall's inner surface, reveals and panes enclose the room, and the facade's window
// holes become the openings. Any envelope would be correct (openings.h); this one is tight.
//
// Conservative by construction. A receiver is cullable only when each of its ray origins is
// inside the closed surface (envelope + caps) by two parity rays in different directions. The
// origins lie in a ball (centre c, radius ρ); an opening in a ball (q, r) is seen from them
// within the cone of axis q − c and half-angle asin((ρ + r)/|q − c|); a dome node lies in the
// cone of its centre and the largest angle to its corners. A node is culled only when its
// cone misses every opening's cone by a margin, so no ray into it can cross an opening.
// Within a node that is not culled, a single ray is skipped when the ray itself misses every
// opening sphere the node's cone meets (ReceiverCulling::misses): the same argument for one
// origin and one direction instead of a ball and a cone.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/base/types.h"
#include "common/light/sky_dome.h"
#include "precompute/openings.h"
#include "precompute/ray_scene.h"

namespace ca {

struct Receiver;

// The cones of one receiver.
class ReceiverCulling {
 public:
  // Culls nothing.
  ReceiverCulling() = default;
  // One cone per opening sphere: unit axis, half-angle (the margin included), and the sphere
  // itself (centre, and its reach: its radius with the ray offset and the angular margin at
  // the farthest ray origin included). A sphere near the receiver, seen over a hemisphere or
  // more, meets every node (`everywhere`): no node is culled, single rays still are.
  struct Cone {
    Vec3 axis;
    double half_angle = 0;
    Vec3 centre;
    double reach = 0;
    bool everywhere = false;
  };
  explicit ReceiverCulling(const std::vector<Cone>& cones);

  bool active() const { return active_; }
  // How many opening cones there are; they are numbered 0..cones() − 1.
  std::uint32_t cones() const { return static_cast<std::uint32_t>(axes_.size()); }
  // Whether no direction within `half_angle` of unit `axis` meets an opening.
  bool culled(const Vec3& axis, double half_angle) const;
  // A node's cone for the test below: its unit axis and the cosine and sine of its half-angle.
  struct NodeCone {
    Vec3 axis;
    double cos = 1, sin = 0;
  };
  // The same among the opening cones `candidates` only; `overlapping` receives those that
  // meet the node's cone. Every direction of a node lies in its parent's spherical triangle,
  // so within its parent's cone: an opening cone that misses the parent's cone misses all of
  // the children's directions. The dome walks therefore pass each node's list down to its
  // children, and a node is tested against the openings near its parent, not all of them.
  bool culled(const NodeCone& node, std::span<const std::uint32_t> candidates,
              std::vector<std::uint32_t>* overlapping) const;
  // Whether the ray from `origin` (one of the receiver's ray origins) along unit `direction`
  // misses every sphere of the opening cones `candidates` by a margin; with candidates those
  // a node's cone meets, a ray into that node that misses them cannot cross an opening.
  bool misses(const Vec3& origin, const Vec3& direction,
              std::span<const std::uint32_t> candidates) const;

 private:
  bool active_ = false;
  std::vector<Vec3> axes_;         // unit, towards each opening sphere in front of the receiver
  std::vector<double> cos_, sin_;  // of its cone's half-angle (the margin included)
  std::vector<Vec3> centres_;      // of each opening sphere
  std::vector<double> reach2_;     // the square of its reach
  std::vector<bool> everywhere_;   // the cone meets every node
};

class PortalCulling {
 public:
  // Culls nothing (the rays as without culling).
  PortalCulling() = default;
  // Finds the envelope and its openings.
  PortalCulling(const RayScene& scene, const PatchMesh& mesh);

  const Openings& openings() const { return openings_; }
  bool in_envelope(PatchId patch) const { return envelope_[patch.value]; }
  bool enabled() const { return enabled_; }
  ReceiverCulling for_receiver(const Receiver& receiver) const;

  // Whether a ray origin is inside the closed surface: every one of two parity rays crosses
  // it an odd number of times. Public for the tests.
  bool inside(const Vec3& origin) const;

 private:
  int crossings(const Vec3& origin, const Vec3& direction) const;

  const RayScene* scene_ = nullptr;
  std::vector<bool> envelope_;  // per patch
  Openings openings_;
  bool enabled_ = false;
};

// The half-angle of every node's cone about its centre, indexed by SkyNodeId::value.
std::vector<double> node_half_angles(const SkyDome& dome);
// Every node's cone (its centre mirrored below the horizon with `ground`), for
// ReceiverCulling::culled; a node wider than a hemisphere gets the cosine −1.
std::vector<ReceiverCulling::NodeCone> node_cones(const SkyDome& dome, bool ground);

}  // namespace ca
