#include "common/evaluation/grid_stats.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "common/base/error.h"
#include "common/base/messages.h"
#include "common/scene/grids.h"

namespace ca {

std::vector<ModelGrid> model_grids(const Model& model) {
  struct Found {
    std::size_t first = 0;  // for the order of the grids
    std::vector<std::pair<GridPointName, std::size_t>> points;
  };
  std::map<std::string, Found> found;
  for (std::size_t s = 0; s < model.sensors.size(); ++s) {
    std::optional<GridPointName> p = parse_grid_point_name(model.sensors[s].name);
    if (!p) continue;
    auto [it, inserted] = found.try_emplace(p->grid);
    if (inserted) it->second.first = s;
    it->second.points.emplace_back(std::move(*p), s);
  }
  std::vector<ModelGrid> grids;
  for (auto& [name, f] : found) {
    ModelGrid g;
    g.name = name;
    for (const auto& [p, s] : f.points) {
      g.columns = std::max(g.columns, p.i + 1);
      g.rows = std::max(g.rows, p.j + 1);
    }
    constexpr std::size_t kMissing = static_cast<std::size_t>(-1);
    g.sensors.assign(static_cast<std::size_t>(g.columns) * static_cast<std::size_t>(g.rows),
                     kMissing);
    for (const auto& [p, s] : f.points) {
      std::size_t& slot = g.sensors[static_cast<std::size_t>(p.j * g.columns + p.i)];
      if (slot != kMissing) {
        throw InputError(model.scene_file + ": grid " + quote(name) + ": point " +
                         quote(grid_point_name(name, p.i, p.j)) + " is there twice");
      }
      slot = s;
    }
    for (int j = 0; j < g.rows; ++j) {
      for (int i = 0; i < g.columns; ++i) {
        if (g.sensors[static_cast<std::size_t>(j * g.columns + i)] == kMissing) {
          throw InputError(model.scene_file + ": grid " + quote(name) + " of " +
                           std::to_string(g.columns) + " x " + std::to_string(g.rows) +
                           " points lacks " + quote(grid_point_name(name, i, j)));
        }
      }
    }
    grids.push_back(std::move(g));
  }
  std::sort(grids.begin(), grids.end(), [&](const ModelGrid& a, const ModelGrid& b) {
    return found.at(a.name).first < found.at(b.name).first;
  });
  return grids;
}

namespace {

// The interpolation cell and its parameter along one axis: centres at k + 0.5, the outer half
// cells extend the first and last intervals (parameter below 0 or above 1).
struct Axis {
  int k0 = 0, k1 = 0;
  double t = 0;
};
Axis locate(double x, int count) {
  if (count == 1) return {0, 0, 0};
  const double c = x - 0.5;
  const int k0 = std::clamp(static_cast<int>(std::floor(c)), 0, count - 2);
  return {k0, k0 + 1, c - k0};
}

}  // namespace

double area_share_at_or_above(const std::vector<double>& values, int columns, int rows,
                              double target) {
  CA_CHECK_EQ(values.size(), static_cast<std::size_t>(columns) * static_cast<std::size_t>(rows));
  constexpr int kSamples = 16;
  auto at = [&](int i, int j) { return values[static_cast<std::size_t>(j * columns + i)]; };
  std::size_t above = 0, total = 0;
  for (int j = 0; j < rows; ++j) {
    for (int sj = 0; sj < kSamples; ++sj) {
      const Axis b = locate(j + (sj + 0.5) / kSamples, rows);
      for (int i = 0; i < columns; ++i) {
        for (int si = 0; si < kSamples; ++si) {
          const Axis a = locate(i + (si + 0.5) / kSamples, columns);
          const double e = (1 - a.t) * (1 - b.t) * at(a.k0, b.k0) +
                           a.t * (1 - b.t) * at(a.k1, b.k0) + (1 - a.t) * b.t * at(a.k0, b.k1) +
                           a.t * b.t * at(a.k1, b.k1);
          above += e >= target ? 1 : 0;
          ++total;
        }
      }
    }
  }
  return static_cast<double>(above) / static_cast<double>(total);
}

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

GridStats grid_stats(const ModelGrid& grid, const std::vector<double>& illuminance_lx,
                     double target_lx, const std::vector<double>& daylight_factor_pct) {
  CA_CHECK(!grid.sensors.empty());
  GridStats g;
  g.name = grid.name;
  g.columns = grid.columns;
  g.rows = grid.rows;
  g.target_lx = target_lx;
  std::vector<double> e;
  e.reserve(grid.sensors.size());
  for (std::size_t s : grid.sensors) e.push_back(illuminance_lx.at(s));
  double sum = 0;
  std::size_t at_target = 0;
  for (double v : e) {
    sum += v;
    at_target += v >= target_lx ? 1 : 0;
  }
  const double n = static_cast<double>(e.size());
  g.mean_lx = sum / n;
  g.min_lx = *std::min_element(e.begin(), e.end());
  g.max_lx = *std::max_element(e.begin(), e.end());
  g.uniformity = g.mean_lx > 0 ? g.min_lx / g.mean_lx : 0;
  g.points_at_target = static_cast<double>(at_target) / n;
  g.area_at_target = area_share_at_or_above(e, grid.columns, grid.rows, target_lx);
  if (!daylight_factor_pct.empty()) {
    std::vector<double> df;
    df.reserve(grid.sensors.size());
    double df_sum = 0;
    for (std::size_t s : grid.sensors) {
      df.push_back(daylight_factor_pct.at(s));
      df_sum += df.back();
    }
    g.df_mean_pct = df_sum / n;
    g.df_median_pct = median(std::move(df));
  }
  return g;
}

std::vector<double> sensor_daylight_factors(const Model& model, const MaterialState& materials,
                                            const Daylight& daylight, const LightState& light,
                                            const Evaluation& evaluation,
                                            const EvaluationOptions& options) {
  return sensor_daylight_factors(model, daylight, light, evaluation, [&](const LightState& l) {
    return evaluate(model, materials, l, options).sensor_irradiance;
  });
}

std::vector<double> sensor_daylight_factors(const Model& model, const Daylight& daylight,
                                            const LightState& light, const Evaluation& evaluation,
                                            const SensorEvaluator& evaluate_sensors) {
  if (daylight.sky_type != 1 || light.sun_normal_lx > 0 || !(light.diffuse_horizontal_lx > 0))
    return {};
  // The same light with emitters and point lights off; evaluated again only if they shine.
  LightState sky_only = light;
  bool changed = false;
  for (std::size_t k = 0; k < model.equations.lights.size(); ++k) {
    const LightKind kind = model.equations.lights[k].kind;
    if (kind != LightKind::Emitter && kind != LightKind::PointLight) continue;
    if (sky_only.light_values[k].max_component() > 0) changed = true;
    sky_only.light_values[k] = Rgb{};
  }
  const std::vector<Rgb> irradiance =
      changed ? evaluate_sensors(sky_only) : evaluation.sensor_irradiance;
  std::vector<double> df;
  df.reserve(irradiance.size());
  for (const Rgb& e : irradiance) df.push_back(100 * e.luminance() / light.diffuse_horizontal_lx);
  return df;
}

std::vector<GridStats> evaluate_grids(const Model& model, const MaterialState& materials,
                                      const Daylight& daylight, const LightState& light,
                                      const Evaluation& evaluation,
                                      const EvaluationOptions& options, double target_lx) {
  return evaluate_grids(
      model, daylight, light, evaluation,
      [&](const LightState& l) { return evaluate(model, materials, l, options).sensor_irradiance; },
      target_lx);
}

std::vector<GridStats> evaluate_grids(const Model& model, const Daylight& daylight,
                                      const LightState& light, const Evaluation& evaluation,
                                      const SensorEvaluator& evaluate_sensors, double target_lx) {
  const std::vector<ModelGrid> grids = model_grids(model);
  if (grids.empty()) {
    throw InputError(model.scene_file +
                     ": the model has no grids (scene.json \"grids\", docs/scene-format.md)");
  }
  std::vector<double> e;
  e.reserve(evaluation.sensor_irradiance.size());
  for (const Rgb& h : evaluation.sensor_irradiance) e.push_back(h.luminance());
  const std::vector<double> df =
      sensor_daylight_factors(model, daylight, light, evaluation, evaluate_sensors);
  std::vector<GridStats> stats;
  for (const ModelGrid& g : grids) stats.push_back(grid_stats(g, e, target_lx, df));
  return stats;
}

std::string describe(const GridStats& g) {
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "E mean %.4g lx (min %.4g, max %.4g), U0 %.3f, %.1f %% of the plane at >= %.4g lx",
                g.mean_lx, g.min_lx, g.max_lx, g.uniformity, 100 * g.area_at_target, g.target_lx);
  std::string text = "grid " + g.name + ": " + buf;
  if (g.df_mean_pct) {
    std::snprintf(buf, sizeof buf, ", DF mean %.3g %% median %.3g %%", *g.df_mean_pct,
                  *g.df_median_pct);
    text += buf;
  }
  return text;
}

}  // namespace ca
