// A projector calibration's correspondences, POINTS.json (viewer/calibration_points.h): any
// bytes as the file. Accepted sets must have points inside the image and finite numbers.
#include <cmath>
#include <string>

#include "common/base/error.h"
#include "common/file/json_reader.h"
#include "fuzz/fuzz_target.h"
#include "viewer/calibration_points.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const ca::JsonDocument doc("points.json",
                               std::string(reinterpret_cast<const char*>(data), size));
    const ca::CorrespondenceSet set = ca::parse_correspondences(doc);
    for (const ca::Correspondence& c : set.points) {
      CA_CHECK(std::isfinite(c.world.x) && std::isfinite(c.world.y) && std::isfinite(c.world.z));
      CA_CHECK(c.pixel.x >= -0.5 && c.pixel.x <= set.width - 0.5);
      CA_CHECK(c.pixel.y >= -0.5 && c.pixel.y <= set.height - 0.5);
    }
  } catch (const ca::InputError&) {
  }
  return 0;
}
