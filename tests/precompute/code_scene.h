// Scenes built in code for the end-to-end tests of the extremes (docs/extremes.md) and of what the
// precompute models (docs/extremes.md, "Model only what the scene requires"): no files, every number in sight. Surfaces are axis-aligned boxes cut
// on one grid of break lines per axis, so neighbouring faces share whole edges (no
// T-junctions) and a cell can be a hole, a window or a lamp.
#pragma once

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/evaluation/model.h"
#include "common/scene/scene.h"
#include "precompute/precompute.h"
#include "precompute/reference.h"

namespace ca::test {

class SceneBuilder {
 public:
  explicit SceneBuilder(double patch_size = 0.5, const Vec3& offset = {0, 0, 0}) : offset_(offset) {
    scene_.scene_file = "in-code-scene.json";  // no such file: the inputs hash reads nothing
    scene_.geometry_file = "in-code-scene.obj";
    scene_.patches.size = patch_size;
  }

  MaterialId diffuse(const std::string& name, double rho, bool editable = true) {
    Material m;
    m.name = name;
    m.reflectance = Rgb::gray(rho);
    m.editable = editable;
    return add(m);
  }
  MaterialId glazing(const std::string& name, double tau, bool editable = true) {
    Material m;
    m.name = name;
    m.kind = MaterialKind::Glazing;
    m.transmittance = tau;
    m.editable = editable;
    return add(m);
  }
  MaterialId emitter(const std::string& name, double exitance, double rho, bool editable = true) {
    Material m;
    m.name = name;
    m.kind = MaterialKind::Emitter;
    m.exitance = Rgb::gray(exitance);
    m.reflectance = Rgb::gray(rho);
    m.editable = editable;
    return add(m);
  }
  void set_patch_size(MaterialId m, double size) { scene_.materials[m.value].patch_size = size; }

  // The quad a b c d, counter-clockwise seen from its front; two triangles of one face.
  void quad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, MaterialId material) {
    const auto first = static_cast<std::uint32_t>(scene_.mesh.positions.size());
    for (const Vec3& p : {a, b, c, d}) scene_.mesh.positions.push_back(p + offset_);
    const FaceId face(next_face_++);
    scene_.mesh.triangles.push_back({{first, first + 1, first + 2}, material, face, 0});
    scene_.mesh.triangles.push_back({{first, first + 2, first + 3}, material, face, 0});
  }

  // Material of one cell of a box face (`normal`: the face's front, into the box for a room),
  // or invalid() for a hole.
  using CellMaterial = std::function<MaterialId(const Vec3& normal, const Vec3& cell_centre)>;

  // The six faces of the box spanned by the first and last breaks of xs, ys, zs (ascending),
  // cut on every break; facing inwards (a room) or outwards (a building seen from outside).
  void box(const std::vector<double>& xs, const std::vector<double>& ys,
           const std::vector<double>& zs, bool inwards, const CellMaterial& material) {
    const std::vector<double>* axes[3] = {&xs, &ys, &zs};
    for (int axis = 0; axis < 3; ++axis) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        const double at = side == 0 ? axes[axis]->front() : axes[axis]->back();
        // Front towards +axis at the low side of a room (its inside), −axis at the high side.
        const bool towards_plus = (side == 0) == inwards;
        Vec3 normal(0);
        normal[axis] = towards_plus ? 1 : -1;
        const std::vector<double>& us = *axes[u];
        const std::vector<double>& vs = *axes[v];
        for (std::size_t i = 0; i + 1 < us.size(); ++i) {
          for (std::size_t j = 0; j + 1 < vs.size(); ++j) {
            auto corner = [&](std::size_t a, std::size_t b) {
              Vec3 p(0);
              p[axis] = at;
              p[u] = us[a];
              p[v] = vs[b];
              return p;
            };
            const Vec3 p00 = corner(i, j), p10 = corner(i + 1, j), p11 = corner(i + 1, j + 1),
                       p01 = corner(i, j + 1);
            const MaterialId m = material(normal, 0.25 * (p00 + p10 + p11 + p01));
            if (!m.valid()) continue;
            // (u, v, axis) is right-handed: u × v = +axis.
            if (towards_plus) {
              quad(p00, p10, p11, p01, m);
            } else {
              quad(p00, p01, p11, p10, m);
            }
          }
        }
      }
    }
  }

  Scene& scene() { return scene_; }

 private:
  MaterialId add(Material m) {
    m.defined_at = FileLoc{scene_.scene_file.string(), 0};
    scene_.materials.push_back(m);
    return MaterialId(static_cast<MaterialId::Value>(scene_.materials.size() - 1));
  }

  Scene scene_;
  Vec3 offset_;
  FaceId::Value next_face_ = 0;
};

inline MaterialId everywhere(MaterialId m) { return m; }

// ---- the small scenes that several tests share

inline constexpr double kLampExitance = 1000;  // lm/m²
inline constexpr double kLampSide = 0.5;       // m, in the middle of a 2 m cube's ceiling

// A closed 2 m cube lit by a 0.5 m square lamp in its ceiling; no opening.
inline Scene lamp_room(double rho = 0.5, bool editable = true) {
  SceneBuilder b(0.3);
  const MaterialId wall = b.diffuse("wall", rho, editable);
  const MaterialId lamp = b.emitter("lamp", kLampExitance, rho, editable);
  b.box({0, 0.75, 1.25, 2}, {0, 0.75, 1.25, 2}, {0, 2}, true, [&](const Vec3& n, const Vec3& c) {
    const bool ceiling_centre = n.z < 0 && std::abs(c.x - 1) < 0.3 && std::abs(c.y - 1) < 0.3;
    return ceiling_centre ? lamp : wall;
  });
  return b.scene();
}

enum class Window { Glazed, Open };

// A 3 × 3 × 2.5 m room closed but for a 1 × 1.2 m window in its south wall (y = 0).
inline Scene window_room(Window window, double tau = 0.8) {
  SceneBuilder b(0.4);
  const MaterialId wall = b.diffuse("wall", 0.6);
  const MaterialId floor = b.diffuse("floor", 0.3);
  auto in_window = [](const Vec3& n, const Vec3& c) {
    return n.y > 0 && c.x > 1 && c.x < 2 && c.z > 0.8 && c.z < 2.0;
  };
  b.box({0, 1, 2, 3}, {0, 3}, {0, 0.8, 2.0, 2.5}, true, [&](const Vec3& n, const Vec3& c) {
    if (in_window(n, c)) return MaterialId::invalid();
    return n.z > 0 ? floor : wall;
  });
  // The pane goes last, so every other patch keeps its id (and its random numbers) whether
  // the window is glazed or open.
  if (window == Window::Glazed) {
    const MaterialId glass = b.glazing("glass", tau);
    b.quad({1, 0, 0.8}, {1, 0, 2.0}, {2, 0, 2.0}, {2, 0, 0.8}, glass);
  }
  return b.scene();
}

// The draft preset at a coarse sky: the properties here do not depend on resolution.
inline PrecomputeSettings quick_settings() {
  PrecomputeSettings s = PrecomputeSettings::preset_named("draft");
  s.sky_level = 4;
  return s;
}

inline Daylight daylight(int sky, double altitude_deg, double azimuth_deg, bool sun = true) {
  Daylight d;
  d.sky_type = sky;
  const double a = altitude_deg * kDegree, z = azimuth_deg * kDegree;
  d.sun_direction = Vec3(std::cos(a) * std::sin(z), std::cos(a) * std::cos(z), std::sin(a));
  d.sun = sun;
  return d;
}

struct BrightRoom {
  double tau;
  Rgb wall, floor, ceiling;
};

// A 6 × 4 × 3 m room, one 3 × 1.5 m window (glazed) in its south wall, and an exterior: the
// south wall's outside face and a terrace in front of it, grey 0.3.
inline Scene bright_room(const BrightRoom& r) {
  SceneBuilder b(0.5);
  auto material = [&](const std::string& name, const Rgb& rho) {
    const MaterialId m = b.diffuse(name, 0.5);
    b.scene().materials[m.value].reflectance = rho;
    return m;
  };
  const MaterialId wall = material("wall", r.wall);
  const MaterialId floor = material("floor", r.floor);
  const MaterialId ceiling = material("ceiling", r.ceiling);
  const MaterialId outside = b.diffuse("outside", 0.3, false);
  auto window = [](const Vec3& c) { return c.x > 1.5 && c.x < 4.5 && c.z > 0.9 && c.z < 2.4; };
  const std::vector<double> xs{0, 1.5, 4.5, 6}, zs{0, 0.9, 2.4, 3};
  b.box(xs, {0, 4}, zs, true, [&](const Vec3& n, const Vec3& c) {
    if (n.y > 0 && window(c)) return MaterialId::invalid();
    return n.z > 0 ? floor : n.z < 0 ? ceiling : wall;
  });
  // The outside of the south wall, facing −y, around the window.
  for (std::size_t i = 0; i + 1 < xs.size(); ++i)
    for (std::size_t j = 0; j + 1 < zs.size(); ++j) {
      const Vec3 c(0.5 * (xs[i] + xs[i + 1]), 0, 0.5 * (zs[j] + zs[j + 1]));
      if (window(c)) continue;
      b.quad({xs[i], 0, zs[j]}, {xs[i], 0, zs[j + 1]}, {xs[i + 1], 0, zs[j + 1]},
             {xs[i + 1], 0, zs[j]}, outside);
    }
  b.quad({-2, -4, 0}, {8, -4, 0}, {8, 0, 0}, {-2, 0, 0}, outside);  // terrace, facing up
  const MaterialId glass = b.glazing("glass", r.tau, true);
  b.quad({1.5, 0, 0.9}, {1.5, 0, 2.4}, {4.5, 0, 2.4}, {4.5, 0, 0.9}, glass);
  b.scene().sensors.push_back({"desk", {3, 2, 0.85}, {0, 0, 1}});
  return b.scene();
}

struct Solved {
  Evaluation symbolic;  // the evaluator
  Evaluation exact;     // the reference solve on the same rows
};

inline Solved solve(const Model& model, const MaterialState& materials, const Daylight& d,
                    const EvaluationOptions& options = {}) {
  const LightState light = make_light_state(model, d, materials);
  return {evaluate(model, materials, light, options), reference_solve(model, materials, light)};
}

inline MaterialState with_reflectance(const Model& model, double rho) {
  MaterialState m = MaterialState::defaults(model);
  for (Rgb& r : m.reflectance) r = Rgb::gray(rho);
  return m;
}

inline bool finite_and_non_negative(const Rgb& c) {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(c[k]) || c[k] < 0) return false;
  return true;
}

inline double relative_difference(double value, double reference) {
  return std::abs(value - reference) / std::max(std::abs(reference), 1e-300);
}

}  // namespace ca::test
