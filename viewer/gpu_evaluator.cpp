#include "viewer/gpu_evaluator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "common/base/error.h"
#include "viewer/gpu_shaders.h"

namespace ca {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Doubles as the shaders' `real`.
class RealPacker {
 public:
  explicit RealPacker(bool fp64) : fp64_(fp64) {}
  std::size_t size() const { return fp64_ ? 8 : 4; }
  std::vector<unsigned char> pack(const std::vector<double>& v) const {
    std::vector<unsigned char> out(v.size() * size());
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (fp64_) {
        std::memcpy(out.data() + 8 * i, &v[i], 8);
      } else {
        const float f = static_cast<float>(v[i]);
        std::memcpy(out.data() + 4 * i, &f, 4);
      }
    }
    return out;
  }
  std::vector<double> unpack(const std::vector<unsigned char>& bytes) const {
    std::vector<double> out(bytes.size() / size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      if (fp64_) {
        std::memcpy(&out[i], bytes.data() + 8 * i, 8);
      } else {
        float f = 0;
        std::memcpy(&f, bytes.data() + 4 * i, 4);
        out[i] = f;
      }
    }
    return out;
  }
  gl::Buffer buffer(const std::vector<double>& v) const {
    const auto bytes = pack(v);
    return gl::Buffer(bytes.size(), bytes.data());
  }
  gl::Buffer zeros(std::size_t n) const { return buffer(std::vector<double>(n, 0.0)); }
  void upload(gl::Buffer& b, const std::vector<double>& v) const {
    const auto bytes = pack(v);
    CA_CHECK_EQ(bytes.size(), b.bytes());
    b.upload(0, bytes.size(), bytes.data());
  }
  std::vector<double> download(const gl::Buffer& b, std::size_t n) const {
    std::vector<unsigned char> bytes(n * size());
    b.download(0, bytes.size(), bytes.data());
    return unpack(bytes);
  }

 private:
  bool fp64_;
};

std::vector<double> flatten(const std::vector<Rgb>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Rgb& c : v) out.insert(out.end(), {c.r, c.g, c.b});
  return out;
}

std::vector<double> flatten(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& c : v) out.insert(out.end(), {c.x, c.y, c.z});
  return out;
}

// The evaluator's per-receiver-set state buffers.
struct SetBuffers {
  const GpuReceiverRows* rows = nullptr;
  std::uint32_t count = 0;
  gl::Buffer normals, sky_run_sums, term_run_sums, groups, next, irradiance;
  gl::Buffer direct_sun;  // per receiver rgb: the direct sun in the irradiance
};

}  // namespace

struct GpuEvaluator::Impl {
  const GpuModel& model;
  bool fp64;
  RealPacker real;
  gl::Program sky_runs, term_runs, combine, full, gather, reduce, finalise;
  SetBuffers sets[2];  // patches, sensors
  gl::Buffer mono, lights, moments, patch_material, reflect, exitance, area, partials;
  gl::Buffer radiosity, display;
  gl::Buffer glazing_view_buffer;  // per patch rgb (float): viewer/display_source.h glazing_view
  gl::Buffer surface;              // per patch vec4: viewer/display_source.h patch_surface_values
  std::uint32_t group_count = 1;
  std::uint32_t exact_bounces = 0;
  std::vector<double> cap_materials;  // per material: 1 if non-glazing patches use it
  SkyDome dome;

  MaterialState materials;
  LightState light;
  EvaluationOptions options;
  bool have_materials = false, have_light = false;
  bool materials_dirty = true, light_dirty = true, options_dirty = true;
  bool run_sums_valid = false, run_sums_with_terms = false;

  Impl(const GpuModel& m, GpuPrecision precision)
      : model(m),
        fp64(precision == GpuPrecision::Double),
        real(fp64),
        dome(m.tables().equations.sky_leaf_level) {
    const Model& t = model.tables();
    sky_runs = gl::Program::compute(shaders::sky_runs(fp64));
    term_runs = gl::Program::compute(shaders::term_runs(fp64));
    combine = gl::Program::compute(shaders::combine(fp64));
    full = gl::Program::compute(shaders::full_pass(fp64));
    gather = gl::Program::compute(shaders::gather(fp64));
    reduce = gl::Program::compute(shaders::reduce_decay(fp64));
    finalise = gl::Program::compute(shaders::finalise(fp64));
    group_count = static_cast<std::uint32_t>(t.equations.patches.bounce_groups);
    CA_CHECK_EQ(t.equations.sensors.bounce_groups, t.equations.patches.bounce_groups);
    exact_bounces = static_cast<std::uint32_t>(t.equations.exact_bounces);
    if (exact_bounces > 0 && !model.has_transport())
      throw InputError("the file has " + std::to_string(exact_bounces) +
                       " exact bounces but no transport rows to evaluate them from");
    std::vector<Vec3> sensor_normals;
    for (const ModelSensor& s : t.sensors) sensor_normals.push_back(s.normal);
    const std::vector<Vec3>* normals[2] = {&t.patch_normal, &sensor_normals};
    for (int k = 0; k < 2; ++k) {
      SetBuffers& s = sets[k];
      s.rows = &model.rows(k == 0 ? Receivers::Patches : Receivers::Sensors);
      s.count = static_cast<std::uint32_t>(s.rows->receivers);
      s.normals = real.buffer(flatten(*normals[k]));
      s.groups = real.zeros(3 * std::size_t{s.count} * group_count);
      s.next = real.zeros(3 * std::size_t{s.count});
      s.irradiance = real.zeros(3 * std::size_t{s.count});
      s.direct_sun = real.zeros(std::max<std::size_t>(3, 3 * std::size_t{s.count}));
    }
    std::vector<std::uint32_t> pm(t.patch_material.begin(), t.patch_material.end());
    patch_material = gl::Buffer(pm.size() * 4, pm.data());
    area = real.buffer(t.patch_area);
    radiosity = real.zeros(3 * t.patch_count());
    display = gl::Buffer(16 * t.patch_count());
    partials = real.zeros(6 * workgroups(static_cast<std::uint32_t>(t.patch_count())));
    cap_materials.assign(t.materials.size(), 0.0);
    for (std::uint32_t pmat : t.patch_material)
      if (t.materials[pmat].kind != MaterialKind::Glazing) cap_materials[pmat] = 1.0;
  }

  static std::uint32_t workgroups(std::uint32_t n) {
    return (n + shaders::kLocalSize - 1) / shaders::kLocalSize;
  }

  void dispatch(const gl::Program& p, std::uint32_t n) {
    if (n == 0) return;
    CA_GL(glProgramUniform1ui(p.id(), p.uniform("count"), n));
    p.use();
    const std::uint32_t groups = workgroups(n);
    const std::uint32_t x = std::min<std::uint32_t>(groups, 65535);
    CA_GL(glDispatchCompute(x, (groups + x - 1) / x, 1));
    CA_GL(glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT));
  }

  void set_real3(const gl::Program& p, const char* name, double x, double y, double z) {
    const GLint loc = p.uniform(name);
    if (fp64)
      CA_GL(glProgramUniform3d(p.id(), loc, x, y, z));
    else
      CA_GL(glProgramUniform3f(p.id(), loc, static_cast<float>(x), static_cast<float>(y),
                               static_cast<float>(z)));
  }
  void set_real3(const gl::Program& p, const char* name, const Rgb& c) {
    set_real3(p, name, c.r, c.g, c.b);
  }
  void set_real(const gl::Program& p, const char* name, double v) {
    const GLint loc = p.uniform(name);
    if (fp64)
      CA_GL(glProgramUniform1d(p.id(), loc, v));
    else
      CA_GL(glProgramUniform1f(p.id(), loc, static_cast<float>(v)));
  }
  void set_uint(const gl::Program& p, const char* name, std::uint32_t v) {
    CA_GL(glProgramUniform1ui(p.id(), p.uniform(name), v));
  }
  void set_bool(const gl::Program& p, const char* name, bool v) {
    CA_GL(glProgramUniform1i(p.id(), p.uniform(name), v ? 1 : 0));
  }

  void set_sun(const gl::Program& p) {
    set_real3(p, "sun_direction", light.sun_direction.x, light.sun_direction.y,
              light.sun_direction.z);
    set_real(p, "sun_normal_lx", light.sun_normal_lx);
    std::uint32_t nodes[16] = {};
    CA_CHECK_LE(light.sun_nodes.size(), 16u);
    for (std::size_t k = 0; k < light.sun_nodes.size(); ++k) nodes[k] = light.sun_nodes[k].value;
    CA_GL(glProgramUniform1uiv(p.id(), p.uniform("sun_nodes"), 16, nodes));
    set_uint(p, "sun_node_count", static_cast<std::uint32_t>(light.sun_nodes.size()));
  }

  void bind_rows(const SetBuffers& s) {
    const GpuReceiverRows& r = *s.rows;
    r.sky_receiver_runs.bind_storage(shaders::kSkyReceiverRuns);
    r.sky_run_begin.bind_storage(shaders::kSkyRunBegin);
    r.sky_run_monomial.bind_storage(shaders::kSkyRunMonomial);
    r.sky_entry_buffer.bind_storage(shaders::kSkyEntries);
    if (r.term_group_runs.id() != 0) {  // in once the terms have streamed
      r.term_group_runs.bind_storage(shaders::kTermGroupRuns);
      r.term_run_begin.bind_storage(shaders::kTermRunBegin);
      r.term_run_monomial.bind_storage(shaders::kTermRunMonomial);
      r.term_group_begin.bind_storage(shaders::kTermGroupBegin);
    }
    r.term_buffer.bind_storage(shaders::kTerms);
    if (r.transport_offsets.id() != 0) r.transport_offsets.bind_storage(shaders::kTransportOffsets);
    r.transport_buffer.bind_storage(shaders::kTransport);
    s.normals.bind_storage(shaders::kNormals);
    if (s.sky_run_sums.id() != 0) s.sky_run_sums.bind_storage(shaders::kSkyRunSums);
    if (s.term_run_sums.id() != 0) s.term_run_sums.bind_storage(shaders::kTermRunSums);
    s.groups.bind_storage(shaders::kGroups);
    s.next.bind_storage(shaders::kNext);
    s.irradiance.bind_storage(shaders::kIrradiance);
    s.direct_sun.bind_storage(shaders::kDirectSun);
  }

  void bind_state() {
    mono.bind_storage(shaders::kMonomialValues);
    lights.bind_storage(shaders::kLightValues);
    moments.bind_storage(shaders::kNodeMoments);
    patch_material.bind_storage(shaders::kPatchMaterial);
    reflect.bind_storage(shaders::kMaterialReflect);
    glazing_view_buffer.bind_storage(shaders::kGlazingView);
    exitance.bind_storage(shaders::kMaterialExitance);
    area.bind_storage(shaders::kPatchArea);
    partials.bind_storage(shaders::kPartials);
    radiosity.bind_storage(shaders::kRadiosity);
    display.bind_storage(shaders::kDisplay);
  }

  void upload_light() {
    lights = real.buffer(flatten(light.light_values));
    moments = real.buffer(flatten(light.node_moment));
  }

  void upload_glazing_view() {
    const std::vector<Rgb> view = glazing_view(model.tables(), dome, light, materials);
    std::vector<float> v(std::max<std::size_t>(3, 3 * view.size()), 0.0f);
    for (std::size_t p = 0; p < view.size(); ++p)
      for (int c = 0; c < 3; ++c) v[3 * p + c] = static_cast<float>(view[p][c]);
    glazing_view_buffer = gl::Buffer(v.size() * 4, v.data());
  }

  void upload_materials() {
    const Model& t = model.tables();
    mono = real.buffer(flatten(monomial_values(t, materials)));
    std::vector<Rgb> rho(t.materials.size()), e(t.materials.size());
    for (std::size_t m = 0; m < t.materials.size(); ++m) {
      if (t.materials[m].kind != MaterialKind::Glazing) rho[m] = materials.reflectance[m];
      if (t.materials[m].kind == MaterialKind::Emitter)
        e[m] = t.materials[m].exitance * materials.emitter_scale[m];
    }
    reflect = real.buffer(flatten(rho));
    exitance = real.buffer(flatten(e));
    const std::vector<float> sv = patch_surface_values(t, materials);
    surface =
        gl::Buffer(std::max<std::size_t>(16, sv.size() * 4), sv.empty() ? nullptr : sv.data());
  }

  void light_sums(bool with_terms) {
    for (SetBuffers& s : sets) {
      // Sized once the runs are known (after streaming), not by the worst case.
      if (s.sky_run_sums.bytes() < 2 * s.rows->sky_runs * real.size())
        s.sky_run_sums = real.zeros(2 * s.rows->sky_runs);
      if (with_terms && s.term_run_sums.bytes() < 3 * s.rows->term_runs * real.size())
        s.term_run_sums = real.zeros(3 * s.rows->term_runs);
      bind_rows(s);
      set_sun(sky_runs);
      dispatch(sky_runs, s.count);
      if (with_terms) dispatch(term_runs, s.count * group_count);
    }
    run_sums_valid = true;
    run_sums_with_terms = with_terms;
  }

  void combine_runs(bool with_terms, const gl::Program& p, bool full_pass) {
    if (full_pass) set_sun(p);
    set_real3(p, "sky_tint", light.sky_tint);
    set_real3(p, "sun_tint", light.sun_tint);
    set_uint(p, "group_count", group_count);
    set_uint(p, "exact_bounces", exact_bounces);
    set_bool(p, "with_terms", with_terms);
    for (SetBuffers& s : sets) {
      bind_rows(s);
      dispatch(p, s.count);
    }
  }

  // Patch values of `src_slot` (a group, or -1: next) gathered into every set's `dst_slot`.
  void sweep(int src_group, int dst_group) {
    SetBuffers& patches = sets[0];
    patches.groups.bind_storage(shaders::kSource);
    set_uint(gather, "src_stride", group_count);
    set_uint(gather, "src_offset", static_cast<std::uint32_t>(src_group));
    // Patches last: their destination is also the source of the sensors' sweep.
    for (int k : {1, 0}) {
      SetBuffers& s = sets[k];
      bind_rows(s);
      patches.groups.bind_storage(shaders::kSource);
      if (dst_group >= 0) {
        s.groups.bind_storage(shaders::kGroups);
        set_uint(gather, "dst_stride", group_count);
        set_uint(gather, "dst_offset", static_cast<std::uint32_t>(dst_group));
      } else {
        s.next.bind_storage(shaders::kGroups);
        set_uint(gather, "dst_stride", 1);
        set_uint(gather, "dst_offset", 0);
      }
      dispatch(gather, s.count);
    }
  }

  Rgb decay(bool use_next) {
    bind_rows(sets[0]);
    set_uint(reduce, "group_count", group_count);
    set_bool(reduce, "use_next", use_next);
    dispatch(reduce, sets[0].count);
    const std::vector<double> p = real.download(partials, 6 * workgroups(sets[0].count));
    double last[3] = {0, 0, 0}, before[3] = {0, 0, 0};
    for (std::size_t w = 0; 6 * w < p.size(); ++w)
      for (int c = 0; c < 3; ++c) {
        last[c] += p[6 * w + static_cast<std::size_t>(c)];
        before[c] += p[6 * w + 3 + static_cast<std::size_t>(c)];
      }
    Rgb cap;
    for (std::size_t m = 0; m < cap_materials.size(); ++m)
      if (cap_materials[m] > 0)
        for (int c = 0; c < 3; ++c) cap[c] = std::max(cap[c], materials.reflectance[m][c]);
    Rgb d;
    for (int c = 0; c < 3; ++c)
      d[c] = before[c] > 0
                 ? std::clamp(last[c] / before[c], 0.0, std::min(cap[c], options.max_ratio))
                 : 0.0;
    return d;
  }

  void finish(bool with_terms) {
    const bool tail = with_terms && options.tail_closure && group_count >= 2;
    const bool use_next = tail && model.has_transport();
    if (use_next) sweep(static_cast<int>(group_count) - 1, -1);
    Rgb q;
    if (tail) {
      const Rgb d = decay(use_next);
      q = Rgb(d.r * d.r, d.g * d.g, d.b * d.b);
    }
    set_uint(finalise, "group_count", group_count);
    set_bool(finalise, "use_next", use_next);
    set_bool(finalise, "tail", tail);
    set_real3(finalise, "q", q);
    for (int k = 0; k < 2; ++k) {
      bind_rows(sets[k]);
      set_bool(finalise, "patches", k == 0);
      dispatch(finalise, sets[k].count);
    }
  }
};

GpuEvaluator::GpuEvaluator(const GpuModel& model, GpuPrecision precision)
    : impl_(std::make_unique<Impl>(model, precision)) {}

GpuEvaluator::~GpuEvaluator() = default;

void GpuEvaluator::set_materials(const MaterialState& materials) {
  impl_->materials = materials;
  impl_->have_materials = true;
  impl_->materials_dirty = true;
}

void GpuEvaluator::set_light(const LightState& light) {
  CA_CHECK_EQ(light.light_values.size(), impl_->model.tables().equations.lights.size());
  impl_->light = light;
  impl_->have_light = true;
  impl_->light_dirty = true;
}

void GpuEvaluator::set_options(const EvaluationOptions& options) {
  impl_->options = options;
  impl_->options_dirty = true;
}

void GpuEvaluator::update(UpdateMode mode) {
  Impl& m = *impl_;
  CA_CHECK(m.have_materials && m.have_light);
  const bool with_terms = m.model.complete();
  partial_ = !with_terms;
  timings_ = {};
  const auto t0 = Clock::now();
  auto lap = [&](double* slot, Clock::time_point* since) {
    if (!profiling_) return;
    CA_GL(glFinish());
    *slot = ms_since(*since);
    *since = Clock::now();
  };
  auto since = t0;
  bool light_changed = m.light_dirty;
  if (m.light_dirty || m.materials_dirty) m.upload_glazing_view();
  if (m.light_dirty) m.upload_light();
  if (m.materials_dirty) m.upload_materials();
  m.bind_state();
  if (mode == UpdateMode::Full) {
    m.combine_runs(with_terms, m.full, true);
    m.run_sums_valid = false;
    lap(&timings_.material_ms, &since);
  } else {
    if (!m.run_sums_valid || m.run_sums_with_terms != with_terms) light_changed = true;
    if (light_changed) m.light_sums(with_terms);
    lap(&timings_.light_ms, &since);
    m.combine_runs(with_terms, m.combine, false);
    lap(&timings_.material_ms, &since);
  }
  if (with_terms)
    for (std::uint32_t d = 1; d <= m.exact_bounces; ++d)
      m.sweep(static_cast<int>(d) - 1, static_cast<int>(d));
  lap(&timings_.transport_ms, &since);
  m.finish(with_terms);
  if (profiling_) {
    CA_GL(glFinish());
    timings_.finish_ms = ms_since(since);
  }
  timings_.total_ms = ms_since(t0);
  m.light_dirty = m.materials_dirty = m.options_dirty = false;
}

Evaluation GpuEvaluator::read_back() const {
  const Impl& m = *impl_;
  const std::size_t n = m.sets[0].count, ns = m.sets[1].count;
  const std::vector<double> h = m.real.download(m.sets[0].irradiance, 3 * n);
  const std::vector<double> b = m.real.download(m.radiosity, 3 * n);
  const std::vector<double> hs = m.real.download(m.sets[1].irradiance, 3 * ns);
  Evaluation e;
  auto rgb = [](const std::vector<double>& v, std::size_t i) {
    return Rgb(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
  };
  for (std::size_t i = 0; i < n; ++i) {
    e.patch_irradiance.push_back(rgb(h, i));
    e.patch_radiosity.push_back(rgb(b, i));
  }
  for (std::size_t i = 0; i < ns; ++i) e.sensor_irradiance.push_back(rgb(hs, i));
  return e;
}

const gl::Buffer& GpuEvaluator::patch_display() const { return impl_->display; }
const gl::Buffer& GpuEvaluator::patch_surface() const { return impl_->surface; }
DisplaySun GpuEvaluator::display_sun() const { return display_sun_of(impl_->light); }

std::vector<Rgb> GpuEvaluator::patch_irradiance() const {
  const Impl& m = *impl_;
  const std::size_t n = m.sets[0].count;
  const std::vector<double> h = m.real.download(m.sets[0].irradiance, 3 * n);
  std::vector<Rgb> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = Rgb(h[3 * i], h[3 * i + 1], h[3 * i + 2]);
  return out;
}

}  // namespace ca
