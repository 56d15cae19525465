#include "bench/truth_compare.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "common/base/error.h"
#include "common/colour/colour.h"
#include "precompute/pathtrace/environment.h"
#include "precompute/pathtrace/integrator.h"
#include "precompute/pathtrace/render.h"
#include "precompute/pathtrace/request.h"
#include "precompute/pathtrace/sampler.h"
#include "precompute/pathtrace/tracer_scene.h"

namespace ca::bench {

namespace {

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double at = p * static_cast<double>(v.size() - 1);
  const std::size_t k = static_cast<std::size_t>(at);
  const double f = at - static_cast<double>(k);
  return k + 1 < v.size() ? v[k] * (1 - f) + v[k + 1] * f : v[k];
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::string Condition::label() const {
  if (lamps_only) return "lamps only";
  return "CIE " + std::to_string(sky) + (sun ? " + sun" : ", no sun");
}

std::vector<Sensor> work_plane_sensors(const Scene& scene, const std::string& floor_material,
                                       double height, int nx, int ny) {
  const std::optional<MaterialId> floor = scene.find_material(floor_material);
  if (!floor)
    throw InputError(scene.scene_file.string() + ": no material \"" + floor_material + "\"");
  Vec3 lo(std::numeric_limits<double>::max()), hi(std::numeric_limits<double>::lowest());
  for (const Mesh::Triangle& t : scene.mesh.triangles) {
    if (t.material != *floor) continue;
    const Vec3 &a = scene.mesh.positions[t.v[0]], &b = scene.mesh.positions[t.v[1]],
               &c = scene.mesh.positions[t.v[2]];
    if (glm::normalize(glm::cross(b - a, c - a)).z < 0.5) continue;
    for (const Vec3& p : {a, b, c}) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  }
  CA_CHECK(lo.x <= hi.x);
  const pathtrace::TracerScene tracer(scene, 1);
  std::vector<Sensor> out;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double u = 0.1 + 0.8 * (i + 0.5) / nx, v = 0.1 + 0.8 * (j + 0.5) / ny;
      const Vec3 p(lo.x + u * (hi.x - lo.x), lo.y + v * (hi.y - lo.y), lo.z + height);
      const auto up = tracer.closest(p, {0, 0, 1});
      if (!up.escaped() && !up.front) continue;  // inside a closed object
      out.push_back({"wp-" + std::to_string(j) + "-" + std::to_string(i), p, {0, 0, 1}});
    }
  return out;
}

std::vector<pathtrace::Probe> surface_probes(const Scene& scene, int count, int per_material,
                                             std::uint64_t seed) {
  const std::size_t nm = scene.materials.size();
  std::vector<std::vector<std::uint32_t>> tris(nm);
  std::vector<std::vector<double>> cdf(nm);
  std::vector<double> area(nm, 0.0);
  for (std::uint32_t t = 0; t < scene.mesh.triangles.size(); ++t) {
    const Mesh::Triangle& tri = scene.mesh.triangles[t];
    const std::size_t m = tri.material.value;
    if (scene.materials[m].kind == MaterialKind::Glazing) continue;
    const Vec3 &a = scene.mesh.positions[tri.v[0]], &b = scene.mesh.positions[tri.v[1]],
               &c = scene.mesh.positions[tri.v[2]];
    area[m] += 0.5 * glm::length(glm::cross(b - a, c - a));
    tris[m].push_back(t);
    cdf[m].push_back(area[m]);
  }
  double total = 0;
  for (double a : area) total += a;
  std::vector<pathtrace::Probe> out;
  for (std::size_t m = 0; m < nm; ++m) {
    if (tris[m].empty()) continue;
    const int n = std::max(per_material, static_cast<int>(std::lround(count * area[m] / total)));
    for (int k = 0; k < n; ++k) {
      pathtrace::Sampler s(seed, pathtrace::StreamKind::Probe, m, static_cast<std::uint64_t>(k));
      const double u = s.next() * area[m];
      const std::size_t i = std::min<std::size_t>(
          static_cast<std::size_t>(std::upper_bound(cdf[m].begin(), cdf[m].end(), u) -
                                   cdf[m].begin()),
          tris[m].size() - 1);
      const Mesh::Triangle& tri = scene.mesh.triangles[tris[m][i]];
      const Vec3 &a = scene.mesh.positions[tri.v[0]], &b = scene.mesh.positions[tri.v[1]],
                 &c = scene.mesh.positions[tri.v[2]];
      pathtrace::Probe p;
      p.name = scene.materials[m].name + "-" + std::to_string(k);
      p.position = pathtrace::triangle_point(a, b, c, s.next2());
      p.normal = glm::normalize(glm::cross(b - a, c - a));
      p.line = static_cast<int>(out.size()) + 1;
      out.push_back(p);
    }
  }
  return out;
}

std::vector<int> probe_patches(const Model& model, const std::vector<pathtrace::Probe>& probes) {
  std::vector<int> out;
  for (const pathtrace::Probe& p : probes) {
    int found = -1;
    for (std::size_t i = 0; i < model.patch_count() && found < 0; ++i) {
      const Vec3& n = model.patch_normal[i];
      if (glm::dot(n, p.normal) < 0.99) continue;
      const auto& v = model.patch_vertices[i];
      const Vec3 &a = model.vertices[v[0]], &b = model.vertices[v[1]], &c = model.vertices[v[2]];
      if (std::abs(glm::dot(n, p.position - a)) > 1e-3) continue;
      // Barycentric coordinates in the patch's plane.
      const Vec3 e1 = b - a, e2 = c - a, q = p.position - a;
      const double d11 = glm::dot(e1, e1), d12 = glm::dot(e1, e2), d22 = glm::dot(e2, e2);
      const double q1 = glm::dot(q, e1), q2 = glm::dot(q, e2);
      const double det = d11 * d22 - d12 * d12;
      if (!(det > 0)) continue;
      const double s = (d22 * q1 - d12 * q2) / det, t = (d11 * q2 - d12 * q1) / det;
      constexpr double kEdge = -1e-9;
      if (s >= kEdge && t >= kEdge && s + t <= 1 - kEdge) found = static_cast<int>(i);
    }
    out.push_back(found);
  }
  return out;
}

Truth trace_truth(const Scene& scene, const std::vector<pathtrace::Probe>& probes,
                  const Daylight& daylight, const TruthSettings& settings, std::ostream* log) {
  const pathtrace::TracerScene tracer(scene, settings.threads);
  const Model flags = pathtrace::flag_model(scene);
  const MaterialState state = MaterialState::defaults(flags);
  const pathtrace::Environment environment(daylight, state.ground_reflectance);
  const pathtrace::Integrator integrator(tracer, pathtrace::SurfaceMaterials::from(scene, state),
                                         environment, pathtrace::point_sources(scene));
  pathtrace::EstimateSettings es;
  es.seed = settings.seed;
  es.threads = settings.threads;
  Truth truth;
  auto t0 = std::chrono::steady_clock::now();
  es.target_error = settings.sensor_error;
  truth.sensors = pathtrace::estimate_sensors(integrator, scene.sensors, es, log);
  truth.sensor_seconds = seconds_since(t0);
  std::vector<std::uint32_t> triangles;
  for (const pathtrace::Probe& p : probes)
    triangles.push_back(pathtrace::probe_triangle(tracer, scene, p, "bench-truth probes"));
  t0 = std::chrono::steady_clock::now();
  es.target_error = settings.probe_error;
  es.max_samples = std::uint64_t{1} << 20;  // dark probes (under a box) would run forever
  truth.probes = pathtrace::estimate_probes(integrator, probes, triangles, es, log);
  truth.probe_seconds = seconds_since(t0);
  return truth;
}

Errors compare_to_truth(const Model& model, const Evaluation& evaluation,
                        const std::vector<int>& probe_patch,
                        const std::vector<pathtrace::Probe>& probes, const Truth& truth) {
  Errors e;
  std::vector<double> rel, noise;
  for (std::size_t s = 0; s < truth.sensors.size(); ++s) {
    const double t = truth.sensors[s].mean.luminance();
    if (!(t > 1e-6)) continue;
    rel.push_back(100 * std::abs(evaluation.sensor_irradiance[s].luminance() - t) / t);
    noise.push_back(100 * truth.sensors[s].relative_error());
  }
  e.sensors = static_cast<int>(rel.size());
  e.sensor_median = percentile(rel, 0.5);
  e.sensor_max = rel.empty() ? 0 : *std::max_element(rel.begin(), rel.end());
  e.noise_sensor = percentile(noise, 0.5);

  std::vector<double> lum;
  for (const auto& p : truth.probes) lum.push_back(p.mean.luminance());
  const double white = percentile(lum, 0.95);
  if (!(white > 0)) return e;
  std::vector<double> de, de_noise;
  std::vector<std::vector<double>> bias(model.materials.size());
  for (std::size_t i = 0; i < probes.size(); ++i) {
    if (probe_patch[i] < 0) continue;
    const Rgb t = truth.probes[i].mean / white;
    if (t.luminance() < 1e-3) continue;
    const Rgb m =
        evaluation.patch_radiosity[static_cast<std::size_t>(probe_patch[i])] / kPi / white;
    const double d = delta_e00(m, t);
    if (d > e.de_max) {
      e.de_max = d;
      e.worst_probe = probes[i].name;
      e.worst_position = probes[i].position;
      e.worst_truth = t.luminance() * white;
      e.worst_model = m.luminance() * white;
    }
    de.push_back(d);
    e.compared.push_back({i, probe_patch[i], t.luminance() * white, m.luminance() * white, d});
    const std::size_t material = model.patch_material[static_cast<std::size_t>(probe_patch[i])];
    bias[material].push_back(m.luminance() / t.luminance() - 1);
    de_noise.push_back(delta_e00(t * (1 + truth.probes[i].relative_error()), t));
  }
  e.probes = static_cast<int>(de.size());
  e.de_p50 = percentile(de, 0.5);
  e.de_p95 = percentile(de, 0.95);
  e.noise_de_p95 = percentile(de_noise, 0.95);
  for (std::size_t k = 0; k < model.materials.size(); ++k)
    if (!bias[k].empty()) {
      double sum = 0;
      for (const double b : bias[k]) sum += b;
      e.material_bias.push_back({model.materials[k].name,
                                 100 * sum / static_cast<double>(bias[k].size()),
                                 100 * percentile(bias[k], 0.5)});
    }
  return e;
}

}  // namespace ca::bench
