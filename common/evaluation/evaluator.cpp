#include "common/evaluation/evaluator.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "common/base/parallel.h"
#include "common/light/cie_sky.h"
#include "common/light/sun.h"

namespace {
// Receivers per parallel_for chunk: small enough to balance 2–16 threads, large enough that
// claiming a chunk costs nothing next to its rows.
constexpr std::size_t kReceiverChunk = 256;
}  // namespace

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
  light.sky_type = daylight.sky_type;
  light.ground_radiance =
      (light.sky_tint * light.diffuse_horizontal_lx + light.sun_tint * light.sun_horizontal_lx) *
      (materials.ground_reflectance / kPi);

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
        light.light_values.push_back(light.ground_radiance);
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

LightState make_light_state(const Model& model, const Daylight& daylight,
                            const MaterialState& materials) {
  return make_light_state(model, SkyDome(model.equations.sky_leaf_level), daylight, materials);
}

Rgb unobstructed_irradiance(const SkyDome& dome, const LightState& light, double ground_reflectance,
                            const Vec3& normal) {
  double sky = 0;
  const std::uint32_t first = SkyDome::first_id(dome.leaf_level()).value;
  for (std::uint32_t k = 0; k < dome.leaves().size(); ++k)
    sky += std::max(0.0, glm::dot(normal, light.node_moment[first + k]));
  const double sun = light.sun_normal_lx * std::max(0.0, glm::dot(normal, light.sun_direction));
  // The ground is a uniform diffuse plane of luminance ρ_g (E_sky + E_sun) / π; a tilted
  // plane sees (1 − n_z) / 2 of it.
  const Rgb ground =
      (light.sky_tint * light.diffuse_horizontal_lx + light.sun_tint * light.sun_horizontal_lx) *
      (ground_reflectance * 0.5 * (1 - normal.z));
  return light.sky_tint * sky + light.sun_tint * sun + ground;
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
    if (sun_lit && std::find(light.sun_nodes.begin(), light.sun_nodes.end(), e.node) !=
                       light.sun_nodes.end()) {
      const double s = e.fraction * light.sun_normal_lx * sun_cos;
      sun[0] += s * mu.r;
      sun[1] += s * mu.g;
      sun[2] += s * mu.b;
    }
  }
  return Rgb(sky[0], sky[1], sky[2]) * light.sky_tint +
         Rgb(sun[0], sun[1], sun[2]) * light.sun_tint;
}

namespace {

Rgb sum_terms(const ReceiverEquations& eq, std::size_t i, int d, const LightState& light,
              const std::vector<Rgb>& mono);

}  // namespace

Rgb receiver_direct_irradiance(const ReceiverEquations& eq, std::size_t i, const Vec3& normal,
                               const LightState& light, const std::vector<Rgb>& mono) {
  return direct_sky_and_sun(eq, i, normal, light, mono) + sum_terms(eq, i, 0, light, mono);
}

std::vector<Rgb> direct_irradiance(const ReceiverEquations& eq, const std::vector<Vec3>& normals,
                                   const LightState& light, const std::vector<Rgb>& mono,
                                   int threads) {
  CA_CHECK_EQ(normals.size(), eq.size());
  std::vector<Rgb> h(eq.size());
  parallel_for(eq.size(), threads, kReceiverChunk, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      h[i] = receiver_direct_irradiance(eq, i, normals[i], light, mono);
  });
  return h;
}

Rgb transport_gather(const TransportRows& rows, std::size_t i, const std::vector<Rgb>& reflected,
                     const std::vector<Rgb>& mono) {
  double s[3] = {0, 0, 0};
  for (std::uint64_t k = rows.offsets[i]; k < rows.offsets[i + 1]; ++k) {
    const TransportEntry& e = rows.entries[k];
    const Rgb& b = reflected[e.target];
    const Rgb& m = mono[e.glazing];
    s[0] += static_cast<double>(e.factor[0]) * m.r * b.r;
    s[1] += static_cast<double>(e.factor[1]) * m.g * b.g;
    s[2] += static_cast<double>(e.factor[2]) * m.b * b.b;
  }
  return {s[0], s[1], s[2]};
}

std::vector<Rgb> reflected_light(const Model& model, const MaterialState& materials,
                                 const std::vector<Rgb>& irradiance) {
  std::vector<Rgb> out(model.patch_count());
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    const std::uint32_t m = model.patch_material[i];
    if (model.materials[m].kind != MaterialKind::Glazing)
      out[i] = materials.reflectance[m] * irradiance[i];
  }
  return out;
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

// Partial sums of one receiver set: per receiver the whole sum so far and its last two
// bounces, which the tail closure needs.
struct PartialSums {
  std::vector<Rgb> total;   // direct + bounces 1..D
  std::vector<Rgb> last;    // S_D
  std::vector<Rgb> before;  // S_{D−1}
};

// `exact[d − 1]`: S_d per receiver for the bounces evaluated from the transport rows.
PartialSums evaluate_receivers(const ReceiverEquations& eq, const std::vector<Rgb>& direct,
                               const std::vector<std::vector<Rgb>>& exact, const LightState& light,
                               const std::vector<Rgb>& mono) {
  const std::size_t n = eq.size();
  CA_CHECK_EQ(direct.size(), n);
  PartialSums out;
  out.total.resize(n);
  out.last.resize(n);
  out.before.resize(n);
  const int groups = eq.bounce_groups;
  for (std::size_t i = 0; i < n; ++i) {
    Rgb total = direct[i];
    for (int d = 1; d < groups; ++d) {
      const Rgb s = d <= static_cast<int>(exact.size()) ? exact[static_cast<std::size_t>(d - 1)][i]
                                                        : sum_terms(eq, i, d, light, mono);
      total += s;
      if (d == groups - 1) out.last[i] = s;
      if (d == groups - 2) out.before[i] = s;
    }
    out.total[i] = total;
  }
  return out;
}

// The decay per bounce of the light that is still travelling after the last bounce
// (docs/method.md, "Tail closure"), per channel: the ratio of the light the patches reflect in
// bounce D to that of bounce D−1, over the whole scene (area-weighted). A per-patch ratio
// S_D/S_{D−1} is no good: it swings far above the decay wherever a patch's bounces alternate (a
// floor lit by the sun and a ceiling lit by the floor take turns) or while light is still spreading
// from the window into the room. No series of reflections decays slower than the largest
// reflectance present, which caps it.
Rgb scene_decay(const Model& model, const MaterialState& materials, const PartialSums& p,
                double max_ratio) {
  double last[3] = {0, 0, 0}, before[3] = {0, 0, 0};
  Rgb cap;
  for (std::size_t i = 0; i < model.patch_count(); ++i) {
    const std::uint32_t m = model.patch_material[i];
    if (model.materials[m].kind == MaterialKind::Glazing) continue;
    const Rgb& rho = materials.reflectance[m];
    for (int c = 0; c < 3; ++c) {
      last[c] += model.patch_area[i] * rho[c] * p.last[i][c];
      before[c] += model.patch_area[i] * rho[c] * p.before[i][c];
      cap[c] = std::max(cap[c], rho[c]);
    }
  }
  Rgb decay;
  for (int c = 0; c < 3; ++c)
    decay[c] =
        before[c] > 0 ? std::clamp(last[c] / before[c], 0.0, std::min(cap[c], max_ratio)) : 0.0;
  return decay;
}

// Adds the tail to every receiver: the sum of the last two bounces decays by λ² every two
// bounces, so the rest is (S_D + S_{D−1})·λ²/(1 − λ²). Exact for a geometric series and for
// an alternating one (eigenvalues ±λ), and it keeps a closed furnace exact: B = E/(1 − ρ).
void add_tail(PartialSums* p, const Rgb& decay) {
  for (std::size_t i = 0; i < p->total.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double q = decay[c] * decay[c];
      p->total[i][c] += (p->last[i][c] + p->before[i][c]) * q / (1 - q);
    }
}

}  // namespace

Evaluation evaluate(const Model& model, const MaterialState& materials, const LightState& light,
                    const EvaluationOptions& options) {
  CA_CHECK_EQ(light.light_values.size(), model.equations.lights.size());
  const std::vector<Rgb> mono = monomial_values(model, materials);
  std::vector<Vec3> sensor_normals;
  for (const ModelSensor& s : model.sensors) sensor_normals.push_back(s.normal);
  const Equations& eq = model.equations;
  const int threads = options.threads;
  const std::vector<Rgb> patch_direct =
      direct_irradiance(eq.patches, model.patch_normal, light, mono, threads);
  const std::vector<Rgb> sensor_direct =
      direct_irradiance(eq.sensors, sensor_normals, light, mono, threads);
  // Every receiver's row on its own: the loops split over threads without changing a sum.
  auto gather_all = [&](const TransportRows& rows, const std::vector<Rgb>& reflected,
                        std::vector<Rgb>* out) {
    parallel_for(out->size(), threads, kReceiverChunk, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i)
        (*out)[i] = transport_gather(rows, i, reflected, mono);
    });
  };
  // The exact bounces: sweeps over the transport rows, each from the previous bounce.
  std::vector<std::vector<Rgb>> patch_exact, sensor_exact;
  if (eq.exact_bounces > 0) {
    CA_CHECK_EQ(model.patch_transport.offsets.size(), model.patch_count() + 1);
    CA_CHECK_EQ(model.sensor_transport.offsets.size(), model.sensors.size() + 1);
  }
  const std::vector<Rgb>* previous = &patch_direct;
  for (int d = 1; d <= eq.exact_bounces; ++d) {
    const std::vector<Rgb> reflected = reflected_light(model, materials, *previous);
    std::vector<Rgb> p(model.patch_count()), s(model.sensors.size());
    gather_all(model.patch_transport, reflected, &p);
    gather_all(model.sensor_transport, reflected, &s);
    patch_exact.push_back(std::move(p));
    sensor_exact.push_back(std::move(s));
    previous = &patch_exact.back();
  }
  PartialSums patches = evaluate_receivers(eq.patches, patch_direct, patch_exact, light, mono);
  PartialSums sensors = evaluate_receivers(eq.sensors, sensor_direct, sensor_exact, light, mono);
  if (options.tail_closure && model.equations.patches.bounce_groups >= 2) {
    // With transport rows, bounce D + 1 is one more exact sweep from bounce D: the tail
    // then starts from light that is already where the next reflection puts it.
    if (model.patch_transport.offsets.size() == model.patch_count() + 1 &&
        model.sensor_transport.offsets.size() == model.sensors.size() + 1) {
      const std::vector<Rgb> reflected = reflected_light(model, materials, patches.last);
      auto advance = [&](PartialSums* p, const TransportRows& rows) {
        std::vector<Rgb> next(p->total.size());
        gather_all(rows, reflected, &next);
        for (std::size_t i = 0; i < next.size(); ++i) {
          p->total[i] += next[i];
          p->before[i] = p->last[i];
          p->last[i] = next[i];
        }
      };
      advance(&patches, model.patch_transport);
      advance(&sensors, model.sensor_transport);
    }
    const Rgb decay = scene_decay(model, materials, patches, options.max_ratio);
    add_tail(&patches, decay);
    add_tail(&sensors, decay);
  }
  Evaluation out;
  out.patch_irradiance = std::move(patches.total);
  out.sensor_irradiance = std::move(sensors.total);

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
