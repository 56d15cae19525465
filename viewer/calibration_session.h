// Click-to-calibrate (docs/projector.md "Calibrating in the window"): the projector shows a
// cross-hair; the user picks a model point in the view (a surface point, or snapped to the
// nearest corner of the model), moves the cross-hair onto that point in the room, confirms,
// and repeats. With enough points the existing solver (viewer/calibration_solver.h) gives
// the calibration, its RMS, uncertainty, the expected misalignment over the image and where
// to click more; CAL.json and POINTS.json are written atomically.
//
// The logic without a window (the window only draws and forwards clicks and keys), so that it
// is tested headless: pick → correspondence list → solve → save.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/evaluation/model.h"
#include "common/file/json_reader.h"
#include "viewer/calibration_points.h"
#include "viewer/calibration_solver.h"
#include "viewer/renderer.h"

namespace ca {

// The model point for a click that hit `patch` at `hit` (world): the nearest vertex of that
// patch's corners and of the model's vertices within `snap_m` of the hit, or the hit itself
// when none is that close (snap_m 0: never snap).
Vec3 snap_to_corner(const Model& model, std::uint32_t patch, const Vec3& hit, double snap_m);

class CalibrationSession {
 public:
  // A projector of width × height pixels; `output` its light (the calibration file's
  // "output" object, copied to the result); `intrinsics` (with `distortion`) held when given,
  // then 4 points suffice. InputError for a size outside 16..16384.
  CalibrationSession(int width, int height, Json output,
                     std::optional<PinholeIntrinsics> intrinsics = std::nullopt,
                     LensDistortion distortion = {});

  int width() const { return width_; }
  int height() const { return height_; }

  // ---- the model point to hit next ----
  void pick(const Vec3& world, std::string name = "");
  const std::optional<Vec3>& picked() const { return picked_; }

  // ---- the cross-hair on the projector (pixels, OpenCV's convention) ----
  const glm::dvec2& cross_hair() const { return cross_hair_; }
  void set_cross_hair(const glm::dvec2& pixel);  // clamped into the image
  void move_cross_hair(double dx, double dy);    // keys: 1 px, or 10 with shift
  // Where the last solution puts the picked point: a start for the cross-hair.
  std::optional<glm::dvec2> predicted_pixel() const;

  // ---- the correspondences ----
  // The picked point ↔ the cross-hair. InputError when nothing is picked or the model point
  // was confirmed before (within 1 mm: the solver would refuse it).
  void confirm();
  bool remove_last();  // false when there was none
  const std::vector<Correspondence>& points() const { return points_; }
  int points_needed() const { return intrinsics_ ? 4 : 6; }
  CorrespondenceSet correspondence_set() const;
  Json points_json()
      const;  // POINTS.json (calibration_points.h), readable by ca-calibrate-projector

  // ---- solving and saving ----
  // Solves from the points so far (InputError from the solver: too few, on one line, in one
  // plane with free intrinsics, behind the projector) and keeps the solution.
  const CalibrationSolution& solve();
  const std::optional<CalibrationSolution>& solution() const { return solution_; }
  // Lines for the panel: RMS, uncertainty, the expected misalignment, where to click more,
  // warnings; what is missing before a solve.
  std::vector<std::string> summary() const;
  // Writes CAL.json (calibration_json: the calibration and the fit's figures) and, when
  // `points_path` is not empty, POINTS.json, each atomically. InputError before a solve.
  void save(const std::string& calibration_path, const std::string& points_path) const;

  // What the projector shows: black, the cross-hair (white, with a gap at its centre pixel),
  // the confirmed points as small green squares and, after a solve, where the solution puts
  // them as red dots.
  Image projector_image() const;

 private:
  int width_, height_;
  Json output_;
  std::optional<PinholeIntrinsics> intrinsics_;
  LensDistortion distortion_;
  std::optional<Vec3> picked_;
  std::string picked_name_;
  glm::dvec2 cross_hair_;
  std::vector<Correspondence> points_;
  std::optional<CalibrationSolution> solution_;
};

}  // namespace ca
