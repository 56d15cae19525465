#include "precompute/reference.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"

namespace ca {


Evaluation reference_solve(const Model& model, const MaterialState& materials,
                           const LightState& light, const ReferenceOptions& options,
                           ReferenceStats* stats) {
  const std::size_t n = model.patch_count();
  if (model.patch_transport.offsets.size() != n + 1 ||
      model.sensor_transport.offsets.size() != model.sensors.size() + 1)
    throw InputError("this file was written without transport rows; ca-reference needs them");
  const std::vector<Rgb> mono = monomial_values(model, materials);
  const std::vector<Rgb> h0 = direct_irradiance(model.equations.patches, model.patch_normal, light, mono);

  std::vector<Rgb> rho(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t m = model.patch_material[i];
    rho[i] = model.materials[m].kind == MaterialKind::Glazing ? Rgb() : materials.reflectance[m];
  }
  // Gauss–Seidel on the reflected light ρ_j H_j, updated in place patch by patch.
  std::vector<Rgb> h = h0;
  std::vector<Rgb> reflected(n);
  for (std::size_t i = 0; i < n; ++i) reflected[i] = rho[i] * h[i];
  ReferenceStats local;
  for (local.iterations = 1; local.iterations <= options.max_iterations; ++local.iterations) {
    double change = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const Rgb next = h0[i] + transport_gather(model.patch_transport, i, reflected, mono);
      for (int c = 0; c < 3; ++c) {
        const double scale = std::max(std::abs(next[c]), 1e-30);
        change = std::max(change, std::abs(next[c] - h[i][c]) / scale);
      }
      h[i] = next;
      reflected[i] = rho[i] * next;
    }
    local.last_change = change;
    if (change < options.tolerance) {
      local.converged = true;
      break;
    }
  }
  local.iterations = std::min(local.iterations, options.max_iterations);
  if (stats) *stats = local;

  Evaluation out;
  out.patch_irradiance = h;
  out.patch_radiosity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t m = model.patch_material[i];
    const ModelMaterial& mat = model.materials[m];
    if (mat.kind == MaterialKind::Glazing) continue;
    Rgb b = reflected[i];
    if (mat.kind == MaterialKind::Emitter) b += mat.exitance * materials.emitter_scale[m];
    out.patch_radiosity[i] = b;
  }
  std::vector<Vec3> sensor_normals;
  for (const ModelSensor& s : model.sensors) sensor_normals.push_back(s.normal);
  const std::vector<Rgb> s0 = direct_irradiance(model.equations.sensors, sensor_normals, light, mono);
  for (std::size_t s = 0; s < model.sensors.size(); ++s)
    out.sensor_irradiance.push_back(s0[s] + transport_gather(model.sensor_transport, s, reflected, mono));
  return out;
}

}  // namespace ca
