// The estimator (docs/pathtrace.md, "Estimator"): unbiased Monte Carlo path tracing of the
// scene model with Lambertian surfaces, thin glazing (straight transmission τ, no reflection,
// no refraction: the precompute's convention), one-sided opaque surfaces and emitters, the
// environment of environment.h and isotropic point lights.
//
// One sample of the irradiance H at a point with normal n is
//     H ≈ D(x) + π L_in(ω),   ω cosine-distributed around n,
// with D the next-event estimate of the lights that are sampled explicitly (the sun disc,
// emitters by area, point lights) and L_in the radiance arriving along ω: the sky or the
// ground when ω leaves the scene, else τ·(L_e·w + ρ/π · H(y)) at the surface y it reaches,
// H(y) again one sample of the same kind. Emitters are reached both ways and weighted by the
// power heuristic (w); the sun only by its disc and the sky and ground only by ω, so nothing
// is counted twice. Paths end by Russian roulette (survival probability q, weight 1/q).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/evaluation/evaluator.h"
#include "common/scene/scene.h"
#include "precompute/pathtrace/environment.h"
#include "precompute/pathtrace/sampler.h"
#include "precompute/pathtrace/tracer_scene.h"

namespace ca::pathtrace {

// The material values of one run (the scene's, edited by the ca-eval flags).
struct SurfaceMaterials {
  std::vector<MaterialKind> kind;
  std::vector<Rgb> reflectance;       // opaque materials and emitters
  std::vector<double> transmittance;  // glazing
  std::vector<Rgb> exitance;          // emitters, lm/m² (scaled by --emitter)

  static SurfaceMaterials from(const Scene& scene, const MaterialState& state);
};

struct PointSource {
  Vec3 position;
  Rgb intensity;  // cd per channel: flux / 4π times the luminance-1 tint
  // Times this towards unit direction d (4π I(d) / Φ); null: isotropic.
  std::shared_ptr<const LuminaireDistribution> distribution;
};
std::vector<PointSource> point_sources(const Scene& scene);

struct IntegratorOptions {
  int roulette_depth = 3;          // surfaces before Russian roulette may end a path
  int max_glazing_crossings = 64;  // per segment; more is a bug (a pane hit over and over)
};

class Integrator {
 public:
  Integrator(const TracerScene& scene, SurfaceMaterials materials, const Environment& environment,
             std::vector<PointSource> lights, const IntegratorOptions& options = {});

  // One sample of the irradiance (lx per channel) arriving at `point` from the hemisphere of
  // unit `normal`. `point` may lie on a surface (it is lifted off it along `normal`).
  Rgb irradiance(const Vec3& point, const Vec3& normal, Sampler& sampler) const;

  // One sample of the luminance (cd/m² per channel) leaving surface triangle `triangle` at
  // `point` on its front: (M + ρ H) / π.
  Rgb surface_luminance(std::uint32_t triangle, const Vec3& point, Sampler& sampler) const;

  // One sample of the radiance (cd/m² per channel) a camera at `origin` sees along unit
  // `direction`: through glazing, emitters at full weight, the sky and the ground where the
  // ray escapes (the sun disc is not drawn), black on the back of an opaque surface.
  Rgb camera_radiance(const Vec3& origin, const Vec3& direction, Sampler& sampler) const;

  const TracerScene& scene() const { return scene_; }
  const SurfaceMaterials& materials() const { return materials_; }

 private:
  struct Segment {
    TracerScene::Hit hit;      // the first opaque triangle, or escaped
    double transmittance = 1;  // Π τ of the panes crossed before it
  };
  // Follows a ray through glazing to the first opaque triangle (within max_distance).
  Segment trace(const Vec3& origin, const Vec3& direction, double max_distance) const;
  // Π τ along the ray if nothing opaque lies within max_distance, else 0.
  double transmission(const Vec3& origin, const Vec3& direction, double max_distance) const;

  Rgb direct(const Vec3& point, const Vec3& normal, Sampler& sampler) const;
  Rgb sun(const Vec3& point, const Vec3& normal, Sampler& sampler) const;
  Rgb emitters(const Vec3& point, const Vec3& normal, Sampler& sampler) const;
  Rgb point_lights(const Vec3& point, const Vec3& normal) const;
  // Solid-angle density with which emitters() picks a direction to `triangle`'s point at
  // `distance` seen under `cos_emitter`.
  double emitter_pdf(std::uint32_t triangle, double distance, double cos_emitter) const;

  const TracerScene& scene_;
  SurfaceMaterials materials_;
  const Environment& environment_;
  std::vector<PointSource> lights_;
  IntegratorOptions options_;
  // Emitter triangles by area × luminance of their exitance: cumulative weights, and each
  // triangle's probability of being picked (0 for non-emitters).
  std::vector<std::uint32_t> emitter_triangles_;
  std::vector<double> emitter_cdf_;
  std::vector<double> pick_probability_;
};

}  // namespace ca::pathtrace
