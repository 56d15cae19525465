#include "bench/tradeoff_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "common/base/error.h"

namespace ca {
namespace {

struct SurfaceCloser {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextCloser {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

constexpr double kPanelW = 560, kPanelH = 500, kTitleH = 34;
constexpr double kLeft = 70, kRight = 20, kTop = 34, kBottom = 52;

// A log10 axis range with some room around the data.
struct LogAxis {
  double lo = 0, hi = 1;  // log10
  double to_unit(double v) const { return (std::log10(v) - lo) / (hi - lo); }
};

LogAxis log_axis(std::vector<double> values) {
  std::vector<double> positive;
  for (double v : values)
    if (v > 0 && std::isfinite(v)) positive.push_back(v);
  if (positive.empty()) return {-1, 1};
  const auto [mn, mx] = std::minmax_element(positive.begin(), positive.end());
  double lo = std::log10(*mn), hi = std::log10(*mx);
  const double pad = std::max(0.08 * (hi - lo), 0.15);
  return {lo - pad, hi + pad};
}

// Ticks: decades, and 2 and 5 within them when the range is short.
std::vector<double> ticks(const LogAxis& a) {
  const bool fine = a.hi - a.lo < 2.5;
  std::vector<double> t;
  for (int e = static_cast<int>(std::floor(a.lo)); e <= static_cast<int>(std::ceil(a.hi)); ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      if (m != 1.0 && !fine) continue;
      const double v = m * std::pow(10.0, e);
      if (std::log10(v) >= a.lo && std::log10(v) <= a.hi) t.push_back(v);
    }
  return t;
}

std::string tick_label(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", v);
  return text;
}

void show_text(cairo_t* cr, double x, double y, const std::string& s, double align_x = 0) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  cairo_move_to(cr, x - align_x * e.x_advance, y);
  cairo_show_text(cr, s.c_str());
}

void font(cairo_t* cr, double size, bool bold = false) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

struct Frame {
  double x0, y0, w, h;  // plot area in pixels
  LogAxis ax, ay;
  double px(double v) const { return x0 + w * ax.to_unit(v); }
  double py(double v) const { return y0 + h * (1 - ay.to_unit(v)); }
};

void draw_axes(cairo_t* cr, const Frame& f, const std::string& x_label,
               const std::string& y_label) {
  font(cr, 11);
  cairo_set_line_width(cr, 1);
  for (double v : ticks(f.ax)) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, f.px(v), f.y0);
    cairo_line_to(cr, f.px(v), f.y0 + f.h);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    show_text(cr, f.px(v), f.y0 + f.h + 16, tick_label(v), 0.5);
  }
  for (double v : ticks(f.ay)) {
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, f.x0, f.py(v));
    cairo_line_to(cr, f.x0 + f.w, f.py(v));
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    show_text(cr, f.x0 - 6, f.py(v) + 4, tick_label(v), 1);
  }
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_rectangle(cr, f.x0, f.y0, f.w, f.h);
  cairo_stroke(cr);
  font(cr, 12);
  show_text(cr, f.x0 + f.w / 2, f.y0 + f.h + 38, x_label, 0.5);
  cairo_save(cr);
  cairo_translate(cr, f.x0 - 52, f.y0 + f.h / 2);
  cairo_rotate(cr, -M_PI / 2);
  show_text(cr, 0, 0, y_label, 0.5);
  cairo_restore(cr);
}

// The staircase through the front, sorted by cost: what is reachable for a given cost.
void draw_front(cairo_t* cr, const Frame& f, std::vector<PlotPoint> front) {
  if (front.empty()) return;
  std::sort(front.begin(), front.end(),
            [](const PlotPoint& a, const PlotPoint& b) { return a.x < b.x; });
  cairo_set_source_rgba(cr, 0.85, 0.1, 0.1, 0.8);
  cairo_set_line_width(cr, 2);
  cairo_move_to(cr, f.px(front[0].x), f.py(front[0].y));
  for (std::size_t k = 1; k < front.size(); ++k) {
    cairo_line_to(cr, f.px(front[k].x), f.py(front[k - 1].y));
    cairo_line_to(cr, f.px(front[k].x), f.py(front[k].y));
  }
  cairo_line_to(cr, f.x0 + f.w, f.py(front.back().y));
  cairo_stroke(cr);
}

void draw_marker(cairo_t* cr, const Frame& f, const PlotPoint& p) {
  const double x = f.px(p.x), y = f.py(p.y);
  if (p.front)
    cairo_set_source_rgb(cr, 0.85, 0.1, 0.1);
  else
    cairo_set_source_rgb(cr, 0.45, 0.45, 0.45);
  if (p.preset)
    cairo_rectangle(cr, x - 5, y - 5, 10, 10);
  else
    cairo_arc(cr, x, y, 3.5, 0, 2 * M_PI);
  cairo_fill(cr);
  if (p.preset) {
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, x - 5, y - 5, 10, 10);
    cairo_stroke(cr);
  }
}

struct Box {
  double x0, y0, x1, y1;
  bool overlaps(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// Labels placed greedily, presets first: the first spot around the point (right, then
// left, then further up or down) that overlaps no marker and no label placed before.
void draw_labels(cairo_t* cr, const Frame& f, const std::vector<PlotPoint>& points) {
  std::vector<Box> taken;
  for (const PlotPoint& p : points)
    taken.push_back({f.px(p.x) - 5, f.py(p.y) - 5, f.px(p.x) + 5, f.py(p.y) + 5});
  std::vector<const PlotPoint*> order;
  for (const PlotPoint& p : points) order.push_back(&p);
  std::stable_sort(order.begin(), order.end(),
                   [](const PlotPoint* a, const PlotPoint* b) { return a->preset && !b->preset; });
  for (const PlotPoint* p : order) {
    font(cr, p->preset ? 11 : 9, p->preset);
    cairo_text_extents_t e;
    cairo_text_extents(cr, p->label.c_str(), &e);
    const double x = f.px(p->x), y = f.py(p->y), h = p->preset ? 11 : 9;
    Box chosen{};
    bool found = false;
    for (double dy : {0.0, 11.0, -11.0, 22.0, -22.0, 33.0, -33.0}) {
      for (bool right : {true, false}) {
        const double bx = right ? x + 7 : x - 7 - e.x_advance, by = y + 4 + dy;  // baseline
        const Box b{bx, by - h, bx + e.x_advance, by + 2};
        const bool inside =
            b.x0 >= f.x0 && b.x1 <= f.x0 + f.w && b.y0 >= f.y0 && b.y1 <= f.y0 + f.h;
        if (!inside ||
            std::any_of(taken.begin(), taken.end(), [&](const Box& t) { return t.overlaps(b); }))
          continue;
        chosen = b;
        found = true;
        break;
      }
      if (found) break;
    }
    if (!found) chosen = {x + 7, y + 4 - h, x + 7 + e.x_advance, y + 6};
    taken.push_back(chosen);
    const double ink = p->preset ? 0 : 0.3;
    cairo_set_source_rgb(cr, ink, ink, ink);
    cairo_move_to(cr, chosen.x0, chosen.y1 - 2);
    cairo_show_text(cr, p->label.c_str());
  }
}

void draw_panel(cairo_t* cr, double left, const PlotPanel& panel, const std::string& x_label,
                const std::string& y_label) {
  std::vector<double> xs, ys;
  for (const PlotPoint& p : panel.points) {
    xs.push_back(p.x);
    ys.push_back(p.y);
  }
  Frame f{left + kLeft, kTitleH + kTop, kPanelW - kLeft - kRight, kPanelH - kTop - kBottom,
          log_axis(xs), log_axis(ys)};
  // Zero errors sit on the bottom edge: a log axis has no zero.
  const double floor_y = std::pow(10.0, f.ay.lo);
  std::vector<PlotPoint> points = panel.points, front;
  for (PlotPoint& p : points) {
    p.y = p.y > 0 ? p.y : floor_y;
    p.x = p.x > 0 ? p.x : std::pow(10.0, f.ax.lo);
    if (p.front) front.push_back(p);
  }
  draw_axes(cr, f, x_label, y_label);
  font(cr, 13, true);
  cairo_set_source_rgb(cr, 0, 0, 0);
  show_text(cr, f.x0 + f.w / 2, kTitleH + 22, panel.title, 0.5);
  cairo_save(cr);
  cairo_rectangle(cr, f.x0, f.y0, f.w, f.h);
  cairo_clip(cr);
  draw_front(cr, f, front);
  cairo_restore(cr);
  for (const PlotPoint& p : points)
    if (!p.front) draw_marker(cr, f, p);
  for (const PlotPoint& p : points)
    if (p.front) draw_marker(cr, f, p);
  draw_labels(cr, f, points);
}

}  // namespace

void write_tradeoff_plot(const std::filesystem::path& png, const std::string& title,
                         const std::string& x_label, const std::string& y_label,
                         const std::vector<PlotPanel>& panels) {
  const int width =
      static_cast<int>(kPanelW * static_cast<double>(std::max<std::size_t>(panels.size(), 1)));
  const int height = static_cast<int>(kTitleH + kPanelH);
  std::unique_ptr<cairo_surface_t, SurfaceCloser> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height));
  std::unique_ptr<cairo_t, ContextCloser> cr(cairo_create(surface.get()));
  cairo_set_source_rgb(cr.get(), 1, 1, 1);
  cairo_paint(cr.get());
  font(cr.get(), 15, true);
  cairo_set_source_rgb(cr.get(), 0, 0, 0);
  show_text(cr.get(), width / 2.0, 22, title, 0.5);
  for (std::size_t k = 0; k < panels.size(); ++k)
    draw_panel(cr.get(), kPanelW * static_cast<double>(k), panels[k], x_label, y_label);
  if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS)
    throw InputError(png.string() +
                     ": drawing failed: " + cairo_status_to_string(cairo_status(cr.get())));
  const cairo_status_t written = cairo_surface_write_to_png(surface.get(), png.c_str());
  if (written != CAIRO_STATUS_SUCCESS)
    throw InputError("cannot write " + png.string() + ": " + cairo_status_to_string(written));
}

}  // namespace ca
