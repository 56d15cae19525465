// The radiometric calibration's command-line path (viewer/projector_radiometry_request.h):
// patterns written, camera pictures read from PNGs, the projector's illuminance taken from
// the model. The camera here sits in the projector (one camera pixel per projector pixel) and
// records through a gamma-2.2 response into 8-bit PNGs. Last in the binary: its headless runs
// end every EGL context on the display.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "common/colour/colour.h"
#include "common/file/json_reader.h"
#include "tests/input_error_message.h"
#include "tests/viewer/viewer_test_support.h"
#include "viewer/headless.h"
#include "viewer/projector.h"
#include "viewer/projector_radiometry_request.h"

namespace ca {
namespace {

const char* kCalibration =
    "{\"resolution\": [96, 64], \"intrinsics\": {\"fx\": 80, \"fy\": 80, \"cx\": 47.5, \"cy\": "
    "31.5}, \"pose\": {\"position\": [2.5, -3, 1.5], \"target\": [2.5, 0, 1.5]}, \"output\": "
    "{\"flux_lm\": 2000, \"gamma\": 2.2, \"black_level\": 0.003}}";

TEST(ProjectorRadiometryCli, CameraPicturesGiveTheModelsReflectanceAndTheResponse) {
  const std::filesystem::path dir =
      std::filesystem::path(CA_BINARY_DIR) / "test-output" / "radiometry-cli";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "captures");
  RadiometryRequest r;
  r.patterns_dir = (dir / "patterns").string();
  r.resolution = "96x64";
  write_radiometric_patterns(r, nullptr);
  const RadiometricPatterns p(96, 64, kRadiometryLevels);
  ASSERT_TRUE(std::filesystem::exists(dir / "patterns" / "36.png"));

  r.calibration = (dir / "cal.json").string();
  std::ofstream(r.calibration) << kCalibration;
  const ProjectorCalibration c = load_projector_calibration(r.calibration);
  std::vector<Rgb> truth(96 * 64);
  {
    HeadlessView headless(test::window_room_model().string());
    headless.evaluate(EvalRequest{});
    const ProjectorView view(headless.tables(), c, headless.renderer());
    const Model& m = headless.tables();
    for (int index = 0; index < p.count(); ++index) {
      Image picture;
      picture.width = 96;
      picture.height = 64;
      for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x) {
          const std::size_t i = std::size_t(y) * 96 + std::size_t(x);
          const std::uint32_t patch = view.patch_ids()[i];
          const Rgb rho = patch == RenderInfo::kNoPatch
                              ? Rgb(0, 0, 0)
                              : m.materials[m.patch_material[patch]].reflectance;
          truth[i] = rho;
          const double light =
              10 + (index == 0
                        ? 0.0
                        : view.full_white_lx(i) * c.output.response.light(0, p.input(index, x, y)));
          for (int k = 0; k < 3; ++k) {
            const double v = std::pow(std::min(1.0, 0.012 * rho[k] / kPi * light), 1 / 2.2);
            picture.rgba.push_back(std::uint8_t(std::lround(v * 255)));
          }
          picture.rgba.push_back(255);
        }
      char name[16];
      std::snprintf(name, sizeof name, "%02d.png", index);
      write_png(picture, (dir / "captures" / name).string());
    }
  }
  r.model = test::window_room_model().string();
  r.captures_dir = (dir / "captures").string();
  r.card = "40,25,55,38";  // on the north wall
  r.card_reflectance = "0.8,0.8,0.78";
  r.camera_gamma = 2.2;
  r.surface_out = (dir / "surface.png").string();
  r.response_out = (dir / "response.json").string();
  r.patterns_dir.clear();
  const RadiometryResult result = run_radiometry(r, nullptr);
  for (std::size_t k = 0; k < p.levels.size(); ++k)
    EXPECT_NEAR(result.light[1][k], c.output.response.light(1, p.levels[k]), 0.02) << p.levels[k];
  int close = 0, lit = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i].luminance() < 0.05) continue;
    ++lit;
    close += delta_e00(result.reflectance[i], truth[i]) < 2;
  }
  EXPECT_GT(lit, 4000);
  EXPECT_GE(close, 0.95 * lit) << close << " of " << lit;
  const JsonDocument response(r.response_out);
  EXPECT_EQ(response.root().json()["response_table"].size(), p.levels.size());
  EXPECT_TRUE(std::filesystem::exists(r.surface_out));

  std::filesystem::remove(dir / "captures" / "20.png");
  EXPECT_NE(test::message_of([&] {
              run_radiometry(r, nullptr);
            }).find("20.png: missing: the camera's picture of pattern 20"),
            std::string::npos);
}

}  // namespace
}  // namespace ca
