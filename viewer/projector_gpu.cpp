#include "viewer/projector_gpu.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "common/base/error.h"
#include "viewer/gpu_shaders.h"

namespace ca {

namespace {

constexpr std::uint32_t kNone = RenderInfo::kNoPatch;
constexpr std::size_t kRun = 8;  // pixels per invocation of the designed-radiance pass

std::size_t bytes_of(std::size_t count, std::size_t size) {
  return std::max<std::size_t>(16, count * size);
}

template <class T>
gl::Buffer buffer_of(const std::vector<T>& v) {
  return gl::Buffer(bytes_of(v.size(), sizeof(T)), v.empty() ? nullptr : v.data());
}

void dispatch(const gl::Program& program, std::size_t n) {
  if (n == 0) return;
  const auto count = static_cast<std::uint32_t>(n);
  CA_GL(glProgramUniform1ui(program.id(), program.uniform("count"), count));
  program.use();
  const std::uint32_t groups = (count + shaders::kLocalSize - 1) / shaders::kLocalSize;
  const std::uint32_t x = std::min<std::uint32_t>(groups, 65535);
  CA_GL(glDispatchCompute(x, (groups + x - 1) / x, 1));
  CA_GL(glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_PIXEL_BUFFER_BARRIER_BIT |
                        GL_BUFFER_UPDATE_BARRIER_BIT));
}

void set_vec3(const gl::Program& p, const char* name, const Rgb& v) {
  CA_GL(glProgramUniform3f(p.id(), p.uniform(name), static_cast<float>(v.r),
                           static_cast<float>(v.g), static_cast<float>(v.b)));
}

std::uint8_t to_byte(double v) {
  return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255));
}

}  // namespace

struct GpuProjector::Impl {
  const ProjectorView& view;
  std::size_t pixels = 0, patches = 0, surface_pixels = 0;
  gl::Program corners_pass, designed_pass, collect_pass, compensate_pass;
  gl::Buffer corner_offsets, corner_patches, areas, corners, pixel_patch, weights, real, sun,
      designed, reach, histogram, collected, counters, response, packed, flags;
  std::unique_ptr<gl::Texture2D> texture;
  int response_rows = 0;
  // What the sun factor was computed for.
  bool sun_known = false;
  Vec3 sun_direction{0, 0, 0};
  std::vector<float> sun_tau;

  Impl(const ProjectorView& projector_view, const SurfaceReflectance& surface)
      : view(projector_view) {
    const Model& m = view.tables();
    pixels = std::size_t(view.width()) * view.height();
    patches = m.patch_count();
    corners_pass = gl::Program::compute(shaders::projector_corners());
    designed_pass = gl::Program::compute(shaders::projector_designed());
    collect_pass = gl::Program::compute(shaders::projector_collect());
    compensate_pass = gl::Program::compute(shaders::projector_compensate());

    const SmoothCorners& around = view.corners();
    corner_offsets = buffer_of(around.offsets);
    corner_patches = buffer_of(around.patches);
    const std::vector<float> area(m.patch_area.begin(), m.patch_area.end());
    areas = buffer_of(area);
    corners = gl::Buffer(bytes_of(3 * patches, 16));

    // Per pixel: the diffuse patch it lights, the weights, the real surface and full white.
    std::vector<std::uint32_t> patch(pixels, kNone);
    std::vector<float> w(4 * pixels, 0.0f), surf(4 * pixels, 0.0f);
    const int width = view.width();
    for (std::size_t i = 0; i < pixels; ++i) {
      const std::uint32_t p = view.patch_ids()[i];
      if (p == kNone || m.materials[m.patch_material[p]].kind != MaterialKind::Diffuse) continue;
      patch[i] = p;
      const glm::vec3& b = view.weights()[i];
      std::copy_n(&b[0], 3, &w[4 * i]);
      const Rgb rho =
          surface.at(m.patch_material[p], int(i % std::size_t(width)), int(i / std::size_t(width)));
      for (int c = 0; c < 3; ++c) surf[4 * i + c] = static_cast<float>(rho[c]);
      surf[4 * i + 3] = static_cast<float>(view.full_white_lx(i));
    }
    surface_pixels = static_cast<std::size_t>(
        std::count_if(patch.begin(), patch.end(), [](std::uint32_t p) { return p != kNone; }));
    pixel_patch = buffer_of(patch);
    weights = buffer_of(w);
    real = buffer_of(surf);
    sun = gl::Buffer(bytes_of(pixels, 4));
    designed = gl::Buffer(bytes_of(pixels, 16));
    reach = gl::Buffer(bytes_of(pixels, 4));
    histogram = gl::Buffer(bytes_of(shaders::kProjectorBins, 4));
    collected = gl::Buffer(bytes_of(pixels, 4));
    counters = gl::Buffer(16);
    packed = gl::Buffer(bytes_of(pixels, 4));
    flags = gl::Buffer(bytes_of(pixels, 4));
    texture = std::make_unique<gl::Texture2D>(GL_RGBA8, view.width(), view.height());

    // The response: a table as inputs, then the light of each channel.
    const ProjectorResponse& r = view.calibration().output.response;
    std::vector<float> table;
    for (double v : r.table_input()) table.push_back(static_cast<float>(v));
    for (int c = 0; c < 3 && !r.table_input().empty(); ++c)
      for (double v : r.table_light(c)) table.push_back(static_cast<float>(v));
    response_rows = static_cast<int>(r.table_input().size());
    response = buffer_of(table);
  }

  // The sun's factor again when the sun moved or a pane's transmittance changed.
  bool update_sun(const DisplaySource& source, Renderer& renderer, std::vector<float>* factor) {
    const DisplaySun s = source.display_sun();
    std::vector<float> surface(4 * patches), tau(patches);
    if (patches > 0) source.patch_surface().download(0, surface.size() * 4, surface.data());
    for (std::size_t p = 0; p < patches; ++p) tau[p] = surface[4 * p + 3];
    const Vec3 direction = s.normal_lx.max_component() > 0 ? s.direction : Vec3(0);
    if (sun_known && direction == sun_direction && tau == sun_tau) return false;
    *factor = view.sun_factors(renderer);
    sun.upload(0, factor->size() * 4, factor->data());
    sun_known = true;
    sun_direction = direction;
    sun_tau = std::move(tau);
    return true;
  }

  // The fit's scale: the histogram's bin holding the quantile, then that bin's values.
  double fit(double fraction) {
    std::vector<std::uint32_t> counts(shaders::kProjectorBins);
    histogram.download(0, counts.size() * 4, counts.data());
    std::size_t n = 0;
    for (std::uint32_t c : counts) n += c;
    if (n == 0) return 1;
    // fit_scale's rank: the k-th smallest (0-based) of n.
    const std::size_t k =
        std::min(n - 1, static_cast<std::size_t>(std::ceil(fraction * double(n) - 1e-9)) - 1);
    std::size_t below = 0;
    int bin = 0;
    while (below + counts[std::size_t(bin)] <= k) below += counts[std::size_t(bin++)];
    const std::uint32_t zero[4] = {0, 0, 0, 0};
    counters.upload(0, 16, zero);
    reach.bind_storage(shaders::kProjReach);
    collected.bind_storage(shaders::kProjCollected);
    counters.bind_storage(shaders::kProjCounters);
    CA_GL(glProgramUniform1i(collect_pass.id(), collect_pass.uniform("target_bin"), bin));
    dispatch(collect_pass, pixels);
    std::uint32_t got = 0;
    counters.download(0, 4, &got);
    std::vector<float> values;
    std::size_t rank = k - below;
    if (got == counts[std::size_t(bin)]) {
      values.resize(got);
      collected.download(0, values.size() * 4, values.data());
    } else {
      // A driver whose two passes put a value into different bins: every overreach, read back.
      std::vector<float> all(pixels);
      reach.download(0, all.size() * 4, all.data());
      for (float r : all)
        if (r >= 0) values.push_back(r);
      rank = k;
    }
    const auto at = values.begin() + std::ptrdiff_t(rank);
    std::nth_element(values.begin(), at, values.end());
    const double q = *at;
    return q > 0 ? 1 / q : 1;
  }
};

GpuProjector::GpuProjector(const ProjectorView& view, const SurfaceReflectance& surface)
    : impl_(std::make_unique<Impl>(view, surface)) {}

GpuProjector::~GpuProjector() = default;

const gl::Texture2D& GpuProjector::input_texture() const { return *impl_->texture; }

const ProjectorStats& GpuProjector::update(const DisplaySource& source, Renderer& renderer,
                                           const ProjectorSettings& settings) {
  check_projector_settings(settings);
  Impl& m = *impl_;
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto last = start;
  auto lap = [&](double* ms) {  // with profiling: the part's time, after glFinish
    if (!profiling_) return;
    CA_GL(glFinish());
    const auto now = Clock::now();
    *ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
  };
  m.update_sun(source, renderer, &sun_factor_);
  lap(&timings_.sun_ms);
  const ProjectorOutput& output = m.view.calibration().output;
  const Rgb ambient =
      settings.ambient_tint / settings.ambient_tint.luminance() * settings.ambient_lx;
  const bool smooth = settings.shading == Shading::Smooth;
  const bool fitting = !settings.scale.has_value();

  // Smooth corners of the display values.
  source.patch_display().bind_storage(shaders::kProjDisplay);
  if (smooth) {
    m.corner_offsets.bind_storage(shaders::kProjCornerOffsets);
    m.corner_patches.bind_storage(shaders::kProjCornerPatches);
    m.areas.bind_storage(shaders::kProjPatchArea);
    m.corners.bind_storage(shaders::kProjCorners);
    dispatch(m.corners_pass, 3 * m.patches);
  }

  // The designed radiance and its overreach.
  if (fitting) {
    const std::vector<std::uint32_t> zero(shaders::kProjectorBins, 0);
    m.histogram.upload(0, zero.size() * 4, zero.data());
  }
  const gl::Program& d = m.designed_pass;
  m.corners.bind_storage(shaders::kProjCorners);
  m.pixel_patch.bind_storage(shaders::kProjPixelPatch);
  m.weights.bind_storage(shaders::kProjWeights);
  source.patch_surface().bind_storage(shaders::kProjSurface);
  m.sun.bind_storage(shaders::kProjSunFactor);
  m.real.bind_storage(shaders::kProjReal);
  m.designed.bind_storage(shaders::kProjDesigned);
  m.reach.bind_storage(shaders::kProjReach);
  m.histogram.bind_storage(shaders::kProjHistogram);
  CA_GL(glProgramUniform1i(d.id(), d.uniform("smooth_shading"), smooth ? 1 : 0));
  CA_GL(glProgramUniform1i(d.id(), d.uniform("fit"), fitting ? 1 : 0));
  set_vec3(d, "sun_lx", source.display_sun().normal_lx);
  set_vec3(d, "white", output.white);
  set_vec3(d, "ambient", ambient);
  CA_GL(glProgramUniform1ui(d.id(), d.uniform("pixels"), static_cast<std::uint32_t>(m.pixels)));
  dispatch(d, (m.pixels + kRun - 1) / kRun);
  lap(&timings_.designed_ms);

  stats_.scale = fitting ? m.fit(settings.fit_fraction) : *settings.scale;
  lap(&timings_.fit_ms);

  // The compensation.
  const std::uint32_t zero[4] = {0, 0, 0, 0};
  m.counters.upload(0, 16, zero);
  const gl::Program& c = m.compensate_pass;
  m.pixel_patch.bind_storage(shaders::kProjPixelPatch);
  m.real.bind_storage(shaders::kProjReal);
  m.designed.bind_storage(shaders::kProjDesigned);
  m.response.bind_storage(shaders::kProjResponse);
  m.counters.bind_storage(shaders::kProjCounters);
  m.packed.bind_storage(shaders::kProjPacked);
  m.flags.bind_storage(shaders::kProjFlags);
  const ProjectorResponse& r = output.response;
  CA_GL(glProgramUniform1f(c.id(), c.uniform("scale"), static_cast<float>(stats_.scale)));
  set_vec3(c, "white", output.white);
  set_vec3(c, "ambient", ambient);
  CA_GL(glProgramUniform1i(c.id(), c.uniform("rows"), m.response_rows));
  CA_GL(glProgramUniform1f(c.id(), c.uniform("gamma"), static_cast<float>(r.gamma_exponent())));
  CA_GL(glProgramUniform1f(c.id(), c.uniform("black_level"), static_cast<float>(r.black_level())));
  set_vec3(c, "black", Rgb(r.black(0), r.black(1), r.black(2)));
  dispatch(c, m.pixels);
  lap(&timings_.compensate_ms);

  // Into the texture the projector window shows (a copy on the GPU, from the pixel buffer).
  CA_GL(glBindBuffer(GL_PIXEL_UNPACK_BUFFER, m.packed.id()));
  CA_GL(glPixelStorei(GL_UNPACK_ALIGNMENT, 4));
  CA_GL(glTextureSubImage2D(m.texture->id(), 0, 0, 0, m.view.width(), m.view.height(), GL_RGBA,
                            GL_UNSIGNED_BYTE, nullptr));
  CA_GL(glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0));

  std::uint32_t counts[4] = {};
  m.counters.download(0, 16, counts);
  stats_.surface_pixels = m.surface_pixels;
  stats_.too_bright = counts[2];
  stats_.too_dark = counts[3];
  lap(&timings_.copy_ms);
  if (profiling_)
    timings_.total_ms = std::chrono::duration<double, std::milli>(last - start).count();
  return stats_;
}

ProjectorFrame GpuProjector::read_frame(const DisplaySource& source,
                                        const ProjectorSettings& settings) const {
  const Impl& m = *impl_;
  const int w = m.view.width(), h = m.view.height();
  const std::size_t n = m.pixels;
  std::vector<std::uint32_t> packed(n), flags(n);
  std::vector<float> designed(4 * n);
  m.packed.download(0, n * 4, packed.data());
  m.flags.download(0, n * 4, flags.data());
  m.designed.download(0, n * 16, designed.data());
  const std::vector<Rgb> irradiance = source.patch_irradiance();

  ProjectorFrame frame;
  frame.scale = stats_.scale;
  frame.surface_pixels = stats_.surface_pixels;
  frame.too_bright = stats_.too_bright;
  frame.too_dark = stats_.too_dark;
  auto radiance = [&](std::size_t i) {
    return Rgb(designed[4 * i], designed[4 * i + 1], designed[4 * i + 2]);
  };
  std::vector<ViewSample> seen;
  for (std::size_t i = 0; i < n; ++i)
    if (flags[i] & 1u) seen.push_back({radiance(i), irradiance[m.view.patch_ids()[i]], true});
  frame.preview_display = choose_display_mapping(settings.display, settings.exposure, seen);
  frame.preview_ev = frame.preview_display.ev;
  for (Image* image : {&frame.input, &frame.mask, &frame.preview}) {
    image->width = w;
    image->height = h;
    image->rgba.assign(4 * n, 0);
    for (std::size_t i = 3; i < image->rgba.size(); i += 4) image->rgba[i] = 255;
  }
  frame.designed.assign(3 * n, 0.0f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t i = std::size_t(y) * w + x;
      const std::uint32_t v = packed[i];
      for (int k = 0; k < 4; ++k) frame.input.rgba[4 * i + k] = std::uint8_t(v >> (8 * k));
      if (!(flags[i] & 1u)) continue;
      std::copy_n(&designed[4 * i], 3, &frame.designed[3 * i]);
      const Rgb shown = frame.preview_display.display(radiance(i));
      const Rgb mask = mask_colour(flags[i] & 2u, flags[i] & 4u, shown);
      for (int k = 0; k < 3; ++k) {
        frame.preview.rgba[4 * i + k] = to_byte(shown[k]);
        frame.mask.rgba[4 * i + k] = to_byte(mask[k]);
      }
    }
  return frame;
}

}  // namespace ca
