// Colour cards (docs/viewer.md): a printable A4 sheet for a room or the whole model that
// lists each material with its pure colour next to its appearance in the lit room, plus a
// small view of the room. Three steps, each usable alone:
//
//   make_colour_card_data()  pure: model + materials + evaluation → numbers per material
//   layout_colour_card()     where everything goes on which page (points, no drawing)
//   write_colour_card()      the PDF and PNG pages through cairo, optionally ICC-converted
//
// render_colour_card() does the whole headless job from a file (ca-view's flags).
//
// The numbers:
// - Pure colour: the material's linear reflectance ρ (MaterialState), as encoded 8-bit
//   sRGB and hex, CIELab (D65) and LRV = 100·Y, the CIE 1931 luminance factor of ρ (D65,
//   sRGB white = 100; common/colour/colour.h lrv()).
// - Lit appearance: the area-weighted mean radiosity B̄ = Σ A_i B_i / Σ A_i over the
//   material's patches in the selection; its radiance B̄/π (cd/m² per channel) drawn in the
//   room view's display model exactly as a flat-shaded screenshot draws a patch
//   (viewer/display_model.h: perceived, or photographic at the view's EV).
//   The mean is taken before the tone curve, so the swatch is the colour of the mean light.
//   Mean luminance Y(B̄)/π in cd/m² and mean illuminance Y(H̄) in lx come with it.
// - Glazing has no surface colour: it is listed apart, with its transmittance and area.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "common/colour/colour.h"
#include "common/colour/icc.h"
#include "common/evaluation/evaluator.h"
#include "common/evaluation/grid_stats.h"
#include "common/evaluation/model.h"
#include "viewer/renderer.h"
#include "viewer/screenshot_request.h"

namespace CLI {
class App;
}

namespace ca {

// One opaque material as the card shows it.
struct CardMaterial {
  MaterialId id;
  std::string name;
  MaterialKind kind = MaterialKind::Diffuse;
  // Pure colour.
  Rgb reflectance;  // linear
  Srgb8 srgb;
  std::string hex;  // "#rrggbb"
  Lab lab;
  double lrv = 0;  // 0..100
  // Where it is in the selection.
  double area_m2 = 0;
  std::uint32_t patch_count = 0;
  // Lit appearance.
  Rgb mean_radiosity;         // lm/m² per channel, area-weighted
  Rgb mean_irradiance;        // lx per channel, area-weighted
  double luminance_cdm2 = 0;  // Y(mean_radiosity) / π
  double illuminance_lx = 0;  // Y(mean_irradiance)
  Rgb lit_display;            // encoded sRGB 0..1 at the card's exposure
  Srgb8 lit_srgb;
  std::string lit_hex;
};

struct CardGlazing {
  MaterialId id;
  std::string name;
  double transmittance = 0;
  double area_m2 = 0;
};

struct ColourCardData {
  std::string title;     // the scene's name
  std::string daylight;  // describe(Daylight)
  std::string room;      // "whole model" or "N patches"
  double room_area_m2 = 0;
  double ev = 0;                        // photographic exposure (reference with perceived)
  DisplayMapping display;               // display model of the lit swatches and the room view
  std::vector<CardMaterial> materials;  // in model order, only those in the selection
  std::vector<CardGlazing> glazing;
  // The model's calculation grids (common/evaluation/grid_stats.h, what ca-eval --grids
  // writes), listed in the notes; empty when the model has none.
  std::vector<GridStats> grids;
};

// The numbers of every grid of the model for the card (evaluate_grids), or none when the model
// has no grids.
std::vector<GridStats> card_grids(const Model& model, const Daylight& daylight,
                                  const LightState& light, const Evaluation& evaluation,
                                  const SensorEvaluator& evaluate_sensors, double target_lx);

// The card's lines about the grids (a heading, then one line per grid):
// "  desk (10 x 8 points): E mean 412.3 lx (min 120.1, max 2210), U0 0.291, 61.2 % of the plane
// (58.8 % of the points) at >= 300 lx, DF mean 4.102 % median 2.903 %".
std::vector<std::string> card_grid_lines(const ColourCardData& data);

// The scene's name for a title: "window-room/scene.json" from the model's scene file (its
// folder and file name), or "untitled" when the model has none.
std::string scene_name(const Model& model);

// The card's numbers for the patches of `room` (nullptr: the whole model). `evaluation`
// belongs to `materials` and the light described by `daylight`; `display` is the room view's
// display model (RenderInfo::display, or choose_display_mapping() of the selection's patch
// radiances). A patch id repeated in
// `room` counts once. InputError when `room` is empty or names a patch the model lacks;
// CA_CHECKs that the evaluation and material state fit the model.
ColourCardData make_colour_card_data(const Model& model, const MaterialState& materials,
                                     const Evaluation& evaluation, const std::vector<PatchId>* room,
                                     const Daylight& daylight, const DisplayMapping& display);

// "0-99,120,130-140" → those patch ids in the order given. InputError naming `flag`
// for anything else (empty items, a range that runs backwards, a number too large).
std::vector<PatchId> parse_patch_list(const std::string& text, const std::string& flag);

// --- layout ---

enum class PageOrientation { Portrait, Landscape };

// A4 in PostScript points (1/72 in): 210 × 297 mm.
inline constexpr double kA4ShortPt = 595.2756;
inline constexpr double kA4LongPt = 841.8898;

// An axis-aligned box on a page, points, origin at the top-left corner, y down.
struct CardRect {
  double x = 0, y = 0, w = 0, h = 0;
  bool contains(double px, double py) const {
    return px >= x && px <= x + w && py >= y && py <= y + h;
  }
};

// Where one material's row goes.
struct CardRowPlace {
  std::size_t material = 0;  // index into ColourCardData::materials
  int page = 0;
  CardRect row, pure, lit;  // the row's box and its two swatches
};

struct CardLayout {
  double page_w = 0, page_h = 0;
  int pages = 1;
  std::optional<CardRect> view;  // on page 0, with the room view's aspect
  std::vector<CardRowPlace> rows;
  int notes_page = 0;  // the notes and the glazing list come last
  CardRect notes;
};

// Rows go top to bottom (portrait: one column; landscape: two), under the header and the
// room view on the first page; a new page starts when the next row or the closing notes
// would reach the footer.
CardLayout layout_colour_card(const ColourCardData& data, const Image* room_view,
                              PageOrientation orientation);

// --- output ---

struct CardOutputOptions {
  PageOrientation orientation = PageOrientation::Portrait;
  double png_dpi = 150;  // PNG pixels per inch (A4 portrait at 150 dpi: 1240 × 1754)
  // Output ICC profile for print; empty: sRGB. With an RGB or gray profile the swatches
  // and the room view are written as that device's values (8-bit), to be printed without
  // further colour management. A CMYK profile can't be drawn by cairo (RGB only): the
  // swatches stay sRGB and each row prints the CMYK values the profile gives.
  std::string icc_profile;
  RenderingIntent intent = RenderingIntent::kRelativeColorimetric;
};

struct CardOutput {
  int pages = 0;
  std::vector<std::string> png_files;  // page 1 at png_path, page n at STEM-n.png
  std::string colour_space;            // what the card says about its colours
};

// Page n ≥ 2 of a card whose first page is `png_path`: "card.png" → "card-2.png".
std::string card_png_page_path(const std::string& png_path, int page);

// Writes the PDF (all pages) and the PNG pages; either path may be empty, not both.
// room_view may be null (no view on the card). Each file is written under a temporary name
// beside it and renamed onto the path when complete. InputError naming the path when a file
// can't be written, or naming the profile when it can't be used.
CardOutput write_colour_card(const ColourCardData& data, const Image* room_view,
                             const std::string& pdf_path, const std::string& png_path,
                             const CardOutputOptions& options = {});

// --- headless ---

// What a colour card adds to a screenshot request.
struct ColourCardRequest {
  std::string pdf, png;  // at least one
  std::string room;      // patch list (parse_patch_list); empty: the whole model
  std::string title;     // empty: scene_name()
  CardOutputOptions output;
  bool cpu = false;  // CPU evaluator and no room view: needs no OpenGL
  // The grids' target (ScreenshotRequest::grid_target_lx) and their planes in the room view
  // (ScreenshotRequest::grid_plane) come with the screenshot request.

  // --card-pdf, --card-png, --card-room, --card-title, --card-icc, --card-landscape,
  // --card-dpi, --card-cpu.
  void add_flags(CLI::App& app);
};

struct ColourCardResult {
  ColourCardData data;
  CardOutput output;
};

// The whole job: opens shot.file, evaluates shot.eval (GPU, or CPU with card.cpu), renders
// the room view with shot.view, shot.render and shot.width × shot.height (also written to
// shot.png when that is set) and writes the card in the view's display model
// (RenderInfo::display). Without a colour view (card.cpu, or false colour) the display model
// is chosen from the radiance of the selection's patches, one sample each; the renderer's
// comes from the pixels it draws (the view through glazing included), so give the
// photographic display at a manual EV where a CPU card must match a GPU view exactly. Progress goes
// to `log` (may be null). InputError for a missing or bad file and bad flags; gl::GlError if the
// context fails.
ColourCardResult render_colour_card(const ScreenshotRequest& shot, const ColourCardRequest& card,
                                    std::ostream* log);

}  // namespace ca
