// The projector image on the GPU (docs/projector.md "On the GPU"): the compensation of
// viewer/projector.h computed in compute shaders from the same per-patch buffers the renderer
// draws (viewer/display_source.h), so that a design edit costs passes over the projector's
// pixels and no CPU work per pixel.
//
//   once per calibration   GpuProjector(view, surface): per projector pixel what an edit does
//                          not change — the patch and the barycentric weights of the lit point,
//                          the real surface's reflectance, the full white's illuminance
//   when the sun moves     the direct sun's factor per pixel (Renderer::sun_factors: cos ×
//                          shadow-map visibility × the panes' τ), so its edge is sharp
//   per update             smooth corners → designed radiance and overreach (a histogram of
//                          it) → the fit's quantile (the histogram's bin, then its values
//                          sorted on the CPU: the same quantile as fit_scale) → the
//                          compensated input, into a texture the projector window shows
//
// The CPU path (compensate_projector with a ProjectorDesign) is the reference it is tested
// against; read_frame() reads back what the PNG outputs need.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "viewer/display_source.h"
#include "viewer/gl.h"
#include "viewer/projector.h"
#include "viewer/renderer.h"

namespace ca {

// What the last update found, without reading the image back.
struct ProjectorStats {
  double scale = 1;
  std::size_t surface_pixels = 0, too_bright = 0, too_dark = 0;
};

// Wall-clock time of the last update() by part, ms, measured with glFinish between parts
// only when GpuProjector::set_profiling(true).
struct ProjectorTimings {
  double sun_ms = 0;         // checking the sun (and its factor again when it moved)
  double designed_ms = 0;    // corners, designed radiance, overreach and its histogram
  double fit_ms = 0;         // the quantile: histogram read back, one bin's values sorted
  double compensate_ms = 0;  // the compensation
  double copy_ms = 0;        // the copy into the texture, the clipped counts read back
  double total_ms = 0;
};

class GpuProjector {
 public:
  // Uploads `view`'s per-pixel geometry and `surface`'s reflectance (the GL context current).
  // `view` must outlive this.
  GpuProjector(const ProjectorView& view, const SurfaceReflectance& surface);
  ~GpuProjector();
  GpuProjector(const GpuProjector&) = delete;
  GpuProjector& operator=(const GpuProjector&) = delete;

  // Computes the image of `source`'s current values (`renderer` draws `source`: its sun map
  // gives the sun's factor, redrawn only when the sun or a pane's transmittance changed).
  // InputError for bad settings.
  const ProjectorStats& update(const DisplaySource& source, Renderer& renderer,
                               const ProjectorSettings& settings);
  const ProjectorStats& stats() const { return stats_; }
  void set_profiling(bool on) { profiling_ = on; }
  const ProjectorTimings& timings() const { return timings_; }
  // The image to project after update(): RGBA8, the image's row order (top row first, so
  // upside down for GL: draw it flipped).
  const gl::Texture2D& input_texture() const;
  // The per-pixel sun factor in use (ProjectorView::sun_factors), for the CPU reference.
  const std::vector<float>& sun_factor() const { return sun_factor_; }

  // Reads the last update back: the input, the mask and the preview (its display model
  // chosen from the designed radiance of the surface pixels and `source`'s irradiance, as
  // compensate_projector does).
  ProjectorFrame read_frame(const DisplaySource& source, const ProjectorSettings& settings) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ProjectorStats stats_;
  ProjectorTimings timings_;
  bool profiling_ = false;
  std::vector<float> sun_factor_;
};

}  // namespace ca
