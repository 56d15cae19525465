// ca-view: the viewer: a window for designers, or headless screenshots and scripts.
#include <CLI/CLI.hpp>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "common/base/error.h"
#include "common/base/flag_values.h"
#include "common/base/tool_main.h"
#include "viewer/colour_card.h"
#include "viewer/gl.h"
#include "viewer/gltf_export.h"
#include "viewer/headless.h"
#include "viewer/projector.h"
#include "viewer/screenshot.h"
#include "viewer/window_app.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Views a precomputed file: streams it to the GPU, evaluates it in compute shaders and draws "
      "it."};
  ca::ScreenshotRequest request;
  bool headless = false, flat = false, no_legend = false, debug = false;
  std::string script, evaluator = "auto", display = "perceived";
  std::string size = "1280x800", view = "perspective", camera, target, quantity = "colour",
              exposure = "auto", range;
  app.add_option("file", request.file, "precomputed .h5 file")->required();
  app.add_flag("--headless", headless, "render without a window (EGL) and write --screenshot");
  app.add_option("--screenshot", request.png, "PNG to write (with --headless)");
  app.add_option(
      "--hdr", request.hdr,
      "with --headless: the view's linear radiance before any display mapping, cd/m2 per channel "
      "(.hdr Radiance RGBE or .exr OpenEXR)");
  app.add_option("--display", display,
                 "perceived (a person adapted to the view: Ward Larson histogram adjustment, "
                 "CAT16) or photographic "
                 "(exposure + Reinhard curve)")
      ->capture_default_str();
  app.add_option(
      "--script", script,
      "run the commands of this file (docs/viewer.md), in the window or with --headless");
  app.add_option("--evaluator", evaluator,
                 "window and scripts: gpu (compute shaders), cpu (the CPU evaluator, whole model "
                 "in memory) or auto "
                 "(cpu where OpenGL is a software renderer)")
      ->capture_default_str();
  app.add_flag("--gl-debug", debug,
               "a debug OpenGL context in the window (every GL message is an error)");
  app.add_option("--size", size, "image size WxH")->capture_default_str();
  app.add_option(
         "--view", view,
         "perspective, elevation-north|east|south|west (orthographic, seen from that side) or plan")
      ->capture_default_str();
  app.add_option("--camera", camera, "perspective eye X,Y,Z (world: x east, y north, z up, m)");
  app.add_option("--target", target, "perspective target X,Y,Z");
  app.add_option("--fov", request.view.fov_y_deg, "perspective vertical field of view, degrees")
      ->capture_default_str();
  app.add_flag("--flat", flat, "one colour per patch instead of smooth per-vertex colours");
  app.add_option("--false-colour", quantity, "colour, or false colour of luminance or illuminance")
      ->capture_default_str();
  app.add_option("--false-range", range,
                 "false-colour scale LO,HI (cd/m2 or lx; default from the patches)");
  app.add_flag("--no-legend", no_legend, "no legend bar with false colour");
  app.add_option(
         "--exposure", exposure,
         "photographic: EV (ISO 100), auto (median luminance of the visible pixels -> key 0.18) or "
         "p95 "
         "(95th percentile -> 1); perceived: an EV fixes the adaptation luminance to 0.18/k(EV)")
      ->capture_default_str();
  request.eval.add_flags(app);
  ca::ColourCardRequest card;
  card.add_flags(app);
  app.add_flag("--grid-plane", request.grid_plane,
               "draw the scene's calculation grids as false-colour planes (legend in lx) and "
               "print their numbers");
  app.add_option("--grid-target", request.grid_target_lx,
                 "the grids' target illuminance, lx (their share of the plane at or above it)")
      ->capture_default_str();
  std::string gltf;
  app.add_option("--export-gltf", gltf,
                 "with --headless: the model in the view's colours as glTF 2.0 (.glb, or .gltf "
                 "with a .bin beside it; docs/viewer.md)");
  ca::ProjectorRequest projector;
  std::string projector_scale = "fit";
  int projector_monitor = -1;
  app.add_option("--projector", projector.calibration, "projector calibration (docs/projector.md)");
  app.add_option("--projector-out", projector.png,
                 "with --headless: the compensated image to project (PNG)");
  app.add_option("--projector-mask", projector.mask_png,
                 "with --headless: where the projector cannot reach the design (PNG)");
  app.add_option("--projector-preview", projector.preview_png,
                 "with --headless: the designed appearance from the projector (PNG)");
  app.add_option("--projector-surface", projector.surface,
                 "the real surfaces' reflectance: a JSON map material -> rgb or #hex, or a PNG per "
                 "projector pixel "
                 "(default: the model's materials)");
  app.add_option("--ambient", projector.settings.ambient_lx,
                 "illuminance on the real surfaces with the projector off, lx")
      ->capture_default_str();
  app.add_option("--projector-scale", projector_scale,
                 "designed radiance x SCALE is projected; fit: the largest scale that keeps 95% of "
                 "the surface reachable")
      ->capture_default_str();
  app.add_option(
      "--projector-monitor", projector_monitor,
      "in the window: show the projector output full screen on this monitor (0, 1, ...)");
  std::string calibrate_out, calibrate_points_out, calibrate_size;
  double calibrate_flux_lm = 0;
  app.add_option("--calibrate-projector", calibrate_out,
                 "in the window: calibrate the projector on --projector-monitor by clicking model "
                 "points and aiming its cross-hair at them; writes this calibration "
                 "(docs/projector.md)");
  app.add_option("--calibration-points", calibrate_points_out,
                 "with --calibrate-projector: also write the clicked points (POINTS.json)");
  app.add_option("--projector-resolution", calibrate_size,
                 "with --calibrate-projector: the projector's pixels WxH (default: the monitor's)");
  std::string calibrate_lens;
  app.add_option("--calibration-lens", calibrate_lens,
                 "with --calibrate-projector: hold this calibration's lens (resolution, "
                 "intrinsics, distortion) and solve only the pose (4 points)");
  app.add_option("--flux-lm", calibrate_flux_lm,
                 "with --calibrate-projector: the projector's light output (ANSI lumens)");
  return ca::tool_main("ca-view", app, argc, argv, [&] {
    try {
      ca::parse_size(size, &request.width, &request.height);
      if (!(request.grid_target_lx > 0))
        throw ca::InputError("--grid-target: must be a positive illuminance in lx");
      request.render.display = ca::parse_display_mode(display);
      if (projector_scale != "fit") {
        try {
          projector.settings.scale = std::stod(projector_scale);
        } catch (const std::exception&) {
          throw ca::InputError("--projector-scale: expected a number or fit, got \"" +
                               projector_scale + "\"");
        }
      }
      if (!headless) {
        ca::WindowOptions window;
        window.file = request.file;
        window.eval = request.eval;
        window.script = script;
        window.width = request.width;
        window.height = request.height;
        window.debug = debug;
        window.evaluator = ca::parse_evaluator_choice(evaluator);
        window.grid_planes = request.grid_plane;
        window.grid_target_lx = request.grid_target_lx;
        window.projector_calibration = projector.calibration;
        window.projector_surface = projector.surface;
        window.projector_settings = projector.settings;
        window.projector_monitor = projector_monitor;
        window.calibrate_out = calibrate_out;
        window.calibrate_points_out = calibrate_points_out;
        window.calibrate_flux_lm = calibrate_flux_lm;
        window.calibrate_lens = calibrate_lens;
        if (!calibrate_size.empty())
          ca::parse_size(calibrate_size, &window.calibrate_width, &window.calibrate_height);
        return ca::run_window_app(window, std::cerr);
      }
      if (!calibrate_out.empty())
        throw ca::InputError(
            "--calibrate-projector is for the window (the headless solver is "
            "ca-calibrate-projector POINTS.json -o CAL.json)");
      if (!script.empty()) {
        if (!request.png.empty())
          throw ca::InputError(
              "--script and --screenshot exclude each other (a script has its own screenshot "
              "command)");
        ca::run_headless_script(request.file, request.eval, script, request.width, request.height,
                                std::cout, ca::parse_evaluator_choice(evaluator));
        return ca::kExitOk;
      }
      request.view.kind = ca::parse_view_kind(view);
      if (!camera.empty()) request.view.eye = ca::parse_point(camera, "--camera");
      if (!target.empty()) request.view.target = ca::parse_point(target, "--target");
      request.render.shading = flat ? ca::Shading::Flat : ca::Shading::Smooth;
      request.render.quantity = ca::parse_display_quantity(quantity);
      request.render.exposure = ca::ExposureSetting::parse(exposure);
      request.render.legend = !no_legend;
      if (!range.empty()) {
        double lo = 0, hi = 0;
        char comma = 0;
        std::stringstream s(range);
        if (!(s >> lo >> comma >> hi) || comma != ',' || !s.eof())
          throw ca::InputError("--false-range: expected LO,HI, got \"" + range + "\"");
        request.render.false_lo = lo;
        request.render.false_hi = hi;
      }
      if (!projector.calibration.empty()) {
        if (projector.png.empty())
          throw ca::InputError("--projector with --headless needs --projector-out image.png");
        projector.file = request.file;
        projector.eval = request.eval;
        projector.settings.shading = request.render.shading;
        projector.settings.exposure = request.render.exposure;
        projector.settings.display = request.render.display;
        ca::render_projector_image(projector, &std::cerr);
        return ca::kExitOk;
      }
      if (!gltf.empty()) {
        ca::export_gltf(request, gltf, &std::cerr);
        return ca::kExitOk;
      }
      if (!card.pdf.empty() || !card.png.empty()) {
        ca::render_colour_card(request, card, &std::cerr);
        return ca::kExitOk;
      }
      if (request.png.empty() && request.hdr.empty())
        throw ca::InputError(
            "--headless needs --screenshot out.png, --hdr out.hdr, --script FILE, "
            "--card-pdf/--card-png, --export-gltf or --projector");
      ca::render_screenshot(request, &std::cerr);
      return ca::kExitOk;
    } catch (const ca::gl::GlError& e) {
      throw std::runtime_error(std::string("OpenGL: ") + e.what());  // exit 2, named
    }
  });
}
