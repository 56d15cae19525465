// Direct light per receiver (patch or sensor), docs/method.md:
// - the sky visibility tree over the dome hierarchy: fully visible nodes and fully blocked
//   ones stop, mixed ones descend, leaves keep their visible fraction; every entry knows the
//   glazing it is seen through;
// - the ground below the horizon: the cosine-weighted visible solid angle of the lower
//   hemisphere (one light variable, uniform radiance);
// - emitters: the point-to-polygon form factor (Lambert's contour integral) of every emitter
//   patch, clipped to the receiver's horizon, times its visibility;
// - point lights: cos θ / r² times visibility times the luminaire's relative intensity
//   towards the point (1 for an isotropic light), averaged over the receiver's points.
//
// Rays leave several stratified points of a patch (one point for a sensor, then several
// jittered rays per leaf instead): visibility fractions average over them. Every random
// number comes from a hash of (seed, receiver, node, sample), so results do not depend on
// threads, ranks or order.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "common/base/types.h"
#include "common/light/photometry.h"
#include "common/light/sky_dome.h"
#include "precompute/half_space_clearance.h"
#include "precompute/portal_culling.h"
#include "precompute/ray_scene.h"

namespace ca {

// Points and normal of one receiver.
struct Receiver {
  std::vector<Vec3> points;  // on the surface (the ray offset is added here)
  Vec3 normal;               // unit
  int rays_per_point = 1;    // jittered rays per point and leaf (sensors use several)
};

// Receivers for a patch: `count` stratified points (1, 4, 16, ...: 4^k subdivision centroids;
// other counts round down to the nearest such number).
Receiver patch_receiver(const PatchMesh& mesh, PatchId patch, int count);

// One stop of a visibility tree, before monomials are numbered. `weight` is the visible
// fraction times the transmittance of any fixed glazing crossed.
struct SkyVisibility {
  SkyNodeId node;
  GlazingSymbol glazing;
  double fraction = 0;
};

// A direct light term of bounce 0 other than the sky: ground, emitter, point light.
struct DirectTerm {
  enum class Source : std::uint8_t { Ground, Emitter, PointLight };
  Source source = Source::Ground;
  std::uint32_t index = 0;  // emitter: MaterialId value; point light: its index
  GlazingSymbol glazing;
  double coefficient = 0;  // ground: ∫ cos dω (sr); emitter: form factor; point: cos/r² (1/m²)
};

struct ReceiverDirectLight {
  std::vector<SkyVisibility> sky;  // sorted by node
  std::vector<DirectTerm> terms;   // sorted by (source, index, glazing)
  std::uint64_t rays = 0;
  // Rays not cast because their dome node, or the ray itself, meets no opening
  // (precompute/portal_culling.h): exactly the rays that would have been cast there, all of
  // which would have been blocked.
  std::uint64_t rays_culled = 0;
  // Rays not cast because nothing lies in front of the receiver (HalfSpaceClearance): exactly
  // the rays that would have been cast, all of which would have escaped through no glazing.
  std::uint64_t rays_unoccluded = 0;
  // How its sky and ground were found: every node traced, culled through the openings, or
  // with nothing in front of it (the report's `direct_receivers`); None for a receiver never
  // computed (a pane: rays pass through it).
  enum class Path : std::uint8_t { None, Traced, Culled, Open };
  Path path = Path::None;
};

struct PointLightSource {
  Vec3 position;
  // 4π I(d) / Φ towards unit direction d (common/light/photometry.h); null: isotropic.
  std::shared_ptr<const LuminaireDistribution> distribution;
};

struct DirectLightSettings {
  std::uint64_t seed = 0xd1ec7;
  // Skip the dome nodes (sky and ground) an interior receiver cannot see through any opening,
  // and take the nodes of a receiver with nothing in front of it as visible with no ray.
  bool cull_openings = true;
};

class DirectLight {
 public:
  // `emitter_material(patch)`: the emitter material of a patch, invalid() if it emits nothing.
  DirectLight(const RayScene& scene, const PatchMesh& mesh, const SkyDome& dome,
              std::vector<PointLightSource> point_lights,
              const std::function<MaterialId(PatchId)>& emitter_material,
              const DirectLightSettings& settings);

  // `id` only seeds the random numbers (patch id, or sensor id + a sensor offset).
  ReceiverDirectLight compute(const Receiver& receiver, std::uint64_t id) const;

  // ∫ ω dω over each dome node (radiance 1): n·g1 is the irradiance of a unit-radiance node
  // fully in front of a plane of normal n. Mirrored (z → −z) for the ground.
  const std::vector<Vec3>& geometric_moments() const { return g1_; }
  // The openings and the culling (disabled with cull_openings false).
  const PortalCulling& culling() const { return culling_; }

 private:
  // Whether nothing of the scene lies in front of the receiver (then `open` below).
  bool front_is_clear(const Receiver& r) const;
  void sky_tree(const Receiver& r, std::uint64_t id, const ReceiverCulling& cull, bool open,
                ReceiverDirectLight* out) const;
  void ground(const Receiver& r, std::uint64_t id, const ReceiverCulling& cull, bool open,
              ReceiverDirectLight* out) const;
  void emitters(const Receiver& r, ReceiverDirectLight* out) const;
  void point_lights(const Receiver& r, ReceiverDirectLight* out) const;

  const RayScene& scene_;
  const PatchMesh& mesh_;
  const SkyDome& dome_;
  std::vector<PointLightSource> lights_;
  std::vector<std::pair<PatchId, MaterialId>> emitter_patches_;
  DirectLightSettings settings_;
  std::vector<Vec3> g1_;
  // Per node: its cone about its centre, and about its centre mirrored (the ground's).
  std::vector<ReceiverCulling::NodeCone> sky_cones_, ground_cones_;
  PortalCulling culling_;
  HalfSpaceClearance clearance_;
};

// Point-to-triangle form factor from a point with unit normal n (Lambert): the fraction of
// the point's cosine-weighted hemisphere the triangle covers, clipped to n·(x − p) ≥ 0.
double point_to_triangle_form_factor(const Vec3& point, const Vec3& normal, const Vec3& a,
                                     const Vec3& b, const Vec3& c);

}  // namespace ca
