// Shared by the viewer tests: one headless context per process and a small precomputed
// window room (made once per build directory, by the CTest fixture or on first use).
#pragma once

#include <filesystem>
#include <string>

#include "common/evaluation/model.h"
#include "common/scene/scene.h"
#include "viewer/egl_context.h"

namespace ca::test {

// `scene` precomputed with the viewer tests' draft settings (sky level 3, 64 rays) into
// `file_name` in the build directory, unless that file is there already.
std::filesystem::path precomputed_test_model(const Scene& scene, const std::string& file_name);

// The window room of examples/, precomputed with draft settings (sky level 3, 64 rays).
const std::filesystem::path& window_room_model();

// A debug context (KHR_debug errors become exceptions), made on first use; prints why and
// fails the test if EGL can't make one.
HeadlessContext& gl_context();

// A window room's opening: the glazing's extent and the reveals' other end (the jamb's other
// plane of constant y). A point sees the sun (unit `sun`, towards it) through it when the ray
// crosses both planes inside the glazing's extent, so the reveals' shadows count.
struct WindowOpening {
  Vec3 lo{1e300}, hi{-1e300};  // the glazing's extent
  double inner_y = 0;          // the reveals' other end
  explicit WindowOpening(const Model& m);
  bool sun_through(const Vec3& p, const Vec3& sun) const;
};

}  // namespace ca::test
