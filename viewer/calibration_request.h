// ca-calibrate-projector (docs/projector.md, "Calibrating on site"): correspondences in, a
// calibration file the viewer reads out, with the fit's own figures (RMS, residuals,
// uncertainty, expected misalignment over the image) beside the calibration's fields.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

#include "common/file/json_reader.h"
#include "viewer/calibration_points.h"
#include "viewer/calibration_solver.h"
#include "viewer/renderer.h"

namespace CLI {
class App;
}

namespace ca {

struct CalibrateRequest {
  std::string points;             // POINTS.json
  std::string out;                // CAL.json
  std::optional<double> flux_lm;  // the light output, where POINTS.json has no "output"
  std::string misalignment_png;   // optional: the expected misalignment map, projector pixels

  void add_flags(CLI::App& app);
};

// The calibration file for `solution` (docs/projector.md): resolution, intrinsics, distortion,
// pose as OpenCV's rotation and the position, `output` (the set's, or {"flux_lm": flux_lm}),
// and the fit: reprojection_rms_px, residuals, uncertainty, misalignment_px, warnings.
Json calibration_json(const CalibrationSolution& solution, const CorrespondenceSet& set,
                      const Json& output);

// The expected misalignment over the image as a picture in projector pixels, to look at or to
// project: per grid cell green below half the limit, yellow up to it, red above (where to
// click more points), the clicked points as white crosses.
Image misalignment_image(const CalibrationSolution& solution, const CorrespondenceSet& set);

// Reads, solves, writes `out` atomically and prints the summary (RMS, uncertainty, where to
// click more points, warnings) to `log` (may be null). InputError for bad input, before
// anything is written.
CalibrationSolution run_calibrate_projector(const CalibrateRequest& request, std::ostream* log);

}  // namespace ca
