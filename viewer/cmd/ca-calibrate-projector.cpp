// ca-calibrate-projector: a projector calibration from clicked correspondences
// (docs/projector.md, "Calibrating on site").
#include <CLI/CLI.hpp>
#include <iostream>

#include "common/base/tool_main.h"
#include "viewer/calibration_request.h"
#include "viewer/projector_radiometry_request.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Solves a projector's calibration (pose, and the intrinsics when not given) from model "
      "points and the projector pixels that hit them, and writes the calibration file ca-view "
      "reads, with the fit's RMS, residuals and uncertainty. With --patterns / --radiometry: the "
      "radiometric calibration with a camera (response table, reflectance per pixel)."};
  ca::CalibrateRequest request;
  request.add_flags(app);
  ca::RadiometryRequest radiometry;
  radiometry.add_flags(app);
  return ca::tool_main("ca-calibrate-projector", app, argc, argv, [&] {
    if (radiometry.patterns())
      ca::write_radiometric_patterns(radiometry, &std::cout);
    else if (radiometry.radiometry())
      ca::run_radiometry(radiometry, &std::cout);
    else
      ca::run_calibrate_projector(request, &std::cout);
    return ca::kExitOk;
  });
}
