// The radiometric calibration on the command line (ca-calibrate-projector --patterns,
// --radiometry; docs/projector.md, "Radiometric calibration"): the patterns to project as
// PNGs, and from the camera's pictures of them the response table and the surface PNG.
#pragma once

#include <array>
#include <iosfwd>
#include <string>

#include "viewer/projector_radiometry.h"

namespace CLI {
class App;
}

namespace ca {

// The flat fields' levels: finer where a gamma curve is steep.
inline const std::vector<double> kRadiometryLevels = {0,   0.05, 0.1, 0.2, 0.3, 0.4,
                                                      0.5, 0.6,  0.7, 0.8, 0.9, 1};

struct RadiometryRequest {
  std::string patterns_dir;  // --patterns DIR: write NN.png there
  std::string resolution;    // --resolution WxH, with --patterns
  std::string model;         // --radiometry MODEL.h5
  std::string calibration;   // --calibration CAL.json (the geometry; its resolution)
  std::string captures_dir;  // --captures DIR: the camera's NN.png, one per pattern
  std::string card;          // --card X0,Y0,X1,Y1 (projector pixels, inside the card)
  std::string card_reflectance = "0.18,0.18,0.18";
  double camera_gamma = 1;   // the camera's values → light (1: linear, e.g. from RAW)
  std::string surface_out;   // --surface-out S.png
  std::string response_out;  // --response-out R.json

  void add_flags(CLI::App& app);
  bool patterns() const { return !patterns_dir.empty(); }
  bool radiometry() const { return !model.empty(); }
};

// Writes the patterns (00.png, 01.png, ...) for the request's resolution.
void write_radiometric_patterns(const RadiometryRequest& request, std::ostream* log);

// Reads the calibration and the camera's pictures, takes the illuminance of full white per
// projector pixel from the model (ProjectorView, headless EGL), calibrates, and writes the
// surface PNG and the response ({"response_table": [[input, r, g, b], ...]}, the calibration
// file's output field). InputError for missing or mismatched pictures, a bad card.
RadiometryResult run_radiometry(const RadiometryRequest& request, std::ostream* log);

}  // namespace ca
