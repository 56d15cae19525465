// Views of a model (docs/viewer.md): perspective, orthographic elevations from the four sides
// and the plan from above, as matrices and as a projection of world points to pixels (the
// tests find known 3-D points in screenshots with it).
//
// World frame: x east, y north, z up, metres. Matrices are double; the renderer draws in a
// frame centred on `origin` so float vertex positions keep the millimetres.
#pragma once

#include <glm/glm.hpp>
#include <optional>
#include <string>

#include "common/base/types.h"
#include "common/evaluation/model.h"

namespace ca {

enum class ViewKind {
  Perspective,
  ElevationNorth,
  ElevationEast,
  ElevationSouth,
  ElevationWest,
  Plan
};

// "perspective", "elevation-north", ..., "plan"; InputError naming the choices otherwise.
ViewKind parse_view_kind(const std::string& name);

struct Camera {
  Vec3 eye, target, up{0, 0, 1};
  bool orthographic = false;
  double fov_y_deg = 60;   // perspective
  double half_height = 1;  // orthographic, metres
  double near_plane = 0.05, far_plane = 1000;
  Vec3 origin;  // the drawing frame's origin (the model's centre)
  // Replaces the perspective/orthographic projection (and ignores the aspect) when set: a
  // calibrated projector's intrinsics (viewer/projector_calibration.h).
  std::optional<glm::dmat4> projection;

  // Clip from world-relative-to-origin coordinates, for an image of this aspect (w / h).
  glm::dmat4 view_projection(double aspect) const;
  // Pixel of world point p in a width × height image (x right, y down, pixel centres at
  // +0.5); empty if behind the camera.
  std::optional<glm::dvec2> project(const Vec3& p, int width, int height) const;
};

struct ViewRequest {
  ViewKind kind = ViewKind::Perspective;
  std::optional<Vec3> eye, target;  // perspective; default below
  double fov_y_deg = 60;
};

// The camera for a view of `model`. Perspective without eye/target: from inside the room
// looking at its windows where the model has glazing (the eye on the glazing's normal, on
// the side where the model extends further, at 70% of that depth), else framing everything
// from a high corner. Elevations and the plan frame the whole model.
Camera make_camera(const Model& model, const ViewRequest& view, double aspect);

}  // namespace ca
