// Draws the evaluated patches (docs/viewer.md): per-vertex smooth colours (each patch corner the
// area-weighted average of the patches around that vertex with the same material and a
// normal within 30°, so creases stay sharp) or flat per patch; then exposure, the tone
// curve and sRGB (viewer/tone_map.h), or false colour of luminance or illuminance with a
// legend bar drawn into the image. Perspective views look through the glazing at the CIE sky,
// the sun's disc and the ground, times the panes' transmittance, and add the direct sun per
// pixel (docs/viewer.md "Through the window", "Direct sun per pixel"). Works in any current GL 4.5
// context (headless EGL here, a GLFW window later); draws into its own framebuffers and hands back
// the pixels.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/evaluation/model.h"
#include "viewer/camera.h"
#include "viewer/display_model.h"
#include "viewer/gl.h"
#include "viewer/gpu_evaluator.h"
#include "viewer/grid_overlay.h"
#include "viewer/tone_map.h"

namespace ca {

enum class Shading { Smooth, Flat };
enum class DisplayQuantity { Colour, FalseLuminance, FalseIlluminance };

// "colour", "luminance", "illuminance"; InputError otherwise.
DisplayQuantity parse_display_quantity(const std::string& name);

struct RenderSettings {
  Shading shading = Shading::Smooth;
  DisplayQuantity quantity = DisplayQuantity::Colour;
  DisplayMode display = DisplayMode::Perceived;  // colour: perceived or photographic
  ExposureSetting exposure;
  std::optional<double> false_lo, false_hi;  // cd/m² or lx; default from the patches
  bool legend = true;                        // with false colour
};

// 8-bit RGBA, top row first.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;
  const std::uint8_t* pixel(int x, int y) const { return &rgba[4 * (std::size_t(y) * width + x)]; }
};

struct RenderInfo {
  double ev = 0;           // the exposure used (colour; photographic auto EV with perceived)
  DisplayMapping display;  // the display model used (colour), from the pixels in view
  double false_lo = 0, false_hi = 0;     // the scale used (false colour)
  double grid_lo = 0, grid_hi = 0;       // the grid planes' scale, lx (with a grid overlay)
  std::vector<std::uint32_t> patch_ids;  // per pixel, top row first; kNoPatch where none
  static constexpr std::uint32_t kNoPatch = 0xffffffffu;
};

class Renderer {
 public:
  // Uploads the geometry of `tables` (vertices relative to `origin`); draws what `evaluator`
  // last evaluated.
  Renderer(const Model& tables, const DisplaySource& evaluator);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // draw() and read_image(), with the patch ids when `info` is given.
  Image render(const Camera& camera, int width, int height, const RenderSettings& settings,
               RenderInfo* info = nullptr);

  // Draws into the renderer's own targets (kept while the size stays the same); `info` gets
  // the exposure or the false-colour scale, not the ids.
  void draw(const Camera& camera, int width, int height, const RenderSettings& settings,
            RenderInfo* info);
  Image read_image() const;  // of the last draw
  // The linear radiance (cd/m² per channel) of the last draw before any display mapping,
  // r, g, b per pixel, top row first; in perspective views the sky, sun or ground where no
  // patch was drawn (and τ × that through glazing), elsewhere 0 where no patch was drawn.
  std::vector<float> read_radiance() const;
  // The direct sun's factor per pixel of a view (top row first): cos θ × the shadow map's
  // visibility × the transmittance of the panes towards the sun — what kPatchFragment
  // multiplies by the sun's normal illuminance and the reflectance — for the opaque surface
  // seen; 0 where none or without sun. Replaces the last draw's radiance and ids (not the
  // image blit() shows unless the size changed). For the projector (viewer/projector_gpu.h).
  std::vector<float> sun_factors(const Camera& camera, int width, int height);
  std::vector<std::uint32_t> read_patch_ids() const;  // per pixel, top row first
  std::uint32_t patch_at(int x, int y) const;  // pixel from the top left; kNoPatch where none
  // Copies the last draw into the bound window's framebuffer at (x, y) (bottom left), size w × h.
  void blit(int x, int y, int width, int height) const;

  // Draws each patch at the given corners (3 per patch, world frame; e.g. an unfolded room)
  // instead of the model's geometry; nullptr returns to the model.
  void set_layout(const std::vector<std::array<Vec3, 3>>* corners);

  // Draws the grids' false-colour planes over the view (viewer/grid_overlay.h; the legend in lx
  // in colour mode, the view's scale in false colour of illuminance); nullptr: none. The
  // overlay must outlive its use.
  void set_grid_overlay(const GridOverlay* overlay);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes an Image as PNG (stb_image_write). InputError naming the path on failure.
void write_png(const Image& image, const std::string& path);

}  // namespace ca
