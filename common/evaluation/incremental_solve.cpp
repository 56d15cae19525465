#include "common/evaluation/incremental_solve.h"

#include <algorithm>
#include <cmath>

#include "common/base/error.h"
#include "common/base/parallel.h"
#include "common/colour/colour.h"

namespace ca {

namespace {

constexpr std::size_t kReceiverChunk = 256;
// No bound holds for a contraction of 1; a scene of perfect reflectors is bounded as if 0.999.
constexpr double kMaxDecay = 0.999;
// The white is the 95th percentile over at most this many patches (evenly strided).
constexpr std::size_t kWhiteSamples = 8192;
// Propagation goes down to this fraction of the tolerance.
constexpr double kTarget = 0.5;
// Propagation after an edit stops after reading this many times every transport entry: a
// room of perfect reflectors (ρ = 1, closed) never loses its light and would run forever, while
// a closed room at ρ 0.95 needs about 180 (ln 10⁻⁴ / ln 0.95) even at the slowest decay.
constexpr std::uint64_t kMaxSweeps = 1024;

bool same_light(const LightState& a, const LightState& b) {
  return a.node_moment == b.node_moment && a.sky_tint == b.sky_tint &&
         a.sun_direction == b.sun_direction && a.sun_normal_lx == b.sun_normal_lx &&
         a.sun_tint == b.sun_tint && a.sun_nodes == b.sun_nodes &&
         a.light_values == b.light_values && a.diffuse_horizontal_lx == b.diffuse_horizontal_lx &&
         a.sun_horizontal_lx == b.sun_horizontal_lx;
}

bool is_zero(const Rgb& c) { return c.r == 0 && c.g == 0 && c.b == 0; }

bool uses_variable(Monomial m, int variable) {
  for (int k = 0; k < m.degree(); ++k)
    if (m.factor(k) == variable) return true;
  return false;
}

std::vector<Vec3> sensor_normals(const Model& model) {
  std::vector<Vec3> normals;
  for (const ModelSensor& s : model.sensors) normals.push_back(s.normal);
  return normals;
}

}  // namespace

bool IncrementalSolve::supports(const Model& model) {
  const Equations& eq = model.equations;
  return model.patch_transport.offsets.size() == model.patch_count() + 1 &&
         model.sensor_transport.offsets.size() == model.sensors.size() + 1 &&
         eq.exact_bounces == eq.patches.bounce_groups - 1;
}

IncrementalSolve::IncrementalSolve(const Model& model, const MaterialState& materials,
                                   const LightState& light, const IncrementalOptions& options)
    : model_(model), options_(options), materials_(materials), light_(light) {
  const Equations& eq = model.equations;
  const std::size_t n = model.patch_count();
  if (model.patch_transport.offsets.size() != n + 1 ||
      model.sensor_transport.offsets.size() != model.sensors.size() + 1)
    throw InputError(model.scene_file +
                     ": the incremental solve needs the transport rows (precompute without "
                     "--no-transport-rows)");
  if (eq.exact_bounces != eq.patches.bounce_groups - 1)
    throw InputError(model.scene_file +
                     ": the incremental solve needs every bounce exact (--exact-bounces equal "
                     "to --bounces)");
  CA_CHECK_EQ(light.light_values.size(), eq.lights.size());
  mono_ = monomial_values(model, materials_);
  build_columns();
  set_reflectances();
  h0_ = direct_irradiance(eq.patches, model.patch_normal, light_, mono_, options_.threads);
  s0_ = direct_irradiance(eq.sensors, sensor_normals(model), light_, mono_, options_.threads);
  main_.x.assign(n, Rgb{});
  main_.r = h0_;
  main_.in_active.assign(n, 0);
  for (std::uint32_t i = 0; i < n; ++i)
    if (!is_zero(main_.r[i])) activate(main_, i);
  classify_panes();
  compute_white();
}

// ---- set-up ----

void IncrementalSolve::build_columns() {
  const std::size_t n = model_.patch_count();
  const TransportRows& rows = model_.patch_transport;
  std::vector<std::uint64_t> count(n + 1, 0);
  for (const TransportEntry& e : rows.entries) {
    CA_CHECK_LT(e.target, n);
    ++count[e.target + 1];
  }
  columns_.offsets.assign(n + 1, 0);
  for (std::size_t j = 0; j < n; ++j) columns_.offsets[j + 1] = columns_.offsets[j] + count[j + 1];
  columns_.entries.resize(rows.entries.size());
  std::vector<std::uint64_t> next(columns_.offsets.begin(), columns_.offsets.end() - 1);
  row_sum_.assign(n, Rgb{});
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint64_t k = rows.offsets[i]; k < rows.offsets[i + 1]; ++k) {
      TransportEntry e = rows.entries[k];
      for (int c = 0; c < 3; ++c) row_sum_[i][c] += e.factor[c];
      if (e.glazing != 0) glazed_entries_.push_back({i, k});
      const std::uint32_t j = e.target;
      e.target = i;  // in a column, the entry names the row it lights
      columns_.entries[next[j]++] = e;
    }
  material_patches_.assign(model_.materials.size(), {});
  for (std::uint32_t i = 0; i < n; ++i) material_patches_[model_.patch_material[i]].push_back(i);
  row_stamp_.assign(n, 0);
}

void IncrementalSolve::set_reflectances() {
  const std::size_t n = model_.patch_count();
  rho_.assign(n, Rgb{});
  std::vector<Rgb> worst_row(model_.materials.size());
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t m = model_.patch_material[i];
    if (model_.materials[m].kind == MaterialKind::Glazing) continue;
    rho_[i] = materials_.reflectance[m];
    for (int c = 0; c < 3; ++c) worst_row[m][c] = std::max(worst_row[m][c], row_sum_[i][c]);
  }
  decay_ = Rgb{};
  for (std::size_t m = 0; m < model_.materials.size(); ++m) {
    if (model_.materials[m].kind == MaterialKind::Glazing) continue;
    for (int c = 0; c < 3; ++c)
      decay_[c] = std::max(decay_[c], materials_.reflectance[m][c] * worst_row[m][c]);
  }
  for (int c = 0; c < 3; ++c) decay_[c] = std::min(decay_[c], kMaxDecay);
}

// A glazing is an exterior pane when its τ variable appears only alone (the monomial τ_g) and in
// no transport entry: then every patch's light is affine in τ_g.
void IncrementalSolve::classify_panes() {
  const Equations& eq = model_.equations;
  std::vector<std::uint8_t> in_transport(eq.monomials.size(), 0);
  for (const TransportRows* rows : {&model_.patch_transport, &model_.sensor_transport})
    for (const TransportEntry& e : rows->entries) in_transport[e.glazing] = 1;
  for (std::uint32_t m = 0; m < model_.materials.size(); ++m) {
    const ModelMaterial& mat = model_.materials[m];
    if (mat.kind != MaterialKind::Glazing || mat.transmittance_variable < 0) continue;
    PaneBasis pane;
    pane.material = m;
    pane.variable = mat.transmittance_variable;
    pane.exterior = true;
    std::vector<std::uint8_t> uses(eq.monomials.size(), 0);
    for (std::size_t k = 0; k < eq.monomials.size(); ++k) {
      if (!uses_variable(eq.monomials[k], pane.variable)) continue;
      uses[k] = 1;
      if (eq.monomials[k].degree() != 1 || in_transport[k]) pane.exterior = false;
    }
    const ReceiverEquations& p = eq.patches;
    for (std::uint32_t i = 0; i < model_.patch_count(); ++i) {
      bool lit = false;
      for (std::uint64_t k = p.sky_offsets[i]; k < p.sky_offsets[i + 1] && !lit; ++k)
        lit = uses[p.sky_entries[k].monomial] != 0;
      for (std::uint64_t k = p.terms_begin(i, 0); k < p.terms_end(i, 0) && !lit; ++k)
        lit = uses[p.terms[k].monomial] != 0;
      if (lit) pane.receivers.push_back(i);
    }
    panes_.push_back(std::move(pane));
  }
}

Rgb IncrementalSolve::radiosity(std::size_t i) const {
  const std::uint32_t m = model_.patch_material[i];
  const ModelMaterial& mat = model_.materials[m];
  Rgb b = rho_[i] * (main_.x[i] + main_.r[i]);
  if (mat.kind == MaterialKind::Emitter) b += mat.exitance * materials_.emitter_scale[m];
  return b;
}

void IncrementalSolve::compute_white() {
  const std::size_t n = model_.patch_count();
  const std::size_t stride = std::max<std::size_t>(1, n / kWhiteSamples);
  std::vector<double> luminance;
  for (std::size_t i = 0; i < n; i += stride) {
    if (model_.materials[model_.patch_material[i]].kind == MaterialKind::Glazing) continue;
    const Rgb b = radiosity(i);
    luminance.push_back(b.luminance());
  }
  white_ = 0;
  if (luminance.empty()) return;
  const std::size_t k = std::min(luminance.size() - 1, luminance.size() * 95 / 100);
  std::nth_element(luminance.begin(), luminance.begin() + static_cast<std::ptrdiff_t>(k),
                   luminance.end());
  white_ = luminance[k];
}

// ---- edits ----

void IncrementalSolve::activate(Unknowns& u, std::uint32_t i) const {
  if (u.in_active[i]) return;
  u.in_active[i] = 1;
  u.active.push_back(i);
}

void IncrementalSolve::mark_row(std::uint32_t i) {
  if (row_stamp_[i] == stamp_) return;
  row_stamp_[i] = stamp_;
  ++stats_.rows_touched;
}

void IncrementalSolve::edit(const MaterialState& materials, const LightState& light) {
  CA_CHECK_EQ(materials.reflectance.size(), model_.materials.size());
  stats_ = {};
  if (++stamp_ == 0) {  // the stamps wrapped: start them again
    std::fill(row_stamp_.begin(), row_stamp_.end(), 0);
    stamp_ = 1;
  }
  const MaterialState old = materials_;
  const bool light_changed = !same_light(light_, light);
  materials_ = materials;
  light_ = light;

  // The transmittances change T's glazed entries (with the old reflectances) ...
  const std::vector<Rgb> old_mono = mono_;
  mono_ = monomial_values(model_, materials_);
  seed_glazed_entries(old_mono);
  // ... then the reflectances change T's columns (with the new transmittances).
  for (std::uint32_t m = 0; m < model_.materials.size(); ++m)
    if (model_.materials[m].kind != MaterialKind::Glazing &&
        old.reflectance[m] != materials_.reflectance[m])
      seed_reflectance(m, old.reflectance[m]);
  set_reflectances();

  // The direct light: everything anew after a light change; else per changed glazing, through
  // its basis (an exterior pane) or on its receivers.
  const Equations& eq = model_.equations;
  if (light_changed) {
    for (PaneBasis& pane : panes_) pane.valid = false;
    seed_direct(
        direct_irradiance(eq.patches, model_.patch_normal, light_, mono_, options_.threads));
    s0_ = direct_irradiance(eq.sensors, sensor_normals(model_), light_, mono_, options_.threads);
  } else {
    bool sensors_stale = false;
    for (PaneBasis& pane : panes_) {
      const double delta =
          materials_.transmittance[pane.material] - old.transmittance[pane.material];
      if (delta == 0) continue;
      if (pane.exterior) {
        if (!pane.valid) build_pane(pane);
        apply_pane(pane, delta);
        continue;
      }
      std::vector<Rgb> h0 = h0_;
      for (std::uint32_t i : pane.receivers)
        h0[i] = receiver_direct_irradiance(eq.patches, i, model_.patch_normal[i], light_, mono_);
      seed_direct(h0);
      sensors_stale = true;
    }
    if (sensors_stale)
      s0_ = direct_irradiance(eq.sensors, sensor_normals(model_), light_, mono_, options_.threads);
  }
  compute_white();
}

void IncrementalSolve::seed_glazed_entries(const std::vector<Rgb>& old_mono) {
  const TransportRows& rows = model_.patch_transport;
  for (const auto& [patch, k] : glazed_entries_) {
    const auto i = patch;  // a copy: clang 14 cannot capture a structured binding
    const TransportEntry& e = rows.entries[k];
    const Rgb delta = mono_[e.glazing] - old_mono[e.glazing];
    if (is_zero(delta)) continue;
    ++stats_.entries;
    const Rgb f(e.factor[0], e.factor[1], e.factor[2]);
    auto seed = [&](Unknowns& u) {
      const Rgb change = f * delta * rho_[e.target] * u.x[e.target];
      if (is_zero(change)) return;
      u.r[i] += change;
      activate(u, i);
    };
    seed(main_);
    for (PaneBasis& pane : panes_)
      if (pane.valid) seed(pane.u);
  }
}

void IncrementalSolve::seed_reflectance(std::uint32_t material, const Rgb& old_rho) {
  const Rgb delta = materials_.reflectance[material] - old_rho;
  auto seed = [&](Unknowns& u) {
    for (std::uint32_t j : material_patches_[material]) {
      const Rgb shot = delta * u.x[j];
      if (is_zero(shot)) continue;
      for (std::uint64_t k = columns_.offsets[j]; k < columns_.offsets[j + 1]; ++k) {
        const TransportEntry& e = columns_.entries[k];
        const Rgb& mu = mono_[e.glazing];
        u.r[e.target] += Rgb(e.factor[0] * mu.r * shot.r, e.factor[1] * mu.g * shot.g,
                             e.factor[2] * mu.b * shot.b);
        activate(u, e.target);
      }
      stats_.entries += columns_.offsets[j + 1] - columns_.offsets[j];
      mark_row(j);
    }
  };
  seed(main_);
  for (PaneBasis& pane : panes_)
    if (pane.valid) seed(pane.u);
}

void IncrementalSolve::seed_direct(const std::vector<Rgb>& h0) {
  for (std::uint32_t i = 0; i < h0.size(); ++i) {
    const Rgb delta = h0[i] - h0_[i];
    if (is_zero(delta)) continue;
    main_.r[i] += delta;
    activate(main_, i);
  }
  h0_ = h0;
}

// The pane's direct light per unit τ (the direct light is affine in τ: the value at τ = 1
// less that at τ = 0), solved like the main system.
void IncrementalSolve::build_pane(PaneBasis& pane) {
  const Equations& eq = model_.equations;
  std::vector<Rgb> open = mono_, shut = mono_;
  for (std::size_t k = 0; k < eq.monomials.size(); ++k)
    if (uses_variable(eq.monomials[k], pane.variable)) {
      open[k] = Rgb::gray(1);
      shut[k] = Rgb{};
    }
  const std::size_t n = model_.patch_count();
  pane.u.x.assign(n, Rgb{});
  pane.u.r.assign(n, Rgb{});
  pane.u.in_active.assign(n, 0);
  pane.u.active.clear();
  pane.u.propagating = false;
  pane.h0.assign(pane.receivers.size(), Rgb{});
  for (std::size_t k = 0; k < pane.receivers.size(); ++k) {
    const std::uint32_t i = pane.receivers[k];
    const Vec3& normal = model_.patch_normal[i];
    pane.h0[k] = receiver_direct_irradiance(eq.patches, i, normal, light_, open) -
                 receiver_direct_irradiance(eq.patches, i, normal, light_, shut);
    pane.u.r[i] = pane.h0[k];
    if (!is_zero(pane.h0[k])) activate(pane.u, pane.receivers[k]);
  }
  const std::vector<Vec3> normals = sensor_normals(model_);
  const std::vector<Rgb> s_open = direct_irradiance(eq.sensors, normals, light_, open, 1);
  const std::vector<Rgb> s_shut = direct_irradiance(eq.sensors, normals, light_, shut, 1);
  pane.s0.resize(s_open.size());
  for (std::size_t k = 0; k < s_open.size(); ++k) pane.s0[k] = s_open[k] - s_shut[k];
  pane.valid = true;
}

// x += Δτ·b and r += Δτ·r_b keep r = H_direct + T·x − x exactly, with H_direct += Δτ·h0_b.
void IncrementalSolve::apply_pane(PaneBasis& pane, double delta_tau) {
  propagate_unknowns(pane.u, std::numeric_limits<std::uint64_t>::max());
  for (std::size_t k = 0; k < pane.receivers.size(); ++k)
    h0_[pane.receivers[k]] += pane.h0[k] * delta_tau;
  for (std::size_t k = 0; k < s0_.size(); ++k) s0_[k] += pane.s0[k] * delta_tau;
  const std::size_t n = model_.patch_count();
  for (std::uint32_t i = 0; i < n; ++i) {
    main_.x[i] += pane.u.x[i] * delta_tau;
    if (is_zero(pane.u.r[i])) continue;
    main_.r[i] += pane.u.r[i] * delta_tau;
    activate(main_, i);
  }
}

// ---- propagation ----

// The largest bound contribution of any active patch, and every active patch's own; drops the
// patches with nothing left and shoots those that reflect nothing (their light stays).
double IncrementalSolve::unshot_max(Unknowns& u, std::vector<double>* weight) const {
  Rgb factor;
  for (int c = 0; c < 3; ++c) factor[c] = decay_[c] / (1 - decay_[c]);
  double largest = 0;
  std::size_t kept = 0;
  weight->clear();
  for (std::size_t k = 0; k < u.active.size(); ++k) {
    const std::uint32_t j = u.active[k];
    const Rgb& r = u.r[j];
    const Rgb& rho = rho_[j];
    double w = 0;
    for (int c = 0; c < 3; ++c) w = std::max(w, std::abs(rho[c] * r[c]) * factor[c]);
    if (w == 0) {  // nothing to reflect: the residual is exact as it stands
      u.x[j] += r;
      u.r[j] = Rgb{};
      u.in_active[j] = 0;
      continue;
    }
    u.active[kept++] = j;
    weight->push_back(w);
    largest = std::max(largest, w);
  }
  u.active.resize(kept);
  return largest;
}

bool IncrementalSolve::propagate(std::uint64_t entry_budget) {
  return propagate_unknowns(main_, entry_budget);
}

bool IncrementalSolve::propagate_unknowns(Unknowns& u, std::uint64_t entry_budget) {
  const std::size_t n = model_.patch_count();
  const TransportRows& rows = model_.patch_transport;
  const std::uint64_t total = rows.entries.size();
  const std::uint64_t start = stats_.entries;
  std::vector<double> weight;
  std::vector<std::uint32_t> block;
  // Converged within the tolerance is left alone; once propagating, it goes down to half of it,
  // so that small edits after (a τ drag's Δτ·r_b) stay within the tolerance without a round.
  // (`propagating` carries that across calls, so that any split into calls ends alike.)
  if (!u.propagating && unshot_max(u, &weight) <= options_.tolerance * white_) return true;
  u.propagating = true;
  while (true) {
    const double largest = unshot_max(u, &weight);
    if (largest <= kTarget * options_.tolerance * white_) {
      u.propagating = false;
      return true;
    }
    if (stats_.entries - start >= entry_budget) return false;
    if (stats_.entries >= kMaxSweeps * total) {
      stats_.exhausted = true;
      return false;
    }
    // The block: every active patch within block_fraction of the largest, in index order.
    block.clear();
    std::uint64_t cost = 0;
    for (std::size_t k = 0; k < u.active.size(); ++k)
      if (weight[k] >= options_.block_fraction * largest) {
        const std::uint32_t j = u.active[k];
        block.push_back(j);
        cost += columns_.offsets[j + 1] - columns_.offsets[j];
      }
    std::sort(block.begin(), block.end());
    ++stats_.rounds;
    if (static_cast<double>(cost) <= options_.gather_share * static_cast<double>(total)) {
      // Few columns: shoot them one after another (serial, so in a fixed order).
      for (std::uint32_t j : block) {
        const Rgb shot = u.r[j] * options_.overshoot;
        u.x[j] += shot;
        u.r[j] = u.r[j] * (1 - options_.overshoot);
        const Rgb reflected = rho_[j] * shot;
        for (std::uint64_t k = columns_.offsets[j]; k < columns_.offsets[j + 1]; ++k) {
          const TransportEntry& e = columns_.entries[k];
          const Rgb& mu = mono_[e.glazing];
          u.r[e.target] += Rgb(e.factor[0] * mu.r * reflected.r, e.factor[1] * mu.g * reflected.g,
                               e.factor[2] * mu.b * reflected.b);
          activate(u, e.target);
        }
        mark_row(j);
      }
      stats_.entries += cost;
      continue;
    }
    // Many: one gather over every row, each row summed on its own (any thread count).
    std::vector<Rgb> reflected(n);
    for (std::uint32_t j : block) {
      const Rgb shot = u.r[j] * options_.overshoot;
      reflected[j] = rho_[j] * shot;
      u.x[j] += shot;
      u.r[j] = u.r[j] * (1 - options_.overshoot);
    }
    parallel_for(n, options_.threads, kReceiverChunk, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i)
        u.r[i] += transport_gather(rows, i, reflected, mono_);
    });
    for (std::uint32_t i = 0; i < n; ++i) {
      if (!is_zero(u.r[i])) activate(u, i);
      mark_row(i);
    }
    stats_.entries += total;
    ++stats_.gathers;
  }
}

bool IncrementalSolve::converged() const {
  const Rgb b = error_bound();
  return !main_.propagating && std::max({b.r, b.g, b.b}) <= options_.tolerance * white_;
}

// ---- results ----

Rgb IncrementalSolve::error_bound() const {
  Rgb largest;
  for (std::uint32_t j : main_.active)
    for (int c = 0; c < 3; ++c)
      largest[c] = std::max(largest[c], std::abs(rho_[j][c] * main_.r[j][c]));
  Rgb bound;
  for (int c = 0; c < 3; ++c) bound[c] = largest[c] * decay_[c] / (1 - decay_[c]);
  return bound;
}

double IncrementalSolve::delta_e_bound(std::size_t max_patches) const {
  if (!(white_ > 0)) return 0;
  const Rgb bound = error_bound();
  if (is_zero(bound)) return 0;
  const std::size_t n = model_.patch_count();
  const std::size_t stride = std::max<std::size_t>(1, n / std::max<std::size_t>(1, max_patches));
  double worst = 0;
  for (std::size_t i = 0; i < n; i += stride) {
    if (model_.materials[model_.patch_material[i]].kind == MaterialKind::Glazing) continue;
    const Rgb b = radiosity(i);
    const Lab at = linear_to_lab(b / white_);
    // Every corner of the box of colours the bound allows (light is never negative).
    for (int corner = 0; corner < 8; ++corner) {
      Rgb other;
      for (int c = 0; c < 3; ++c)
        other[c] = std::max(0.0, b[c] + ((corner >> c) & 1 ? bound[c] : -bound[c]));
      worst = std::max(worst, ciede2000(at, linear_to_lab(other / white_)));
    }
  }
  return worst;
}

Evaluation IncrementalSolve::evaluation() const {
  const std::size_t n = model_.patch_count();
  Evaluation out;
  out.patch_irradiance.resize(n);
  out.patch_radiosity.resize(n);
  std::vector<Rgb> reflected(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.patch_irradiance[i] = main_.x[i] + main_.r[i];
    const std::uint32_t m = model_.patch_material[i];
    const ModelMaterial& mat = model_.materials[m];
    if (mat.kind == MaterialKind::Glazing) continue;
    reflected[i] = rho_[i] * out.patch_irradiance[i];
    out.patch_radiosity[i] = reflected[i];
    if (mat.kind == MaterialKind::Emitter)
      out.patch_radiosity[i] += mat.exitance * materials_.emitter_scale[m];
  }
  out.sensor_irradiance.resize(model_.sensors.size());
  for (std::size_t s = 0; s < model_.sensors.size(); ++s)
    out.sensor_irradiance[s] =
        s0_[s] + transport_gather(model_.sensor_transport, s, reflected, mono_);
  return out;
}

}  // namespace ca
