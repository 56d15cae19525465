#include "viewer/cpu_display.h"

#include <algorithm>

#include "common/base/parallel.h"

namespace ca {

CpuDisplay::CpuDisplay(const Model& model)
    : model_(model),
      dome_(model.equations.sky_leaf_level),
      display_(std::max<std::size_t>(16, 16 * model.patch_count())),
      surface_(std::max<std::size_t>(16, 16 * model.patch_count())) {}

void CpuDisplay::update(const MaterialState& materials, const LightState& light,
                        std::uint64_t entry_budget) {
  if (IncrementalSolve::supports(model_)) {
    IncrementalOptions o;
    o.threads = options_.threads;
    if (!solve_)
      solve_ = std::make_unique<IncrementalSolve>(model_, materials, light, o);
    else
      solve_->edit(materials, light);
    solve_->propagate(entry_budget);
    evaluation_ = solve_->evaluation();
  } else {
    evaluation_ = evaluate(model_, materials, light, options_);
  }
  last_materials_ = materials;
  last_light_ = light;
  upload(materials, light);
}

bool CpuDisplay::refine(std::uint64_t entry_budget) {
  if (converged() || solve_->stats().exhausted) return false;
  solve_->propagate(entry_budget);
  evaluation_ = solve_->evaluation();
  upload(last_materials_, last_light_);
  return true;
}

namespace {
bool same_light_values(const LightState& a, const LightState& b) {
  return a.node_moment == b.node_moment && a.sky_tint == b.sky_tint &&
         a.sun_direction == b.sun_direction && a.sun_normal_lx == b.sun_normal_lx &&
         a.sun_tint == b.sun_tint && a.sun_nodes == b.sun_nodes && a.light_values == b.light_values;
}
}  // namespace

void CpuDisplay::upload(const MaterialState& materials, const LightState& light) {
  const std::size_t n = model_.patch_count();
  if (!sun_light_ || !same_light_values(*sun_light_, light) ||
      sun_transmittance_ != materials.transmittance) {
    through_ = glazing_view(model_, dome_, light, materials);
    // The direct sun of each patch (the sun's share of direct_sky_and_sun: the sky entries on
    // the sun's node chain), taken out of the display values: the renderer adds it per pixel.
    std::vector<char> on_sun_chain(dome_.size(), 0);
    for (SkyNodeId node : light.sun_nodes) on_sun_chain[node.value] = 1;
    const Rgb sun_normal = light.sun_tint * light.sun_normal_lx;
    const ReceiverEquations& eq = model_.equations.patches;
    const std::vector<Rgb> mono = monomial_values(model_, materials);
    sun_.assign(n, Rgb{});
    parallel_for(n, options_.threads, 256, [&](std::size_t begin, std::size_t end) {
      for (std::size_t p = begin; p < end; ++p) {
        const double cos_sun = glm::dot(model_.patch_normal[p], light.sun_direction);
        if (!(light.sun_normal_lx > 0 && cos_sun > 0)) continue;
        double share[3] = {0, 0, 0};
        for (std::uint64_t k = eq.sky_offsets[p]; k < eq.sky_offsets[p + 1]; ++k) {
          const SkyTreeEntry& e = eq.sky_entries[k];
          if (!on_sun_chain[e.node.value]) continue;
          const Rgb& mu = mono[e.monomial];
          share[0] += e.fraction * mu.r;
          share[1] += e.fraction * mu.g;
          share[2] += e.fraction * mu.b;
        }
        sun_[p] = Rgb(share[0], share[1], share[2]) * sun_normal * cos_sun;
      }
    });
    sun_light_ = light;
    sun_transmittance_ = materials.transmittance;
  }
  const std::vector<float> surface = patch_surface_values(model_, materials);
  std::vector<float> values(4 * n);
  for (std::size_t p = 0; p < n; ++p) {
    const Rgb rho(surface[4 * p], surface[4 * p + 1], surface[4 * p + 2]);
    const Rgb b = evaluation_.patch_radiosity[p] - rho * sun_[p] + through_[p];
    values[4 * p] = static_cast<float>(b.r);
    values[4 * p + 1] = static_cast<float>(b.g);
    values[4 * p + 2] = static_cast<float>(b.b);
    values[4 * p + 3] =
        static_cast<float>(evaluation_.patch_irradiance[p].luminance() - sun_[p].luminance());
  }
  if (!values.empty()) {
    display_.upload(0, values.size() * 4, values.data());
    surface_.upload(0, surface.size() * 4, surface.data());
  }
  display_sun_ = display_sun_of(light);
}

}  // namespace ca
