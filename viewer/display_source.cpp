#include "viewer/display_source.h"

#include <array>
#include <cmath>
#include <map>

namespace ca {

std::vector<Rgb> glazing_view(const Model& t, const SkyDome& dome, const LightState& light,
                              const MaterialState& materials) {
  std::vector<Rgb> view(t.patch_count());
  std::map<std::array<long long, 3>, Rgb> by_normal;  // panes of one façade share a normal
  for (std::size_t p = 0; p < t.patch_count(); ++p) {
    const std::uint32_t mat = t.patch_material[p];
    if (t.materials[mat].kind != MaterialKind::Glazing) continue;
    const Vec3& n = t.patch_normal[p];
    const std::array<long long, 3> key{std::llround(n.x * 1e4), std::llround(n.y * 1e4),
                                       std::llround(n.z * 1e4)};
    auto it = by_normal.find(key);
    if (it == by_normal.end())
      it = by_normal
               .emplace(key, unobstructed_irradiance(dome, light, materials.ground_reflectance, n))
               .first;
    view[p] = it->second * materials.transmittance[mat];
  }
  return view;
}

DisplaySun display_sun_of(const LightState& light) {
  DisplaySun s;
  s.direction = light.sun_direction;
  s.normal_lx = light.sun_normal_lx > 0 ? light.sun_tint * light.sun_normal_lx : Rgb();
  s.sky_type = light.sky_type;
  s.sky_diffuse_horizontal_lx = light.diffuse_horizontal_lx;
  s.sky_tint = light.sky_tint;
  s.ground_radiance = light.ground_radiance;
  return s;
}

std::vector<float> patch_surface_values(const Model& t, const MaterialState& materials) {
  std::vector<float> v(4 * t.patch_count(), 0.0f);
  for (std::size_t p = 0; p < t.patch_count(); ++p) {
    const std::uint32_t m = t.patch_material[p];
    if (t.materials[m].kind == MaterialKind::Glazing) {
      v[4 * p + 3] = static_cast<float>(materials.transmittance[m]);
    } else {
      for (int c = 0; c < 3; ++c) v[4 * p + c] = static_cast<float>(materials.reflectance[m][c]);
    }
  }
  return v;
}

}  // namespace ca
