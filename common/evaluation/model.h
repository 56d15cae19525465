// Everything one precompute produces, in memory: the patches, the materials and variables,
// the sensors, the symbolic equations and the transport rows the exact reference needs. The
// HDF5 file (common/file/model_file.h) stores exactly this; the evaluators read it.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "common/base/types.h"
#include "common/evaluation/equations.h"
#include "common/scene/scene.h"

namespace ca {

// A material as the evaluators need it: its default values and whether it is a variable.
struct ModelMaterial {
  std::string name;
  MaterialKind kind = MaterialKind::Diffuse;
  bool editable = true;
  Rgb reflectance;                  // default (scene file) value
  double transmittance = 0;         // glazing
  Rgb exitance;                     // emitter, lm/m²
  int reflectance_variable = -1;    // index into Equations::variables, -1 if none
  int transmittance_variable = -1;  // glazing only
  double area_m2 = 0;
  std::uint32_t patch_count = 0;
};

struct ModelPointLight {
  std::string name;
  Vec3 position;
  double flux_lm = 0;
  Rgb colour{1, 1, 1};  // luminance 1
};

struct ModelSensor {
  std::string name;
  Vec3 position;
  Vec3 normal;
};

// A receiver's exact transport row, for ca-reference: the fraction of its cosine-weighted
// hemisphere that lands on opaque patch `target` after crossing the glazing of `glazing`
// (an index into Equations::monomials of τ variables) and with fixed glazing folded in.
struct TransportEntry {
  std::uint32_t target = 0;
  std::uint32_t glazing = 0;
  std::array<float, 3> factor{};
};

struct TransportRows {
  std::vector<std::uint64_t> offsets{0};  // rows of receiver i: [offsets[i], offsets[i + 1])
  std::vector<TransportEntry> entries;
};

struct Model {
  // Provenance: the scene file, a hash of its inputs, the settings and the report (JSON).
  std::string scene_file;
  std::string scene_hash;
  std::string settings_json;
  std::string report_json;

  Site site;
  double ground_reflectance = 0.2;
  bool ground_editable = true;

  // Geometry (world frame: x east, y north, z up, metres).
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> patch_vertices;
  std::vector<std::uint32_t> patch_material;
  std::vector<double> patch_area;
  std::vector<Vec3> patch_normal;
  std::vector<Vec3> patch_centroid;

  std::vector<ModelMaterial> materials;
  std::vector<ModelPointLight> point_lights;
  std::vector<ModelSensor> sensors;

  Equations equations;

  TransportRows patch_transport;  // for the exact reference
  TransportRows sensor_transport;

  std::size_t patch_count() const { return patch_area.size(); }
};

}  // namespace ca
