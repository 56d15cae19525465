#include "precompute/pathtrace/integrator.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/base/error.h"

namespace ca::pathtrace {

namespace {

double power_heuristic(double chosen, double other) {
  const double a = chosen * chosen, b = other * other;
  return a + b > 0 ? a / (a + b) : 0.0;
}

}  // namespace

SurfaceMaterials SurfaceMaterials::from(const Scene& scene, const MaterialState& state) {
  SurfaceMaterials m;
  CA_CHECK_EQ(state.reflectance.size(), scene.materials.size());
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const Material& mat = scene.materials[i];
    m.kind.push_back(mat.kind);
    m.reflectance.push_back(mat.kind == MaterialKind::Glazing ? Rgb() : state.reflectance[i]);
    m.transmittance.push_back(mat.kind == MaterialKind::Glazing ? state.transmittance[i] : 0.0);
    m.exitance.push_back(mat.kind == MaterialKind::Emitter ? mat.exitance * state.emitter_scale[i]
                                                           : Rgb());
  }
  return m;
}

std::vector<PointSource> point_sources(const Scene& scene) {
  std::vector<PointSource> out;
  for (const PointLight& l : scene.lights) {
    const double lum = l.colour.luminance();
    const Rgb tint = lum > 0 ? l.colour / lum : Rgb(1, 1, 1);
    out.push_back({l.position, tint * (l.flux_lm / (4 * kPi)), l.distribution});
  }
  return out;
}

Integrator::Integrator(const TracerScene& scene, SurfaceMaterials materials,
                       const Environment& environment, std::vector<PointSource> lights,
                       const IntegratorOptions& options)
    : scene_(scene),
      materials_(std::move(materials)),
      environment_(environment),
      lights_(std::move(lights)),
      options_(options),
      pick_probability_(scene.size(), 0.0) {
  double total = 0;
  for (std::uint32_t t = 0; t < scene.size(); ++t) {
    const std::uint32_t m = scene.material(t).value;
    CA_CHECK_LT(m, materials_.kind.size());
    if (materials_.kind[m] != MaterialKind::Emitter) continue;
    const double w = scene.area(t) * materials_.exitance[m].luminance();
    if (!(w > 0)) continue;
    total += w;
    emitter_triangles_.push_back(t);
    emitter_cdf_.push_back(total);
  }
  for (std::size_t k = 0; k < emitter_triangles_.size(); ++k) {
    const double before = k == 0 ? 0.0 : emitter_cdf_[k - 1];
    pick_probability_[emitter_triangles_[k]] = (emitter_cdf_[k] - before) / total;
  }
  for (double& c : emitter_cdf_) c /= total;
}

Integrator::Segment Integrator::trace(const Vec3& origin, const Vec3& direction,
                                      double max_distance) const {
  Segment s;
  Vec3 from = origin;
  double left = max_distance, travelled = 0;
  for (int crossings = 0;; ++crossings) {
    CA_CHECK_LE(crossings, options_.max_glazing_crossings);
    const TracerScene::Hit hit = scene_.closest(from, direction, left);
    if (hit.escaped()) return s;
    const std::uint32_t m = scene_.material(hit.triangle).value;
    if (materials_.kind[m] != MaterialKind::Glazing) {
      s.hit = hit;
      s.hit.distance = travelled + hit.distance;
      return s;
    }
    s.transmittance *= materials_.transmittance[m];
    if (s.transmittance <= 0) {
      s.hit = hit;  // an opaque pane: treat as a blocker with nothing behind
      s.hit.front = false;
      return s;
    }
    // Continue just beyond the pane (its offset, along the ray).
    const Vec3 at = from + direction * hit.distance;
    const double skip = 4 * scene_.offset(at);
    from = at + direction * skip;
    left -= hit.distance + skip;
    travelled += hit.distance + skip;
    if (left <= 0) return s;
  }
}

double Integrator::transmission(const Vec3& origin, const Vec3& direction,
                                double max_distance) const {
  const Segment s = trace(origin, direction, max_distance);
  return s.hit.escaped() ? s.transmittance : 0.0;
}

Rgb Integrator::sun(const Vec3& point, const Vec3& normal, Sampler& sampler) const {
  if (!environment_.has_sun()) return {};
  const Vec3 d =
      cone_direction(environment_.sun_direction(), environment_.sun_cos_radius(), sampler.next2());
  const double c = glm::dot(normal, d);
  if (c <= 0) return {};
  const double tau =
      transmission(scene_.lift(point, normal), d, std::numeric_limits<double>::infinity());
  // L_sun · Ω · cos / (pdf · Ω) with L_sun = E_n / Ω: E_n cos per sample.
  return environment_.sun_normal_rgb() * (c * tau);
}

double Integrator::emitter_pdf(std::uint32_t triangle, double distance, double cos_emitter) const {
  const double p = pick_probability_[triangle];
  if (p <= 0 || cos_emitter <= 0) return 0;
  return p / scene_.area(triangle) * distance * distance / cos_emitter;
}

Rgb Integrator::emitters(const Vec3& point, const Vec3& normal, Sampler& sampler) const {
  if (emitter_triangles_.empty()) return {};
  const double u = sampler.next();
  const Vec2 uv = sampler.next2();
  const auto it = std::upper_bound(emitter_cdf_.begin(), emitter_cdf_.end(), u);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - emitter_cdf_.begin()),
                                              emitter_triangles_.size() - 1);
  const std::uint32_t t = emitter_triangles_[k];
  const auto c = scene_.corners(t);
  const Vec3 y = triangle_point(c[0], c[1], c[2], uv);
  const Vec3 from = scene_.lift(point, normal);
  const Vec3 v = y - from;
  const double distance = glm::length(v);
  if (!(distance > 0)) return {};
  const Vec3 d = v / distance;
  const double cos_r = glm::dot(normal, d);
  const double cos_e = -glm::dot(scene_.normal(t), d);
  if (cos_r <= 0 || cos_e <= 0) return {};  // behind the receiver, or the emitter faces away
  const double stop = distance * (1 - 1e-7) - 2 * scene_.offset(y);
  if (stop <= 0) return {};
  const double tau = transmission(from, d, stop);
  if (tau <= 0) return {};
  const double pdf_light = emitter_pdf(t, distance, cos_e);
  const double pdf_bsdf = cos_r / kPi;
  const Rgb radiance = materials_.exitance[scene_.material(t).value] / kPi;
  return radiance * (tau * cos_r / pdf_light * power_heuristic(pdf_light, pdf_bsdf));
}

Rgb Integrator::point_lights(const Vec3& point, const Vec3& normal) const {
  Rgb sum;
  const Vec3 from = scene_.lift(point, normal);
  for (const PointSource& l : lights_) {
    const Vec3 v = l.position - from;
    const double d2 = glm::dot(v, v);
    if (!(d2 > 0)) continue;
    const double distance = std::sqrt(d2);
    const Vec3 d = v / distance;
    const double c = glm::dot(normal, d);
    if (c <= 0) continue;
    const double tau = transmission(from, d, distance);
    const double shape = l.distribution ? l.distribution->relative(-d) : 1.0;
    if (tau > 0) sum += l.intensity * (shape * c * tau / d2);
  }
  return sum;
}

Rgb Integrator::direct(const Vec3& point, const Vec3& normal, Sampler& sampler) const {
  return sun(point, normal, sampler) + emitters(point, normal, sampler) +
         point_lights(point, normal);
}

Rgb Integrator::irradiance(const Vec3& point, const Vec3& normal, Sampler& sampler) const {
  Rgb total;
  Rgb beta(1, 1, 1);  // weight of the irradiance at the current vertex
  Vec3 x = point, n = normal;
  for (int depth = 0;; ++depth) {
    total += beta * direct(x, n, sampler);
    const Vec3 d = cosine_direction(n, sampler.next2());
    const Segment s = trace(scene_.lift(x, n), d, std::numeric_limits<double>::infinity());
    if (s.hit.escaped()) {
      total += beta * environment_.sky_or_ground(d) * (kPi * s.transmittance);
      break;
    }
    if (!s.hit.front) break;  // the back of an opaque surface absorbs
    const std::uint32_t t = s.hit.triangle;
    const std::uint32_t m = scene_.material(t).value;
    const Vec3 y = scene_.lift(x, n) + d * s.hit.distance;
    if (materials_.kind[m] == MaterialKind::Emitter) {
      const double cos_e = -glm::dot(scene_.normal(t), d);
      const double w = power_heuristic(glm::dot(n, d) / kPi, emitter_pdf(t, s.hit.distance, cos_e));
      total += beta * materials_.exitance[m] * (s.transmittance * w);  // π · (M/π) · w
    }
    beta = beta * materials_.reflectance[m] * s.transmittance;
    if (depth + 1 >= options_.roulette_depth) {
      const double q = std::min(0.95, beta.max_component());
      if (!(q > 0) || sampler.next() >= q) break;
      beta *= 1 / q;
    } else if (!(beta.max_component() > 0)) {
      break;
    }
    x = y;
    n = scene_.normal(t);
  }
  return total;
}

Rgb Integrator::surface_luminance(std::uint32_t triangle, const Vec3& point,
                                  Sampler& sampler) const {
  const std::uint32_t m = scene_.material(triangle).value;
  const Rgb& rho = materials_.reflectance[m];
  Rgb h;
  if (rho.max_component() > 0) h = irradiance(point, scene_.normal(triangle), sampler);
  return (materials_.exitance[m] + rho * h) / kPi;
}

Rgb Integrator::camera_radiance(const Vec3& origin, const Vec3& direction, Sampler& sampler) const {
  const Segment s = trace(origin, direction, std::numeric_limits<double>::infinity());
  if (s.hit.escaped()) return environment_.sky_or_ground(direction) * s.transmittance;
  if (!s.hit.front) return {};
  const Vec3 y = origin + direction * s.hit.distance;
  return surface_luminance(s.hit.triangle, y, sampler) * s.transmittance;
}

}  // namespace ca::pathtrace
