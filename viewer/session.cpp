#include "viewer/session.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>

#include "common/base/error.h"
#include "common/file/json_reader.h"
#include "viewer/cpu_display.h"

namespace ca {

namespace {

bool same_materials(const MaterialState& a, const MaterialState& b) {
  return a.reflectance == b.reflectance && a.transmittance == b.transmittance &&
         a.emitter_scale == b.emitter_scale && a.ground_reflectance == b.ground_reflectance;
}

// The light state depends on the ground's reflectance too (the ground's light is a light).
bool same_light(const DesignState& a, const DesignState& b) {
  return a.light == b.light && a.materials.ground_reflectance == b.materials.ground_reflectance;
}

constexpr std::size_t kUndoLimit = 500;
// Transport entries one progressive frame propagates (a few ms on one core).
constexpr std::uint64_t kFrameEntries = 2'000'000;

}  // namespace

EvaluatorChoice parse_evaluator_choice(const std::string& name) {
  if (name == "auto") return EvaluatorChoice::Auto;
  if (name == "gpu") return EvaluatorChoice::Gpu;
  if (name == "cpu") return EvaluatorChoice::Cpu;
  throw InputError("--evaluator: " + quote(name) + " is not one of auto, gpu, cpu");
}

namespace {

bool software_renderer() {
  const auto* text = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  gl::check("glGetString(GL_RENDERER)", __FILE__, __LINE__);
  const std::string name = text ? text : "";
  for (const char* soft : {"llvmpipe", "softpipe", "SwiftShader"})
    if (name.find(soft) != std::string::npos) return true;
  return false;
}

}  // namespace

// One design's evaluation (GPU or CPU) and its renderer.
struct ViewerSession::Side {
  std::unique_ptr<GpuEvaluator> gpu;
  std::unique_ptr<CpuDisplay> cpu;
  std::unique_ptr<Renderer> renderer;
  std::optional<DesignState> evaluated;
  bool complete = false;  // evaluated with every row in

  Side(const Model& tables, GpuModel* gpu_model, const Model* cpu_model,
       const EvaluationOptions& options) {
    if (cpu_model) {
      cpu = std::make_unique<CpuDisplay>(*cpu_model);
      cpu->set_options(options);
      renderer = std::make_unique<Renderer>(tables, *cpu);
    } else {
      gpu = std::make_unique<GpuEvaluator>(*gpu_model);
      gpu->set_options(options);
      renderer = std::make_unique<Renderer>(tables, *gpu);
    }
  }
  const gl::Buffer& display() const { return cpu ? cpu->patch_display() : gpu->patch_display(); }
};

ViewerSession::ViewerSession(const std::string& file, const EvalRequest& initial, std::ostream* log,
                             EvaluatorChoice evaluator)
    : file_name_(file), log_(log) {
  if (!std::filesystem::exists(file)) throw InputError(file + ": no such file");
  file_ = std::make_unique<ModelFile>(file);
  const Model& t = file_->tables();
  design_.name = "as precomputed";
  design_.materials = initial.material_state(t);
  design_.light = initial.light_choice(t);
  design_.light.daylight();  // validates now rather than at the first draw
  const bool cpu = evaluator == EvaluatorChoice::Cpu ||
                   (evaluator == EvaluatorChoice::Auto && software_renderer());
  if (cpu) {
    cpu_model_ = std::make_unique<Model>(read_model(file));
    if (log_)
      *log_ << "ca-view: evaluating on the CPU"
            << (evaluator == EvaluatorChoice::Auto
                    ? " (software OpenGL; --evaluator gpu for the shaders)"
                    : "")
            << "\n";
  } else {
    gpu_model_ = std::make_unique<GpuModel>(*file_);
  }
  dome_ = std::make_unique<SkyDome>(t.equations.sky_leaf_level);
  has_grids_ = !model_grids(t).empty();
  options_.tail_closure = !initial.no_tail;
  main_ = std::make_unique<Side>(t, gpu_model_.get(), cpu_model_.get(), options_);
  set_view(ViewKind::Perspective);
}

ViewerSession::~ViewerSession() = default;

bool ViewerSession::stream_step() {
  if (!gpu_model_) return false;  // the CPU evaluation read the whole model at the start
  const bool more = gpu_model_->stream_next([&](const StreamProgress& p) {
    stage_ = p.stage;
    rows_done_ = p.rows_done;
  });
  if (!more) stage_ = "complete";
  return more;
}

void ViewerSession::stream_all() {
  int last = -1;
  while (stream_step()) {
    const int percent = static_cast<int>(100 * stream_fraction());
    if (log_ && percent / 25 != last / 25)
      *log_ << "ca-view: streaming " << stage_ << " " << percent << "%\n";
    last = percent;
  }
}

bool ViewerSession::loaded() const { return !gpu_model_ || gpu_model_->complete(); }

double ViewerSession::stream_fraction() const {
  if (loaded()) return 1;
  const std::uint64_t total = gpu_model_->rows_total();
  return total ? std::min(1.0, double(rows_done_) / double(total)) : 0.0;
}

// ---- The design ----

void ViewerSession::change(DesignState next, bool merge) {
  next.materials.variable_values(tables());  // sizes checked here, not in a shader
  check_fixed_materials(tables(), next.materials);
  next.light.daylight();
  if (!(merge && step_open_ && !undo_.empty())) {
    undo_.push_back(design_);
    if (undo_.size() > kUndoLimit) undo_.erase(undo_.begin());
  }
  redo_.clear();
  step_open_ = true;  // the next edit with merge continues this step
  design_ = std::move(next);
  ++version_;
}

void ViewerSession::apply(const DesignState& next, bool merge) { change(next, merge); }

void ViewerSession::set_reflectance(std::uint32_t material, const Rgb& linear, bool merge) {
  CA_CHECK(material < tables().materials.size());
  const ModelMaterial& m = tables().materials[material];
  if (m.kind == MaterialKind::Glazing)
    throw InputError(quote(m.name) + " is a glazing: set its transmittance");
  for (int c = 0; c < 3; ++c)
    if (!(linear[c] >= 0 && linear[c] <= 1))
      throw InputError(quote(m.name) + ": a reflectance must lie in [0, 1]");
  DesignState next = design_;
  next.materials.reflectance[material] = linear;
  change(std::move(next), merge);
}

void ViewerSession::set_transmittance(std::uint32_t material, double t, bool merge) {
  CA_CHECK(material < tables().materials.size());
  const ModelMaterial& m = tables().materials[material];
  if (m.kind != MaterialKind::Glazing) throw InputError(quote(m.name) + " is not a glazing");
  if (!(t >= 0 && t <= 1)) throw InputError(quote(m.name) + ": a transmittance must lie in [0, 1]");
  DesignState next = design_;
  next.materials.transmittance[material] = t;
  change(std::move(next), merge);
}

void ViewerSession::set_emitter_scale(std::uint32_t material, double scale, bool merge) {
  CA_CHECK(material < tables().materials.size());
  const ModelMaterial& m = tables().materials[material];
  if (m.kind != MaterialKind::Emitter) throw InputError(quote(m.name) + " is not an emitter");
  if (!(scale >= 0) || !std::isfinite(scale))
    throw InputError(quote(m.name) + ": the dimming scale must be ≥ 0");
  DesignState next = design_;
  next.materials.emitter_scale[material] = scale;
  change(std::move(next), merge);
}

void ViewerSession::set_ground_reflectance(double r, bool merge) {
  if (!(r >= 0 && r <= 1)) throw InputError("ground reflectance: must lie in [0, 1]");
  DesignState next = design_;
  next.materials.ground_reflectance = r;
  change(std::move(next), merge);
}

void ViewerSession::set_light(const LightChoice& light, bool merge) {
  DesignState next = design_;
  next.light = light;
  change(std::move(next), merge);
}

bool ViewerSession::undo() {
  if (undo_.empty()) return false;
  redo_.push_back(design_);
  design_ = undo_.back();
  undo_.pop_back();
  ++version_;
  step_open_ = false;
  return true;
}

bool ViewerSession::redo() {
  if (redo_.empty()) return false;
  undo_.push_back(design_);
  design_ = redo_.back();
  redo_.pop_back();
  ++version_;
  step_open_ = false;
  return true;
}

void ViewerSession::save_variant(const std::string& path) const {
  ca::save_variant(path, tables(), design_);
}

void ViewerSession::load_variant(const std::string& path) {
  DesignState next = ca::load_variant(path, tables());
  if (next.name.empty()) next.name = std::filesystem::path(path).stem().string();
  change(std::move(next), false);
}

void ViewerSession::compare_with(const std::string& path) {
  if (path.empty()) {
    comparison_.reset();
    compare_.reset();
    return;
  }
  DesignState other = ca::load_variant(path, tables());
  if (other.name.empty()) other.name = std::filesystem::path(path).stem().string();
  if (!compare_)
    compare_ = std::make_unique<Side>(tables(), gpu_model_.get(), cpu_model_.get(), options_);
  comparison_ = std::move(other);
}

// ---- Evaluation ----

bool ViewerSession::evaluate(Side& side, const DesignState& state) {
  const bool complete = loaded();
  const bool fresh = !side.evaluated || side.complete != complete;
  const bool light = fresh || !same_light(*side.evaluated, state);
  const bool materials = fresh || !same_materials(side.evaluated->materials, state.materials);
  if (!light && !materials) return side.cpu && progressive_ && side.cpu->refine(kFrameEntries);
  if (side.cpu) {
    side.cpu->update(state.materials,
                     make_light_state(tables(), *dome_, state.light.daylight(), state.materials),
                     progressive_ ? kFrameEntries : CpuDisplay::kAll);
  } else {
    if (materials) side.gpu->set_materials(state.materials);
    if (light)
      side.gpu->set_light(
          make_light_state(tables(), *dome_, state.light.daylight(), state.materials));
    side.gpu->update();
  }
  side.evaluated = state;
  side.complete = complete;
  return true;
}

void ViewerSession::update() {
  if (gpu_model_ && !gpu_model_->direct_ready()) return;
  const auto t0 = std::chrono::steady_clock::now();
  bool any = evaluate(*main_, design_);
  if (comparison_) any = evaluate(*compare_, *comparison_) || any;
  if (any) ++evaluations_;
  if (any)
    last_update_ms_ =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

bool ViewerSession::converged() const {
  return (!main_->cpu || main_->cpu->converged()) &&
         (!compare_ || !compare_->cpu || compare_->cpu->converged());
}

double ViewerSession::error_bound_de00() const {
  return main_->cpu && !main_->cpu->converged() ? main_->cpu->error_bound_de00() : 0.0;
}

// ---- The view ----

void ViewerSession::set_view(ViewKind kind) {
  view_.kind = kind;
  view_.unfolded = false;
  if (kind == ViewKind::Perspective) {
    ViewRequest request;
    request.kind = kind;
    view_.camera = make_camera(tables(), request, 1.6);
  }
}

const std::vector<Room>& ViewerSession::rooms() {
  if (!rooms_) rooms_ = find_rooms(tables(), seen_from_transport(*file_));
  return *rooms_;
}

void ViewerSession::set_unfolded(std::size_t room) {
  const std::vector<Room>& found = rooms();
  if (room >= found.size())
    throw InputError("unfolded view: no room " + std::to_string(room + 1) + " (the model has " +
                     std::to_string(found.size()) + (found.size() == 1 ? " room)" : " rooms)"));
  view_.unfolded = true;
  view_.room = room;
}

void ViewerSession::frame_all() {
  set_view(ViewKind::Perspective);
  Vec3 lo(1e300), hi(-1e300);
  for (const Vec3& v : tables().vertices) lo = glm::min(lo, v), hi = glm::max(hi, v);
  const Vec3 centre = 0.5 * (lo + hi);
  const double radius = 0.5 * glm::length(hi - lo) + 1e-3;
  Camera& c = view_.camera;
  Vec3 back = c.eye - c.target;
  if (glm::length(back) < 1e-9) back = Vec3(1, -1.3, 0.9);
  c.target = centre;
  c.eye = centre + glm::normalize(back) * (radius / std::sin(0.5 * c.fov_y_deg * kDegree));
  c.far_plane = std::max(c.far_plane, 4 * radius + glm::length(c.eye - centre));
  view_.mode = CameraMode::Orbit;
}

namespace {

// Yaw about z and pitch about the horizontal axis, of `v`; pitch stops short of the poles.
Vec3 turned(const Vec3& v, double yaw_deg, double pitch_deg) {
  const double r = glm::length(v);
  double az = std::atan2(v.y, v.x) + yaw_deg * kDegree;
  double el = std::asin(std::clamp(v.z / r, -1.0, 1.0)) + pitch_deg * kDegree;
  el = std::clamp(el, -89 * kDegree, 89 * kDegree);
  return r * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

}  // namespace

void ViewerSession::orbit(double yaw_deg, double pitch_deg) {
  Camera& c = view_.camera;
  c.eye = c.target + turned(c.eye - c.target, yaw_deg, pitch_deg);
}

void ViewerSession::look(double yaw_deg, double pitch_deg) {
  Camera& c = view_.camera;
  c.target = c.eye + turned(c.target - c.eye, yaw_deg, pitch_deg);
}

void ViewerSession::dolly(double factor) {
  Camera& c = view_.camera;
  if (!(factor > 0)) throw InputError("dolly: the factor must be > 0");
  c.eye = c.target + (c.eye - c.target) * factor;
}

void ViewerSession::walk(double forward_m, double right_m, double up_m) {
  Camera& c = view_.camera;
  Vec3 ahead = c.target - c.eye;
  ahead.z = 0;
  if (glm::length(ahead) < 1e-9) ahead = Vec3(0, 1, 0);
  ahead = glm::normalize(ahead);
  const Vec3 right(ahead.y, -ahead.x, 0);
  const Vec3 step = forward_m * ahead + right_m * right + Vec3(0, 0, up_m);
  c.eye += step;
  c.target += step;
}

void ViewerSession::save_viewpoint(const std::string& name) { viewpoints_[name] = view_; }

void ViewerSession::go_to_viewpoint(const std::string& name) {
  const auto it = viewpoints_.find(name);
  if (it == viewpoints_.end()) throw InputError("no saved viewpoint " + quote(name));
  const RenderSettings keep = view_.render;
  view_ = it->second;
  view_.render = keep;  // a viewpoint is where one looks from, not how the picture is made
}

Camera ViewerSession::camera(double aspect) const {
  if (view_.unfolded && unfolded_) {
    Camera c;
    const Vec3 centre = 0.5 * (unfolded_->lo + unfolded_->hi), size = unfolded_->hi - unfolded_->lo;
    c.orthographic = true;
    c.target = centre;
    c.eye = centre + Vec3(0, 0, 10 + size.z);
    c.up = {0, 1, 0};
    c.half_height = 0.53 * std::max(size.y, size.x / aspect) + 0.05;
    c.near_plane = 0.01;
    c.far_plane = 20 + 2 * size.z;
    return c;
  }
  if (view_.kind == ViewKind::Perspective) return view_.camera;
  ViewRequest request;
  request.kind = view_.kind;
  return make_camera(tables(), request, aspect);
}

// ---- Drawing ----

void ViewerSession::draw_side(Side& side, int width, int height) {
  if (view_.unfolded) {
    if (!unfolded_ || unfolded_room_ != view_.room) {
      unfolded_ = unfold_room(tables(), rooms().at(view_.room));
      unfolded_room_ = view_.room;
    }
    side.renderer->set_layout(&unfolded_->corners);
  } else {
    side.renderer->set_layout(nullptr);
  }
  const bool grids = &side == main_.get() && grid_planes_ && has_grids_ && !view_.unfolded;
  side.renderer->set_grid_overlay(grids ? &current_grid_overlay() : nullptr);
  side.renderer->draw(camera(double(width) / height), width, height, view_.render, &info_);
}

void ViewerSession::set_grid_target(double lx) {
  if (!(lx > 0)) throw InputError("grid target: must be a positive illuminance in lx");
  grid_target_lx_ = lx;
  grid_key_.reset();
}

// Made again when the design changed and once more when the progressive solve has converged
// (not every frame of it: the daylight factor may take a whole evaluation).
const GridOverlay& ViewerSession::current_grid_overlay() {
  const std::pair<std::uint64_t, bool> key{version_, converged()};
  if (!grid_overlay_ || grid_key_ != key) {
    const Evaluation e = main_->cpu ? main_->cpu->evaluation() : main_->gpu->read_back();
    const Daylight daylight = design_.light.daylight();
    const LightState light = make_light_state(tables(), *dome_, daylight, design_.materials);
    const SensorEvaluator sensors = main_->cpu ? SensorEvaluator([&](const LightState& l) {
      return ca::evaluate(*cpu_model_, design_.materials, l, options_).sensor_irradiance;
    })
                                               : gpu_sensor_evaluator(*main_->gpu, light);
    grid_overlay_ = make_grid_overlay(tables(), daylight, light, e, sensors, grid_target_lx_);
    grid_key_ = key;
  }
  return *grid_overlay_;
}

const std::vector<GridStats>& ViewerSession::grid_stats() {
  static const std::vector<GridStats> none;
  if (!has_grids_ || !loaded()) return none;
  update();
  return current_grid_overlay().stats;
}

void ViewerSession::draw(int width, int height) {
  update();
  width_ = width;
  height_ = height;
  left_width_ = comparison_ ? width / 2 : width;
  if (comparison_) draw_side(*compare_, width - left_width_, height);
  draw_side(*main_, left_width_, height);  // last, so info_ is the main side's
}

Image ViewerSession::image() const {
  Image left = main_->renderer->read_image();
  if (!comparison_) return left;
  const Image right = compare_->renderer->read_image();
  Image both;
  both.width = left.width + right.width;
  both.height = left.height;
  both.rgba.resize(4 * std::size_t(both.width) * both.height);
  for (int y = 0; y < both.height; ++y) {
    std::copy_n(&left.rgba[4 * std::size_t(y) * left.width], 4 * left.width,
                &both.rgba[4 * std::size_t(y) * both.width]);
    std::copy_n(&right.rgba[4 * std::size_t(y) * right.width], 4 * right.width,
                &both.rgba[4 * (std::size_t(y) * both.width + left.width)]);
  }
  return both;
}

void ViewerSession::blit(int x, int y) const {
  main_->renderer->blit(x, y, left_width_, height_);
  if (comparison_) compare_->renderer->blit(x + left_width_, y, width_ - left_width_, height_);
}

Readout ViewerSession::pick(int x, int y) {
  Readout r;
  Side& side = comparison_ && x >= left_width_ ? *compare_ : *main_;
  r.patch = side.renderer->patch_at(&side == main_.get() ? x : x - left_width_, y);
  if (r.patch == RenderInfo::kNoPatch) return r;
  r.material = tables().patch_material[r.patch];
  float v[4] = {0, 0, 0, 0};
  side.display().download(16 * std::size_t{r.patch}, 16, v);
  r.radiosity = Rgb(v[0], v[1], v[2]);
  r.luminance_cdm2 = r.radiosity.luminance() / kPi;
  r.illuminance_lx = v[3];
  return r;
}

std::optional<std::pair<std::uint32_t, Vec3>> ViewerSession::pick_point(int x, int y) {
  if (view_.unfolded || width_ <= 0 || x < 0 || y < 0 || x >= left_width_ || y >= height_)
    return std::nullopt;
  const std::uint32_t patch = main_->renderer->patch_at(x, y);
  if (patch == RenderInfo::kNoPatch) return std::nullopt;
  Camera c = camera(double(left_width_) / height_);
  c.origin = Vec3(0);
  const glm::dmat4 inverse = glm::inverse(c.view_projection(double(left_width_) / height_));
  const glm::dvec2 ndc(2 * (x + 0.5) / left_width_ - 1, 1 - 2 * (y + 0.5) / height_);
  const glm::dvec4 a = inverse * glm::dvec4(ndc, -1, 1), b = inverse * glm::dvec4(ndc, 1, 1);
  const Vec3 from = Vec3(a) / a.w, to = Vec3(b) / b.w;
  const Vec3& n = tables().patch_normal[patch];
  const double along = glm::dot(n, to - from);
  if (!(std::abs(along) > 1e-12)) return std::nullopt;
  const double t = glm::dot(n, tables().patch_centroid[patch] - from) / along;
  return std::make_pair(patch, from + (to - from) * t);
}

// ---- Outputs ----

Evaluation ViewerSession::evaluation() {
  update();
  if (main_->cpu) main_->cpu->refine();  // outputs are of the converged solution
  return main_->cpu ? main_->cpu->evaluation() : main_->gpu->read_back();
}

CardOutput ViewerSession::colour_card(const std::string& pdf, const std::string& png,
                                      std::optional<std::size_t> room, int width, int height,
                                      const CardOutputOptions& options) {
  std::vector<PatchId> patches;
  if (room) {
    const std::vector<Room>& found = rooms();
    if (*room >= found.size())
      throw InputError("colour card: no room " + std::to_string(*room + 1) + " (the model has " +
                       std::to_string(found.size()) + ")");
    for (std::uint32_t p : found[*room].patches) patches.push_back(PatchId(p));
  }
  draw(width, height);
  const Image view = image();
  ColourCardData data =
      make_colour_card_data(tables(), design_.materials, evaluation(), room ? &patches : nullptr,
                            design_.light.daylight(), info_.display);
  if (room) data.room = rooms()[*room].name;
  if (has_grids_) data.grids = current_grid_overlay().stats;
  return write_colour_card(data, &view, pdf, png, options);
}

const ProjectorStats& ViewerSession::update_projector(const std::string& calibration,
                                                      const std::string& surface,
                                                      const ProjectorSettings& settings) {
  if (!projector_view_ || projector_calibration_ != calibration) {
    projector_gpu_.reset();
    main_->renderer->set_layout(nullptr);  // the projector lights the real geometry
    projector_view_ = std::make_unique<ProjectorView>(
        tables(), load_projector_calibration(calibration), *main_->renderer);
    projector_calibration_ = calibration;
  }
  if (!projector_gpu_ || projector_surface_ != surface) {
    const SurfaceReflectance real = SurfaceReflectance::load(
        surface, tables(), projector_view_->width(), projector_view_->height());
    projector_gpu_ = std::make_unique<GpuProjector>(*projector_view_, real);
    projector_surface_ = surface;
  }
  const DisplaySource& source =
      main_->cpu ? static_cast<const DisplaySource&>(*main_->cpu) : *main_->gpu;
  return projector_gpu_->update(source, *main_->renderer, settings);
}

const gl::Texture2D& ViewerSession::projector_texture() const {
  CA_CHECK(projector_gpu_ != nullptr);
  return projector_gpu_->input_texture();
}

ProjectorFrame ViewerSession::projector_frame(const std::string& calibration,
                                              const std::string& surface,
                                              const ProjectorSettings& settings) {
  update();
  if (main_->cpu) main_->cpu->refine();  // outputs are of the converged solution
  update_projector(calibration, surface, settings);
  const DisplaySource& source =
      main_->cpu ? static_cast<const DisplaySource&>(*main_->cpu) : *main_->gpu;
  return projector_gpu_->read_frame(source, settings);
}

}  // namespace ca
