#include "viewer/window_app.h"

#include "viewer/gl.h"  // before GLFW, which must not bring in the old GL header
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "common/file/json_reader.h"
#include "common/light/cie_sky.h"
#include "viewer/calibration_session.h"
#include "viewer/gl.h"
#include "viewer/script.h"
#include "viewer/session.h"

namespace ca {

namespace {

constexpr float kPanelWidth = 380;

// A starting palette of architectural colours (sRGB hex); the picker reaches every other.
struct PaletteColour {
  const char* name;
  const char* hex;
};
const PaletteColour kPalette[] = {
    {"chalk white", "#f2efe6"}, {"warm white", "#ede3cf"}, {"linen", "#e3d8c2"},
    {"pale grey", "#cfcfca"},   {"stone", "#b9b1a0"},      {"taupe", "#9a8c7a"},
    {"graphite", "#4a4b4d"},    {"black", "#1e1e1e"},      {"ochre", "#c9922e"},
    {"saffron", "#e3a92b"},     {"orange", "#e8762d"},     {"terracotta", "#b85a3c"},
    {"brick", "#8e3b2e"},       {"rose", "#d9a3a0"},       {"plum", "#6e4a5e"},
    {"sage", "#a3b09a"},        {"olive", "#6f7345"},      {"forest", "#3d5a45"},
    {"teal", "#3a7a78"},        {"sky blue", "#9fbfd6"},   {"cobalt", "#2f5c9a"},
    {"navy", "#253650"},        {"sand", "#d8c39a"},       {"oak", "#b08a5a"},
};

std::string format(const char* fmt, auto... values) {
  char text[256];
  std::snprintf(text, sizeof text, fmt, values...);
  return text;
}

struct GlfwLibrary {
  GlfwLibrary() {
    glfwSetErrorCallback(
        [](int code, const char* text) { last_error = format("GLFW error %d: %s", code, text); });
    if (!glfwInit()) throw gl::GlError("cannot start GLFW (no display?): " + last_error);
  }
  ~GlfwLibrary() { glfwTerminate(); }
  static inline std::string last_error;
};

// The context every window of ca-view asks for: OpenGL 4.5 core.
void request_gl45_core(bool debug) {
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_OPENGL_DEBUG_CONTEXT, debug ? GLFW_TRUE : GLFW_FALSE);
}

struct Window {
  GLFWwindow* handle = nullptr;
  Window(int width, int height, const char* title, bool debug) {
    request_gl45_core(debug);
    handle = glfwCreateWindow(width, height, title, nullptr, nullptr);
    if (!handle)
      throw gl::GlError("cannot open an OpenGL 4.5 core window: " + GlfwLibrary::last_error);
    glfwMakeContextCurrent(handle);
    glfwSwapInterval(1);
  }
  ~Window() { glfwDestroyWindow(handle); }
};

struct ImGuiRuntime {
  explicit ImGuiRuntime(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside the user's files
    ImGui::StyleColorsDark();
    if (!ImGui_ImplGlfw_InitForOpenGL(window, true))
      throw gl::GlError("ImGui: the GLFW backend failed to start");
    if (!ImGui_ImplOpenGL3_Init("#version 450"))
      throw gl::GlError("ImGui: the OpenGL 3 backend failed to start");
  }
  ~ImGuiRuntime() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
};

// Reads the bound window framebuffer (back buffer, after drawing) as PNG.
void write_window_png(int width, int height, const std::string& path) {
  Image image;
  image.width = width;
  image.height = height;
  image.rgba.resize(4 * std::size_t(width) * height);
  std::vector<std::uint8_t> rows(image.rgba.size());
  CA_GL(glPixelStorei(GL_PACK_ALIGNMENT, 1));
  CA_GL(glReadBuffer(GL_BACK));
  CA_GL(glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data()));
  const std::size_t stride = 4 * std::size_t(width);
  for (int y = 0; y < height; ++y)
    std::copy_n(rows.data() + (height - 1 - y) * stride, stride, image.rgba.data() + y * stride);
  write_png(image, path);
}

// The projector's full-screen window on its monitor, sharing the main window's objects: the
// compensated image is uploaded to a texture there and copied to this window's screen.
class ProjectorWindow {
 public:
  ProjectorWindow(GLFWwindow* share, int monitor_index, std::ostream& log) : share_(share) {
    int count = 0;
    GLFWmonitor** monitors = glfwGetMonitors(&count);
    if (monitor_index < 0 || monitor_index >= count)
      throw InputError("--projector-monitor: no monitor " + std::to_string(monitor_index) +
                       " (this display has " + std::to_string(count) + ")");
    GLFWmonitor* monitor = monitors[monitor_index];
    const GLFWvidmode* mode = glfwGetVideoMode(monitor);
    request_gl45_core(false);
    width_ = mode->width;
    height_ = mode->height;
    handle_ = glfwCreateWindow(mode->width, mode->height, "ca-view projector", monitor, share);
    if (!handle_) throw gl::GlError("cannot open the projector window: " + GlfwLibrary::last_error);
    glfwMakeContextCurrent(share_);
    log << "ca-view: projector output on monitor " << monitor_index << " ("
        << glfwGetMonitorName(monitor) << ", " << mode->width << "x" << mode->height << ")\n";
  }
  ~ProjectorWindow() {
    if (fbo_) {
      glfwMakeContextCurrent(handle_);
      glDeleteFramebuffers(1, &fbo_);  // a framebuffer belongs to the context that made it
      glfwMakeContextCurrent(share_);
    }
    glfwDestroyWindow(handle_);
  }
  ProjectorWindow(const ProjectorWindow&) = delete;
  ProjectorWindow& operator=(const ProjectorWindow&) = delete;

  // Shows `texture` (RGBA8, width × height, the image's top row first, as the GPU projector
  // writes it: drawn flipped; the main window's objects); the main window's context is current
  // before and after.
  void show(const gl::Texture2D& texture, int width, int height) {
    CA_GL(glFinish());  // what made the texture is complete before the other context reads it
    glfwMakeContextCurrent(handle_);
    if (!fbo_) CA_GL(glCreateFramebuffers(1, &fbo_));
    if (attached_ != texture.id()) {
      CA_GL(glNamedFramebufferTexture(fbo_, GL_COLOR_ATTACHMENT0, texture.id(), 0));
      attached_ = texture.id();
    }
    int w = 0, h = 0;
    glfwGetFramebufferSize(handle_, &w, &h);
    CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, 0));
    CA_GL(glClearColor(0, 0, 0, 1));
    CA_GL(glClear(GL_COLOR_BUFFER_BIT));
    // The calibration's resolution is the projector's; a monitor of another size is filled.
    CA_GL(glBlitNamedFramebuffer(fbo_, 0, 0, 0, width, height, 0, h, w, 0, GL_COLOR_BUFFER_BIT,
                                 GL_LINEAR));
    glfwSwapBuffers(handle_);
    glfwMakeContextCurrent(share_);
  }

 private:
  GLFWwindow* share_;
  GLFWwindow* handle_ = nullptr;
  GLuint fbo_ = 0;
  GLuint attached_ = 0;  // the texture attached to fbo_
  int width_ = 0, height_ = 0;

 public:
  int width() const { return width_; }  // the monitor's mode
  int height() const { return height_; }
};

class App : public ScriptHost {
 public:
  App(const WindowOptions& options, std::ostream& log)
      : options_(options),
        log_(log),
        window_(options.width, options.height, "ca-view", options.debug),
        imgui_(window_.handle) {
    if (options.debug) gl::enable_debug_output();
    session_ = std::make_unique<ViewerSession>(options.file, options.eval, &log, options.evaluator);
    session_->set_grid_planes(options.grid_planes && session_->has_grids());
    session_->set_grid_target(options.grid_target_lx);
    session_->set_progressive(options.script.empty());  // a script's screenshots wait
    glfwSetWindowTitle(window_.handle, ("ca-view — " + options.file).c_str());
    if (!options.script.empty())
      script_ = std::make_unique<ScriptRunner>(options.script, *session_, *this, log);
    if (!options.projector_calibration.empty() || !options.calibrate_out.empty()) {
      if (options.projector_monitor < 0)
        throw InputError(
            std::string(options.calibrate_out.empty() ? "--projector" : "--calibrate-projector") +
            " in the window needs --projector-monitor N");
      projector_ =
          std::make_unique<ProjectorWindow>(window_.handle, options.projector_monitor, log);
    }
    if (!options.calibrate_out.empty()) {
      if (!(options.calibrate_flux_lm > 0))
        throw InputError("--calibrate-projector needs the projector's light output: --flux-lm N");
      int w = options.calibrate_width > 0 ? options.calibrate_width : projector_->width();
      int h = options.calibrate_height > 0 ? options.calibrate_height : projector_->height();
      std::optional<PinholeIntrinsics> lens;
      LensDistortion distortion;
      if (!options.calibrate_lens.empty()) {
        const ProjectorCalibration held = load_projector_calibration(options.calibrate_lens);
        lens = held.intrinsics;
        distortion = held.distortion;
        w = held.intrinsics.width;
        h = held.intrinsics.height;
      }
      calibration_ = std::make_unique<CalibrationSession>(
          w, h, Json{{"flux_lm", options.calibrate_flux_lm}}, lens, distortion);
      calibrating_ = true;
      log << "ca-view: calibrating a " << w << "x" << h << " projector"
          << (lens ? " (lens held from " + options.calibrate_lens + ": the pose from 4 points)"
                   : std::string())
          << ": pick a model point, "
          << "move the cross-hair onto it in the room, confirm (Enter); writes "
          << options.calibrate_out << "\n";
    }
  }

  int run() {
    while (!glfwWindowShouldClose(window_.handle)) {
      glfwPollEvents();
      if (!session_->loaded()) session_->stream_step();
      run_script_line();
      if (quit_) break;
      frame();
    }
    return exit_code_;
  }

  // ---- ScriptHost ----
  void view_size(int* width, int* height) const override {
    int w = 0, h = 0;
    glfwGetFramebufferSize(window_.handle, &w, &h);
    *width = std::max(16, w - static_cast<int>(kPanelWidth));
    *height = std::max(16, h);
  }
  void window_screenshot(const std::string& path) override { pending_window_png_ = path; }

 private:
  void run_script_line() {
    if (!script_) return;
    if (script_->done()) {
      if (!script_finished_) log_ << "ca-view: script done\n";
      script_finished_ = true;
      return;
    }
    try {
      script_->step();
      if (script_->done() && script_->quit_requested()) quit_ = true;
    } catch (const InputError& e) {
      log_ << "ca-view: " << e.what() << "\n";
      exit_code_ = 1;
      quit_ = true;
    }
  }

  void frame() {
    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(window_.handle, &fb_w, &fb_h);
    int view_w = 0, view_h = 0;
    view_size(&view_w, &view_h);
    try {
      panel();
      handle_view_input(view_w, view_h);
    } catch (const InputError& e) {
      message_ = e.what();
    }
    CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, 0));
    CA_GL(glViewport(0, 0, fb_w, fb_h));
    CA_GL(glClearColor(0.12f, 0.12f, 0.13f, 1));
    CA_GL(glClear(GL_COLOR_BUFFER_BIT));
    if (session_->tables().patch_count() > 0) {
      session_->draw(view_w, view_h);
      CA_GL(glBindFramebuffer(GL_FRAMEBUFFER, 0));
      session_->blit(static_cast<int>(kPanelWidth), 0);
    }
    ImGui::Render();
    CA_GL(glViewport(0, 0, fb_w, fb_h));
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (pending_window_png_) {
      write_window_png(fb_w, fb_h, *pending_window_png_);
      log_ << "window screenshot " << *pending_window_png_ << " (" << fb_w << "x" << fb_h << ")\n";
      pending_window_png_.reset();
    }
    glfwSwapBuffers(window_.handle);
    if (calibrating_)
      show_cross_hair();
    else
      update_projector();
  }

  // The calibration's projector image, uploaded when it changed.
  void show_cross_hair() {
    if (!projector_ || shown_calibration_ == calibration_version_) return;
    const Image image = calibration_->projector_image();
    if (!cross_hair_texture_)
      cross_hair_texture_ = std::make_unique<gl::Texture2D>(GL_RGBA8, image.width, image.height);
    CA_GL(glPixelStorei(GL_UNPACK_ALIGNMENT, 1));  // top row first, as show() takes it
    CA_GL(glTextureSubImage2D(cross_hair_texture_->id(), 0, 0, 0, image.width, image.height,
                              GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data()));
    projector_->show(*cross_hair_texture_, image.width, image.height);
    shown_calibration_ = calibration_version_;
  }

  // The projector follows every edit and every progressive step once the file is in
  // (computed on the GPU from the display values the view draws).
  void update_projector() {
    if (!projector_ || options_.projector_calibration.empty() || !session_->loaded() ||
        projected_ == session_->evaluations())
      return;
    ProjectorSettings settings = options_.projector_settings;
    settings.shading = session_->view().render.shading;
    const ProjectorStats& s = session_->update_projector(options_.projector_calibration,
                                                         options_.projector_surface, settings);
    const gl::Texture2D& texture = session_->projector_texture();
    int w = 0, h = 0;
    CA_GL(glGetTextureLevelParameteriv(texture.id(), 0, GL_TEXTURE_WIDTH, &w));
    CA_GL(glGetTextureLevelParameteriv(texture.id(), 0, GL_TEXTURE_HEIGHT, &h));
    projector_->show(texture, w, h);
    projected_ = session_->evaluations();
    const double n = std::max<double>(1, double(s.surface_pixels));
    message_ = format("projector: scale %.3g, %.1f%% too bright, %.1f%% too dark", s.scale,
                      100 * double(s.too_bright) / n, 100 * double(s.too_dark) / n);
  }

  // ---- Mouse and keys over the view ----
  void handle_view_input(int view_w, int view_h) {
    ImGuiIO& io = ImGui::GetIO();
    const ImVec2 mouse = io.MousePos;
    const int x = static_cast<int>(mouse.x - kPanelWidth), y = static_cast<int>(mouse.y);
    const bool over_view = !io.WantCaptureMouse && x >= 0 && y >= 0 && x < view_w && y < view_h;
    hover_.reset();
    if (over_view && session_->loaded()) hover_ = session_->pick(x, y);
    ViewState& v = session_->view();
    const bool free_camera = v.kind == ViewKind::Perspective && !v.unfolded;
    if (over_view) {
      if (ImGui::IsMouseClicked(ImGuiMouseButton_Left)) drag_distance_ = 0;
      if (ImGui::IsMouseDragging(ImGuiMouseButton_Left, 2) && free_camera) {
        const ImVec2 d = io.MouseDelta;
        drag_distance_ += std::abs(d.x) + std::abs(d.y);
        if (v.mode == CameraMode::Orbit)
          session_->orbit(-0.3 * d.x, 0.3 * d.y);
        else
          session_->look(-0.2 * d.x, -0.2 * d.y);
      }
      if (ImGui::IsMouseReleased(ImGuiMouseButton_Left) && drag_distance_ < 3 && hover_ &&
          hover_->patch != RenderInfo::kNoPatch) {
        if (calibrating_)
          pick_calibration_point(x, y);
        else
          session_->selected = hover_->material;
      }
      if (io.MouseWheel != 0 && free_camera) {
        if (v.mode == CameraMode::Orbit)
          session_->dolly(std::pow(0.9, io.MouseWheel));
        else
          session_->walk(0.3 * io.MouseWheel, 0, 0);
      }
    }
    if (!io.WantCaptureKeyboard) {
      const double step = 2.0 * io.DeltaTime;
      if (free_camera && v.mode == CameraMode::Walk) {
        auto down = [&](int key) { return glfwGetKey(window_.handle, key) == GLFW_PRESS; };
        if (down(GLFW_KEY_W)) session_->walk(step, 0, 0);
        if (down(GLFW_KEY_S)) session_->walk(-step, 0, 0);
        if (down(GLFW_KEY_D)) session_->walk(0, step, 0);
        if (down(GLFW_KEY_A)) session_->walk(0, -step, 0);
      }
      const bool f_down = glfwGetKey(window_.handle, GLFW_KEY_F) == GLFW_PRESS;
      if (f_down && !f_was_down_) session_->frame_all();
      f_was_down_ = f_down;
      if (io.KeyCtrl && ImGui::IsKeyPressed(ImGuiKey_Z))
        io.KeyShift ? session_->redo() : session_->undo();
      if (io.KeyCtrl && ImGui::IsKeyPressed(ImGuiKey_Y)) session_->redo();
      if (calibrating_) calibration_keys(io);
    }
  }

  // ---- Click-to-calibrate ----
  void pick_calibration_point(int x, int y) {
    const auto hit = session_->pick_point(x, y);
    if (!hit) {
      message_ = "calibration: no model point there (the unfolded room can't be picked)";
      return;
    }
    const Vec3 p =
        snap_to_corner(session_->tables(), hit->first, hit->second, snap_ ? 0.01 * snap_cm_ : 0.0);
    const std::string& material =
        session_->tables().materials[session_->tables().patch_material[hit->first]].name;
    calibration_->pick(p, material + " " + format("(%.3f, %.3f, %.3f)", p.x, p.y, p.z));
    if (calibration_->predicted_pixel())
      calibration_->set_cross_hair(*calibration_->predicted_pixel());
    ++calibration_version_;
  }

  // Arrows move the cross-hair by 1 px (10 with shift), Enter confirms, Backspace removes the
  // last point.
  void calibration_keys(const ImGuiIO& io) {
    const double step = io.KeyShift ? 10 : 1;
    const std::pair<ImGuiKey, glm::dvec2> moves[] = {{ImGuiKey_LeftArrow, {-step, 0}},
                                                     {ImGuiKey_RightArrow, {step, 0}},
                                                     {ImGuiKey_UpArrow, {0, -step}},
                                                     {ImGuiKey_DownArrow, {0, step}}};
    for (const auto& [key, d] : moves)
      if (ImGui::IsKeyPressed(key)) {
        calibration_->move_cross_hair(d.x, d.y);
        ++calibration_version_;
      }
    if (ImGui::IsKeyPressed(ImGuiKey_Enter) && calibration_->picked()) confirm_point();
    if (ImGui::IsKeyPressed(ImGuiKey_Backspace) && calibration_->remove_last())
      ++calibration_version_;
  }

  void confirm_point() {
    calibration_->confirm();
    ++calibration_version_;
    if (int(calibration_->points().size()) >= calibration_->points_needed()) {
      try {
        calibration_->solve();
      } catch (const InputError& e) {
        message_ = e.what();  // e.g. all points in one plane so far: click on another surface
      }
    }
  }

  void calibration_tab() {
    CalibrationSession& c = *calibration_;
    if (ImGui::Checkbox("Calibrating (the projector shows the cross-hair)", &calibrating_))
      shown_calibration_ = projected_ = ~std::uint64_t{0};  // show the one chosen again
    ImGui::Checkbox("Snap to corners within", &snap_);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(80);
    ImGui::SliderFloat("cm", &snap_cm_, 0.5f, 20.0f, "%.1f");
    if (c.picked())
      ImGui::TextWrapped("Picked: (%.3f, %.3f, %.3f): move the cross-hair onto it in the room",
                         c.picked()->x, c.picked()->y, c.picked()->z);
    else
      ImGui::TextWrapped("Click a model point in the view (a corner you can find in the room)");
    float aim[2] = {float(c.cross_hair().x), float(c.cross_hair().y)};
    if (ImGui::DragFloat2("cross-hair px", aim, 0.25f, 0.0f, float(std::max(c.width(), c.height())),
                          "%.0f")) {
      c.set_cross_hair({std::round(aim[0]), std::round(aim[1])});
      ++calibration_version_;
    }
    ImGui::TextDisabled("arrows: 1 px, shift: 10 px; Enter: confirm; Backspace: remove last");
    if (ImGui::Button("Confirm point") && c.picked()) confirm_point();
    ImGui::SameLine();
    if (ImGui::Button("Remove last") && c.remove_last()) ++calibration_version_;
    ImGui::SameLine();
    if (ImGui::Button("Solve")) {
      c.solve();
      ++calibration_version_;
    }
    for (const std::string& line : c.summary()) ImGui::TextWrapped("%s", line.c_str());
    if (c.solution() && ImGui::Button("Save calibration")) {
      c.save(options_.calibrate_out, options_.calibrate_points_out);
      message_ =
          "wrote " + options_.calibrate_out +
          (options_.calibrate_points_out.empty() ? "" : " and " + options_.calibrate_points_out);
      log_ << "ca-view: " << message_ << "\n";
      saved_calibration_ = true;
    }
    if (saved_calibration_ && ImGui::Button("Project the design with it")) {
      options_.projector_calibration = options_.calibrate_out;
      calibrating_ = false;
      projected_ = ~std::uint64_t{0};
    }
    for (const Correspondence& p : c.points())
      ImGui::TextDisabled("%d: (%.3f, %.3f, %.3f) at (%.0f, %.0f)", p.index, p.world.x, p.world.y,
                          p.world.z, p.pixel.x, p.pixel.y);
  }

  // ---- The panel ----
  void panel() {
    int fb_w = 0, fb_h = 0;
    glfwGetFramebufferSize(window_.handle, &fb_w, &fb_h);
    ImGui::SetNextWindowPos(ImVec2(0, 0));
    ImGui::SetNextWindowSize(ImVec2(kPanelWidth, static_cast<float>(fb_h)));
    ImGui::Begin("Colored Architecture", nullptr,
                 ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
    if (!session_->loaded()) {
      ImGui::Text("Loading %s", session_->stream_stage().c_str());
      ImGui::ProgressBar(static_cast<float>(session_->stream_fraction()));
    }
    if (ImGui::Button("Undo") && session_->can_undo()) session_->undo();
    ImGui::SameLine();
    if (ImGui::Button("Redo") && session_->can_redo()) session_->redo();
    ImGui::SameLine();
    ImGui::TextDisabled("update %.1f ms", session_->last_update_ms());
    if (!session_->converged()) {
      ImGui::SameLine();
      ImGui::Text("±%.2f ΔE00", session_->error_bound_de00());
    }
    readout();
    if (!message_.empty()) ImGui::TextColored(ImVec4(1, 0.5f, 0.4f, 1), "%s", message_.c_str());
    if (ImGui::BeginTabBar("tabs")) {
      if (ImGui::BeginTabItem("Materials")) {
        materials_tab();
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Daylight")) {
        daylight_tab();
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("View")) {
        view_tab();
        ImGui::EndTabItem();
      }
      if (ImGui::BeginTabItem("Variants")) {
        variants_tab();
        ImGui::EndTabItem();
      }
      if (calibration_ && ImGui::BeginTabItem("Calibrate")) {
        calibration_tab();
        ImGui::EndTabItem();
      }
      if (session_->has_grids() && ImGui::BeginTabItem("Grids")) {
        grids_tab();
        ImGui::EndTabItem();
      }
      ImGui::EndTabBar();
    }
    ImGui::End();
  }

  void readout() {
    if (hover_ && hover_->patch != RenderInfo::kNoPatch)
      ImGui::Text("%s: %.1f cd/m², %.0f lx",
                  session_->tables().materials[hover_->material].name.c_str(),
                  hover_->luminance_cdm2, hover_->illuminance_lx);
    else
      ImGui::TextDisabled("(point at a surface)");
  }

  // Whether an edit made now continues the one of the widget just used (one undo step per drag).
  static bool continuing() { return !ImGui::IsItemActivated(); }

  void materials_tab() {
    const Model& t = session_->tables();
    const DesignState& d = session_->design();
    ImGui::BeginChild("list", ImVec2(0, 180), true);
    for (std::uint32_t m = 0; m < t.materials.size(); ++m) {
      const ModelMaterial& mat = t.materials[m];
      const Rgb shown = mat.kind == MaterialKind::Glazing
                            ? Rgb(d.materials.transmittance[m], d.materials.transmittance[m],
                                  d.materials.transmittance[m])
                            : d.materials.reflectance[m];
      const Rgb e = srgb_encode(clamp_unit(shown));
      ImGui::ColorButton(("##swatch" + mat.name).c_str(),
                         ImVec4(float(e.r), float(e.g), float(e.b), 1),
                         ImGuiColorEditFlags_NoTooltip, ImVec2(14, 14));
      ImGui::SameLine();
      if (ImGui::Selectable(mat.name.c_str(), session_->selected == m)) session_->selected = m;
    }
    ImGui::EndChild();
    if (!session_->selected) {
      ImGui::TextWrapped("Click a surface in the view or a material above.");
      return;
    }
    const std::uint32_t m = *session_->selected;
    const ModelMaterial& mat = t.materials[m];
    ImGui::Text("%s (%s, %.1f m²)", mat.name.c_str(),
                mat.kind == MaterialKind::Glazing   ? "glazing"
                : mat.kind == MaterialKind::Emitter ? "emitter"
                                                    : "diffuse",
                mat.area_m2);
    if (mat.kind == MaterialKind::Glazing) {
      float tau = static_cast<float>(d.materials.transmittance[m]);
      ImGui::BeginDisabled(mat.transmittance_variable < 0);
      if (ImGui::SliderFloat("transmittance", &tau, 0, 1, "%.3f"))
        session_->set_transmittance(m, tau, continuing());
      ImGui::EndDisabled();
      if (mat.transmittance_variable < 0) ImGui::TextDisabled("fixed in the precompute");
      return;
    }
    if (mat.kind == MaterialKind::Emitter) {
      float scale = static_cast<float>(d.materials.emitter_scale[m]);
      if (ImGui::SliderFloat("dimming", &scale, 0, 2, "%.2f"))
        session_->set_emitter_scale(m, scale, continuing());
    }
    ImGui::BeginDisabled(mat.reflectance_variable < 0);
    const Rgb rho = d.materials.reflectance[m];
    const Rgb enc = srgb_encode(rho);
    float srgb[3] = {float(enc.r), float(enc.g), float(enc.b)};
    if (ImGui::ColorPicker3("sRGB", srgb,
                            ImGuiColorEditFlags_PickerHueWheel | ImGuiColorEditFlags_NoSidePreview))
      session_->set_reflectance(m, clamp_unit(srgb_decode(Rgb(srgb[0], srgb[1], srgb[2]))),
                                continuing());
    std::string hex = format_hex_colour(rho);
    if (ImGui::InputText("hex", &hex, ImGuiInputTextFlags_EnterReturnsTrue))
      session_->set_reflectance(m, parse_hex_colour(hex));
    const Lab lab = linear_to_lab(rho);
    float lab_f[3] = {float(lab.l), float(lab.a), float(lab.b)};
    if (ImGui::InputFloat3("CIELab", lab_f, "%.1f", ImGuiInputTextFlags_EnterReturnsTrue)) {
      const auto r = lab_to_reflectance(Lab{lab_f[0], lab_f[1], lab_f[2]});
      if (!r) throw InputError("CIELab: outside the sRGB gamut");
      session_->set_reflectance(m, *r);
    }
    float v = static_cast<float>(lrv(rho));
    if (ImGui::SliderFloat("LRV", &v, 0, 100, "%.1f")) {
      const Rgb scaled = with_lrv(rho, v);
      if (in_unit_cube(scaled)) session_->set_reflectance(m, scaled, continuing());
    }
    ImGui::Text("palette");
    int k = 0;
    for (const PaletteColour& p : kPalette) {
      const Rgb c = parse_hex_colour(p.hex);
      const Rgb e = srgb_encode(c);
      if (k++ % 8) ImGui::SameLine();
      if (ImGui::ColorButton(p.name, ImVec4(float(e.r), float(e.g), float(e.b), 1), 0,
                             ImVec2(32, 22)))
        session_->set_reflectance(m, c);
    }
    ImGui::EndDisabled();
    if (mat.reflectance_variable < 0)
      ImGui::TextDisabled("fixed in the precompute (\"editable\": false)");
  }

  void daylight_tab() {
    LightChoice l = session_->design().light;
    bool changed = false, merge = false;
    auto edited = [&](bool c) {
      if (c) {
        changed = true;
        merge = continuing();
      }
    };
    const auto types = cie_sky_types();
    const std::string current = format("%d: %s", l.sky_type, types[l.sky_type - 1].name);
    if (ImGui::BeginCombo("CIE sky", current.c_str())) {
      for (const CieSkyType& s : types)
        if (ImGui::Selectable(format("%d: %s", s.number, s.name).c_str(), s.number == l.sky_type)) {
          l.sky_type = s.number;
          changed = true;
        }
      ImGui::EndCombo();
    }
    double lat = l.site.latitude, lon = l.site.longitude, tz = l.site.timezone;
    edited(ImGui::InputDouble("latitude", &lat, 0, 0, "%.4f"));
    edited(ImGui::InputDouble("longitude", &lon, 0, 0, "%.4f"));
    edited(ImGui::InputDouble("time zone (h)", &tz, 0, 0, "%.2f"));
    l.site.latitude = std::clamp(lat, -90.0, 90.0);
    l.site.longitude = std::clamp(lon, -180.0, 180.0);
    l.site.timezone = std::clamp(tz, -12.0, 14.0);
    bool fixed = l.sun_position.has_value();
    if (ImGui::Checkbox("fixed sun position", &fixed)) {
      if (fixed)
        l.sun_position = l.sun_altitude_azimuth();
      else
        l.sun_position.reset();
      changed = true;
    }
    if (l.sun_position) {
      float alt = float(l.sun_position->altitude_deg), az = float(l.sun_position->azimuth_deg);
      edited(ImGui::SliderFloat("sun altitude", &alt, -10, 90, "%.1f°"));
      edited(ImGui::SliderFloat("sun azimuth", &az, 0, 360, "%.1f°"));
      l.sun_position = AltitudeAzimuth{alt, az};
    } else {
      int date[3] = {l.date.year, l.date.month, l.date.day};
      if (ImGui::InputInt3("date (y m d)", date)) {
        LocalDate next{date[0], std::clamp(date[1], 1, 12), 1};
        next.day = std::clamp(date[2], 1, days_in_month(next.year, next.month));
        l.date = next;
        changed = true;
      }
      float hours = static_cast<float>(l.time.hours());
      if (ImGui::SliderFloat("time", &hours, 0, 23.99f,
                             format_time_of_day(hours).substr(0, 5).c_str())) {
        const int minutes = static_cast<int>(std::lround(hours * 60));
        l.time = LocalTime{minutes / 60 % 24, minutes % 60, 0};
        changed = true;
        merge = continuing();
      }
    }
    sun_path(l);
    edited(ImGui::Checkbox("sun", &l.sun));
    float diffuse = static_cast<float>(l.diffuse_lx);
    edited(ImGui::SliderFloat("diffuse (lx)", &diffuse, 100, 60000, "%.0f",
                              ImGuiSliderFlags_Logarithmic));
    l.diffuse_lx = diffuse;
    bool auto_sun = !l.sun_normal_lx;
    if (ImGui::Checkbox("sun illuminance from the clear-sky model", &auto_sun)) {
      if (auto_sun)
        l.sun_normal_lx.reset();
      else
        l.sun_normal_lx = 70000;
      changed = true;
    }
    if (l.sun_normal_lx) {
      float sun = static_cast<float>(*l.sun_normal_lx);
      edited(ImGui::SliderFloat("sun normal (lx)", &sun, 0, 120000, "%.0f"));
      l.sun_normal_lx = sun;
    }
    if (changed) session_->set_light(l, merge);
    const Model& t = session_->tables();
    float ground = static_cast<float>(session_->design().materials.ground_reflectance);
    ImGui::BeginDisabled(!t.ground_editable);
    if (ImGui::SliderFloat("ground reflectance", &ground, 0, 1, "%.2f"))
      session_->set_ground_reflectance(ground, continuing());
    ImGui::EndDisabled();
    for (std::uint32_t m = 0; m < t.materials.size(); ++m)
      if (t.materials[m].kind == MaterialKind::Emitter) {
        float scale = static_cast<float>(session_->design().materials.emitter_scale[m]);
        if (ImGui::SliderFloat(("dim " + t.materials[m].name).c_str(), &scale, 0, 2, "%.2f"))
          session_->set_emitter_scale(m, scale, continuing());
      }
  }

  // The day's sun path in azimuth (x) and altitude (y), the current sun as a dot.
  void sun_path(const LightChoice& l) {
    const ImVec2 size(kPanelWidth - 30, 90), at = ImGui::GetCursorScreenPos();
    ImDrawList* draw = ImGui::GetWindowDrawList();
    draw->AddRectFilled(at, ImVec2(at.x + size.x, at.y + size.y), IM_COL32(30, 40, 60, 255));
    auto to_screen = [&](double alt, double az) {
      return ImVec2(at.x + float(az / 360.0) * size.x,
                    at.y + size.y * (1 - float((alt + 10) / 100.0)));
    };
    const ImVec2 h0 = to_screen(0, 0), h1 = to_screen(0, 360);
    draw->AddLine(h0, h1, IM_COL32(120, 120, 120, 255));
    LightChoice day = l;
    day.sun_position.reset();
    std::optional<ImVec2> last;
    for (int q = 0; q <= 96; ++q) {
      day.time = LocalTime{q / 4 % 24, 15 * (q % 4), q == 96 ? 59.0 : 0.0};
      if (q == 96) day.time = LocalTime{23, 59, 59};
      const AltitudeAzimuth aa = day.sun_altitude_azimuth();
      const ImVec2 p = to_screen(std::max(aa.altitude_deg, -10.0), aa.azimuth_deg);
      if (last && std::abs(p.x - last->x) < size.x / 2)
        draw->AddLine(*last, p, IM_COL32(240, 200, 80, 255), 1.5f);
      last = p;
    }
    const AltitudeAzimuth now = l.sun_altitude_azimuth();
    draw->AddCircleFilled(to_screen(std::max(now.altitude_deg, -10.0), now.azimuth_deg), 5,
                          IM_COL32(255, 240, 120, 255));
    ImGui::Dummy(size);
    ImGui::TextDisabled("sun: altitude %.1f°, azimuth %.1f°", now.altitude_deg, now.azimuth_deg);
  }

  void view_tab() {
    ViewState& v = session_->view();
    const char* names[] = {"perspective",     "elevation-north", "elevation-east",
                           "elevation-south", "elevation-west",  "plan"};
    for (int k = 0; k < 6; ++k) {
      if (ImGui::RadioButton(names[k], !v.unfolded && static_cast<int>(v.kind) == k))
        session_->set_view(static_cast<ViewKind>(k));
      if (k % 2 == 0) ImGui::SameLine();
    }
    const std::vector<Room>& rooms = session_->rooms();
    if (rooms.empty()) {
      ImGui::TextDisabled("no rooms found for the unfolded view");
    } else {
      const std::string label = v.unfolded ? rooms[v.room].name : "unfolded room...";
      if (ImGui::BeginCombo("unfolded", label.c_str())) {
        for (std::size_t r = 0; r < rooms.size(); ++r)
          if (ImGui::Selectable(rooms[r].name.c_str(), v.unfolded && v.room == r))
            session_->set_unfolded(r);
        ImGui::EndCombo();
      }
    }
    int mode = v.mode == CameraMode::Orbit ? 0 : 1;
    ImGui::RadioButton("orbit", &mode, 0);
    ImGui::SameLine();
    ImGui::RadioButton("walk (W A S D, drag to look)", &mode, 1);
    v.mode = mode == 0 ? CameraMode::Orbit : CameraMode::Walk;
    if (ImGui::Button("frame all (F)")) session_->frame_all();
    ImGui::InputText("viewpoint", &viewpoint_name_);
    ImGui::SameLine();
    if (ImGui::Button("save") && !viewpoint_name_.empty())
      session_->save_viewpoint(viewpoint_name_);
    for (const auto& [name, state] : session_->viewpoints())
      if (ImGui::Button(name.c_str())) session_->go_to_viewpoint(name);
    ImGui::Separator();
    RenderSettings& r = v.render;
    int quantity = static_cast<int>(r.quantity);
    ImGui::RadioButton("colour", &quantity, 0);
    ImGui::SameLine();
    ImGui::RadioButton("luminance", &quantity, 1);
    ImGui::SameLine();
    ImGui::RadioButton("illuminance", &quantity, 2);
    r.quantity = static_cast<DisplayQuantity>(quantity);
    ImGui::Checkbox("legend", &r.legend);
    bool smooth = r.shading == Shading::Smooth;
    ImGui::Checkbox("smooth shading", &smooth);
    r.shading = smooth ? Shading::Smooth : Shading::Flat;
    int display = r.display == DisplayMode::Perceived ? 0 : 1;
    ImGui::RadioButton("perceived", &display, 0);
    ImGui::SameLine();
    ImGui::RadioButton("photographic", &display, 1);
    r.display = display == 0 ? DisplayMode::Perceived : DisplayMode::Photographic;
    int exposure = static_cast<int>(r.exposure.mode);
    ImGui::RadioButton("EV", &exposure, 0);
    ImGui::SameLine();
    ImGui::RadioButton("auto", &exposure, 1);
    ImGui::SameLine();
    ImGui::RadioButton("p95", &exposure, 2);
    if (exposure == 0 && r.exposure.mode != ExposureMode::Manual)
      r.exposure.ev = session_->render_info().ev;
    r.exposure.mode = static_cast<ExposureMode>(exposure);
    if (r.exposure.mode == ExposureMode::Manual) {
      float ev = static_cast<float>(r.exposure.ev);
      if (ImGui::SliderFloat("EV (ISO 100)", &ev, -4, 18, "%.1f")) r.exposure.ev = ev;
    } else {
      ImGui::TextDisabled("EV %.2f", session_->render_info().ev);
    }
  }

  // The calculation grids: their false-colour planes in the view and their numbers
  // (common/evaluation/grid_stats.h, as ca-eval --grids writes them).
  void grids_tab() {
    bool planes = session_->grid_planes();
    if (ImGui::Checkbox("false-colour planes in the view (lx)", &planes))
      session_->set_grid_planes(planes);
    double target = session_->grid_target();
    if (ImGui::InputDouble("target lx", &target, 50, 100, "%.0f") && target > 0)
      session_->set_grid_target(target);
    if (planes)
      ImGui::TextDisabled("scale %.3g .. %.3g lx (legend)", session_->render_info().grid_lo,
                          session_->render_info().grid_hi);
    for (const GridStats& g : session_->grid_stats()) {
      ImGui::Separator();
      ImGui::Text("%s (%d x %d points)", g.name.c_str(), g.columns, g.rows);
      ImGui::Text("E mean %.0f lx, min %.0f, max %.0f", g.mean_lx, g.min_lx, g.max_lx);
      ImGui::Text("U0 %.3f; %.1f %% of the plane at >= %.0f lx", g.uniformity,
                  100 * g.area_at_target, g.target_lx);
      if (g.df_mean_pct)
        ImGui::Text("DF mean %.2f %%, median %.2f %%", *g.df_mean_pct, *g.df_median_pct);
      else
        ImGui::TextDisabled("DF: under the CIE overcast sky without the sun only");
    }
  }

  void variants_tab() {
    DesignState d = session_->design();
    std::string name = d.name;
    if (ImGui::InputText("name", &name, ImGuiInputTextFlags_EnterReturnsTrue)) {
      d.name = name;
      session_->apply(d);
    }
    if (ImGui::Button("keep this variant")) kept_.push_back(session_->design());
    for (std::size_t k = 0; k < kept_.size(); ++k) {
      ImGui::PushID(static_cast<int>(k));
      if (ImGui::Button(kept_[k].name.empty() ? "(unnamed)" : kept_[k].name.c_str()))
        session_->apply(kept_[k]);
      ImGui::PopID();
    }
    ImGui::Separator();
    ImGui::InputText("file", &variant_path_);
    if (ImGui::Button("save")) {
      session_->save_variant(variant_path_);
      message_ = "saved " + variant_path_;
    }
    ImGui::SameLine();
    if (ImGui::Button("load")) session_->load_variant(variant_path_);
    ImGui::SameLine();
    if (ImGui::Button("compare side by side")) session_->compare_with(variant_path_);
    ImGui::SameLine();
    if (ImGui::Button("single")) session_->compare_with("");
    if (session_->comparison())
      ImGui::TextDisabled("right half: %s", session_->comparison()->name.c_str());
  }

  WindowOptions options_;
  std::ostream& log_;
  GlfwLibrary glfw_;
  Window window_;
  ImGuiRuntime imgui_;
  std::unique_ptr<ViewerSession> session_;
  std::unique_ptr<ProjectorWindow> projector_;
  std::uint64_t projected_ = ~std::uint64_t{0};
  std::unique_ptr<CalibrationSession> calibration_;
  bool calibrating_ = false, snap_ = true, saved_calibration_ = false;
  float snap_cm_ = 5;
  std::unique_ptr<gl::Texture2D> cross_hair_texture_;
  std::uint64_t calibration_version_ = 0, shown_calibration_ = ~std::uint64_t{0};
  std::unique_ptr<ScriptRunner> script_;
  bool script_finished_ = false, quit_ = false;
  int exit_code_ = 0;
  std::optional<std::string> pending_window_png_;
  std::optional<Readout> hover_;
  float drag_distance_ = 0;
  bool f_was_down_ = false;
  std::string message_, viewpoint_name_ = "view 1", variant_path_ = "variant.json";
  std::vector<DesignState> kept_;
};

}  // namespace

int run_window_app(const WindowOptions& options, std::ostream& log) {
  App app(options, log);
  return app.run();
}

}  // namespace ca
