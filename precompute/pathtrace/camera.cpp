#include "precompute/pathtrace/camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "common/base/error.h"

namespace ca::pathtrace {

namespace {

struct Box {
  Vec3 lo{std::numeric_limits<double>::max()}, hi{std::numeric_limits<double>::lowest()};
  Vec3 centre() const { return 0.5 * (lo + hi); }
  Vec3 size() const { return hi - lo; }
};

Box box_of(const Scene& scene) {
  Box b;
  for (const Mesh::Triangle& t : scene.mesh.triangles)
    for (std::uint32_t v : t.v) {
      b.lo = glm::min(b.lo, scene.mesh.positions[v]);
      b.hi = glm::max(b.hi, scene.mesh.positions[v]);
    }
  if (scene.mesh.triangles.empty()) b.lo = b.hi = Vec3(0);
  return b;
}

double exit_distance(const Box& b, const Vec3& p, const Vec3& d) {
  double t = std::numeric_limits<double>::max();
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12) t = std::min(t, (b.hi[k] - p[k]) / d[k]);
    if (d[k] < -1e-12) t = std::min(t, (b.lo[k] - p[k]) / d[k]);
  }
  return std::max(0.0, t);
}

// The viewer's default: inside the room looking at its windows (area-weighted centre and
// normal of the glazing, looking horizontally, from 70 % of the deeper side's depth).
bool looking_at_windows(const Scene& scene, const Box& b, Vec3* eye, Vec3* target) {
  Vec3 centre(0), normal(0);
  double area = 0;
  for (const Mesh::Triangle& t : scene.mesh.triangles) {
    if (scene.materials[t.material.value].kind != MaterialKind::Glazing) continue;
    const Vec3 &p0 = scene.mesh.positions[t.v[0]], &p1 = scene.mesh.positions[t.v[1]],
               &p2 = scene.mesh.positions[t.v[2]];
    const Vec3 c = glm::cross(p1 - p0, p2 - p0);
    const double a = 0.5 * glm::length(c);
    if (!(a > 0)) continue;
    centre += (p0 + p1 + p2) / 3.0 * a;
    normal += c / (2 * a) * a;
    area += a;
  }
  if (!(area > 0) || glm::length(normal) <= 1e-9 * area) return false;
  centre /= area;
  Vec3 n = glm::normalize(normal);
  n.z = 0;
  if (glm::length(n) < 1e-6) return false;
  n = glm::normalize(n);
  if (exit_distance(b, centre, -n) > exit_distance(b, centre, n)) n = -n;
  *eye = centre + n * (0.7 * exit_distance(b, centre, n));
  *target = centre;
  return true;
}

}  // namespace

PinholeCamera::PinholeCamera(const Scene& scene, const ViewSpec& view, int width, int height)
    : width_(width), height_(height) {
  CA_CHECK(width > 0 && height > 0);
  const double aspect = static_cast<double>(width) / height;
  const Box b = box_of(scene);
  const Vec3 size = b.size();
  const double radius = 0.5 * glm::length(size) + 1e-3;
  auto side = [&](const Vec3& from, double w, double h) {
    orthographic_ = true;
    eye_ = b.centre() + from * (2 * radius);
    target_ = b.centre();
    half_height_ = 0.55 * std::max(h, w / aspect);
  };
  if (view.kind == "elevation-north") {
    side({0, 1, 0}, size.x, size.z);
  } else if (view.kind == "elevation-south") {
    side({0, -1, 0}, size.x, size.z);
  } else if (view.kind == "elevation-east") {
    side({1, 0, 0}, size.y, size.z);
  } else if (view.kind == "elevation-west") {
    side({-1, 0, 0}, size.y, size.z);
  } else if (view.kind == "plan") {
    side({0, 0, 1}, size.x, size.y);
    up_ = {0, 1, 0};  // north up
  } else if (view.kind == "perspective") {
    if (!(view.fov_y_deg > 0 && view.fov_y_deg < 180))
      throw InputError("--fov: the vertical field of view must lie in (0, 180) degrees");
    fov_y_deg_ = view.fov_y_deg;
    if (!view.eye || !view.target) {
      if (!looking_at_windows(scene, b, &eye_, &target_)) {
        target_ = b.centre();
        eye_ = b.centre() + glm::normalize(Vec3(1, -1.3, 0.9)) *
                                (radius / std::tan(0.5 * view.fov_y_deg * kDegree));
      }
    }
    if (view.eye) eye_ = *view.eye;
    if (view.target) target_ = *view.target;
    if (glm::length(eye_ - target_) < 1e-9)
      throw InputError("--camera and --target are the same point");
    if (glm::length(glm::cross(target_ - eye_, up_)) < 1e-9 * glm::length(target_ - eye_))
      up_ = {0, 1, 0};
  } else {
    throw InputError("--view: \"" + view.kind +
                     "\" is not one of perspective, elevation-north, elevation-east, "
                     "elevation-south, elevation-west, plan");
  }
  // glm::lookAt's frame: forward f, right s = f × up, image up u = s × f.
  forward_ = glm::normalize(target_ - eye_);
  right_ = glm::normalize(glm::cross(forward_, up_));
  image_up_ = glm::cross(right_, forward_);
}

CameraRay PinholeCamera::ray(double x, double y) const {
  const double aspect = static_cast<double>(width_) / height_;
  const double nx = 2 * x / width_ - 1, ny = 1 - 2 * y / height_;
  if (orthographic_) {
    const Vec3 o = eye_ + right_ * (nx * half_height_ * aspect) + image_up_ * (ny * half_height_);
    return {o, forward_};
  }
  const double t = std::tan(0.5 * fov_y_deg_ * kDegree);
  return {eye_, glm::normalize(forward_ + right_ * (nx * t * aspect) + image_up_ * (ny * t))};
}

}  // namespace ca::pathtrace
