// A calibrated projector (docs/projector.md): resolution, pinhole intrinsics,
// Brown–Conrady lens distortion in OpenCV's convention, its pose in the model's world frame
// (x east, y north, z up, metres) and its light output; read from a JSON calibration file.
//
// Conventions are OpenCV's, so that calibration tools' numbers can be pasted in:
//   projector frame: x right, y down, z forward (along the optical axis);
//   normalised (x, y) = (X/Z, Y/Z); distorted by LensDistortion::apply;
//   pixel (u, v) = (fx·x_d + cx, fy·y_d + cy) with the centre of the top-left pixel at (0, 0).
// Camera::project puts pixel centres at +0.5, so it gives (u + 0.5, v + 0.5).
#pragma once

#include <filesystem>
#include <glm/glm.hpp>
#include <optional>
#include <string>

#include "common/base/types.h"
#include "viewer/camera.h"
#include "viewer/projector_compensation.h"

namespace ca {

class JsonDocument;
class JsonNode;

// Brown–Conrady radial (k1, k2, k3) and tangential (p1, p2) terms, as OpenCV's distCoeffs
// (k1, k2, p1, p2, k3):
//   r² = x² + y²,  radial = 1 + k1 r² + k2 r⁴ + k3 r⁶
//   x_d = x·radial + 2 p1 x y + p2 (r² + 2x²),  y_d = y·radial + p1 (r² + 2y²) + 2 p2 x y
struct LensDistortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;

  bool none() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  glm::dvec2 apply(const glm::dvec2& normalised) const;
  // ∂(x_d, y_d) / ∂(x, y).
  glm::dmat2 jacobian(const glm::dvec2& normalised) const;
  // The normalised point that `apply` maps onto `distorted` (Newton's method from the
  // distorted point); empty where it does not converge (beyond the lens model's range).
  std::optional<glm::dvec2> remove(const glm::dvec2& distorted) const;
};

// An ideal pinhole image: size and intrinsics in pixels (OpenCV's pixel convention).
struct PinholeIntrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;

  // The OpenGL projection (eye space: x right, y up, looking down −z) that draws this image
  // into a width × height framebuffer: a point at pixel (u, v) lands at NDC
  // (2(u + 0.5)/width − 1, 1 − 2(v + 0.5)/height); depth as glm::perspective's.
  glm::dmat4 gl_projection(double near_plane, double far_plane) const;
};

struct ProjectorCalibration {
  std::string file;  // where it was read from, for messages
  PinholeIntrinsics intrinsics;
  LensDistortion distortion;
  Vec3 position;                                          // the projection centre, world
  Vec3 right{1, 0, 0}, down{0, 0, -1}, forward{0, 1, 0};  // projector axes in the world
  double near_plane = 0.05, far_plane = 100;
  ProjectorOutput output;

  // Projector frame of a world point.
  Vec3 to_projector(const Vec3& world) const;
  // The pixel (OpenCV convention, distortion applied) of a world point; empty behind the
  // projector. May lie outside the image.
  std::optional<glm::dvec2> project(const Vec3& world) const;
  // The normalised undistorted (x, y) of pixel (u, v); empty where distortion can't be undone.
  std::optional<glm::dvec2> normalised(const glm::dvec2& pixel) const;
  // The unit world direction of normalised (x, y).
  Vec3 direction(const glm::dvec2& normalised) const;
  // Solid angle (sr) of one pixel around normalised (x, y): the pixel's area in normalised
  // coordinates (distortion included) times cos³ of its angle off the axis.
  double pixel_solid_angle(const glm::dvec2& normalised) const;
  // A Camera that draws `pinhole` from this pose (with its explicit projection).
  Camera camera(const PinholeIntrinsics& pinhole) const;
};

// Reads a calibration file (format in docs/projector.md). InputError with file:line for
// anything wrong: unknown fields, wrong types, impossible values (fx ≤ 0, a rotation that is
// not a rotation, far ≤ near, a response table that falls, ...).
ProjectorCalibration load_projector_calibration(const std::filesystem::path& file);
ProjectorCalibration parse_projector_calibration(const JsonDocument& doc);

// Pieces of that reader, for files that embed the same fields (viewer/calibration_points.h):
// "resolution" (required), "intrinsics" (required), "distortion" (optional) and "output"
// (required) of the object `root`, with the same checks and messages.
void read_projector_resolution(const JsonNode& root, ProjectorCalibration* c);
void read_projector_intrinsics(const JsonNode& root, ProjectorCalibration* c);
void read_projector_distortion(const JsonNode& root, ProjectorCalibration* c);
void read_projector_output(const JsonNode& root, ProjectorCalibration* c);

}  // namespace ca
