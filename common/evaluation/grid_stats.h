// The numbers of a calculation grid (docs/scene-format.md, "grids"): mean, minimum and maximum
// illuminance, the uniformity U0 = Emin / Emean (EN 12464-1), the share of the plane at or
// above a target illuminance (EN 17037 style: "300 lx over 50 % of the plane") and, under
// the CIE overcast sky, the daylight factor's mean and median.
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"

namespace ca {

// A grid found again in a model's sensors from their names ("desk[i,j]", common/scene/grids.h).
struct ModelGrid {
  std::string name;
  int columns = 0, rows = 0;
  std::vector<std::size_t> sensors;  // Model::sensors index of cell (i, j) at [j * columns + i]
};

// Every grid of the model, in the order of their first point. Throws InputError when sensors
// named NAME[i,j] do not make up a complete grid (a point missing or named twice).
std::vector<ModelGrid> model_grids(const Model& model);

// The share (0..1) of the grid's plane where the illuminance is at or above `target`: the
// cell-centre values (at [j * columns + i]) interpolated bilinearly, and linearly extended
// over the half cells at the edges, sampled 16 x 16 times per cell (all cells are the same
// size, so each sample stands for the same area).
double area_share_at_or_above(const std::vector<double>& values, int columns, int rows,
                              double target);

struct GridStats {
  std::string name;
  int columns = 0, rows = 0;
  double mean_lx = 0, min_lx = 0, max_lx = 0;
  double uniformity = 0;  // U0 = Emin / Emean (0 when the mean is 0)
  double target_lx = 0;
  double points_at_target = 0;  // share (0..1) of the points with E >= target
  double area_at_target = 0;    // share (0..1) of the plane, area_share_at_or_above
  std::optional<double> df_mean_pct, df_median_pct;  // only under the CIE overcast sky
};

// `illuminance_lx` and `daylight_factor_pct` are per model sensor (the latter may be empty).
GridStats grid_stats(const ModelGrid& grid, const std::vector<double>& illuminance_lx,
                     double target_lx, const std::vector<double>& daylight_factor_pct);

// The daylight factor (%) of every sensor, 100 E / E_h with E the illuminance from the sky and
// the ground alone (emitters and point lights left out) and E_h the sky's diffuse horizontal
// illuminance. Only for the CIE overcast sky (general sky 1, docs/validation.md) without the
// sun: empty for any other light.
std::vector<double> sensor_daylight_factors(const Model& model, const MaterialState& materials,
                                            const Daylight& daylight, const LightState& light,
                                            const Evaluation& evaluation,
                                            const EvaluationOptions& options);

// The sensors' irradiance under a light, from whichever evaluator holds the model (the CPU's
// evaluate(), or the viewer's GPU evaluator whose model has no equations on the CPU).
using SensorEvaluator = std::function<std::vector<Rgb>(const LightState& light)>;

// The same, with the sky-only light evaluated by `evaluate_sensors` when emitters or point
// lights shine (`model` then needs only its tables: the lights' kinds).
std::vector<double> sensor_daylight_factors(const Model& model, const Daylight& daylight,
                                            const LightState& light, const Evaluation& evaluation,
                                            const SensorEvaluator& evaluate_sensors);

// The numbers of every grid of the model for one evaluation (what ca-eval --grids writes).
// Throws InputError when the model has no grids.
std::vector<GridStats> evaluate_grids(const Model& model, const MaterialState& materials,
                                      const Daylight& daylight, const LightState& light,
                                      const Evaluation& evaluation,
                                      const EvaluationOptions& options, double target_lx);
// The same with the daylight factor's sky-only evaluation by `evaluate_sensors`.
std::vector<GridStats> evaluate_grids(const Model& model, const Daylight& daylight,
                                      const LightState& light, const Evaluation& evaluation,
                                      const SensorEvaluator& evaluate_sensors, double target_lx);

// "grid desk: E mean 412 lx (min 120, max 2210), U0 0.29, 61 % of the plane at >= 300 lx,
// DF mean 4.1 % median 2.9 %"
std::string describe(const GridStats& grid);

}  // namespace ca
