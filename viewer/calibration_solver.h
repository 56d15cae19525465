// Solving a projector's calibration from correspondences (docs/projector.md, "Calibrating on
// site"), with OpenCV:
//   intrinsics given     the pose from ≥ 4 points: cv::solvePnP (SQPnP or EPnP) +
//   cv::solvePnPRefineLM; intrinsics free      ≥ 6 points not in one plane: seeds from the DLT and
//   a grid of focal
//                        lengths and principal points (the pose by SQPnP for each), then a
//                        joint Levenberg–Marquardt fit on cv::projectPoints and its Jacobian
//                        (square pixels, principal point free, radial k1 from 15 points on,
//                        k2 from 30, no tangential terms).
// Then, at the solution, the Gauss–Newton covariance of the free parameters,
// Σ = s² (JᵀJ)⁻¹, J the reprojection Jacobian (cv::projectPoints) and s² the residual
// variance (Σ r² / (2n − p), at least the 1/12 px² of whole-pixel clicks), propagated to
// the position, the orientation, fx and the pixel a model point lands on.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "viewer/calibration_points.h"
#include "viewer/projector_calibration.h"

namespace ca {

struct PointResidual {
  glm::dvec2 predicted{0.0};  // where the solution puts the model point, px
  glm::dvec2 residual{0.0};   // clicked − predicted, px
  double depth_m = 0;         // along the projector's axis
};

// Standard deviations from the covariance (1σ): `position_m` = √trace Σ_position,
// `orientation_deg` = √trace Σ_rotation (the small rotation, in degrees), `fx_rel` = σ_fx / fx
// (0 when the intrinsics are held).
struct CalibrationUncertainty {
  double position_m = 0, orientation_deg = 0, fx_rel = 0;
};

// The expected misalignment (1σ, √trace of the 2 × 2 pixel covariance) of model points at
// depth `depth_m` over a grid of the image: cell (column, row) centres.
struct MisalignmentMap {
  double depth_m = 0;
  int columns = 0, rows = 0;
  std::vector<glm::dvec2> centres;  // row-major
  std::vector<double> sigma_px;     // row-major
  double median_px = 0, p95_px = 0, max_px = 0;
  // Cell centres above `kMisalignmentLimitPx`, worst first: where more points are needed.
  std::vector<glm::dvec2> more_points_near;
};
inline constexpr double kMisalignmentLimitPx = 1.0;

struct CalibrationSolution {
  ProjectorCalibration calibration;  // geometry solved; output as given (or default)
  bool intrinsics_solved = false;
  int radial_terms = 0;  // k1, k2 solved (0..2)
  int parameters = 0;    // free parameters
  double rms_px = 0;     // √(Σ |r|² / n)
  double sigma_px = 0;   // s, the per-coordinate noise the covariance assumes
  std::vector<PointResidual> residuals;
  CalibrationUncertainty uncertainty;
  MisalignmentMap misalignment;
  std::vector<std::string> warnings;  // outliers (> 3 × RMS), near-degenerate geometry

  // The parameter covariance (parameters × parameters, row-major) in the order
  // rvec (3), tvec (3), then f, cx, cy, k1, k2 as far as solved; rvec/tvec are OpenCV's, in
  // the frame of the points' centroid `origin` (X_p = R (X_w − origin) + t).
  std::vector<double> covariance;
  Vec3 origin{0.0};
  // The expected misalignment (1σ, px) of a model point seen at `pixel` at `depth_m`.
  double expected_misalignment_px(const glm::dvec2& pixel, double depth_m) const;
};

// Solves and checks. InputError naming the file (and the point, with its line) for: fewer
// points than the case needs, points on one line, points in one plane with free intrinsics,
// a point behind the projector in the best fit.
CalibrationSolution solve_projector_calibration(const CorrespondenceSet& set);

}  // namespace ca
