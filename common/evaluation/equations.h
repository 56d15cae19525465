// The symbolic radiosity equations (docs/method.md): what the precompute writes, the file stores
// and the evaluators read. Everything here is geometry-only; material values and the light
// state are applied at evaluation.
//
// Irradiance of a receiver (patch or sensor) i:
//
//   H_i = Σ_sky-tree  f · (n_i · M1[node]) · μ(τ)                 direct sky, full resolution
//       + E_sun · max(0, n_i · s) · V_i(s) · μ(τ)                  direct sun, from the tree
//       + Σ_d Σ_terms c_t · ℓ_l(t) · μ_k(t)                        bounce d = 0..D
//
// Bounce 0 holds the direct light of the ground, the emitters and the point lights; bounce
// d ≥ 1 the light that reached i after d reflections. Keeping the bounces apart gives the
// partial sums S_d that the geometric tail closure needs.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/base/types.h"

namespace ca {

// --- variables and monomials ---

enum class VariableKind : std::uint8_t { Reflectance = 0, Transmittance = 1 };

// An editable material property: ρ of a diffuse/emitter material or τ of a glazing.
struct Variable {
  MaterialId material;
  VariableKind kind = VariableKind::Reflectance;
};

// A product of variables, e.g. ρ_wall²·ρ_jamb·τ_glass: up to kMaxDegree factors, stored as
// sorted 1-based variable numbers (0 = empty slot) packed into one 64-bit word, so equal
// monomials have equal keys and multiplication is an insert.
class Monomial {
 public:
  static constexpr int kMaxDegree = 8;
  static constexpr int kMaxVariables = 255;

  constexpr Monomial() = default;
  static constexpr Monomial from_key(std::uint64_t key) { return Monomial(key); }

  constexpr std::uint64_t key() const { return key_; }
  int degree() const;
  // The factor in slot k (0-based variable index), k < degree().
  int factor(int k) const { return static_cast<int>((key_ >> (8 * k)) & 0xffu) - 1; }
  // This monomial times variable v; false if the degree would exceed kMaxDegree.
  bool times(int variable, Monomial* product) const;
  bool times(Monomial other, Monomial* product) const;
  // Value per channel for the given per-variable values.
  Rgb evaluate(const std::vector<Rgb>& variable_values) const;
  std::string str(const std::vector<std::string>& variable_names) const;

  constexpr auto operator<=>(const Monomial&) const = default;

 private:
  constexpr explicit Monomial(std::uint64_t key) : key_(key) {}
  std::uint64_t key_ = 0;  // slots from the low byte up, ascending, zero-padded
};

// --- light variables ---

enum class LightKind : std::uint8_t {
  SkyNode = 0,    // a transfer-level sky node (the sun is folded into the node holding it)
  Ground = 1,     // the ground below the horizon
  Emitter = 2,    // an emissive material; value = its exitance
  PointLight = 3  // a point light of the scene file; value = flux · colour / 4π (cd)
};

struct LightVariable {
  LightKind kind = LightKind::SkyNode;
  std::uint32_t ref = 0;  // sky node id / unused / material id / index into Scene::lights
};

// --- per-receiver equations (CSR over receivers) ---

// A node where a receiver's sky visibility tree stopped: fully visible node, or a leaf with
// its visible fraction, seen through the glazing of `monomial` (a τ product; empty if open).
struct SkyTreeEntry {
  SkyNodeId node;
  std::uint32_t monomial = 0;  // index into Equations::monomials
  float fraction = 0;          // visible fraction of the node, (0, 1]
};

struct Term {
  std::uint32_t light = 0;             // index into Equations::lights
  std::uint32_t monomial = 0;          // index into Equations::monomials
  std::array<float, 3> coefficient{};  // per channel: fixed materials on the path are folded in
};

// Equations of one receiver set (the patches, or the sensors).
struct ReceiverEquations {
  // sky_entries of receiver i: [sky_offsets[i], sky_offsets[i + 1])
  std::vector<std::uint64_t> sky_offsets{0};
  std::vector<SkyTreeEntry> sky_entries;

  // terms of receiver i and bounce d: [term_offsets[i * bounce_groups + d], ... + 1)
  int bounce_groups = 1;  // D + 1
  std::vector<std::uint64_t> term_offsets{0};
  std::vector<Term> terms;

  std::size_t size() const { return sky_offsets.size() - 1; }
  std::size_t group(std::size_t i, int d) const {
    return i * static_cast<std::size_t>(bounce_groups) + static_cast<std::size_t>(d);
  }
  std::uint64_t terms_begin(std::size_t i, int d) const { return term_offsets[group(i, d)]; }
  std::uint64_t terms_end(std::size_t i, int d) const { return term_offsets[group(i, d) + 1]; }
};

struct Equations {
  int sky_leaf_level = 6;
  int transfer_level = 2;
  // Bounces 1..exact_bounces are not stored as terms but evaluated exactly from the
  // transport rows, S_d,i = Σ_j F_ij · μ(τ) · ρ_j · H_j^(d−1), starting from every patch's
  // direct irradiance H^(0) (sky tree, sun, bounce-0 terms); their stored groups are empty.
  // Sunlit spots and sharp shadows then reflect exactly; the transfer-level approximation
  // of the sky and the sun starts at bounce exact_bounces + 1, where light is smooth.
  int exact_bounces = 0;
  std::vector<Variable> variables;
  std::vector<Monomial> monomials;  // index 0 is the empty monomial (value 1)
  std::vector<LightVariable> lights;
  ReceiverEquations patches;
  ReceiverEquations sensors;
};

}  // namespace ca
