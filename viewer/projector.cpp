#include "viewer/projector.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <ostream>

#include "common/base/error.h"
#include "common/file/json_reader.h"
#include "common/file/model_file.h"
#include "viewer/headless.h"
#include "viewer/projector_gpu.h"

namespace ca {

namespace {

constexpr std::uint32_t kNone = RenderInfo::kNoPatch;

// The undistorted normalised coordinates of every projector pixel's centre.
std::vector<std::optional<glm::dvec2>> pixel_rays(const ProjectorCalibration& c) {
  const int w = c.intrinsics.width, h = c.intrinsics.height;
  std::vector<std::optional<glm::dvec2>> rays(std::size_t(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) rays[std::size_t(y) * w + x] = c.normalised({x, y});
  return rays;
}

// Without distortion, the projector's own intrinsics. With it, the same focal lengths (less
// where that would exceed 4× the projector's size) and a principal point and size that take
// in every ray with a pixel to spare.
PinholeIntrinsics pinhole_for(const ProjectorCalibration& c,
                              const std::vector<std::optional<glm::dvec2>>& rays) {
  if (c.distortion.none()) return c.intrinsics;
  glm::dvec2 lo(1e300), hi(-1e300);
  for (const auto& r : rays)
    if (r) {
      lo = glm::min(lo, *r);
      hi = glm::max(hi, *r);
    }
  if (lo.x > hi.x) return c.intrinsics;  // no pixel has a ray: everything stays black
  const double limit =
      std::min(16384.0, 4.0 * std::max(c.intrinsics.width, c.intrinsics.height)) - 3;
  const glm::dvec2 span = glm::max(hi - lo, glm::dvec2(1e-9));
  const double shrink =
      std::min({1.0, limit / (c.intrinsics.fx * span.x), limit / (c.intrinsics.fy * span.y)});
  PinholeIntrinsics p;
  p.fx = c.intrinsics.fx * shrink;
  p.fy = c.intrinsics.fy * shrink;
  p.cx = 1 - p.fx * lo.x;
  p.cy = 1 - p.fy * lo.y;
  p.width = std::max(16, static_cast<int>(std::ceil(p.fx * span.x)) + 3);
  p.height = std::max(16, static_cast<int>(std::ceil(p.fy * span.y)) + 3);
  return p;
}

// Barycentric weights of p (on the triangle's plane) in triangle abc, clamped into the
// triangle: a pixel whose nearest id sample is this patch may aim just past its edge.
glm::dvec3 barycentric(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - a, e2 = p - a;
  const double d00 = glm::dot(e0, e0), d01 = glm::dot(e0, e1), d11 = glm::dot(e1, e1);
  const double d20 = glm::dot(e2, e0), d21 = glm::dot(e2, e1);
  const double det = d00 * d11 - d01 * d01;
  if (!(det > 0)) return {1.0 / 3, 1.0 / 3, 1.0 / 3};
  const double v = (d11 * d20 - d01 * d21) / det, w = (d00 * d21 - d01 * d20) / det;
  glm::dvec3 l = glm::max(glm::dvec3(1 - v - w, v, w), glm::dvec3(0));
  return l / (l.x + l.y + l.z);
}

std::uint8_t to_byte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255));
}

Image blank(int width, int height) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.assign(4 * std::size_t(width) * height, 0);
  for (std::size_t i = 3; i < image.rgba.size(); i += 4) image.rgba[i] = 255;
  return image;
}

void put(Image* image, std::size_t i, const Rgb& c) {
  for (int k = 0; k < 3; ++k) image->rgba[4 * i + k] = to_byte(c[k]);
}

}  // namespace

Rgb mask_colour(bool too_bright, bool too_dark, const Rgb& shown) {
  return too_bright ? (too_dark ? Rgb(1, 0, 1) : Rgb(1, 0, 0))
                    : (too_dark ? Rgb(0, 0, 1) : Rgb::gray(0.6 * shown.luminance()));
}

void check_projector_settings(const ProjectorSettings& s) {
  if (!(s.ambient_lx >= 0) || !std::isfinite(s.ambient_lx))
    throw InputError("--ambient: the ambient illuminance must be 0 or more lx, got " +
                     format_number(s.ambient_lx));
  const Rgb& t = s.ambient_tint;
  if (t.r < 0 || t.g < 0 || t.b < 0 || !(t.luminance() > 0))
    throw InputError("--ambient-tint: needs no negative channel and some luminance");
  if (s.scale && !(*s.scale > 0 && std::isfinite(*s.scale)))
    throw InputError("--projector-scale: must be greater than 0, got " + format_number(*s.scale));
  if (!(s.fit_fraction > 0 && s.fit_fraction <= 1))
    throw InputError("--projector-fit: the fraction within reach must be in (0, 1], got " +
                     format_number(s.fit_fraction));
}

namespace {

std::string percent(std::size_t part, std::size_t whole) {
  return format_number(whole ? 100.0 * double(part) / double(whole) : 0.0, 3) + "%";
}

}  // namespace

ProjectorView::ProjectorView(const Model& tables, const ProjectorCalibration& calibration,
                             Renderer& renderer)
    : tables_(tables), calibration_(calibration), corners_(smooth_corners(tables)) {
  const std::vector<std::optional<glm::dvec2>> rays = pixel_rays(calibration_);
  pinhole_ = pinhole_for(calibration_, rays);
  RenderSettings settings;
  settings.shading = Shading::Flat;
  settings.legend = false;
  RenderInfo info;
  renderer.render(calibration_.camera(pinhole_), pinhole_.width, pinhole_.height, settings, &info);

  const std::size_t n = rays.size();
  patch_.assign(n, kNone);
  texel_.assign(n, kNone);
  weights_.assign(n, glm::vec3(0));
  full_white_lx_.assign(n, 0);
  const double pixel_flux = calibration_.output.flux_lm / double(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!rays[i]) continue;
    const glm::dvec2 r = *rays[i];
    const long ix = std::lround(std::floor(pinhole_.fx * r.x + pinhole_.cx + 0.5));
    const long iy = std::lround(std::floor(pinhole_.fy * r.y + pinhole_.cy + 0.5));
    if (ix < 0 || iy < 0 || ix >= pinhole_.width || iy >= pinhole_.height) continue;
    const std::size_t texel = std::size_t(iy) * pinhole_.width + std::size_t(ix);
    const std::uint32_t p = info.patch_ids[texel];
    if (p == kNone) continue;
    // Where the pixel's ray meets the patch's plane: the lit point, its distance and angle.
    const Vec3 dir = calibration_.direction(r);
    const Vec3& normal = tables.patch_normal[p];
    const double facing = glm::dot(normal, dir);
    if (!(std::abs(facing) > 1e-12)) continue;
    const double t = glm::dot(normal, tables.patch_centroid[p] - calibration_.position) / facing;
    if (!(t > 0)) continue;
    const auto& v = tables.patch_vertices[p];
    const Vec3 point = calibration_.position + dir * t;
    patch_[i] = p;
    texel_[i] = static_cast<std::uint32_t>(texel);
    weights_[i] = glm::vec3(
        barycentric(point, tables.vertices[v[0]], tables.vertices[v[1]], tables.vertices[v[2]]));
    const double intensity = pixel_flux / calibration_.pixel_solid_angle(r);  // cd
    full_white_lx_[i] = static_cast<float>(intensity * std::abs(facing) / (t * t));
  }
}

Rgb ProjectorView::designed_radiance(std::size_t i, const std::vector<Rgb>& patch_radiance,
                                     const std::vector<Rgb>* corner_radiance) const {
  const std::uint32_t p = patch_[i];
  CA_CHECK_NE(p, kNone);
  if (!corner_radiance) return patch_radiance[p];
  const glm::vec3& w = weights_[i];
  return (*corner_radiance)[3 * p] * w.x + (*corner_radiance)[3 * p + 1] * w.y +
         (*corner_radiance)[3 * p + 2] * w.z;
}

std::vector<float> ProjectorView::sun_factors(Renderer& renderer) const {
  const std::vector<float> drawn =
      renderer.sun_factors(calibration_.camera(pinhole_), pinhole_.width, pinhole_.height);
  std::vector<float> out(patch_.size(), 0.0f);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (texel_[i] != kNone) out[i] = drawn[texel_[i]];
  return out;
}

namespace {

// The compensation of every pixel on a diffuse surface, from its designed radiance.
template <class Designed>
ProjectorFrame compensate_pixels(const ProjectorView& view, const Designed& designed_at,
                                 const std::vector<Rgb>& irradiance,
                                 const SurfaceReflectance& surface,
                                 const ProjectorSettings& settings) {
  const Model& m = view.tables();
  const ProjectorOutput& output = view.calibration().output;
  const Rgb ambient =
      settings.ambient_tint / settings.ambient_tint.luminance() * settings.ambient_lx;
  const int w = view.width(), h = view.height();
  const std::size_t n = std::size_t(w) * h;
  auto lit = [&](std::size_t i) {
    const std::uint32_t p = view.patch_ids()[i];
    return p != kNone && m.materials[m.patch_material[p]].kind == MaterialKind::Diffuse;
  };
  auto sample_at = [&](std::size_t i) {
    SurfaceSample s;
    s.reflectance = surface.at(m.patch_material[view.patch_ids()[i]], int(i % std::size_t(w)),
                               int(i / std::size_t(w)));
    s.ambient_lx = ambient;
    s.full_white_lx = view.full_white_lx(i);
    return s;
  };

  ProjectorFrame frame;
  frame.scale = settings.scale.value_or(1);
  if (!settings.scale) {
    std::vector<double> reach;
    for (std::size_t i = 0; i < n; ++i)
      if (lit(i)) reach.push_back(overreach(sample_at(i), output, designed_at(i)));
    frame.scale = fit_scale(std::move(reach), settings.fit_fraction);
  }
  std::vector<ViewSample> seen;
  for (std::size_t i = 0; i < n; ++i)
    if (lit(i)) seen.push_back({designed_at(i), irradiance[view.patch_ids()[i]], true});
  frame.preview_display = choose_display_mapping(settings.display, settings.exposure, seen);
  frame.preview_ev = frame.preview_display.ev;

  frame.input = blank(w, h);
  frame.mask = blank(w, h);
  frame.preview = blank(w, h);
  frame.designed.assign(3 * n, 0.0f);
  for (std::size_t i = 0; i < n; ++i) {
    if (!lit(i)) continue;
    const Rgb designed = designed_at(i);
    for (int k = 0; k < 3; ++k) frame.designed[3 * i + k] = static_cast<float>(designed[k]);
    const Compensation c = compensate(sample_at(i), output, designed * frame.scale);
    ++frame.surface_pixels;
    frame.too_bright += c.too_bright;
    frame.too_dark += c.too_dark;
    put(&frame.input, i, c.input);
    const Rgb shown = frame.preview_display.display(designed);
    put(&frame.preview, i, shown);
    put(&frame.mask, i, mask_colour(c.too_bright, c.too_dark, shown));
  }
  return frame;
}

}  // namespace

ProjectorFrame compensate_projector(const ProjectorView& view, const Evaluation& evaluation,
                                    const SurfaceReflectance& surface,
                                    const ProjectorSettings& settings) {
  check_projector_settings(settings);
  const Model& m = view.tables();
  CA_CHECK_EQ(evaluation.patch_radiosity.size(), m.patch_count());
  std::vector<Rgb> radiance(m.patch_count());
  for (std::size_t p = 0; p < radiance.size(); ++p)
    radiance[p] = evaluation.patch_radiosity[p] / kPi;
  std::vector<Rgb> corners;
  if (settings.shading == Shading::Smooth) corners = corner_values(m, view.corners(), radiance);
  const std::vector<Rgb>* corner_ptr = settings.shading == Shading::Smooth ? &corners : nullptr;
  return compensate_pixels(
      view, [&](std::size_t i) { return view.designed_radiance(i, radiance, corner_ptr); },
      evaluation.patch_irradiance, surface, settings);
}

ProjectorDesign projector_design(const ProjectorView& view, const DisplaySource& source,
                                 Renderer& renderer) {
  const std::size_t patches = view.tables().patch_count();
  std::vector<float> display(4 * patches), surface(4 * patches);
  if (patches > 0) {
    source.patch_display().download(0, display.size() * 4, display.data());
    source.patch_surface().download(0, surface.size() * 4, surface.data());
  }
  ProjectorDesign d;
  for (std::size_t p = 0; p < patches; ++p) {
    d.display.emplace_back(display[4 * p], display[4 * p + 1], display[4 * p + 2]);
    d.reflectance.emplace_back(surface[4 * p], surface[4 * p + 1], surface[4 * p + 2]);
  }
  d.irradiance = source.patch_irradiance();
  d.sun_lx = source.display_sun().normal_lx;
  d.sun_factor = view.sun_factors(renderer);
  return d;
}

Rgb designed_radiance(const ProjectorView& view, const ProjectorDesign& design, std::size_t i,
                      const std::vector<Rgb>* corner_radiance) {
  const std::uint32_t p = view.patch_ids()[i];
  std::vector<Rgb> none;
  const Rgb surfaces =
      corner_radiance ? view.designed_radiance(i, none, corner_radiance) : design.display[p] / kPi;
  const double f = design.sun_factor[i];
  return surfaces + design.reflectance[p] * design.sun_lx * (f / kPi);
}

ProjectorFrame compensate_projector(const ProjectorView& view, const ProjectorDesign& design,
                                    const SurfaceReflectance& surface,
                                    const ProjectorSettings& settings) {
  check_projector_settings(settings);
  const Model& m = view.tables();
  CA_CHECK_EQ(design.display.size(), m.patch_count());
  CA_CHECK_EQ(design.sun_factor.size(), view.patch_ids().size());
  std::vector<Rgb> radiance(m.patch_count());
  for (std::size_t p = 0; p < radiance.size(); ++p) radiance[p] = design.display[p] / kPi;
  std::vector<Rgb> corners;
  if (settings.shading == Shading::Smooth) corners = corner_values(m, view.corners(), radiance);
  const std::vector<Rgb>* corner_ptr = settings.shading == Shading::Smooth ? &corners : nullptr;
  return compensate_pixels(
      view, [&](std::size_t i) { return designed_radiance(view, design, i, corner_ptr); },
      design.irradiance, surface, settings);
}

ProjectorFrame render_projector_image(const ProjectorRequest& request, std::ostream* log) {
  if (request.png.empty()) throw InputError("--projector-out: give the PNG to write");
  check_projector_settings(request.settings);
  const ProjectorCalibration calibration = load_projector_calibration(request.calibration);
  const auto t0 = std::chrono::steady_clock::now();
  HeadlessView headless(request.file);
  const Model& tables = headless.tables();
  const SurfaceReflectance surface = SurfaceReflectance::load(
      request.surface, tables, calibration.intrinsics.width, calibration.intrinsics.height);
  headless.evaluate(request.eval);
  GpuEvaluator& evaluator = headless.evaluator();
  Renderer& renderer = headless.renderer();
  const ProjectorView view(tables, calibration, renderer);
  GpuProjector gpu(view, surface);
  gpu.update(evaluator, renderer, request.settings);
  const ProjectorFrame frame = gpu.read_frame(evaluator, request.settings);
  write_png(frame.input, request.png);
  if (!request.mask_png.empty()) write_png(frame.mask, request.mask_png);
  if (!request.preview_png.empty()) write_png(frame.preview, request.preview_png);
  if (log) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    *log << "ca-view: projector " << view.width() << "x" << view.height() << " from "
         << calibration.file << " (" << headless.context().renderer() << "); "
         << describe(headless.daylight()) << "; surfaces: " << surface.description() << "\n"
         << "ca-view: " << frame.surface_pixels
         << " pixels on surfaces; targets = designed radiance x " << format_number(frame.scale, 4)
         << (request.settings.scale ? "" : " (fit)") << "; too bright "
         << percent(frame.too_bright, frame.surface_pixels) << " (red in the mask), too dark "
         << percent(frame.too_dark, frame.surface_pixels) << " (blue)\n"
         << "ca-view: wrote " << request.png;
    if (!request.mask_png.empty()) *log << ", " << request.mask_png;
    if (!request.preview_png.empty()) *log << ", " << request.preview_png;
    *log << " in " << format_number(ms, 4) << " ms\n";
  }
  return frame;
}

}  // namespace ca
