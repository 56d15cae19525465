// Correspondences for calibrating a projector (docs/projector.md, "Calibrating on site"):
// model points in the world frame and the projector pixels the cross-hair was put on to hit
// them, read from a POINTS.json:
//   {"resolution": [W, H], "points": [{"world": [x, y, z], "pixel": [u, v]}, ...]}
// with optional "intrinsics" (+ "distortion") to hold the lens fixed and solve the pose
// only, and an optional "output" (the projector's light, as in a calibration file) copied to
// the result. Pixels in OpenCV's convention (the centre of the top-left pixel is (0, 0)).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/base/error.h"
#include "common/base/types.h"
#include "common/file/json_reader.h"
#include "viewer/projector_calibration.h"

namespace ca {

struct Correspondence {
  Vec3 world{0.0};
  glm::dvec2 pixel{0.0};
  std::string name;  // optional, for messages ("room corner NE")
  FileLoc loc;       // where the point is in its file
  int index = 0;     // 1-based, as messages count them

  // "point 3" or "point 3 (room corner NE)", for messages.
  std::string label() const;
};

struct CorrespondenceSet {
  std::string file;
  int width = 0, height = 0;
  // Held fixed when given: the pose alone is solved.
  std::optional<PinholeIntrinsics> intrinsics;
  LensDistortion distortion;  // with `intrinsics` only
  std::vector<Correspondence> points;
  std::optional<Json> output;  // the "output" object as written (already checked)
  FileLoc loc;                 // the file, for messages about the set as a whole
};

// Reads and checks a POINTS.json. InputError with file:line for a point that is not a number
// (null, a string, NaN is not JSON and fails as malformed), a pixel outside the image, a model
// point given twice (within 1 mm), unknown fields, and what the calibration file's reader
// rejects in "resolution", "intrinsics", "distortion" and "output".
CorrespondenceSet load_correspondences(const std::filesystem::path& file);
CorrespondenceSet parse_correspondences(const JsonDocument& doc);

}  // namespace ca
