#include "precompute/pathtrace/sampler.h"

#include <algorithm>
#include <cmath>

namespace ca::pathtrace {

std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

Sampler::Sampler(std::uint64_t seed, StreamKind kind, std::uint64_t index, std::uint64_t sample)
    : key_(mix64(mix64(mix64(seed) ^ static_cast<std::uint64_t>(kind)) ^ index) ^
           mix64(sample * 0xd1b54a32d192ed03ull)) {}

double Sampler::next() {
  const std::uint64_t bits = mix64(key_ ^ mix64(++counter_));
  return static_cast<double>(bits >> 11) * (1.0 / 9007199254740992.0);  // 53 bits
}

namespace {

// Two unit vectors completing unit n to a right-handed frame (Duff et al. 2017).
void frame(const Vec3& n, Vec3* t, Vec3* b) {
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double c = n.x * n.y * a;
  *t = Vec3(1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x);
  *b = Vec3(c, sign + n.y * n.y * a, -n.y);
}

}  // namespace

Vec3 cosine_direction(const Vec3& n, const Vec2& u) {
  const double r = std::sqrt(u.x), phi = 2 * kPi * u.y;
  const double z = std::sqrt(std::max(0.0, 1 - u.x));
  Vec3 t, b;
  frame(n, &t, &b);
  return glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * z);
}

Vec3 cone_direction(const Vec3& axis, double cos_max, const Vec2& u) {
  const double z = 1 - u.x * (1 - cos_max);
  const double r = std::sqrt(std::max(0.0, 1 - z * z)), phi = 2 * kPi * u.y;
  Vec3 t, b;
  frame(axis, &t, &b);
  return glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + axis * z);
}

Vec3 triangle_point(const Vec3& a, const Vec3& b, const Vec3& c, const Vec2& u) {
  const double s = std::sqrt(u.x);
  return a * (1 - s) + b * (s * (1 - u.y)) + c * (s * u.y);
}

}  // namespace ca::pathtrace
