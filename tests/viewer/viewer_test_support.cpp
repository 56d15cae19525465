#include "tests/viewer/viewer_test_support.h"

#include <gtest/gtest.h>

#include <iostream>
#include <memory>

#include "common/file/model_file.h"
#include "common/scene/scene.h"
#include "precompute/precompute.h"

namespace ca::test {

std::filesystem::path precomputed_test_model(const Scene& scene, const std::string& file_name) {
  const std::filesystem::path p = std::filesystem::path(CA_BINARY_DIR) / file_name;
  if (!std::filesystem::exists(p)) {
    PrecomputeSettings settings = PrecomputeSettings::preset_named("draft");
    settings.sky_level = 3;
    settings.rays = 64;
    write_model(run_precompute(scene, settings, nullptr).model, p);
  }
  return p;
}

const std::filesystem::path& window_room_model() {
  static const std::filesystem::path path = precomputed_test_model(
      load_scene(std::filesystem::path(CA_SOURCE_DIR) / "examples/window-room/scene.json"),
      "viewer-test-window-room.h5");
  return path;
}

HeadlessContext& gl_context() {
  static std::unique_ptr<HeadlessContext> context;
  if (!context) {
    try {
      context = std::make_unique<HeadlessContext>(true);
    } catch (const std::exception& e) {
      std::cerr << "viewer tests: no headless OpenGL context: " << e.what() << "\n";
      throw;
    }
  }
  return *context;
}

}  // namespace ca::test
