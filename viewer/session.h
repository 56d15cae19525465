// One viewing session (docs/viewer.md): the file streaming into the GPU, its evaluation, the
// design being edited (materials and light, with undo and redo), the view, the selection and
// the variant shown beside it for comparison. The window (viewer/window_app.h) and the
// scripts (viewer/script.h) drive the same session, so whatever the UI does can be run and
// checked without a person. Needs a current OpenGL 4.5 context for its whole life.
#pragma once

#include <chrono>
#include <iosfwd>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/evaluation/eval_request.h"
#include "common/evaluation/variant.h"
#include "common/file/model_file.h"
#include "viewer/camera.h"
#include "viewer/colour_card.h"
#include "viewer/gpu_evaluator.h"
#include "viewer/gpu_model.h"
#include "viewer/projector.h"
#include "viewer/projector_gpu.h"
#include "viewer/renderer.h"
#include "viewer/rooms.h"

namespace ca {

enum class CameraMode { Orbit, Walk };

struct ViewState {
  ViewKind kind = ViewKind::Perspective;
  bool unfolded = false;  // the unfolded interior elevation of `room`
  std::size_t room = 0;
  Camera camera;  // perspective (orbit/walk); the others follow from the model
  CameraMode mode = CameraMode::Orbit;
  RenderSettings render;
};

// What lies under a pixel.
struct Readout {
  std::uint32_t patch = RenderInfo::kNoPatch;
  std::uint32_t material = 0;
  double luminance_cdm2 = 0;  // of the patch's radiosity
  double illuminance_lx = 0;  // on the patch
  Rgb radiosity;              // lm/m² per channel (glazing: the light it lets through)
};

class ViewerSession {
 public:
  // Opens the file and starts streaming; `initial` gives the starting materials and light.
  // InputError for a missing or bad file or bad flags.
  ViewerSession(const std::string& file, const EvalRequest& initial, std::ostream* log,
                EvaluatorChoice evaluator = EvaluatorChoice::Auto);
  ~ViewerSession();
  ViewerSession(const ViewerSession&) = delete;
  ViewerSession& operator=(const ViewerSession&) = delete;

  // ---- Streaming ----
  bool stream_step();  // one chunk; false once everything is in
  void stream_all();
  bool loaded() const;
  double stream_fraction() const;
  const std::string& stream_stage() const { return stage_; }
  const Model& tables() const { return file_->tables(); }
  const std::string& file_name() const { return file_name_; }

  // ---- The design, with undo/redo ----
  const DesignState& design() const { return design_; }
  // Replaces the design; `merge` folds it into the last undo step (a slider being dragged).
  void apply(const DesignState& next, bool merge = false);
  void set_reflectance(std::uint32_t material, const Rgb& linear, bool merge = false);
  void set_transmittance(std::uint32_t material, double t, bool merge = false);
  void set_emitter_scale(std::uint32_t material, double scale, bool merge = false);
  void set_ground_reflectance(double r, bool merge = false);
  void set_light(const LightChoice& light, bool merge = false);
  bool undo();
  bool redo();
  bool can_undo() const { return !undo_.empty(); }
  std::uint64_t design_version() const { return version_; }  // changes with every edit, undo, redo
  bool can_redo() const { return !redo_.empty(); }

  void save_variant(const std::string& path) const;
  void load_variant(const std::string& path);  // applied as one undoable edit
  // Shows `path`'s variant beside the current design (right half); empty path: no comparison.
  void compare_with(const std::string& path);
  const std::optional<DesignState>& comparison() const { return comparison_; }

  // ---- Evaluation ----
  // Brings the GPU results up to date (separable: only what changed since the last call).
  void update();
  bool cpu_evaluation() const { return cpu_model_ != nullptr; }
  double last_update_ms() const { return last_update_ms_; }  // of the last update that evaluated
  // Progressive (the window): each update() propagates an edit by one frame's share and the
  // next ones refine it, with error_bound_de00() shown meanwhile. Otherwise (scripts, headless)
  // every update converges, so that screenshots do not depend on timing.
  void set_progressive(bool on) { progressive_ = on; }
  bool converged() const;
  double error_bound_de00() const;  // of the main design; 0 when converged or without a bound

  // ---- The view ----
  ViewState& view() { return view_; }
  const ViewState& view() const { return view_; }
  void set_view(ViewKind kind);         // the model's camera for that view
  void set_unfolded(std::size_t room);  // InputError if no such room
  const std::vector<Room>& rooms();     // found on first use
  void frame_all();
  void orbit(double yaw_deg, double pitch_deg);  // about the target
  void look(double yaw_deg, double pitch_deg);   // about the eye (walk)
  void dolly(double factor);                     // towards the target (< 1) or away
  void walk(double forward_m, double right_m, double up_m);
  void save_viewpoint(const std::string& name);
  void go_to_viewpoint(const std::string& name);  // InputError if unknown
  const std::map<std::string, ViewState>& viewpoints() const { return viewpoints_; }
  // The camera that draws the current view into an image of this aspect.
  Camera camera(double aspect) const;

  // ---- Drawing and picking ----
  // Draws the view (and the comparison beside it) at width × height; the result stays in
  // the renderers for blit(), image() and pick().
  void draw(int width, int height);
  Image image() const;
  void blit(int x, int y) const;  // into the bound window framebuffer, bottom left at (x, y)
  Readout pick(int x, int y);     // pixel from the top left of the last draw
  // The model point under a pixel of the last draw (the main side, not the unfolded room): the
  // patch and where the pixel's ray meets its plane; empty where no patch is.
  std::optional<std::pair<std::uint32_t, Vec3>> pick_point(int x, int y);
  std::optional<std::uint32_t> selected;  // material
  const RenderInfo& render_info() const { return info_; }

  // ---- Calculation grids (viewer/grid_overlay.h) ----
  bool has_grids() const { return has_grids_; }
  // Draws the grids' false-colour planes in the view (and on the colour card's view).
  void set_grid_planes(bool on) { grid_planes_ = on; }
  bool grid_planes() const { return grid_planes_; }
  void set_grid_target(double lx);  // InputError unless > 0
  double grid_target() const { return grid_target_lx_; }
  // The grids' numbers (common/evaluation/grid_stats.h) of the design as drawn last; empty
  // without grids.
  const std::vector<GridStats>& grid_stats();

  // ---- Outputs ----
  // The current design's results (GPU, read back).
  Evaluation evaluation();
  // A colour card of room `room` (0-based; empty: the whole model) with the view drawn last
  // (width × height) as its picture and its exposure for the lit swatches.
  CardOutput colour_card(const std::string& pdf, const std::string& png,
                         std::optional<std::size_t> room, int width, int height,
                         const CardOutputOptions& options = {});
  // The projector image of the current display values (progressive: as far as the last
  // update() got) from `calibration`'s pose, on the GPU (viewer/projector_gpu.h); the view
  // of a calibration and the surface are kept for the next call. Then projector_texture()
  // holds the image to project.
  const ProjectorStats& update_projector(const std::string& calibration, const std::string& surface,
                                         const ProjectorSettings& settings);
  const gl::Texture2D& projector_texture() const;  // after update_projector()
  // The compensated projector image of the current design, converged, read back.
  ProjectorFrame projector_frame(const std::string& calibration, const std::string& surface,
                                 const ProjectorSettings& settings);
  // Counts the update() calls that changed the display values (edits and progressive steps).
  std::uint64_t evaluations() const { return evaluations_; }

 private:
  struct Side;  // an evaluator and a renderer for one design
  bool evaluate(Side& side, const DesignState& state);  // false: already up to date
  void change(DesignState next, bool merge);
  void draw_side(Side& side, int width, int height);

  std::string file_name_;
  std::ostream* log_;
  std::unique_ptr<ModelFile> file_;
  std::unique_ptr<GpuModel> gpu_model_;  // GPU evaluation
  std::unique_ptr<Model> cpu_model_;     // CPU evaluation
  std::unique_ptr<SkyDome> dome_;
  std::unique_ptr<Side> main_, compare_;
  DesignState design_;
  std::optional<DesignState> comparison_;
  EvaluationOptions options_;
  std::vector<DesignState> undo_, redo_;
  bool step_open_ = false;  // the last change was an edit (not undo/redo) that a drag may continue
  std::uint64_t version_ = 0;
  std::string stage_ = "starting";
  std::uint64_t rows_done_ = 0;
  ViewState view_;
  std::map<std::string, ViewState> viewpoints_;
  std::optional<std::vector<Room>> rooms_;
  std::string projector_calibration_;
  std::unique_ptr<ProjectorView> projector_view_;
  std::string projector_surface_;
  std::unique_ptr<GpuProjector> projector_gpu_;
  std::uint64_t evaluations_ = 0;
  std::optional<UnfoldedRoom> unfolded_;
  std::size_t unfolded_room_ = ~std::size_t{0};
  int width_ = 0, height_ = 0, left_width_ = 0;
  RenderInfo info_;
  bool has_grids_ = false, grid_planes_ = false;
  double grid_target_lx_ = 300;
  std::optional<GridOverlay> grid_overlay_;
  std::optional<std::pair<std::uint64_t, bool>> grid_key_;  // (version, converged) of the overlay
  const GridOverlay& current_grid_overlay();
  double last_update_ms_ = 0;
  bool progressive_ = false;
};

}  // namespace ca
