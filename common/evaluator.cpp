#include "common/evaluator.h"

#include <algorithm>
#include <cmath>

#include "common/cie_sky.h"
#include "common/error.h"
#include "common/sun.h"

namespace ca {

MaterialState MaterialState::defaults(const Model& model) {
  MaterialState s;
  for (const ModelMaterial& m : model.materials) {
    s.reflectance.push_back(m.reflectance);
    s.transmittance.push_back(m.transmittance);
    s.emitter_scale.push_back(1.0);
  }
  s.ground_reflectance = model.ground_reflectance;
  return s;
}

std::vector<Rgb> MaterialState::variable_values(const Model& model) const {
  std::vector<Rgb> values;
  values.reserve(model.equations.variables.size());
  for (const Variable& v : model.equations.variables) {
    const std::uint32_t m = v.material.value;
    CA_CHECK_LT(m, reflectance.size());
    values.push_back(v.kind == VariableKind::Reflectance ? reflectance[m]
                                                         : Rgb::gray(transmittance[m]));
  }
  return values;
}

std::vector<Rgb> monomial_values(const Model& model, const MaterialState& materials) {
  const std::vector<Rgb> variables = materials.variable_values(model);
  std::vector<Rgb> values;
  values.reserve(model.equations.monomials.size());
  for (const Monomial& m : model.equations.monomials) values.push_back(m.evaluate(variables));
  return values;
}

LightState make_light_state(const Model& model, const SkyDome& dome, const Daylight& daylight,
                            const MaterialState& materials) {
  CA_CHECK_EQ(dome.leaf_level(), model.equations.sky_leaf_level);
  LightState light;
  const CieSky sky(daylight.sky_type, daylight.sun_direction,
                   SkyScale::diffuse_horizontal_illuminance(daylight.diffuse_horizontal_lx),
                   daylight.sky_tint);
  const SkyMoments moments = sky_moments(dome, sky);
  light.node_moment = moments.m1;
  light.sky_tint = sky.tint();
  light.sun_direction = sky.sun_direction();
  light.diffuse_horizontal_lx = sky.diffuse_horizontal_illuminance();
  const double sun_altitude_deg = std::asin(std::clamp(light.sun_direction.z, -1.0, 1.0)) / kDegree;
  if (daylight.sun && light.sun_direction.z > 0) {
    light.sun_normal_lx = daylight.sun_normal_lx ? *daylight.sun_normal_lx
                                                 : sun_normal_illuminance_lx(sun_altitude_deg);
    const double tint_luminance = daylight.sun_tint.luminance();
    CA_CHECK_GT(tint_luminance, 0.0);
    light.sun_tint = daylight.sun_tint / tint_luminance;
    for (SkyNodeId n = dome.find_leaf(light.sun_direction); n.valid(); n = dome.parent(n))
      light.sun_nodes.push_back(n);
  }
  light.sun_horizontal_lx = light.sun_normal_lx * std::max(0.0, light.sun_direction.z);

  // The sun's transfer node: the ancestor of its leaf at the transfer level.
  SkyNodeId sun_transfer;
  for (SkyNodeId n : light.sun_nodes)
    if (dome.node(n).level == model.equations.transfer_level) sun_transfer = n;

  for (const LightVariable& v : model.equations.lights) {
    switch (v.kind) {
      case LightKind::SkyNode: {
        const SkyNodeId node(v.ref);
        const double omega = dome.node(node).solid_angle;
        Rgb value = light.sky_tint * (moments.m0[v.ref] / omega);
        if (node == sun_transfer) value += light.sun_tint * (light.sun_normal_lx / omega);
        light.light_values.push_back(value);
        break;
      }
      case LightKind::Ground:
        light.light_values.push_back((light.sky_tint * light.diffuse_horizontal_lx +
                                      light.sun_tint * light.sun_horizontal_lx) *
                                     (materials.ground_reflectance / kPi));
        break;
      case LightKind::Emitter:
        light.light_values.push_back(model.materials[v.ref].exitance *
                                     materials.emitter_scale[v.ref]);
        break;
      case LightKind::PointLight: {
        const ModelPointLight& p = model.point_lights[v.ref];
        light.light_values.push_back(p.colour * (p.flux_lm / (4 * kPi)));
        break;
      }
    }
  }
  return light;
}

Rgb direct_sky_and_sun(const ReceiverEquations& eq, std::size_t i, const Vec3& normal,
                       const LightState& light, const std::vector<Rgb>& monomial_values) {
  double sky[3] = {0, 0, 0};
  double sun[3] = {0, 0, 0};
  const double sun_cos = glm::dot(normal, light.sun_direction);
  const bool sun_lit = light.sun_normal_lx > 0 && sun_cos > 0;
  for (std::uint64_t k = eq.sky_offsets[i]; k < eq.sky_offsets[i + 1]; ++k) {
    const SkyTreeEntry& e = eq.sky_entries[k];
    const Rgb& mu = monomial_values[e.monomial];
    // Clamped per entry: a leaf cut by the receiver's horizon must not subtract light.
    const double irradiance =
        e.fraction * std::max(0.0, glm::dot(normal, light.node_moment[e.node.value]));
    sky[0] += irradiance * mu.r;
    sky[1] += irradiance * mu.g;
    sky[2] += irradiance * mu.b;
    if (sun_lit &&
        std::find(light.sun_nodes.begin(), light.sun_nodes.end(), e.node) != light.sun_nodes.end()) {
      const double s = e.fraction * light.sun_normal_lx * sun_cos;
      sun[0] += s * mu.r;
      sun[1] += s * mu.g;
      sun[2] += s * mu.b;
    }
  }
  return Rgb(sky[0], sky[1], sky[2]) * light.sky_tint + Rgb(sun[0], sun[1], sun[2]) * light.sun_tint;
}

namespace {

Rgb sum_terms(const ReceiverEquations& eq, std::size_t i, int d, const LightState& light,
              const std::vector<Rgb>& mono) {
  double s[3] = {0, 0, 0};
  for (std::uint64_t k = eq.terms_begin(i, d); k < eq.terms_end(i, d); ++k) {
    const Term& t = eq.terms[k];
    const Rgb& l = light.light_values[t.light];
    const Rgb& m = mono[t.monomial];
    s[0] += static_cast<double>(t.coefficient[0]) * l.r * m.r;
    s[1] += static_cast<double>(t.coefficient[1]) * l.g * m.g;
    s[2] += static_cast<double>(t.coefficient[2]) * l.b * m.b;
  }
  return {s[0], s[1], s[2]};
}

// Geometric closure of the bounce series per channel: B ≈ ΣS + S_D · r / (1 − r),
// r = clamp(S_D / S_{D−1}, 0, r_max).
double tail(double last, double before, double max_ratio) {
  if (!(before > 0) || !(last > 0)) return 0;
  const double r = std::clamp(last / before, 0.0, max_ratio);
  return last * r / (1 - r);
}

std::vector<Rgb> evaluate_receivers(const ReceiverEquations& eq,
                                    const std::vector<Vec3>& normals, const LightState& light,
                                    const std::vector<Rgb>& mono,
                                    const EvaluationOptions& options) {
  const std::size_t n = eq.size();
  CA_CHECK_EQ(normals.size(), n);
  std::vector<Rgb> irradiance(n);
  const int groups = eq.bounce_groups;
  std::vector<Rgb> partial(static_cast<std::size_t>(groups));
  for (std::size_t i = 0; i < n; ++i) {
    for (int d = 0; d < groups; ++d) partial[d] = sum_terms(eq, i, d, light, mono);
    partial[0] += direct_sky_and_sun(eq, i, normals[i], light, mono);
    Rgb total;
    for (const Rgb& p : partial) total += p;
    if (options.tail_closure && groups >= 2) {
      const Rgb& last = partial[groups - 1];
      const Rgb& before = partial[groups - 2];
      for (int c = 0; c < 3; ++c) total[c] += tail(last[c], before[c], options.max_ratio);
    }
    irradiance[i] = total;
  }
  return irradiance;
}

}  // namespace

Evaluation evaluate(const Model& model, const MaterialState& materials, const LightState& light,
                    const EvaluationOptions& options) {
  CA_CHECK_EQ(light.light_values.size(), model.equations.lights.size());
  const std::vector<Rgb> mono = monomial_values(model, materials);
  Evaluation out;
  out.patch_irradiance =
      evaluate_receivers(model.equations.patches, model.patch_normal, light, mono, options);
  std::vector<Vec3> sensor_normals;
  for (const ModelSensor& s : model.sensors) sensor_normals.push_back(s.normal);
  out.sensor_irradiance =
      evaluate_receivers(model.equations.sensors, sensor_normals, light, mono, options);

  out.patch_radiosity.resize(model.patch_count());
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    const std::uint32_t m = model.patch_material[i];
    const ModelMaterial& mat = model.materials[m];
    if (mat.kind == MaterialKind::Glazing) continue;  // transparent: no radiosity of its own
    Rgb b = materials.reflectance[m] * out.patch_irradiance[i];
    if (mat.kind == MaterialKind::Emitter) b += mat.exitance * materials.emitter_scale[m];
    out.patch_radiosity[i] = b;
  }
  return out;
}

}  // namespace ca
