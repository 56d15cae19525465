#include "viewer/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <limits>

#include "common/base/error.h"

namespace ca {

namespace {

struct Bounds {
  Vec3 lo{std::numeric_limits<double>::max()}, hi{std::numeric_limits<double>::lowest()};
  Vec3 centre() const { return (lo + hi) * 0.5; }
  Vec3 size() const { return hi - lo; }
};

Bounds bounds(const Model& model) {
  Bounds b;
  for (const Vec3& v : model.vertices) {
    b.lo = glm::min(b.lo, v);
    b.hi = glm::max(b.hi, v);
  }
  if (model.vertices.empty()) b.lo = b.hi = Vec3(0);
  return b;
}

// Distance from p along unit d to where it leaves the box.
double exit_distance(const Bounds& b, const Vec3& p, const Vec3& d) {
  double t = std::numeric_limits<double>::max();
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12) t = std::min(t, (b.hi[k] - p[k]) / d[k]);
    if (d[k] < -1e-12) t = std::min(t, (b.lo[k] - p[k]) / d[k]);
  }
  return std::max(0.0, t);
}

Camera looking_at_windows(const Model& model, const Bounds& b, bool* found) {
  Vec3 centre(0), normal(0);
  double area = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i)
    if (model.materials[model.patch_material[i]].kind == MaterialKind::Glazing) {
      centre += model.patch_centroid[i] * model.patch_area[i];
      normal += model.patch_normal[i] * model.patch_area[i];
      area += model.patch_area[i];
    }
  Camera c;
  *found = area > 0 && glm::length(normal) > 1e-9 * area;
  if (!*found) return c;
  centre /= area;
  Vec3 n = glm::normalize(normal);
  n.z = 0;  // look horizontally
  if (glm::length(n) < 1e-6) {
    *found = false;
    return c;
  }
  n = glm::normalize(n);
  if (exit_distance(b, centre, -n) > exit_distance(b, centre, n)) n = -n;
  c.eye = centre + n * (0.7 * exit_distance(b, centre, n));
  c.target = centre;
  return c;
}

}  // namespace

ViewKind parse_view_kind(const std::string& name) {
  if (name == "perspective") return ViewKind::Perspective;
  if (name == "elevation-north") return ViewKind::ElevationNorth;
  if (name == "elevation-east") return ViewKind::ElevationEast;
  if (name == "elevation-south") return ViewKind::ElevationSouth;
  if (name == "elevation-west") return ViewKind::ElevationWest;
  if (name == "plan") return ViewKind::Plan;
  throw InputError(
      "--view: \"" + name +
      "\" is not one of perspective, elevation-north, elevation-east, elevation-south, "
      "elevation-west, plan");
}

glm::dmat4 Camera::view_projection(double aspect) const {
  const glm::dmat4 view = glm::lookAt(eye - origin, target - origin, up);
  if (projection) return *projection * view;
  const glm::dmat4 proj =
      orthographic ? glm::ortho(-half_height * aspect, half_height * aspect, -half_height,
                                half_height, near_plane, far_plane)
                   : glm::perspective(fov_y_deg * kDegree, aspect, near_plane, far_plane);
  return proj * view;
}

std::optional<glm::dvec2> Camera::project(const Vec3& p, int width, int height) const {
  const glm::dvec4 clip = view_projection(double(width) / height) * glm::dvec4(p - origin, 1.0);
  if (clip.w <= 0) return std::nullopt;
  const glm::dvec2 ndc(clip.x / clip.w, clip.y / clip.w);
  return glm::dvec2((ndc.x + 1) * 0.5 * width, (1 - ndc.y) * 0.5 * height);
}

Camera make_camera(const Model& model, const ViewRequest& view, double aspect) {
  const Bounds b = bounds(model);
  const Vec3 size = b.size();
  const double radius = 0.5 * glm::length(size) + 1e-3;
  Camera c;
  c.origin = b.centre();
  c.far_plane = 10 * radius + 100;
  auto side = [&](const Vec3& from, double width, double height) {
    c.orthographic = true;
    c.eye = b.centre() + from * (2 * radius);
    c.target = b.centre();
    c.half_height = 0.55 * std::max(height, width / aspect);
    c.near_plane = 0.01;
  };
  switch (view.kind) {
    case ViewKind::ElevationNorth:
      side({0, 1, 0}, size.x, size.z);
      break;
    case ViewKind::ElevationSouth:
      side({0, -1, 0}, size.x, size.z);
      break;
    case ViewKind::ElevationEast:
      side({1, 0, 0}, size.y, size.z);
      break;
    case ViewKind::ElevationWest:
      side({-1, 0, 0}, size.y, size.z);
      break;
    case ViewKind::Plan:
      side({0, 0, 1}, size.x, size.y);
      c.up = {0, 1, 0};  // north up
      break;
    case ViewKind::Perspective: {
      c.fov_y_deg = view.fov_y_deg;
      bool windows = false;
      if (!view.eye || !view.target) {
        const Camera w = looking_at_windows(model, b, &windows);
        if (windows) {
          c.eye = w.eye;
          c.target = w.target;
        } else {
          c.target = b.centre();
          c.eye = b.centre() + glm::normalize(Vec3(1, -1.3, 0.9)) *
                                   (radius / std::tan(0.5 * view.fov_y_deg * kDegree));
        }
      }
      if (view.eye) c.eye = *view.eye;
      if (view.target) c.target = *view.target;
      if (glm::length(c.eye - c.target) < 1e-9)
        throw InputError("--camera and --target are the same point");
      if (glm::length(glm::cross(c.target - c.eye, c.up)) < 1e-9 * glm::length(c.target - c.eye))
        c.up = {0, 1, 0};
      c.near_plane = 0.02;
      break;
    }
  }
  return c;
}

}  // namespace ca
