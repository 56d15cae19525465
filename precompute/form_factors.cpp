#include "precompute/form_factors.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

#include "common/base/error.h"

namespace ca {

namespace {

// SplitMix64 (Steele, Lea, Flood 2014): tiny, fast and the same on every platform, unlike
// the standard distributions.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::size_t below(std::size_t n) {
    return std::min(n - 1, static_cast<std::size_t>(uniform() * static_cast<double>(n)));
  }

 private:
  std::uint64_t state_;
};

std::uint64_t patch_seed(std::uint64_t seed, PatchId patch) {
  Rng mix(seed ^ (0x632be59bd9b4e019ull * (static_cast<std::uint64_t>(patch.value) + 1)));
  return mix.next();
}

std::uint32_t reverse_bits(std::uint32_t k, int bits) {
  std::uint32_t r = 0;
  for (int b = 0; b < bits; ++b) r |= ((k >> b) & 1u) << (bits - 1 - b);
  return r;
}

// Jittered Hammersley points with a random digital shift in y (see the header).
std::vector<Vec2> stratified_square(std::uint32_t count, Rng& rng) {
  const int bits = std::bit_width(std::max<std::uint32_t>(count, 1) - 1);
  const std::uint32_t rows = 1u << bits;
  const std::uint32_t shift = static_cast<std::uint32_t>(rng.next()) & (rows - 1);
  std::vector<Vec2> points(count);
  for (std::uint32_t k = 0; k < count; ++k) {
    points[k].x = (k + rng.uniform()) / count;
    points[k].y = ((reverse_bits(k, bits) ^ shift) + rng.uniform()) / rows;
  }
  return points;
}

void shuffle(std::vector<Vec2>& v, Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.below(i)]);
}

// Heitz 2019: area-preserving, and it keeps square strata compact on the triangle.
Vec3 barycentric_from_square(Vec2 u) {
  double b0, b1;
  if (u.y > u.x) {
    b0 = u.x / 2;
    b1 = u.y - b0;
  } else {
    b1 = u.y / 2;
    b0 = u.x - b1;
  }
  return {b0, b1, 1 - b0 - b1};
}

// Shirley–Chiu concentric map, lifted to the hemisphere (Malley): cosine-weighted, z up.
Vec3 cosine_direction(Vec2 u) {
  const double a = 2 * u.x - 1;
  const double b = 2 * u.y - 1;
  double r = 0, phi = 0;
  if (a == 0 && b == 0) {
    r = 0;
  } else if (std::abs(a) > std::abs(b)) {
    r = a;
    phi = (kPi / 4) * (b / a);
  } else {
    r = b;
    phi = kPi / 2 - (kPi / 4) * (a / b);
  }
  const double x = r * std::cos(phi);
  const double y = r * std::sin(phi);
  return {x, y, std::sqrt(std::max(0.0, 1 - x * x - y * y))};
}

// Orthonormal basis around a unit normal (Duff et al. 2017), continuous except at n.z = 0's
// sign flip, which is harmless for sampling.
struct Frame {
  Vec3 t, b, n;
  explicit Frame(const Vec3& normal) : n(normal) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double c = n.x * n.y * a;
    t = {1 + sign * n.x * n.x * a, sign * c, -sign * n.x};
    b = {c, sign + n.y * n.y * a, -n.y};
  }
  Vec3 to_world(const Vec3& v) const { return v.x * t + v.y * b + v.z * n; }
};

struct Arrival {
  PatchId patch;  // invalid(): escaped
  GlazingSymbol glazing;
  auto operator<=>(const Arrival&) const = default;
};

}  // namespace

double FormFactorRow::sum() const {
  double s = 0;
  for (const FormFactorEntry& e : entries) s += e.value;
  return s;
}

double FormFactorRow::escaped_fraction() const {
  double s = 0;
  for (const EscapeEntry& e : escapes) s += e.fraction;
  return s;
}

double FormFactorRow::back_hit_fraction() const {
  return rays == 0 ? 0.0 : static_cast<double>(back_hits) / rays;
}

namespace {

// The row of a surface element: rays from point_at(u) (u: a stratified point of the unit
// square) in cosine-weighted directions about `normal`.
template <class PointAt>
FormFactorRow row_from(const RayScene& scene, const Vec3& normal, int rays, std::uint64_t seed,
                       PointAt point_at) {
  CA_CHECK_GT(rays, 0);
  CA_CHECK(std::abs(glm::length(normal) - 1) < 1e-9);
  const Frame frame(normal);
  const auto n = static_cast<std::uint32_t>(rays);
  Rng rng(seed);
  const std::vector<Vec2> points = stratified_square(n, rng);
  std::vector<Vec2> directions = stratified_square(n, rng);
  shuffle(directions, rng);

  FormFactorRow row;
  row.rays = n;
  std::vector<Arrival> arrivals;
  arrivals.reserve(n);
  for (std::uint32_t k = 0; k < n; ++k) {
    const Vec3 origin = point_at(points[k]);
    const Vec3 direction = frame.to_world(cosine_direction(directions[k]));
    TracedRay traced = scene.trace_through_glazing(scene.spawn_ray(origin, normal, direction));
    if (!traced.hit.escaped() && !traced.hit.front) {
      ++row.back_hits;
      continue;
    }
    arrivals.push_back({traced.hit.patch, std::move(traced.glazing)});
  }

  // Sorted, invalid() (escapes) last; equal keys are counted once with their multiplicity.
  std::sort(arrivals.begin(), arrivals.end());
  for (std::size_t i = 0; i < arrivals.size();) {
    std::size_t j = i;
    while (j < arrivals.size() && arrivals[j] == arrivals[i]) ++j;
    const double value = static_cast<double>(j - i) / n;
    if (arrivals[i].patch.valid()) {
      row.entries.push_back({arrivals[i].patch, std::move(arrivals[i].glazing), value});
    } else {
      row.escapes.push_back({std::move(arrivals[i].glazing), value});
    }
    i = j;
  }
  return row;
}

}  // namespace

FormFactorRow form_factor_row(const RayScene& scene, const PatchMesh& mesh, PatchId patch,
                              int rays, std::uint64_t seed) {
  CA_CHECK_LT(patch.value, mesh.size());
  const Patch& p = mesh[patch];
  const Vec3& a = mesh.vertices[p.vertices[0].value];
  const Vec3& b = mesh.vertices[p.vertices[1].value];
  const Vec3& c = mesh.vertices[p.vertices[2].value];
  return row_from(scene, p.normal, rays, patch_seed(seed, patch), [&](Vec2 u) {
    const Vec3 w = barycentric_from_square(u);
    return w.x * a + w.y * b + w.z * c;
  });
}

FormFactorRow form_factor_row_from_point(const RayScene& scene, const Vec3& point,
                                         const Vec3& normal, int rays, std::uint64_t seed) {
  return row_from(scene, normal, rays, seed, [&](Vec2) { return point; });
}

std::vector<FormFactorRow> compute_form_factors(const RayScene& scene, const PatchMesh& mesh,
                                                PatchId begin, PatchId end,
                                                const FormFactorOptions& options) {
  CA_CHECK_LE(begin.value, end.value);
  CA_CHECK_LE(end.value, mesh.size());
  CA_CHECK_EQ(scene.size(), mesh.size());
  std::vector<FormFactorRow> rows(end.value - begin.value);
  // Small chunks: patches differ a lot in cost (glazing, depth), so balance dynamically.
  parallel_for(rows.size(), options.threads, 8, [&](std::size_t first, std::size_t last) {
    for (std::size_t r = first; r < last; ++r) {
      const PatchId patch(begin.value + static_cast<PatchId::Value>(r));
      rows[r] = form_factor_row(scene, mesh, patch, options.rays_per_patch, options.seed);
    }
  });
  return rows;
}

std::vector<FormFactorRow> compute_form_factors(const RayScene& scene, const PatchMesh& mesh,
                                                const FormFactorOptions& options) {
  return compute_form_factors(scene, mesh, PatchId(0),
                              PatchId(static_cast<PatchId::Value>(mesh.size())), options);
}

FormFactorSummary summarize(const std::vector<FormFactorRow>& rows) {
  FormFactorSummary s;
  for (const FormFactorRow& row : rows) {
    s.rays += row.rays;
    s.back_hits += row.back_hits;
    s.entries += row.entries.size();
    if (row.back_hits > 0) ++s.patches_with_back_hits;
    s.escaped_rays += row.escaped_fraction() * row.rays;
  }
  return s;
}

}  // namespace ca
