// The calculation grids in the view (docs/viewer.md "Grid planes"): each grid of the model
// (docs/scene-format.md "grids": its points are the sensors named GRID[i,j]) as a false-colour
// work plane, one flat cell per point in the colour of that point's illuminance on a log scale
// in lx (the false-colour ramp of viewer/renderer.h, with its legend), and the grid's numbers
// from common/evaluation/grid_stats.h (the ones ca-eval --grids writes; no second computation).
#pragma once

#include <array>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/evaluator.h"
#include "common/evaluation/grid_stats.h"
#include "common/evaluation/model.h"
#include "viewer/gl.h"
#include "viewer/gpu_evaluator.h"

namespace ca {

// One cell of a grid: the rectangle around its point (world frame, in order around it) and
// the point's illuminance.
struct GridCell {
  std::array<Vec3, 4> corners;
  double lx = 0;
};

struct GridOverlay {
  std::vector<GridCell> cells;   // of every grid
  std::vector<GridStats> stats;  // per grid, in the model's order
  double lo = 1, hi = 10;        // the colour scale, lx (log10 between them)
};

// The cells of `grid`: a cell of the grid's spacing (the distance between neighbouring points)
// around each point, in the plane of its points (a grid of one row or column takes square
// cells; a single point a 0.5 m square facing its normal). `lx` is per model sensor.
std::vector<GridCell> grid_cells(const Model& model, const ModelGrid& grid,
                                 const std::vector<double>& lx);

// The cells and numbers of every grid of the model for one evaluation; the scale spans the
// decades around the points' smallest and largest illuminance (at most 4 decades below the
// largest). InputError when the model has no grids.
// `evaluate_sensors` evaluates the daylight factor's sky-only light (grid_stats.h).
GridOverlay make_grid_overlay(const Model& model, const Daylight& daylight, const LightState& light,
                              const Evaluation& evaluation, const SensorEvaluator& evaluate_sensors,
                              double target_lx);

// The sensors' irradiance under a light from the GPU evaluator: evaluated there, then the
// evaluator is set back to `current` (its light before) and updated again.
SensorEvaluator gpu_sensor_evaluator(GpuEvaluator& evaluator, const LightState& current);

// Position 0..1 of `value` on the log scale lo..hi (clamped), and the ramp's encoded sRGB
// there: blue, cyan, green, yellow, red, as the renderer's false colour and legend.
double false_colour_position(double value, double lo, double hi);
Rgb false_colour_ramp(double t);

// Draws the cells into the bound framebuffer (its depth test against the scene's depth, no
// depth writes, pulled slightly towards the eye so that a plane on a floor stays visible).
// `view_projection` is the camera's, on positions relative to `origin`.
class GridOverlayPass {
 public:
  GridOverlayPass();
  // The colours on the scale lo..hi (lx).
  void draw(const GridOverlay& overlay, const glm::mat4& view_projection, const Vec3& origin,
            double lo, double hi);

 private:
  gl::Program program_;
  gl::VertexArray vao_;
};

}  // namespace ca
