#include "viewer/screenshot.h"

#include <chrono>
#include <filesystem>
#include <optional>
#include <ostream>

#include "common/base/error.h"
#include "common/file/hdr_image.h"
#include "viewer/headless.h"

namespace ca {

namespace {

// Bad output paths fail before the file is read and evaluated.
void check_output(const std::string& path, const char* flag) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError(std::string(flag) + ": cannot write \"" + path + "\": no folder " +
                     parent.string());
}

}  // namespace

void render_screenshot(const ScreenshotRequest& request, std::ostream* log) {
  if (request.png.empty() && request.hdr.empty())
    throw InputError("--headless: give --screenshot and/or --hdr");
  if (!request.png.empty()) check_output(request.png, "--screenshot");
  if (!request.hdr.empty()) {
    hdr_format_of(request.hdr, "--hdr");
    check_output(request.hdr, "--hdr");
  }
  const auto t0 = std::chrono::steady_clock::now();
  HeadlessView headless(request.file, log);
  headless.evaluate(request.eval);
  const Model& tables = headless.tables();
  const Camera camera = make_camera(tables, request.view, double(request.width) / request.height);
  RenderInfo info;
  Renderer& renderer = headless.renderer();
  std::optional<GridOverlay> grids;
  if (request.grid_plane) {
    grids = make_grid_overlay(
        tables, headless.daylight(), headless.light(), headless.evaluator().read_back(),
        gpu_sensor_evaluator(headless.evaluator(), headless.light()), request.grid_target_lx);
    renderer.set_grid_overlay(&*grids);
  }
  const Image image = renderer.render(camera, request.width, request.height, request.render, &info);
  if (!request.hdr.empty())
    write_hdr_image({request.width, request.height, renderer.read_radiance()}, request.hdr,
                    "--hdr");
  renderer.set_grid_overlay(nullptr);
  if (!request.png.empty()) write_png(image, request.png);
  if (log && grids)
    for (const GridStats& g : grids->stats) *log << "ca-view: " << describe(g) << "\n";
  if (log) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *log << "ca-view: " << describe(headless.daylight()) << "; " << tables.patch_count()
         << " patches; camera " << camera.eye.x << "," << camera.eye.y << "," << camera.eye.z
         << " -> " << camera.target.x << "," << camera.target.y << "," << camera.target.z;
    if (request.render.quantity == DisplayQuantity::Colour)
      *log << "; " << info.display.describe();
    else
      *log << "; false colour " << info.false_lo << " .. " << info.false_hi;
    *log << "; wrote";
    if (!request.png.empty()) *log << " " << request.png;
    if (!request.hdr.empty()) *log << " " << request.hdr << " (radiance, cd/m2)";
    *log << " in " << ms << " ms\n";
  }
}

}  // namespace ca
