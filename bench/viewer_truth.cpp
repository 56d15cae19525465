// The viewer's HDR picture against ca-pathtrace's image of the same camera (docs/viewer.md,
// "The picture against the path tracer"): per time of day, the per-pixel luminance error of
// the room's pixels and of the outside seen through the window, the path tracer's own noise
// (two seeds), and how far the sun patch's edge on the floor lies from the path tracer's.
// Not a CTest measurement (a smoke test runs it tiny).
//
//   bench-viewer-truth examples/window-room/scene.json room.h5 [--times 09:30,13:00]
//       [--size 320x200] [--pixel-samples 512] [--out-dir DIR]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "bench/viewer_truth_compare.h"
#include "common/base/error.h"
#include "common/base/flag_values.h"
#include "common/base/tool_main.h"
#include "common/file/hdr_image.h"
#include "common/light/cie_sky.h"
#include "precompute/pathtrace/request.h"
#include "viewer/headless.h"

namespace {

std::string point_text(const ca::Vec3& p) {
  std::ostringstream s;
  s << p.x << "," << p.y << "," << p.z;
  return s.str();
}

std::vector<double> luminance(const std::vector<float>& rgb) {
  std::vector<double> y(rgb.size() / 3);
  for (std::size_t i = 0; i < y.size(); ++i)
    y[i] = ca::Rgb(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]).luminance();
  return y;
}

// The path tracer's image of the viewer's camera for this daylight.
ca::HdrImage trace(const std::string& scene, const ca::EvalRequest& eval, const ca::Vec3& eye,
                   const ca::Vec3& target, double fov, const std::string& size, int samples,
                   std::uint64_t seed, int threads, const std::filesystem::path& out) {
  ca::pathtrace::PathTraceRequest r;
  r.scene_file = scene;
  r.eval = eval;
  r.image = out.string();
  r.camera = point_text(eye);
  r.target = point_text(target);
  r.fov_y_deg = fov;
  r.size = size;
  r.pixel_samples = samples;
  r.seed = seed;
  r.threads = threads;
  r.quiet = true;
  r.check();
  std::ostringstream ignored;
  ca::pathtrace::run_pathtrace(r, ignored, nullptr);
  return ca::read_rgbe(out);
}

// Room, outside or skipped, per pixel: the sun's disc (the path tracer does not draw it) and
// a pixel around it are skipped.
std::vector<ca::PixelClass> classify(const ca::Model& m, const std::vector<std::uint32_t>& ids,
                                     const std::vector<double>& viewer, int width, int height) {
  std::vector<ca::PixelClass> c(ids.size(), ca::PixelClass::Skip);
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == ca::RenderInfo::kNoPatch)
      c[i] = viewer[i] > 0 ? ca::PixelClass::Outside : ca::PixelClass::Skip;
    else
      c[i] = m.materials[m.patch_material[ids[i]]].kind == ca::MaterialKind::Glazing
                 ? ca::PixelClass::Outside
                 : ca::PixelClass::Room;
  }
  constexpr double kDisc = 1e6;  // cd/m²: only the sun's disc is this bright
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      if (viewer[std::size_t(y) * width + x] > kDisc)
        for (int v = std::max(0, y - 1); v <= std::min(height - 1, y + 1); ++v)
          for (int u = std::max(0, x - 1); u <= std::min(width - 1, x + 1); ++u)
            c[std::size_t(v) * width + u] = ca::PixelClass::Skip;
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"The viewer's HDR picture against ca-pathtrace's image of the same camera."};
  std::string scene, file, date = "2026-03-21", size = "320x200", out_dir;
  std::vector<std::string> times = {"09:30", "13:00"};
  std::string camera = "2.5,-0.8,2.4", target = "2.5,-3.4,0.3";
  double fov = 75;
  int sky = 12, samples = 512, threads = 0;
  app.add_option("scene", scene, "scene.json")->required();
  app.add_option("file", file, "the scene precomputed (.h5)")->required();
  app.add_option("--date", date, "local date YYYY-MM-DD")->capture_default_str();
  app.add_option("--times", times, "local times HH:MM")->delimiter(',')->capture_default_str();
  app.add_option("--sky", sky, "CIE sky type")->capture_default_str();
  app.add_option("--camera", camera, "eye X,Y,Z")->capture_default_str();
  app.add_option("--target", target, "target X,Y,Z")->capture_default_str();
  app.add_option("--fov", fov, "vertical field of view, degrees")->capture_default_str();
  app.add_option("--size", size, "image size WxH")->capture_default_str();
  app.add_option("--pixel-samples", samples, "path tracer samples per pixel and seed (two seeds)")
      ->capture_default_str();
  app.add_option("--threads", threads, "path tracer threads (0: all)")->capture_default_str();
  app.add_option("--out-dir", out_dir,
                 "also write the images there (viewer-HH-MM.hdr, truth-HH-MM.hdr)");
  bool reuse = false;
  app.add_flag("--reuse-truth", reuse,
               "take the path tracer's images from --out-dir where they are (same flags!)");
  return ca::tool_main("bench-viewer-truth", app, argc, argv, [&] {
    int width = 0, height = 0;
    ca::parse_size(size, &width, &height);
    const ca::Vec3 eye = ca::parse_point(camera, "--camera"),
                   at = ca::parse_point(target, "--target");
    const std::filesystem::path work =
        out_dir.empty() ? std::filesystem::temp_directory_path() : std::filesystem::path(out_dir);
    std::filesystem::create_directories(work);
    ca::HeadlessView view(file);
    const ca::Model& m = view.tables();
    std::printf(
        "viewer %s (%s) vs ca-pathtrace %s, %dx%d, %d samples per pixel x 2 seeds, CIE %d, "
        "%s, camera %s -> %s, fov %g\n\n",
        file.c_str(), view.context().renderer().c_str(), scene.c_str(), width, height, samples, sky,
        date.c_str(), camera.c_str(), target.c_str(), fov);
    std::printf(
        "| time | sun alt, az | room px | room median | room p95 | outside px | outside "
        "median | outside p95 | truth noise median / p95 | edge px | edge offset median / "
        "p95 |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const std::string& time : times) {
      ca::EvalRequest eval;
      eval.sky = sky;
      eval.date = date;
      eval.time = time;
      view.evaluate(eval);
      ca::ViewRequest request;
      request.eye = eye;
      request.target = at;
      request.fov_y_deg = fov;
      const ca::Camera cam = ca::make_camera(m, request, double(width) / height);
      ca::RenderInfo info;
      view.renderer().render(cam, width, height, ca::RenderSettings{}, &info);
      const std::vector<float> viewer_rgb = view.renderer().read_radiance();
      std::string stem = time;
      std::replace(stem.begin(), stem.end(), ':', '-');
      if (!out_dir.empty()) {
        ca::HdrImage v;
        v.width = width;
        v.height = height;
        v.rgb = viewer_rgb;
        ca::write_hdr_image(v, work / ("viewer-" + stem + ".hdr"), "--out-dir");
      }
      auto truth = [&](std::uint64_t seed, const std::filesystem::path& path) {
        if (reuse && std::filesystem::exists(path)) return ca::read_rgbe(path);
        return trace(scene, eval, eye, at, fov, size, samples, seed, threads, path);
      };
      const ca::HdrImage a = truth(1, work / ("truth-" + stem + ".hdr"));
      const ca::HdrImage b = truth(2, work / ("truth-" + stem + "-seed2.hdr"));
      if (a.width != width || a.height != height || b.width != width || b.height != height)
        throw ca::InputError("--reuse-truth: the images in " + work.string() + " are not " + size);
      std::vector<float> mean(a.rgb.size());
      for (std::size_t i = 0; i < mean.size(); ++i) mean[i] = 0.5f * (a.rgb[i] + b.rgb[i]);
      const std::vector<double> lv = luminance(viewer_rgb), lt = luminance(mean),
                                la = luminance(a.rgb);
      const std::vector<ca::PixelClass> classes = classify(m, info.patch_ids, lv, width, height);
      const ca::LuminanceError room = ca::luminance_error(lv, lt, classes, ca::PixelClass::Room);
      const ca::LuminanceError outside =
          ca::luminance_error(lv, lt, classes, ca::PixelClass::Outside);
      const ca::LuminanceError noise = ca::luminance_error(la, lt, classes, ca::PixelClass::Room);
      std::vector<bool> floor(lv.size(), false);
      for (std::size_t i = 0; i < floor.size(); ++i)
        floor[i] = info.patch_ids[i] != ca::RenderInfo::kNoPatch &&
                   m.materials[m.patch_material[info.patch_ids[i]]].name == "floor";
      const ca::EdgeOffset edge = ca::sun_patch_edge_offset(lv, lt, floor, width, height);
      const ca::AltitudeAzimuth sun = ca::altitude_azimuth(view.light().sun_direction);
      std::printf(
          "| %s | %.1f°, %.1f° | %zu | %.1f %% | %.1f %% | %zu | %.1f %% | %.1f %% | %.1f "
          "%% / %.1f %% | %zu | %.2f / %.2f px |\n",
          time.c_str(), sun.altitude_deg, sun.azimuth_deg, room.pixels, 100 * room.median,
          100 * room.p95, outside.pixels, 100 * outside.median, 100 * outside.p95,
          100 * noise.median, 100 * noise.p95, edge.edge_pixels, edge.median, edge.p95);
      std::fflush(stdout);
    }
    std::printf(
        "\nerror: |L_viewer - L_truth| / L_truth per pixel, L_truth the mean of the two "
        "seeds; truth noise: |L_seed1 - L_truth| / L_truth over the room's pixels; edge: "
        "distance from each pixel of the viewer's sun-patch edge on the floor to the "
        "truth's\n");
    return ca::kExitOk;
  });
}
