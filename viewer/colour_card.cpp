#include "viewer/colour_card.h"

#include <cairo-pdf.h>
#include <cairo.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <ostream>
#include <sstream>

#include "common/evaluation/eval_request.h"
#include "common/file/atomic_write.h"
#include "common/file/model_file.h"
#include "viewer/headless.h"
#include "viewer/tone_map.h"

namespace ca {

// ---------------------------------------------------------------------------------------
// Data
// ---------------------------------------------------------------------------------------

std::string scene_name(const Model& model) {
  if (model.scene_file.empty()) return "untitled";
  const std::filesystem::path p(model.scene_file);
  const std::filesystem::path folder = p.parent_path().filename();
  return folder.empty() ? p.filename().string() : (folder / p.filename()).string();
}

namespace {

struct MaterialSums {
  double area = 0;
  Rgb radiosity_area, irradiance_area;  // Σ A·B, Σ A·H
  std::uint32_t patches = 0;
};

// Which patches are in the room; every patch when room is null.
std::vector<char> selected_patches(const Model& model, const std::vector<PatchId>* room) {
  const std::size_t n = model.patch_count();
  if (room == nullptr) return std::vector<char>(n, 1);
  if (room->empty()) throw InputError("colour card: the room has no patches");
  std::vector<char> chosen(n, 0);
  for (const PatchId id : *room) {
    if (!id.valid() || id.value >= n)
      throw InputError("colour card: patch " + std::to_string(id.value) +
                       " is not in the model (it has " + std::to_string(n) + " patches, 0.." +
                       std::to_string(n == 0 ? 0 : n - 1) + ")");
    chosen[id.value] = 1;
  }
  return chosen;
}

CardMaterial card_material(const Model& model, std::uint32_t m, const Rgb& reflectance,
                           const MaterialSums& s, const DisplayMapping& display) {
  CardMaterial c;
  c.id = MaterialId(m);
  c.name = model.materials[m].name;
  c.kind = model.materials[m].kind;
  c.reflectance = reflectance;
  c.srgb = srgb8_from_linear(reflectance);
  c.hex = format_hex_colour(reflectance);
  c.lab = linear_to_lab(reflectance);
  c.lrv = lrv(reflectance);
  c.area_m2 = s.area;
  c.patch_count = s.patches;
  c.mean_radiosity = s.area > 0 ? s.radiosity_area / s.area : Rgb();
  c.mean_irradiance = s.area > 0 ? s.irradiance_area / s.area : Rgb();
  c.luminance_cdm2 = c.mean_radiosity.luminance() / kPi;
  c.illuminance_lx = c.mean_irradiance.luminance();
  c.lit_display = display.display(c.mean_radiosity / kPi);
  // display() is already encoded; decode so that the 8-bit helpers re-encode it exactly.
  const Rgb lit_linear = srgb_decode(c.lit_display);
  c.lit_srgb = srgb8_from_linear(lit_linear);
  c.lit_hex = format_hex_colour(lit_linear);
  return c;
}

}  // namespace

ColourCardData make_colour_card_data(const Model& model, const MaterialState& materials,
                                     const Evaluation& evaluation, const std::vector<PatchId>* room,
                                     const Daylight& daylight, const DisplayMapping& display) {
  CA_CHECK_EQ(evaluation.patch_radiosity.size(), model.patch_count());
  CA_CHECK_EQ(evaluation.patch_irradiance.size(), model.patch_count());
  CA_CHECK_EQ(materials.reflectance.size(), model.materials.size());
  CA_CHECK_EQ(materials.transmittance.size(), model.materials.size());
  const std::vector<char> chosen = selected_patches(model, room);

  std::vector<MaterialSums> sums(model.materials.size());
  std::size_t chosen_count = 0;
  double room_area = 0;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    if (!chosen[i]) continue;
    const std::uint32_t m = model.patch_material[i];
    CA_CHECK_LT(m, sums.size());
    const double a = model.patch_area[i];
    MaterialSums& s = sums[m];
    s.area += a;
    s.radiosity_area += evaluation.patch_radiosity[i] * a;
    s.irradiance_area += evaluation.patch_irradiance[i] * a;
    ++s.patches;
    ++chosen_count;
    room_area += a;
  }

  ColourCardData data;
  data.title = scene_name(model);
  data.daylight = describe(daylight);
  data.room = room ? std::to_string(chosen_count) + " patches" : "whole model";
  data.room_area_m2 = room_area;
  data.ev = display.ev;
  data.display = display;
  for (std::uint32_t m = 0; m < model.materials.size(); ++m) {
    if (sums[m].patches == 0) continue;
    if (model.materials[m].kind == MaterialKind::Glazing)
      data.glazing.push_back(
          {MaterialId(m), model.materials[m].name, materials.transmittance[m], sums[m].area});
    else
      data.materials.push_back(card_material(model, m, materials.reflectance[m], sums[m], display));
  }
  return data;
}

std::vector<PatchId> parse_patch_list(const std::string& text, const std::string& flag) {
  const auto bad = [&](const std::string& why) {
    return InputError(flag + ": " + why + " in \"" + text +
                      "\" (expected ids and ranges, e.g. 0-99,120)");
  };
  const auto parse_id = [&](const std::string& s) -> std::uint32_t {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
      throw bad("\"" + s + "\" is not a patch id");
    if (s.size() > 10 || std::stoull(s) >= PatchId::invalid().value)
      throw bad("patch id " + s + " is too large");
    return static_cast<std::uint32_t>(std::stoull(s));
  };
  // A bound on one range, so that a typing slip can't ask for billions of ids.
  constexpr std::uint32_t kMaxRange = 1u << 26;
  std::vector<PatchId> ids;
  if (text.empty() || text.back() == ',') throw bad("an empty item");
  std::stringstream items(text);
  std::string item;
  while (std::getline(items, item, ',')) {
    if (item.empty()) throw bad("an empty item");
    const std::size_t dash = item.find('-');
    const std::uint32_t first = parse_id(item.substr(0, dash));
    const std::uint32_t last = dash == std::string::npos ? first : parse_id(item.substr(dash + 1));
    if (last < first) throw bad("the range " + item + " runs backwards");
    if (last - first >= kMaxRange)
      throw bad("the range " + item + " is longer than " + std::to_string(kMaxRange));
    for (std::uint64_t v = first; v <= last; ++v)
      ids.push_back(PatchId(static_cast<std::uint32_t>(v)));
  }
  return ids;
}

// ---------------------------------------------------------------------------------------
// Layout
// ---------------------------------------------------------------------------------------

namespace {

// Measures in points. Rows hold four or five lines of 8.5 pt text beside two 52 pt swatches.
constexpr double kMargin = 40;
constexpr double kFirstHeader = 74;  // title and three lines
constexpr double kLaterHeader = 26;  // title (continued)
constexpr double kFooter = 20;
constexpr double kColumnHead = 13;  // "pure" / "lit" above the first row of a column
constexpr double kRowHeight = 62;
constexpr double kSwatch = 52;
constexpr double kSwatchGap = 5;
constexpr double kColumnGap = 18;
constexpr double kNoteLine = 10.5;
constexpr double kGap = 10;

}  // namespace

std::vector<std::string> card_grid_lines(const ColourCardData& data) {
  std::vector<std::string> lines;
  if (data.grids.empty()) return lines;
  lines.push_back(
      "Calculation grids (the points' illuminance; U0 = Emin/Emean; DF under the CIE "
      "overcast sky only):");
  for (const GridStats& g : data.grids) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "  %s (%d x %d points): E mean %.4g lx (min %.4g, max %.4g), U0 %.3f",
                  g.name.c_str(), g.columns, g.rows, g.mean_lx, g.min_lx, g.max_lx, g.uniformity);
    lines.push_back(buf);
    std::snprintf(buf, sizeof buf, "    %.1f %% of the plane (%.1f %% of the points) at >= %.4g lx",
                  100 * g.area_at_target, 100 * g.points_at_target, g.target_lx);
    std::string line = buf;
    if (g.df_mean_pct) {
      std::snprintf(buf, sizeof buf, ", DF mean %.4g %% median %.4g %%", *g.df_mean_pct,
                    *g.df_median_pct);
      line += buf;
    }
    lines.push_back(line);
  }
  return lines;
}

std::vector<GridStats> card_grids(const Model& model, const Daylight& daylight,
                                  const LightState& light, const Evaluation& evaluation,
                                  const SensorEvaluator& evaluate_sensors, double target_lx) {
  if (model_grids(model).empty()) return {};
  return evaluate_grids(model, daylight, light, evaluation, evaluate_sensors, target_lx);
}

namespace {

// The closing notes, one string per line (layout needs their count, drawing their text).
std::vector<std::string> note_lines(const ColourCardData& data) {
  char ev[32];
  std::snprintf(ev, sizeof ev, "%.2f", data.ev);
  std::vector<std::string> lines = {
      "Pure: the reflectance as sRGB (IEC 61966-2-1), CIELab (D65) and LRV = 100 Y,",
      "the CIE luminance factor of the reflectance (white 100).",
      "Lit: the area-weighted mean radiosity B of the material's surfaces in this selection,",
  };
  if (data.display.mode == DisplayMode::Photographic) {
    lines.push_back(std::string("as a flat-shaded room view draws it, photographic at EV ") + ev +
                    ": radiance B/\u03c0,");
    lines.push_back(
        "k = 1/(1.2\u00b72^EV), Reinhard on luminance, sRGB; cd/m\u00b2 and lx: their mean");
  } else {
    char la[64];
    std::snprintf(la, sizeof la, "%.3g", data.display.adapting_luminance);
    lines.push_back(
        "as a flat-shaded room view draws it, as perceived by a person adapted to the view:");
    lines.push_back(std::string("radiance B/\u03c0, CAT16 to the light seen (D ") +
                    std::to_string(data.display.degree).substr(0, 4) +
                    "), Ward 1994 contrast scale at La " + la + " cd/m\u00b2;");
    lines.push_back("sRGB. cd/m\u00b2 and lx: their mean");
  }
  lines.push_back("luminance and illuminance.");
  for (const std::string& g : card_grid_lines(data)) lines.push_back(g);
  if (!data.glazing.empty()) {
    lines.push_back("Glazing (no surface colour):");
    for (const CardGlazing& g : data.glazing) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "  %s: transmittance %.2f, %.2f m\u00b2", g.name.c_str(),
                    g.transmittance, g.area_m2);
      lines.push_back(buf);
    }
  }
  return lines;
}

CardRect fit_view(const Image& view, double x, double y, double max_w, double max_h) {
  const double aspect = double(view.width) / view.height;
  double w = max_w, h = max_w / aspect;
  if (h > max_h) {
    h = max_h;
    w = max_h * aspect;
  }
  return {x, y, w, h};
}

}  // namespace

CardLayout layout_colour_card(const ColourCardData& data, const Image* room_view,
                              PageOrientation orientation) {
  CardLayout L;
  const bool portrait = orientation == PageOrientation::Portrait;
  L.page_w = portrait ? kA4ShortPt : kA4LongPt;
  L.page_h = portrait ? kA4LongPt : kA4ShortPt;
  const double content_w = L.page_w - 2 * kMargin;
  const double bottom = L.page_h - kMargin - kFooter;  // nothing but the footer below
  const int columns = portrait ? 1 : 2;
  const double column_w = (content_w - (columns - 1) * kColumnGap) / columns;

  double top = kMargin + kFirstHeader;
  if (room_view != nullptr && room_view->width > 0 && room_view->height > 0) {
    L.view = fit_view(*room_view, kMargin, top, content_w, portrait ? 220 : 170);
    top += L.view->h + kGap;
  }
  int page = 0;
  double y = top + kColumnHead;
  int column = 0;
  for (std::size_t i = 0; i < data.materials.size(); ++i) {
    if (y + kRowHeight > bottom) {
      ++page;
      y = kMargin + kLaterHeader + kColumnHead;
    }
    const double x = kMargin + column * (column_w + kColumnGap);
    CardRowPlace r;
    r.material = i;
    r.page = page;
    r.row = {x, y, column_w, kRowHeight};
    r.pure = {x, y + 2, kSwatch, kSwatch};
    r.lit = {x + kSwatch + kSwatchGap, y + 2, kSwatch, kSwatch};
    L.rows.push_back(r);
    if (++column == columns) {
      column = 0;
      y += kRowHeight;
    }
  }
  if (column != 0) y += kRowHeight;
  const double notes_h = double(note_lines(data).size()) * kNoteLine + 4;
  y += kGap;
  if (y + notes_h > bottom) {
    ++page;
    y = kMargin + kLaterHeader;
  }
  L.notes_page = page;
  L.notes = {kMargin, y, content_w, notes_h};
  L.pages = page + 1;
  return L;
}

// ---------------------------------------------------------------------------------------
// Colours for the page: sRGB, or an output profile's device values
// ---------------------------------------------------------------------------------------

namespace {

struct FillColour {
  double r = 0, g = 0, b = 0;  // what cairo draws, 0..1 in steps of 1/255
  std::string device_values;   // a profile's values ("RGB 201 203 196"), empty for sRGB
};

double byte_fraction(double v) { return std::round(std::clamp(v, 0.0, 1.0) * 255.0) / 255.0; }

// Without a profile every colour is its 8-bit sRGB value. With one, lcms converts the
// linear colour; cairo's 16-bit colour of n/255 is n·257, so PNG pixels come out as n.
class CardColours {
 public:
  explicit CardColours(const CardOutputOptions& options) {
    if (options.icc_profile.empty()) {
      note_ = "Colours: sRGB (IEC 61966-2-1), as on screen.";
      return;
    }
    const IccProfile profile = IccProfile::from_file(options.icc_profile);
    transform_.emplace(IccTransform::from_linear_srgb(profile, options.intent));
    const std::string desc =
        profile.description().empty() ? std::string() : " \"" + profile.description() + "\"";
    const std::string name = std::filesystem::path(options.icc_profile).filename().string();
    note_ = transform_->device_space() == DeviceSpace::kCmyk
                ? "Colours: sRGB on this sheet; CMYK for print from ICC profile" + desc + " (" +
                      name + ")."
                : "Colours: device values of ICC profile" + desc + " (" + name +
                      "); print without further colour management.";
  }

  const std::string& note() const { return note_; }

  FillColour fill(const Rgb& linear) const {
    FillColour f;
    if (!transform_ || transform_->device_space() == DeviceSpace::kCmyk) {
      const Srgb8 s = srgb8_from_linear(linear);
      f = {s.r / 255.0, s.g / 255.0, s.b / 255.0, {}};
    }
    if (!transform_) return f;
    const std::vector<double> v = transform_->apply(clamp_unit(linear));
    char buf[80];
    switch (transform_->device_space()) {
      case DeviceSpace::kCmyk:
        std::snprintf(buf, sizeof buf, "CMYK %.0f %.0f %.0f %.0f %%", 100 * v[0], 100 * v[1],
                      100 * v[2], 100 * v[3]);
        break;
      case DeviceSpace::kGray:
        f.r = f.g = f.b = byte_fraction(v[0]);
        std::snprintf(buf, sizeof buf, "gray %.0f", 255 * f.r);
        break;
      case DeviceSpace::kRgb:
        f.r = byte_fraction(v[0]);
        f.g = byte_fraction(v[1]);
        f.b = byte_fraction(v[2]);
        std::snprintf(buf, sizeof buf, "RGB %.0f %.0f %.0f", 255 * f.r, 255 * f.g, 255 * f.b);
        break;
    }
    f.device_values = buf;
    return f;
  }

  // The room view's 8-bit sRGB pixels in the page's colours (unchanged for sRGB and CMYK).
  std::vector<std::uint8_t> convert_rgba(const Image& image) const {
    std::vector<std::uint8_t> out = image.rgba;
    if (!transform_ || transform_->device_space() == DeviceSpace::kCmyk) return out;
    const std::size_t n = std::size_t(image.width) * image.height;
    std::vector<Rgb> linear(n);
    for (std::size_t i = 0; i < n; ++i)
      linear[i] =
          linear_from_srgb8({image.rgba[4 * i], image.rgba[4 * i + 1], image.rgba[4 * i + 2]});
    std::vector<double> device(n * std::size_t(transform_->channels()));
    transform_->apply(linear, device);
    const std::size_t ch = std::size_t(transform_->channels());
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c)
        out[4 * i + c] = static_cast<std::uint8_t>(
            std::lround(255 * byte_fraction(device[i * ch + (ch == 1 ? 0 : c)])));
    return out;
  }

 private:
  std::optional<IccTransform> transform_;
  std::string note_;
};

// ---------------------------------------------------------------------------------------
// Drawing
// ---------------------------------------------------------------------------------------

struct SurfaceCloser {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextCloser {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using SurfacePtr = std::unique_ptr<cairo_surface_t, SurfaceCloser>;
using ContextPtr = std::unique_ptr<cairo_t, ContextCloser>;

void check_cairo(cairo_status_t status, const std::string& path, const std::string& what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw InputError(FileLoc{path}, "cannot write the colour card (" + what +
                                        "): " + cairo_status_to_string(status));
}

// Everything one page needs, so that the PDF and the PNG draw from the same call.
struct PageContent {
  const ColourCardData& data;
  const CardLayout& layout;
  const CardColours& colours;
  cairo_surface_t* view = nullptr;  // the room view as a cairo image, or null
};

enum class Weight { Regular, Bold };

void set_font(cairo_t* cr, double size, Weight weight) {
  cairo_select_font_face(
      cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
      weight == Weight::Bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

void pop_utf8_character(std::string& s) {
  while (!s.empty() && (static_cast<unsigned char>(s.back()) & 0xc0) == 0x80) s.pop_back();
  if (!s.empty()) s.pop_back();
}

// Draws `s` with its baseline at (x, y), cut with an ellipsis where it would pass max_w.
void text(cairo_t* cr, double x, double y, std::string s, double max_w) {
  const std::string ellipsis = "\u2026";
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  if (e.x_advance > max_w) {
    do {
      pop_utf8_character(s);
      cairo_text_extents(cr, (s + ellipsis).c_str(), &e);
    } while (!s.empty() && e.x_advance > max_w);
    s += ellipsis;
  }
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

void grey(cairo_t* cr, double v) { cairo_set_source_rgb(cr, v, v, v); }

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v >= 100 ? "%.0f" : (v >= 10 ? "%.1f" : "%.2f"), v);
  return buf;
}

void draw_header(cairo_t* cr, const PageContent& p, int page) {
  const double w = p.layout.page_w - 2 * kMargin;
  grey(cr, 0);
  if (page > 0) {
    set_font(cr, 12, Weight::Bold);
    text(cr, kMargin, kMargin + 12, p.data.title + " (continued)", w);
    return;
  }
  set_font(cr, 18, Weight::Bold);
  text(cr, kMargin, kMargin + 18, p.data.title, w);
  set_font(cr, 9.5, Weight::Regular);
  char room[200];
  std::snprintf(room, sizeof room, "Colour card: %s, %.1f m\u00b2, %zu materials; display %s",
                p.data.room.c_str(), p.data.room_area_m2, p.data.materials.size(),
                p.data.display.mode == DisplayMode::Perceived
                    ? "as perceived (lit swatches adapted to the view)"
                    : ("photographic, EV " + number(p.data.ev)).c_str());
  text(cr, kMargin, kMargin + 36, "Daylight: " + p.data.daylight, w);
  text(cr, kMargin, kMargin + 50, room, w);
  text(cr, kMargin, kMargin + 64, p.colours.note(), w);
}

void draw_view(cairo_t* cr, const PageContent& p) {
  const CardRect& r = *p.layout.view;
  const double sx = r.w / cairo_image_surface_get_width(p.view),
               sy = r.h / cairo_image_surface_get_height(p.view);
  cairo_save(cr);
  cairo_translate(cr, r.x, r.y);
  cairo_scale(cr, sx, sy);
  cairo_set_source_surface(cr, p.view, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_GOOD);
  cairo_pattern_set_extend(cairo_get_source(cr), CAIRO_EXTEND_PAD);  // no faded edge
  cairo_rectangle(cr, 0, 0, cairo_image_surface_get_width(p.view),
                  cairo_image_surface_get_height(p.view));
  cairo_fill(cr);
  cairo_restore(cr);
  grey(cr, 0.6);
  cairo_set_line_width(cr, 0.5);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  cairo_stroke(cr);
}

void swatch(cairo_t* cr, const CardRect& r, const FillColour& c) {
  cairo_set_source_rgb(cr, c.r, c.g, c.b);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  cairo_fill(cr);
  // A hairline frame so white swatches show on white paper; it covers only the edge.
  grey(cr, 0.6);
  cairo_set_line_width(cr, 0.4);
  cairo_rectangle(cr, r.x, r.y, r.w, r.h);
  cairo_stroke(cr);
}

void draw_row(cairo_t* cr, const PageContent& p, const CardRowPlace& r, bool first_in_column) {
  const CardMaterial& m = p.data.materials[r.material];
  if (first_in_column) {
    set_font(cr, 7.5, Weight::Regular);
    grey(cr, 0.35);
    text(cr, r.pure.x, r.row.y - 3, "pure", kSwatch);
    text(cr, r.lit.x, r.row.y - 3, "lit", kSwatch);
  }
  const FillColour pure = p.colours.fill(m.reflectance);
  const FillColour lit = p.colours.fill(srgb_decode(m.lit_display));
  swatch(cr, r.pure, pure);
  swatch(cr, r.lit, lit);

  const double x = r.lit.x + kSwatch + 10, w = r.row.x + r.row.w - x;
  char line[4][200];
  std::snprintf(line[0], sizeof line[0], "%s   sRGB %d %d %d   LRV %.1f", m.hex.c_str(), m.srgb.r,
                m.srgb.g, m.srgb.b, m.lrv);
  std::snprintf(line[1], sizeof line[1], "CIELab  L %.2f  a %.2f  b %.2f", m.lab.l, m.lab.a,
                m.lab.b);
  std::snprintf(line[2], sizeof line[2], "lit %s   %s cd/m\u00b2   %s lx", m.lit_hex.c_str(),
                number(m.luminance_cdm2).c_str(), number(m.illuminance_lx).c_str());
  std::snprintf(line[3], sizeof line[3], "%.2f m\u00b2 in %u patch%s%s", m.area_m2, m.patch_count,
                m.patch_count == 1 ? "" : "es", m.kind == MaterialKind::Emitter ? ", emitter" : "");
  grey(cr, 0);
  set_font(cr, 10.5, Weight::Bold);
  text(cr, x, r.row.y + 11, m.name, w);
  set_font(cr, 8.5, Weight::Regular);
  for (int i = 0; i < 4; ++i) text(cr, x, r.row.y + 23 + 10.5 * i, line[i], w);
  if (!pure.device_values.empty())
    text(cr, x, r.row.y + 23 + 10.5 * 4,
         "print " + pure.device_values + "   lit " + lit.device_values, w);
}

void draw_notes(cairo_t* cr, const PageContent& p) {
  const CardRect& r = p.layout.notes;
  set_font(cr, 7.5, Weight::Regular);
  grey(cr, 0.25);
  double y = r.y + kNoteLine;
  for (const std::string& s : note_lines(p.data)) {
    text(cr, r.x, y, s, r.w);
    y += kNoteLine;
  }
}

void draw_footer(cairo_t* cr, const PageContent& p, int page) {
  set_font(cr, 7.5, Weight::Regular);
  grey(cr, 0.4);
  const std::string s = "Colored Architecture colour card, page " + std::to_string(page + 1) +
                        " of " + std::to_string(p.layout.pages);
  text(cr, kMargin, p.layout.page_h - kMargin, s, p.layout.page_w - 2 * kMargin);
}

void draw_page(cairo_t* cr, const PageContent& p, int page) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  draw_header(cr, p, page);
  if (page == 0 && p.layout.view && p.view) draw_view(cr, p);
  double column_top = -1;
  for (const CardRowPlace& r : p.layout.rows) {
    if (r.page != page) continue;
    if (column_top < 0) column_top = r.row.y;
    draw_row(cr, p, r, r.row.y == column_top);
  }
  if (page == p.layout.notes_page) draw_notes(cr, p);
  draw_footer(cr, p, page);
}

// The room view as a cairo image (opaque: the renderer's alpha is not a print matte).
SurfacePtr view_surface(const Image& image, const CardColours& colours, const std::string& path) {
  SurfacePtr s(cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height));
  check_cairo(cairo_surface_status(s.get()), path, "room view");
  const std::vector<std::uint8_t> rgba = colours.convert_rgba(image);
  cairo_surface_flush(s.get());
  unsigned char* data = cairo_image_surface_get_data(s.get());
  const int stride = cairo_image_surface_get_stride(s.get());
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + std::size_t(y) * stride);
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* px = &rgba[4 * (std::size_t(y) * image.width + x)];
      row[x] = (std::uint32_t(px[0]) << 16) | (std::uint32_t(px[1]) << 8) | px[2];
    }
  }
  cairo_surface_mark_dirty(s.get());
  return s;
}

void write_pdf(const PageContent& p, const std::string& path) {
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    SurfacePtr surface(cairo_pdf_surface_create(tmp.c_str(), p.layout.page_w, p.layout.page_h));
    check_cairo(cairo_surface_status(surface.get()), path, "PDF");
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_TITLE,
                                   ("Colour card: " + p.data.title).c_str());
    cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATOR,
                                   "Colored Architecture");
    {
      ContextPtr cr(cairo_create(surface.get()));
      for (int page = 0; page < p.layout.pages; ++page) {
        draw_page(cr.get(), p, page);
        cairo_show_page(cr.get());
        check_cairo(cairo_status(cr.get()), path, "page " + std::to_string(page + 1));
      }
    }
    cairo_surface_finish(surface.get());  // writes the file; errors show in the status
    check_cairo(cairo_surface_status(surface.get()), path, "PDF");
  });
}

void write_png_page(const PageContent& p, int page, double dpi, const std::string& path) {
  const double scale = dpi / 72.0;
  const int w = static_cast<int>(std::lround(p.layout.page_w * scale));
  const int h = static_cast<int>(std::lround(p.layout.page_h * scale));
  SurfacePtr surface(cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h));
  check_cairo(cairo_surface_status(surface.get()), path, "PNG page");
  {
    ContextPtr cr(cairo_create(surface.get()));
    cairo_scale(cr.get(), scale, scale);
    draw_page(cr.get(), p, page);
    check_cairo(cairo_status(cr.get()), path, "page " + std::to_string(page + 1));
  }
  cairo_surface_flush(surface.get());
  write_atomically(path, [&](const std::filesystem::path& tmp) {
    check_cairo(cairo_surface_write_to_png(surface.get(), tmp.c_str()), path, "PNG");
  });
}

}  // namespace

std::string card_png_page_path(const std::string& png_path, int page) {
  if (page <= 1) return png_path;
  const std::filesystem::path p(png_path);
  return (p.parent_path() /
          (p.stem().string() + "-" + std::to_string(page) + p.extension().string()))
      .string();
}

CardOutput write_colour_card(const ColourCardData& data, const Image* room_view,
                             const std::string& pdf_path, const std::string& png_path,
                             const CardOutputOptions& options) {
  if (pdf_path.empty() && png_path.empty())
    throw InputError("colour card: no PDF or PNG path given");
  if (!(options.png_dpi >= 30 && options.png_dpi <= 1200))
    throw InputError("--card-dpi: " + std::to_string(options.png_dpi) + " is outside 30..1200");
  const CardColours colours(options);
  const CardLayout layout = layout_colour_card(data, room_view, options.orientation);
  SurfacePtr view;
  if (room_view && layout.view)
    view = view_surface(*room_view, colours, pdf_path.empty() ? png_path : pdf_path);
  const PageContent content{data, layout, colours, view.get()};

  CardOutput out;
  out.pages = layout.pages;
  out.colour_space = colours.note();
  if (!pdf_path.empty()) write_pdf(content, pdf_path);
  if (!png_path.empty()) {
    for (int page = 0; page < layout.pages; ++page) {
      out.png_files.push_back(card_png_page_path(png_path, page + 1));
      write_png_page(content, page, options.png_dpi, out.png_files.back());
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Headless
// ---------------------------------------------------------------------------------------

void ColourCardRequest::add_flags(CLI::App& app) {
  app.add_option("--card-pdf", pdf,
                 "write a colour card (A4 PDF) of the materials in view of --card-room");
  app.add_option("--card-png", png, "write the colour card as PNG (page n > 1: STEM-n.png)");
  app.add_option("--card-room", room,
                 "patch ids of the room, e.g. 0-99,120 (default: the whole model)");
  app.add_option("--card-title", title,
                 "the card's title (default: the scene's folder and file name)");
  app.add_option("--card-icc", output.icc_profile, "output ICC profile for print (default: sRGB)");
  app.add_flag_callback(
      "--card-landscape", [this] { output.orientation = PageOrientation::Landscape; },
      "A4 landscape (two columns) instead of portrait");
  app.add_option("--card-dpi", output.png_dpi, "PNG resolution, pixels per inch")
      ->capture_default_str();
  app.add_flag("--card-cpu", cpu, "evaluate on the CPU and leave the room view out (no OpenGL)");
}

namespace {

struct Evaluated {
  Model tables;
  MaterialState materials;
  Daylight daylight;
  LightState light;
  Evaluation eval;
  std::optional<Image> view;
  DisplayMapping display;
  std::vector<GridStats> grids;
};

// Without a drawn view: the display model from the radiance of the patches (one sample each).
DisplayMapping display_of(const ScreenshotRequest& shot, const Model& tables,
                          const Evaluation& eval, const std::optional<std::vector<PatchId>>& room) {
  std::vector<char> chosen(tables.patch_count(), room ? 0 : 1);
  if (room)
    for (PatchId p : *room)
      if (p.value < chosen.size()) chosen[p.value] = 1;
  std::vector<ViewSample> seen;
  for (std::size_t p = 0; p < tables.patch_count(); ++p) {
    if (!chosen[p]) continue;
    seen.push_back({eval.patch_radiosity[p] / kPi, eval.patch_irradiance[p],
                    tables.materials[tables.patch_material[p]].kind == MaterialKind::Diffuse});
  }
  return choose_display_mapping(shot.render.display, shot.render.exposure, seen);
}

Evaluated evaluate_on_cpu(const ScreenshotRequest& shot,
                          const std::optional<std::vector<PatchId>>& room) {
  Evaluated e;
  Model model = read_model(shot.file);
  e.materials = shot.eval.material_state(model);
  e.daylight = shot.eval.daylight(model);
  EvaluationOptions options;
  options.tail_closure = !shot.eval.no_tail;
  e.light = make_light_state(model, e.daylight, e.materials);
  e.eval = evaluate(model, e.materials, e.light, options);
  e.grids = card_grids(
      model, e.daylight, e.light, e.eval,
      [&](const LightState& l) {
        return evaluate(model, e.materials, l, options).sensor_irradiance;
      },
      shot.grid_target_lx);
  e.display = display_of(shot, model, e.eval, room);
  e.tables = std::move(model);
  return e;
}

Evaluated evaluate_on_gpu(const ScreenshotRequest& shot,
                          const std::optional<std::vector<PatchId>>& room, std::ostream* log) {
  Evaluated e;
  HeadlessView headless(shot.file, log);
  headless.evaluate(shot.eval);
  e.tables = headless.tables();
  e.materials = headless.materials();
  e.daylight = headless.daylight();
  e.light = headless.light();
  e.eval = headless.evaluator().read_back();
  Renderer& renderer = headless.renderer();
  const Camera camera = make_camera(e.tables, shot.view, double(shot.width) / shot.height);
  RenderInfo info;
  const SensorEvaluator sensors = gpu_sensor_evaluator(headless.evaluator(), e.light);
  e.grids = card_grids(e.tables, e.daylight, e.light, e.eval, sensors, shot.grid_target_lx);
  std::optional<GridOverlay> grids;
  if (shot.grid_plane && !e.grids.empty()) {
    grids = make_grid_overlay(e.tables, e.daylight, e.light, e.eval, sensors, shot.grid_target_lx);
    renderer.set_grid_overlay(&*grids);
  }
  e.view = renderer.render(camera, shot.width, shot.height, shot.render, &info);
  renderer.set_grid_overlay(nullptr);
  if (!shot.png.empty()) write_png(*e.view, shot.png);
  e.display = shot.render.quantity == DisplayQuantity::Colour
                  ? info.display
                  : display_of(shot, e.tables, e.eval, room);
  return e;
}

}  // namespace

ColourCardResult render_colour_card(const ScreenshotRequest& shot, const ColourCardRequest& card,
                                    std::ostream* log) {
  if (card.pdf.empty() && card.png.empty())
    throw InputError("colour card: give --card-pdf and/or --card-png");
  if (card.cpu && !shot.png.empty())
    throw InputError("--card-cpu draws no room view; leave out --screenshot");
  if (!card.output.icc_profile.empty())
    IccProfile::from_file(card.output.icc_profile).device_space();  // fail early
  std::optional<std::vector<PatchId>> room;
  if (!card.room.empty()) room = parse_patch_list(card.room, "--card-room");
  if (!std::filesystem::exists(shot.file)) throw InputError(shot.file + ": no such file");

  const auto t0 = std::chrono::steady_clock::now();
  const Evaluated e = card.cpu ? evaluate_on_cpu(shot, room) : evaluate_on_gpu(shot, room, log);
  ColourCardData data = make_colour_card_data(e.tables, e.materials, e.eval,
                                              room ? &*room : nullptr, e.daylight, e.display);
  data.grids = e.grids;
  if (!card.title.empty()) data.title = card.title;
  CardOutput out =
      write_colour_card(data, e.view ? &*e.view : nullptr, card.pdf, card.png, card.output);
  if (log) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *log << "ca-view: colour card of " << data.room << ", " << data.materials.size()
         << " materials, " << out.pages << (out.pages == 1 ? " page" : " pages") << ", "
         << data.display.describe() << "; " << out.colour_space;
    if (!card.pdf.empty()) *log << " wrote " << card.pdf;
    for (const std::string& f : out.png_files) *log << " " << f;
    *log << " in " << ms << " ms\n";
  }
  return {std::move(data), std::move(out)};
}

}  // namespace ca
