// The pinhole and orthographic cameras of the images, defined as the viewer's (viewer/camera.h,
// which precompute/ may not include): the same views, the same default eye and target, the
// same projection (glm::lookAt + glm::perspective / glm::ortho, pixel centres at +0.5, x
// right, y down). tests/precompute/pathtrace_test.cpp checks that a pixel's ray projects back
// onto that pixel through those matrices.
#pragma once

#include <optional>
#include <string>

#include "common/base/types.h"
#include "common/scene/scene.h"

namespace ca::pathtrace {

struct ViewSpec {
  std::string kind = "perspective";  // perspective, elevation-north|east|south|west, plan
  std::optional<Vec3> eye, target;   // perspective
  double fov_y_deg = 60;
};

struct CameraRay {
  Vec3 origin, direction;  // direction unit
};

class PinholeCamera {
 public:
  // The view of `scene` for an image of width × height. InputError for an unknown view, a fov
  // outside (0, 180), or eye == target.
  PinholeCamera(const Scene& scene, const ViewSpec& view, int width, int height);

  // The ray through image point (x, y) in pixels (x right, y down; pixel centres at +0.5).
  CameraRay ray(double x, double y) const;

  const Vec3& eye() const { return eye_; }
  const Vec3& target() const { return target_; }
  const Vec3& up() const { return up_; }
  bool orthographic() const { return orthographic_; }
  double fov_y_deg() const { return fov_y_deg_; }
  double half_height() const { return half_height_; }

 private:
  Vec3 eye_, target_, up_{0, 0, 1};
  bool orthographic_ = false;
  double fov_y_deg_ = 60, half_height_ = 1;
  int width_ = 1, height_ = 1;
  Vec3 forward_, right_, image_up_;
};

}  // namespace ca::pathtrace
