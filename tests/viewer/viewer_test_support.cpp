#include "tests/viewer/viewer_test_support.h"

#include <gtest/gtest.h>

#include <cmath>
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

WindowOpening::WindowOpening(const Model& m) {
  Vec3 jlo(1e300), jhi(-1e300);
  for (std::size_t i = 0; i < m.patch_count(); ++i)
    for (std::uint32_t v : m.patch_vertices[i]) {
      if (m.materials[m.patch_material[i]].kind == MaterialKind::Glazing) {
        lo = glm::min(lo, m.vertices[v]);
        hi = glm::max(hi, m.vertices[v]);
      }
      if (m.materials[m.patch_material[i]].name == "jamb") {
        jlo = glm::min(jlo, m.vertices[v]);
        jhi = glm::max(jhi, m.vertices[v]);
      }
    }
  inner_y = std::abs(jlo.y - lo.y) > std::abs(jhi.y - lo.y) ? jlo.y : jhi.y;
}

bool WindowOpening::sun_through(const Vec3& p, const Vec3& sun) const {
  for (double plane : {lo.y, inner_y}) {
    const double t = (plane - p.y) / sun.y;
    const Vec3 q = p + sun * t;
    if (!(t > 0 && q.x > lo.x && q.x < hi.x && q.z > lo.z && q.z < hi.z)) return false;
  }
  return true;
}

}  // namespace ca::test
