// Small value types shared by every library: vectors, colours and typed ids.
#pragma once

#include <cstdint>
#include <functional>
#include <glm/glm.hpp>
#include <limits>

namespace ca {

// Geometry is in double: patches of 1 mm sit next to 100 m walls and buildings sit at
// UTM-sized offsets, where float loses the millimetres.
using Vec3 = glm::dvec3;
using Vec2 = glm::dvec2;

// Linear-sRGB (D65) triple: a reflectance, a radiance or an illuminance per channel.
// A distinct type so that a colour is never passed where a direction is meant.
struct Rgb {
  double r = 0, g = 0, b = 0;

  constexpr Rgb() = default;
  constexpr Rgb(double red, double green, double blue) : r(red), g(green), b(blue) {}
  static constexpr Rgb gray(double v) { return {v, v, v}; }

  constexpr double operator[](int c) const { return c == 0 ? r : (c == 1 ? g : b); }
  constexpr double& operator[](int c) { return c == 0 ? r : (c == 1 ? g : b); }

  // Photometric luminance weight of linear sRGB (ITU-R BT.709 primaries, D65).
  constexpr double luminance() const { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }
  constexpr double max_component() const { return r > g ? (r > b ? r : b) : (g > b ? g : b); }

  constexpr Rgb operator+(const Rgb& o) const { return {r + o.r, g + o.g, b + o.b}; }
  constexpr Rgb operator-(const Rgb& o) const { return {r - o.r, g - o.g, b - o.b}; }
  constexpr Rgb operator*(const Rgb& o) const { return {r * o.r, g * o.g, b * o.b}; }
  constexpr Rgb operator*(double s) const { return {r * s, g * s, b * s}; }
  constexpr Rgb operator/(double s) const { return {r / s, g / s, b / s}; }
  constexpr Rgb& operator+=(const Rgb& o) {
    r += o.r;
    g += o.g;
    b += o.b;
    return *this;
  }
  constexpr Rgb& operator*=(double s) {
    r *= s;
    g *= s;
    b *= s;
    return *this;
  }
  constexpr bool operator==(const Rgb&) const = default;
};
constexpr Rgb operator*(double s, const Rgb& c) { return c * s; }

// A typed index: PatchId, MaterialId and SkyNodeId are different types, so one can't be
// passed for another. `invalid()` marks "none".
template <class Tag>
struct Id {
  using Value = std::uint32_t;
  Value value = std::numeric_limits<Value>::max();

  constexpr Id() = default;
  constexpr explicit Id(Value v) : value(v) {}
  static constexpr Id invalid() { return Id(); }
  constexpr bool valid() const { return value != std::numeric_limits<Value>::max(); }
  constexpr auto operator<=>(const Id&) const = default;
};

using PatchId = Id<struct PatchTag>;
using MaterialId = Id<struct MaterialTag>;
using SkyNodeId = Id<struct SkyNodeTag>;
using VertexId = Id<struct VertexTag>;
using FaceId = Id<struct FaceTag>;
using SensorId = Id<struct SensorTag>;
using LightId = Id<struct LightTag>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegree = kPi / 180.0;

}  // namespace ca

template <class Tag>
struct std::hash<ca::Id<Tag>> {
  std::size_t operator()(ca::Id<Tag> id) const noexcept {
    return std::hash<std::uint32_t>{}(id.value);
  }
};
