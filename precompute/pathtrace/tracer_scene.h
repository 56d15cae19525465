// The path tracer's own Embree BVH over the scene's triangles (not the patches): an
// independent reference must not share the radiosity path's ray casting (docs/pathtrace.md).
//
// Geometry is stored relative to the centre of the triangles' bounding box (so float keeps
// the millimetres at UTM-sized offsets); rays are given in world coordinates (double) and
// shifted in double before rounding. A ray leaving a surface starts kRelativeOffset × (scene
// half-diagonal + distance from the centre) off it along the normal, which clears the float
// rounding of the triangle it leaves.
#pragma once

#include <embree3/rtcore.h>

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "common/base/types.h"
#include "common/scene/scene.h"

namespace ca::pathtrace {

// One Embree device with an error callback that throws, and one committed scene. Move-only.
class TracerScene {
 public:
  // Every triangle of `scene.mesh`, with its material. Throws InputError for an empty mesh.
  explicit TracerScene(const Scene& scene, int threads = 0);
  ~TracerScene();
  TracerScene(TracerScene&& other) noexcept;
  TracerScene& operator=(TracerScene&& other) noexcept;
  TracerScene(const TracerScene&) = delete;
  TracerScene& operator=(const TracerScene&) = delete;

  struct Hit {
    std::uint32_t triangle = kNone;  // kNone: the ray left the scene
    double distance = std::numeric_limits<double>::infinity();
    bool front = false;  // arrived on the triangle's normal side
    bool escaped() const { return triangle == kNone; }
  };
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

  // The closest triangle along unit `direction` from `origin` within (0, max_distance).
  Hit closest(const Vec3& origin, const Vec3& direction,
              double max_distance = std::numeric_limits<double>::infinity()) const;

  std::size_t size() const { return normal_.size(); }
  const Vec3& normal(std::uint32_t t) const { return normal_[t]; }  // unit, front side
  double area(std::uint32_t t) const { return area_[t]; }
  MaterialId material(std::uint32_t t) const { return material_[t]; }
  // The triangle's corners, world frame.
  std::array<Vec3, 3> corners(std::uint32_t t) const;

  // The offset for rays leaving `point` (metres).
  double offset(const Vec3& point) const;
  // `point` moved off its surface to the side of `side_normal` (the side the ray goes to).
  Vec3 lift(const Vec3& point, const Vec3& side_normal) const {
    return point + side_normal * offset(point);
  }
  const Vec3& centre() const { return centre_; }
  double half_diagonal() const { return half_diagonal_; }

 private:
  void release() noexcept;

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  Vec3 centre_;
  double half_diagonal_ = 0;
  std::vector<Vec3> positions_;
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<Vec3> normal_;
  std::vector<double> area_;
  std::vector<MaterialId> material_;
};

}  // namespace ca::pathtrace
