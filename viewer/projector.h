// The on-site projector output (docs/projector.md): the image a calibrated
// projector must show so that the real surfaces it lights look like the design.
//
//   ProjectorView       once per calibration and model: which patch, where on it and how much
//                       of the projector's light each projector pixel reaches (draws patch
//                       ids from the projector's pose, then undoes the lens distortion)
//   compensate_projector  per design state: the designed radiance per pixel, the scale to
//                       the projector's reach, and the radiometric compensation
//   render_projector_image  ca-view's headless entry point: file in, PNGs out
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "common/evaluation/eval_request.h"
#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "viewer/projector_calibration.h"
#include "viewer/renderer.h"
#include "viewer/smooth_corners.h"
#include "viewer/surface_reflectance.h"

namespace ca {

class ProjectorView {
 public:
  // Draws patch ids with `renderer` (its GL context current) from the projector's pose into
  // a pinhole image that covers the undistorted rays of every projector pixel, and records
  // per projector pixel the patch, the barycentric weights of the lit point and the
  // illuminance the projector's full white gives there. `tables` must outlive the view.
  ProjectorView(const Model& tables, const ProjectorCalibration& calibration, Renderer& renderer);

  const Model& tables() const { return tables_; }
  const ProjectorCalibration& calibration() const { return calibration_; }
  int width() const { return calibration_.intrinsics.width; }
  int height() const { return calibration_.intrinsics.height; }
  // Per projector pixel, top row first; RenderInfo::kNoPatch where it lights no patch.
  const std::vector<std::uint32_t>& patch_ids() const { return patch_; }
  // The size of the pinhole image the ids were drawn in.
  const PinholeIntrinsics& pinhole() const { return pinhole_; }

  // The radiance (cd/m² per channel) the evaluation gives the point pixel i lights.
  Rgb designed_radiance(std::size_t i, const std::vector<Rgb>& patch_radiance,
                        const std::vector<Rgb>* corner_radiance) const;
  double full_white_lx(std::size_t i) const { return full_white_lx_[i]; }
  const SmoothCorners& corners() const { return corners_; }
  // Per projector pixel: the barycentric weights of the lit point in its patch (0 where none).
  const std::vector<glm::vec3>& weights() const { return weights_; }
  // Per projector pixel the direct sun's factor at the point it lights (cos θ × shadow-map
  // visibility × the panes' transmittance towards the sun: Renderer::sun_factors of the same
  // pinhole image the ids came from), 0 where none; `renderer` draws the current design.
  std::vector<float> sun_factors(Renderer& renderer) const;

 private:
  const Model& tables_;
  ProjectorCalibration calibration_;
  PinholeIntrinsics pinhole_;
  SmoothCorners corners_;
  std::vector<std::uint32_t> patch_;
  std::vector<std::uint32_t> texel_;  // the pinhole image's pixel (top row first) it was read from
  std::vector<glm::vec3> weights_;    // barycentric, per corner of the patch
  std::vector<float> full_white_lx_;
};

struct ProjectorSettings {
  double ambient_lx = 0;      // illuminance on the surfaces with the projector off
  Rgb ambient_tint{1, 1, 1};  // its colour, luminance 1
  // Targets = scale · designed radiance. Empty: fit, the smallest scale-down that brings
  // `fit_fraction` of the surface pixels within the projector's reach.
  std::optional<double> scale;
  double fit_fraction = 0.95;
  Shading shading = Shading::Smooth;
  DisplayMode display = DisplayMode::Perceived;  // for the preview only
  ExposureSetting exposure;                      // for the preview only
};

struct ProjectorFrame {
  Image input;    // what to project: the projector's input values, black off the surfaces
  Image mask;     // black: no surface; grey: reachable; red: too bright (dimmed, hue kept);
                  // blue: too dark (below ambient + black level); magenta: both
  Image preview;  // the designed appearance from the projector, in ca-view's display model
                  // (viewer/display_model.h) chosen from the surface pixels
  std::vector<float> designed;  // the designed radiance, cd/m² r, g, b per pixel, top row
                                // first; 0 off the surfaces
  double scale = 1;
  double preview_ev = 0;
  DisplayMapping preview_display;
  std::size_t surface_pixels = 0, too_bright = 0, too_dark = 0;
};

// InputError for settings out of range (negative ambient light, scale ≤ 0, fit outside (0, 1]).
void check_projector_settings(const ProjectorSettings& settings);
// The mask's colour (ProjectorFrame::mask) of a pixel shown as `shown` (display values).
Rgb mask_colour(bool too_bright, bool too_dark, const Rgb& shown);

// The compensated image for one evaluation (its patch radiosity) of `view`'s model: the
// direct sun as the evaluation has it, per patch (smeared over whole patches).
ProjectorFrame compensate_projector(const ProjectorView& view, const Evaluation& evaluation,
                                    const SurfaceReflectance& surface,
                                    const ProjectorSettings& settings);

// A design as the renderer draws it (viewer/display_source.h): the patch values without the
// direct sun, and the sun added per projector pixel. The CPU reference of the GPU projector
// (viewer/projector_gpu.h).
struct ProjectorDesign {
  std::vector<Rgb> display;       // per patch: radiosity without the direct sun (lm/m²)
  std::vector<Rgb> reflectance;   // per patch: the design's reflectance (0 for glazing)
  std::vector<Rgb> irradiance;    // per patch, lx per channel: the preview's adaptation
  Rgb sun_lx;                     // the sun's normal illuminance per channel
  std::vector<float> sun_factor;  // per projector pixel (ProjectorView::sun_factors)
};
// Reads `source`'s current values back; `renderer` draws `source`.
ProjectorDesign projector_design(const ProjectorView& view, const DisplaySource& source,
                                 Renderer& renderer);
// The designed radiance of pixel i (cd/m² per channel): the display values (smooth or flat)
// plus ρ × E_sun × factor, over π — the renderer's rule.
Rgb designed_radiance(const ProjectorView& view, const ProjectorDesign& design, std::size_t i,
                      const std::vector<Rgb>* corner_radiance);
// The compensated image of that design: per-pixel sun, sharp at the shadow's edge.
ProjectorFrame compensate_projector(const ProjectorView& view, const ProjectorDesign& design,
                                    const SurfaceReflectance& surface,
                                    const ProjectorSettings& settings);

struct ProjectorRequest {
  std::string file;         // precomputed .h5
  EvalRequest eval;         // the designed materials and daylight
  std::string calibration;  // projector calibration (JSON)
  std::string surface;      // real reflectance: "" (the model's), .json map or .png per pixel
  ProjectorSettings settings;
  std::string png;          // the projector image
  std::string mask_png;     // optional
  std::string preview_png;  // optional
};

// Reads the file and the calibration, evaluates on the GPU (headless EGL), writes the PNGs;
// what was done (scale, clipped percentages) goes to `log` (may be null). InputError for bad
// files or settings; gl::GlError if the context fails.
ProjectorFrame render_projector_image(const ProjectorRequest& request, std::ostream* log);

}  // namespace ca
