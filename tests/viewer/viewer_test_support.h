// Shared by the viewer tests: one headless context per process and a small precomputed
// window room (made once per build directory, by the CTest fixture or on first use).
#pragma once

#include <filesystem>
#include <string>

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

}  // namespace ca::test
