// Counter-based random numbers: every sample of every receiver (sensor, probe, pixel) has its
// own stream, a pure function of (seed, what, index, sample), so results are the same for any
// thread count and any order of work.
#pragma once

#include <cstdint>

#include "common/base/types.h"

namespace ca::pathtrace {

// What a stream belongs to: keeps the streams of a sensor and of a probe with the same index
// apart.
enum class StreamKind : std::uint64_t { Sensor = 1, Probe = 2, Pixel = 3 };

class Sampler {
 public:
  Sampler(std::uint64_t seed, StreamKind kind, std::uint64_t index, std::uint64_t sample);
  // Uniform in [0, 1).
  double next();
  Vec2 next2() { return {next(), next()}; }

 private:
  std::uint64_t key_;
  std::uint64_t counter_ = 0;
};

// SplitMix64's finaliser: a bijection of 64 bits with full avalanche.
std::uint64_t mix64(std::uint64_t x);

// Unit direction around unit `n`, cosine-weighted (pdf cos θ / π), from two uniforms.
Vec3 cosine_direction(const Vec3& n, const Vec2& u);
// Unit direction inside the cone of half-angle acos(cos_max) around unit `axis`, uniform in
// solid angle (pdf 1 / (2π (1 − cos_max))).
Vec3 cone_direction(const Vec3& axis, double cos_max, const Vec2& u);
// A point of the triangle a b c, uniform in area.
Vec3 triangle_point(const Vec3& a, const Vec3& b, const Vec3& c, const Vec2& u);

}  // namespace ca::pathtrace
