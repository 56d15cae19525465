// Ray casting against the patches with Embree 3: RAII handles, closest hits, rays that pass
// through glazing (docs/method.md) and thread-parallel batches.
//
// Precision far from the origin (docs/extremes.md). Embree stores float vertices; a building at
// UTM-sized offsets (5e5 m) would keep only ~3 cm in float. The scene is therefore stored
// RELATIVE to a scene origin, the centre of the patches' bounding box: the double world
// positions are shifted in double, then rounded to float. Rays are given in world
// coordinates (double) and shifted by the same origin before they are rounded, so all float
// magnitudes are at most the scene's size and the offset costs no precision.
//
// Ray offsets. A float coordinate of magnitude m is off by up to 2^-24 m, and Embree's
// triangle test adds a few ulps. A ray that leaves a surface at point p starts at
//     p + eps(p) n,     eps(p) = 2^-20 (R + |p - origin|),
// with n the surface normal on the side the ray goes to and R the bounding box's half
// diagonal: 8 float ulps of the largest coordinate that can occur, relative to the scene
// and not to the world. Such rays use tnear = 0: the offset already clears the surface, and
// a larger tnear would skip geometry close to the start (the neighbouring wall in a corner).
#pragma once

#include <embree3/rtcore.h>

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/base/parallel.h"
#include "common/base/types.h"
#include "common/scene/patches.h"

namespace ca {

// An error reported by Embree, with its code's name and Embree's message.
class EmbreeError : public std::runtime_error {
 public:
  explicit EmbreeError(const std::string& message) : std::runtime_error(message) {}
};

// Owns an RTCDevice. The error function is registered at creation: every Embree error on
// this device (from any thread) is thrown as EmbreeError out of the failing call.
class RayDevice {
 public:
  // `config`: Embree's device configuration string ("threads=2", "verbose=1"); empty for
  // the defaults.
  explicit RayDevice(const std::string& config = "");
  ~RayDevice();
  RayDevice(RayDevice&& other) noexcept;
  RayDevice& operator=(RayDevice&& other) noexcept;
  RayDevice(const RayDevice&) = delete;
  RayDevice& operator=(const RayDevice&) = delete;

  RTCDevice get() const { return device_; }
  // Throws EmbreeError if Embree recorded an error on this thread since the last check
  // (errors the error function could not throw, e.g. inside Embree's own build threads).
  void check(const char* what) const;

 private:
  RTCDevice device_ = nullptr;
};

// Owns an RTCScene (and keeps its device alive with a reference of its own).
class SceneHandle {
 public:
  SceneHandle() = default;
  explicit SceneHandle(const RayDevice& device);
  ~SceneHandle();
  SceneHandle(SceneHandle&& other) noexcept;
  SceneHandle& operator=(SceneHandle&& other) noexcept;
  SceneHandle(const SceneHandle&) = delete;
  SceneHandle& operator=(const SceneHandle&) = delete;

  RTCScene get() const { return scene_; }

 private:
  void reset() noexcept;
  RTCScene scene_ = nullptr;
  RTCDevice device_ = nullptr;
};

// A ray in the world frame. `direction` must be unit length, so t is in metres.
struct Ray {
  Vec3 origin;
  Vec3 direction;
  double tnear = 0;
  double tfar = std::numeric_limits<double>::infinity();
};

struct RayHit {
  PatchId patch;  // invalid(): the ray escaped (to the sky or the ground)
  double distance = std::numeric_limits<double>::infinity();  // metres along the ray
  bool front = false;  // the ray arrived on the patch's normal side
  bool escaped() const { return !patch.valid(); }
};

// How often one glazing material was crossed.
struct GlazingCrossing {
  MaterialId material;
  std::uint32_t count = 0;
  auto operator<=>(const GlazingCrossing&) const = default;
};

// The glazing a ray passed through, as the monomial Π τ_m^count: two panes of the same
// glass are {(glass, 2)}, i.e. τ_glass². Sorted by material, counts > 0; empty: no glazing.
// Ordered (lexicographically) so that it can key sorted rows.
class GlazingSymbol {
 public:
  void add(MaterialId material, std::uint32_t times = 1);
  const std::vector<GlazingCrossing>& crossings() const { return crossings_; }
  bool empty() const { return crossings_.empty(); }
  std::uint32_t total_crossings() const;
  std::uint32_t crossings_of(MaterialId material) const;
  // Π τ_m^count with the given transmittances.
  double evaluate(const std::function<double(MaterialId)>& transmittance) const;
  auto operator<=>(const GlazingSymbol&) const = default;

 private:
  std::vector<GlazingCrossing> crossings_;
};

// The first opaque patch along a ray (or its escape), and the glazing it crossed on the way.
struct TracedRay {
  RayHit hit;
  GlazingSymbol glazing;
};

// The patches of a PatchMesh as one Embree triangle geometry whose primID is the PatchId.
// Immutable after construction, so every query may be called from many threads at once.
class RayScene {
 public:
  // `is_glazing(material)`: true for materials rays pass through (MaterialKind::Glazing).
  RayScene(const RayDevice& device, const PatchMesh& mesh,
           const std::function<bool(MaterialId)>& is_glazing);
  // Every patch opaque.
  RayScene(const RayDevice& device, const PatchMesh& mesh);

  std::size_t size() const { return normals_.size(); }
  // Centre of the bounding box: the float scene is stored relative to it.
  const Vec3& origin() const { return origin_; }
  // Half diagonal of the bounding box (at least 1e-6 m).
  double extent() const { return extent_; }
  bool is_glazing(PatchId patch) const { return glazing_[patch.value].valid(); }
  // The glazing material of a patch, invalid() for an opaque one.
  MaterialId glazing_material(PatchId patch) const { return glazing_[patch.value]; }
  const Vec3& normal(PatchId patch) const { return normals_[patch.value]; }

  // eps(p) of the header comment, in metres.
  double ray_epsilon(const Vec3& point) const;
  // A ray leaving a surface point with normal `normal` towards unit `direction`, offset by
  // eps(point) to the side the direction points to.
  Ray spawn_ray(const Vec3& point, const Vec3& normal, const Vec3& direction) const;
  // A shadow ray from a surface point (normal `normal`) to `target`: spawned as above, aimed
  // from the offset origin, and ending kShadowEndEpsilons · eps(target) short of the target,
  // measured from that origin. Whatever it hits lies between the two ends, never the
  // target's own surface (a lamp, or the ceiling a point light sits on) within rounding.
  Ray shadow_ray(const Vec3& point, const Vec3& normal, const Vec3& target) const;

  // Closest patch along the ray in [tnear, tfar], glazing included.
  RayHit closest_hit(const Ray& ray) const;
  // Whether anything (glazing included) lies along the ray in [tnear, tfar].
  bool occluded(const Ray& ray) const;
  // Passes through glazing patches (either side) and stops at the first opaque one. A
  // surface less than eps behind a crossed pane counts as part of that pane's crossing.
  TracedRay trace_through_glazing(const Ray& ray) const;
  // trace_through_glazing for each ray, `threads` threads (0: all hardware threads).
  std::vector<TracedRay> trace_batch(std::span<const Ray> rays, int threads = 0) const;

 private:
  SceneHandle scene_;
  Vec3 origin_;
  double extent_ = 0;
  std::vector<Vec3> normals_;        // per patch, world frame
  std::vector<MaterialId> glazing_;  // per patch; invalid(): opaque
};

}  // namespace ca
