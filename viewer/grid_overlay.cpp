#include "viewer/grid_overlay.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "common/colour/colour.h"

namespace ca {

namespace {

const char* kGridVertex = R"(#version 450
layout(location = 0) in vec3 position;  // relative to the renderer's origin
layout(location = 1) in vec3 tint;      // encoded sRGB
uniform mat4 view_projection;
out vec3 c;
void main() {
  gl_Position = view_projection * vec4(position, 1.0);
  c = tint;
}
)";

const char* kGridFragment = R"(#version 450
in vec3 c;
out vec4 colour;
void main() { colour = vec4(c, 1.0); }
)";

// Any unit vector perpendicular to n.
Vec3 perpendicular(const Vec3& n) {
  const Vec3 a = std::abs(n.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
  return glm::normalize(glm::cross(n, a));
}

}  // namespace

std::vector<GridCell> grid_cells(const Model& model, const ModelGrid& grid,
                                 const std::vector<double>& lx) {
  CA_CHECK_EQ(grid.sensors.size(), std::size_t(grid.columns) * std::size_t(grid.rows));
  auto point = [&](int i, int j) {
    return model.sensors
        .at(grid.sensors[std::size_t(j) * std::size_t(grid.columns) + std::size_t(i)])
        .position;
  };
  const Vec3 normal = model.sensors.at(grid.sensors[0]).normal;
  // Half a cell along i and along j.
  Vec3 u, v;
  if (grid.columns > 1)
    u = 0.5 * (point(grid.columns - 1, 0) - point(0, 0)) / double(grid.columns - 1);
  if (grid.rows > 1) v = 0.5 * (point(0, grid.rows - 1) - point(0, 0)) / double(grid.rows - 1);
  if (grid.columns == 1 && grid.rows == 1) {
    u = 0.25 * perpendicular(normal);
    v = 0.25 * glm::normalize(glm::cross(normal, u));
  } else if (grid.columns == 1) {
    u = glm::length(v) * glm::normalize(glm::cross(v, normal));
  } else if (grid.rows == 1) {
    v = glm::length(u) * glm::normalize(glm::cross(normal, u));
  }
  std::vector<GridCell> cells;
  for (int j = 0; j < grid.rows; ++j)
    for (int i = 0; i < grid.columns; ++i) {
      const Vec3 p = point(i, j);
      GridCell c;
      c.corners = {p - u - v, p + u - v, p + u + v, p - u + v};
      c.lx = lx.at(grid.sensors[std::size_t(j) * std::size_t(grid.columns) + std::size_t(i)]);
      cells.push_back(c);
    }
  return cells;
}

SensorEvaluator gpu_sensor_evaluator(GpuEvaluator& evaluator, const LightState& current) {
  return [&evaluator, current](const LightState& light) {
    evaluator.set_light(light);
    evaluator.update();
    std::vector<Rgb> sensors = evaluator.read_back().sensor_irradiance;
    evaluator.set_light(current);
    evaluator.update();
    return sensors;
  };
}

GridOverlay make_grid_overlay(const Model& model, const Daylight& daylight, const LightState& light,
                              const Evaluation& evaluation, const SensorEvaluator& evaluate_sensors,
                              double target_lx) {
  GridOverlay overlay;
  overlay.stats = evaluate_grids(model, daylight, light, evaluation, evaluate_sensors, target_lx);
  std::vector<double> lx;
  lx.reserve(evaluation.sensor_irradiance.size());
  for (const Rgb& e : evaluation.sensor_irradiance) lx.push_back(e.luminance());
  for (const ModelGrid& g : model_grids(model)) {
    const std::vector<GridCell> cells = grid_cells(model, g, lx);
    overlay.cells.insert(overlay.cells.end(), cells.begin(), cells.end());
  }
  double max_lx = 0, min_lx = 1e300;
  for (const GridCell& c : overlay.cells) {
    max_lx = std::max(max_lx, c.lx);
    if (c.lx > 0) min_lx = std::min(min_lx, c.lx);
  }
  if (max_lx > 0) {
    overlay.hi = std::pow(10.0, std::ceil(std::log10(max_lx) - 1e-9));
    overlay.lo = std::pow(10.0, std::floor(std::log10(std::max(min_lx, 1e-4 * max_lx)) + 1e-9));
    if (!(overlay.hi > overlay.lo)) overlay.lo = overlay.hi / 10;
  }
  return overlay;
}

double false_colour_position(double value, double lo, double hi) {
  if (!(value > 0)) return 0;
  return std::clamp(std::log(value / lo) / std::log(hi / lo), 0.0, 1.0);
}

Rgb false_colour_ramp(double t) {
  static const Rgb stops[5] = {{0, 0, 1}, {0, 1, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
  const double x = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, int(x));
  const double f = x - i;
  const Rgb& a = stops[i];
  const Rgb& b = stops[i + 1];
  const Rgb linear(a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b));
  return srgb_encode(linear);
}

GridOverlayPass::GridOverlayPass() : program_(gl::Program::graphics(kGridVertex, kGridFragment)) {}

void GridOverlayPass::draw(const GridOverlay& overlay, const glm::mat4& view_projection,
                           const Vec3& origin, double lo, double hi) {
  std::vector<float> vertices;
  vertices.reserve(overlay.cells.size() * 6 * 6);
  for (const GridCell& c : overlay.cells) {
    const Rgb colour = false_colour_ramp(false_colour_position(c.lx, lo, hi));
    for (int k : {0, 1, 2, 0, 2, 3}) {
      const Vec3 p = c.corners[std::size_t(k)] - origin;
      vertices.insert(vertices.end(), {float(p.x), float(p.y), float(p.z), float(colour.r),
                                       float(colour.g), float(colour.b)});
    }
  }
  if (vertices.empty()) return;
  gl::Buffer buffer(vertices.size() * 4, vertices.data());
  CA_GL(glVertexArrayVertexBuffer(vao_.id(), 0, buffer.id(), 0, 6 * sizeof(float)));
  CA_GL(glEnableVertexArrayAttrib(vao_.id(), 0));
  CA_GL(glEnableVertexArrayAttrib(vao_.id(), 1));
  CA_GL(glVertexArrayAttribFormat(vao_.id(), 0, 3, GL_FLOAT, GL_FALSE, 0));
  CA_GL(glVertexArrayAttribFormat(vao_.id(), 1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float)));
  CA_GL(glVertexArrayAttribBinding(vao_.id(), 0, 0));
  CA_GL(glVertexArrayAttribBinding(vao_.id(), 1, 0));
  CA_GL(glProgramUniformMatrix4fv(program_.id(), program_.uniform("view_projection"), 1, GL_FALSE,
                                  &view_projection[0][0]));
  CA_GL(glEnable(GL_DEPTH_TEST));
  CA_GL(glDepthFunc(GL_LEQUAL));
  CA_GL(glDepthMask(GL_FALSE));
  CA_GL(glEnable(GL_POLYGON_OFFSET_FILL));
  CA_GL(glPolygonOffset(-1.0f, -4.0f));
  program_.use();
  CA_GL(glBindVertexArray(vao_.id()));
  CA_GL(glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size() / 6)));
  CA_GL(glDisable(GL_POLYGON_OFFSET_FILL));
  CA_GL(glDepthMask(GL_TRUE));
  CA_GL(glDepthFunc(GL_LESS));
  CA_GL(glDisable(GL_DEPTH_TEST));
}

}  // namespace ca
