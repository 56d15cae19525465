// A projector calibration JSON (viewer/projector_calibration.h): any bytes as the file; a
// calibration that is accepted then projects a point and undoes its distortion, which must
// not crash on any accepted numbers.
#include <string>

#include "common/base/error.h"
#include "common/file/json_reader.h"
#include "fuzz/fuzz_target.h"
#include "viewer/projector_calibration.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const ca::JsonDocument doc("projector.json",
                               std::string(reinterpret_cast<const char*>(data), size));
    const ca::ProjectorCalibration calibration = ca::parse_projector_calibration(doc);
    const ca::Vec3 ahead = calibration.position + calibration.direction({0.1, -0.05});
    if (const auto pixel = calibration.project(ahead)) (void)calibration.normalised(*pixel);
  } catch (const ca::InputError&) {
  }
  return 0;
}
