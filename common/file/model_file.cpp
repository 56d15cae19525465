// Reading and validating a model file (common/file/model_file.h): ModelFile, read_model(),
// and the checks the writer makes too (model_file_internal.h).
#include "common/file/model_file.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "common/file/model_file_internal.h"

namespace ca {

using namespace model_file_detail;

namespace {

namespace fs = std::filesystem;

}  // namespace

namespace model_file_detail {

// --- failures -----------------------------------------------------------------------------

// Every value below `limit`; `what` names what the values count ("monomials").
void check_below(const Complaint& complain, std::string_view dataset,
                 std::span<const std::uint32_t> values, std::uint64_t first_row,
                 std::uint64_t limit, std::string_view what) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] >= limit)
      complain(dataset, "row " + str(first_row + i) + " is " + str(values[i]) + ", but there are " +
                            str(limit) + " " + std::string(what));
  }
}

// Rows [first_row, first_row + values.size()) of an offsets array of `rows` rows that must
// start at 0, never decrease and end at `end` (the row count of `target`). `previous` carries
// the last value between blocks.
void check_offsets_block(const Complaint& complain, std::string_view dataset,
                         std::span<const std::uint64_t> values, std::uint64_t first_row,
                         std::uint64_t rows, std::uint64_t end, std::string_view target,
                         std::uint64_t* previous) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::uint64_t row = first_row + i;
    const std::uint64_t v = values[i];
    if (row == 0 && v != 0) complain(dataset, "row 0 is " + str(v) + ": offsets start at 0");
    if (row > 0 && v < *previous)
      complain(dataset, "row " + str(row) + " is " + str(v) + ", below row " + str(row - 1) + " (" +
                            str(*previous) + "): offsets must not decrease");
    if (v > end || (row + 1 == rows && v != end))
      complain(dataset, "row " + str(row) + " is " + str(v) + ", but " + std::string(target) +
                            " has " + str(end) + " rows" +
                            (row + 1 == rows ? " (the last offset must equal it)" : ""));
    *previous = v;
  }
}

// A whole in-memory offsets array.
void check_offsets(const Complaint& complain, std::string_view dataset,
                   std::span<const std::uint64_t> values, std::uint64_t end,
                   std::string_view target) {
  std::uint64_t previous = 0;
  check_offsets_block(complain, dataset, values, 0, values.size(), end, target, &previous);
}

std::string monomial_problem(std::uint64_t key, std::uint64_t variables) {
  unsigned previous = 0;
  bool ended = false;
  for (int k = 0; k < Monomial::kMaxDegree; ++k) {
    const unsigned slot = static_cast<unsigned>((key >> (8 * k)) & 0xffu);
    if (slot == 0) {
      ended = true;
    } else if (ended) {
      return "has a factor after an empty slot";
    } else if (slot < previous) {
      return "has its factors out of order";
    } else if (slot > variables) {
      return "has factor " + str(slot - 1) + ", but there are " + str(variables) + " variables";
    }
    previous = std::max(previous, slot);
  }
  return {};
}

// --- checks shared by the writer and the reader -------------------------------------------

void check_variable_ref(const Complaint& complain, const Model& model, std::string_view dataset,
                        std::size_t m, int v, VariableKind kind) {
  const auto& variables = model.equations.variables;
  if (v == -1) return;
  if (v < -1 || static_cast<std::size_t>(v) >= variables.size())
    complain(dataset, "row " + str(m) + " is " + std::to_string(v) + ", but there are " +
                          str(variables.size()) + " variables (-1: none)");
  const Variable& var = variables[static_cast<std::size_t>(v)];
  if (var.material.value != m || var.kind != kind)
    complain(dataset, "row " + str(m) + " is variable " + std::to_string(v) +
                          ", which is not this material's " +
                          (kind == VariableKind::Reflectance ? "reflectance" : "transmittance"));
}

void check_lights(const Complaint& complain, const Model& model) {
  const Equations& eq = model.equations;
  const std::uint64_t first = first_node(eq.transfer_level);
  const std::uint64_t end = first_node(eq.transfer_level + 1);
  for (std::size_t i = 0; i < eq.lights.size(); ++i) {
    const LightVariable& light = eq.lights[i];
    const std::string row = "row " + str(i) + " is ";
    switch (light.kind) {
      case LightKind::SkyNode:
        if (light.ref < first || light.ref >= end)
          complain("/lights/ref", row + "sky node " + str(light.ref) +
                                      ", not a node of transfer level " +
                                      std::to_string(eq.transfer_level) + " (" + str(first) + ".." +
                                      str(end - 1) + ")");
        break;
      case LightKind::Ground:
        break;
      case LightKind::Emitter:
        if (light.ref >= model.materials.size() ||
            model.materials[light.ref].kind != MaterialKind::Emitter)
          complain("/lights/ref", row + "material " + str(light.ref) + ", which is not an emitter");
        break;
      case LightKind::PointLight:
        if (light.ref >= model.point_lights.size())
          complain("/lights/ref", row + str(light.ref) + ", but there are " +
                                      str(model.point_lights.size()) + " point lights");
        break;
    }
  }
}

// Everything but the per-receiver rows: indices between the tables.
void check_tables(const Complaint& complain, const Model& model) {
  const Equations& eq = model.equations;
  if (eq.sky_leaf_level < 0 || eq.sky_leaf_level > kMaxLeafLevel)
    complain("/equations", "sky_leaf_level " + std::to_string(eq.sky_leaf_level) +
                               " is not in 0.." + std::to_string(kMaxLeafLevel));
  if (eq.transfer_level < 0 || eq.transfer_level > eq.sky_leaf_level)
    complain("/equations", "transfer_level " + std::to_string(eq.transfer_level) +
                               " is not in 0..sky_leaf_level (" +
                               std::to_string(eq.sky_leaf_level) + ")");
  for (std::size_t p = 0; p < model.patch_vertices.size(); ++p) {
    for (std::uint32_t v : model.patch_vertices[p]) {
      if (v >= model.vertices.size())
        complain("/geometry/patch_vertices", "row " + str(p) + " has vertex " + str(v) +
                                                 ", but there are " + str(model.vertices.size()) +
                                                 " vertices");
    }
  }
  check_below(complain, "/geometry/patch_material", model.patch_material, 0, model.materials.size(),
              "materials");
  for (std::size_t m = 0; m < model.materials.size(); ++m) {
    const ModelMaterial& material = model.materials[m];
    check_variable_ref(complain, model, "/materials/reflectance_variable", m,
                       material.reflectance_variable, VariableKind::Reflectance);
    check_variable_ref(complain, model, "/materials/transmittance_variable", m,
                       material.transmittance_variable, VariableKind::Transmittance);
  }
  if (eq.variables.size() > static_cast<std::size_t>(Monomial::kMaxVariables))
    complain("/variables/material", str(eq.variables.size()) + " variables, at most " +
                                        std::to_string(Monomial::kMaxVariables) +
                                        " fit a monomial");
  for (std::size_t v = 0; v < eq.variables.size(); ++v) {
    if (eq.variables[v].material.value >= model.materials.size())
      complain("/variables/material", "row " + str(v) + " is " +
                                          str(eq.variables[v].material.value) + ", but there are " +
                                          str(model.materials.size()) + " materials");
  }
  for (std::size_t k = 0; k < eq.monomials.size(); ++k) {
    const std::string problem = monomial_problem(eq.monomials[k].key(), eq.variables.size());
    if (!problem.empty()) complain("/monomials/key", "row " + str(k) + " " + problem);
  }
  if (!eq.monomials.empty() && eq.monomials[0].key() != 0)
    complain("/monomials/key", "row 0 must be the empty monomial (key 0)");
  check_lights(complain, model);
}

// What a sky node id must be below, for messages.
std::string dome_nodes(int leaf_level) {
  return "sky nodes in a dome of leaf level " + std::to_string(leaf_level);
}

// Local rows of a range about to be written: offsets consistent with its entries.
void check_local_offsets(const Complaint& complain, const std::string& dataset,
                         std::span<const std::uint64_t> offsets, std::uint64_t expected_size,
                         std::uint64_t entries, std::string_view target) {
  if (offsets.size() != expected_size)
    complain(dataset, str(offsets.size()) + " offsets, expected " + str(expected_size));
  check_offsets(complain, dataset, offsets, entries, target);
}

}  // namespace model_file_detail

// --- reading ------------------------------------------------------------------------------

namespace {

// --- values: every float finite, and inside its range where it has one -------------------

struct ValueRange {
  double low = -std::numeric_limits<double>::infinity();
  double high = std::numeric_limits<double>::infinity();
  bool open_low = false;  // (low, high] instead of [low, high]
  const char* text = "";  // "[0, 1]", for messages; "" when any finite value will do
};
constexpr ValueRange kFinite{};
constexpr ValueRange kUnit{0, 1, false, "[0, 1]"};
constexpr ValueRange kFraction{0, 1, true, "(0, 1]"};
constexpr ValueRange kNonNegative{0, std::numeric_limits<double>::infinity(), false, "0 or more"};
constexpr ValueRange kPositive{0, std::numeric_limits<double>::infinity(), true, "above 0"};
// Metres from the model's origin: 10,000 km. Anything beyond is damage, not a building.
constexpr ValueRange kCoordinate{-1e7, 1e7, false, "[-1e7, 1e7] m"};
constexpr ValueRange kLatitude{-90, 90, false, "[-90, 90] degrees"};
constexpr ValueRange kLongitude{-180, 180, false, "[-180, 180] degrees"};
constexpr ValueRange kTimezone{-14, 14, false, "[-14, 14] hours"};

std::string value_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// `values` are rows [first_row, ...) of `per_row` values each.
template <class T>
void check_values(const Complaint& complain, std::string_view dataset, std::span<const T> values,
                  std::uint64_t first_row, std::size_t per_row, const ValueRange& range) {
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double v = static_cast<double>(values[i]);
    const bool finite = std::isfinite(v);
    if (finite && (range.open_low ? v > range.low : v >= range.low) && v <= range.high) continue;
    const std::string where = "row " + str(first_row + i / per_row) +
                              (per_row > 1 ? " column " + str(i % per_row) : std::string()) +
                              " is " + value_text(v);
    complain(dataset, where + (finite ? ", outside " + std::string(range.text)
                                      : ": values must be finite numbers"));
  }
}
template <class T>
void check_values(const Complaint& complain, std::string_view dataset, const std::vector<T>& values,
                  std::size_t per_row, const ValueRange& range) {
  check_values(complain, dataset, std::span<const T>(values), 0, per_row, range);
}

// Unit vectors (normals), as the writer stores them: length 1 within float rounding.
void check_unit_vectors(const Complaint& complain, std::string_view dataset,
                        const std::vector<double>& flat_values) {
  check_values(complain, dataset, flat_values, 3, ValueRange{-1, 1, false, "[-1, 1]"});
  for (std::size_t i = 0; 3 * i + 2 < flat_values.size(); ++i) {
    const double length =
        std::hypot(flat_values[3 * i], flat_values[3 * i + 1], flat_values[3 * i + 2]);
    if (std::abs(length - 1) > 1e-3)
      complain(dataset,
               "row " + str(i) + " has length " + value_text(length) + ", not a unit vector");
  }
}

std::vector<Vec3> vec3s(const std::vector<double>& flat_values) {
  std::vector<Vec3> out(flat_values.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = Vec3(flat_values[3 * i], flat_values[3 * i + 1], flat_values[3 * i + 2]);
  return out;
}

Rgb rgb_at(const std::vector<double>& flat_values, std::size_t i) {
  return {flat_values[3 * i], flat_values[3 * i + 1], flat_values[3 * i + 2]};
}

}  // namespace

ModelFile::ModelFile(const std::filesystem::path& path) : path_(path) {
  try {
    open_checked();
    read_layout();
    read_tables();
    check_offsets();
  } catch (const h5::Error& e) {
    refuse(e.what());
  }
}

void ModelFile::refuse(const std::string& message) const {
  throw InputError(FileLoc{path_.string(), 0}, message);
}

void ModelFile::open_checked() {
  std::error_code ec;
  if (!fs::is_regular_file(path_, ec)) refuse("no such file");
  h5::init_library();
  const htri_t is_hdf5 = H5Fis_hdf5(path_.string().c_str());
  if (is_hdf5 < 0) (void)h5::error_stack();  // clears it; the open below says what is wrong
  if (is_hdf5 == 0) refuse("not an HDF5 file, so not a Colored Architecture radiosity file");
  try {
    file_ = h5::File::open(path_);
  } catch (const h5::Error& e) {
    refuse(std::string("cannot be opened as HDF5 (truncated or damaged?): ") + e.what());
  }
  const std::string kind = "not a Colored Architecture radiosity file";
  if (!file_.has_attribute("format")) refuse(kind + " (its root has no \"format\" attribute)");
  std::string format;
  try {
    format = file_.string_attribute("format");
  } catch (const h5::Error&) {
    refuse(kind + " (its \"format\" attribute is not a string)");
  }
  if (format != kModelFormat) refuse(kind + " (its format is \"" + format + "\")");
  if (!file_.has_attribute("format_version")) refuse("no \"format_version\" attribute on /");
  const std::int64_t version = file_.attribute<std::int64_t>("format_version");
  if (version != kModelFormatVersion)
    refuse("file format version " + std::to_string(version) + ", but this program reads version " +
           std::to_string(kModelFormatVersion) +
           " (write it again with this version's ca-precompute)");
  if (h5::superblock_version(file_.id()) < 2)
    refuse("its HDF5 metadata carries no checksums (superblock version " +
           std::to_string(h5::superblock_version(file_.id())) + "), which version " +
           std::to_string(kModelFormatVersion) +
           " files always have: damaged, or not written by ca-precompute");
  if (!file_.has_attribute("complete") || file_.attribute<std::int64_t>("complete") != 1)
    refuse("incomplete: its root lacks complete = 1, so the run that wrote it did not finish");
}

void ModelFile::read_layout() {
  auto rows = [&](const std::string& path) -> std::uint64_t {
    return file_.open_dataset(path).rows();
  };
  auto small_int = [&](const h5::Object& object, std::string_view name, std::int64_t low,
                       std::int64_t high) {
    const std::int64_t v = object.attribute<std::int64_t>(name);
    if (v < low || v > high)
      refuse(object.path() + ": attribute " + std::string(name) + " is " + std::to_string(v) +
             ", not in " + std::to_string(low) + ".." + std::to_string(high));
    return static_cast<int>(v);
  };
  ModelLayout& l = layout_;
  l.vertices = rows("/geometry/vertices");
  l.patches = rows("/geometry/patch_vertices");
  l.materials = rows("/materials/name");
  l.variables = rows("/variables/material");
  l.monomials = rows("/monomials/key");
  l.lights = rows("/lights/kind");
  l.point_lights = rows("/point_lights/name");
  l.sensors = rows("/sensors/name");
  const h5::Group equations = file_.open_group("/equations");
  l.sky_leaf_level = small_int(equations, "sky_leaf_level", 0, kMaxLeafLevel);
  l.transfer_level = small_int(equations, "transfer_level", 0, l.sky_leaf_level);
  l.exact_bounces = small_int(equations, "exact_bounces", 0, kMaxBounceGroups - 1);
  l.transport = file_.kind("/transport") == h5::Kind::Group;
  if (l.exact_bounces > 0 && !l.transport)
    refuse("/equations: exact_bounces is " + std::to_string(l.exact_bounces) +
           " but the file has no /transport rows");
  for (Receivers which : kReceiverSets) {
    ReceiverLayout& r = l.receivers(which);
    r.receivers = which == Receivers::Patches ? l.patches : l.sensors;
    r.bounce_groups = small_int(file_.open_dataset(eq_path(which, "term_offsets")), "bounce_groups",
                                1, kMaxBounceGroups);
    r.sky_entries = rows(eq_path(which, "sky_node"));
    r.terms = rows(eq_path(which, "term_light"));
    if (l.transport) r.transport_entries = rows(tr_path(which, "target"));
  }
  for (const Spec& spec : dataset_specs(l)) {
    const h5::Dataset d = file_.open_dataset(spec.path);
    const std::vector<hsize_t> shape = d.shape();
    const std::vector<hsize_t> expected = spec_dims(spec);
    if (shape != expected)
      refuse(spec.path + ": shape " + shape_text(shape) + ", expected " + shape_text(expected) +
             (spec.rows_are.empty() ? "" : " (rows: " + spec.rows_are + ")"));
    check_storage(d);
  }
}

// Before anything of a dataset's size is allocated: its size is below a limit, and the bytes
// stored in the file can hold it (deflate packs at most about 1032:1), so damaged dimensions
// are refused instead of allocating without bound.
void ModelFile::check_storage(const h5::Dataset& d) const {
  constexpr double kMaxBytes = 64.0 * (1ull << 30);  // per dataset; bigger is damage
  constexpr double kMaxDeflateRatio = 1100;
  const h5::Handle type = d.stored_type();
  const double element_bytes = static_cast<double>(H5Tget_size(type.id()));
  const double logical = static_cast<double>(d.element_count()) * element_bytes;
  const double stored = static_cast<double>(d.storage_bytes());
  auto mib = [](double bytes) { return value_text(bytes / (1 << 20)) + " MiB"; };
  if (logical > kMaxBytes)
    refuse(d.path() + ": " + mib(logical) + " of data, more than the " + mib(kMaxBytes) +
           " a dataset may hold (damaged dimensions?)");
  const double room = d.is_compressed() ? kMaxDeflateRatio * stored + (1 << 16) : stored;
  if (logical > room && logical > (1 << 20))
    refuse(d.path() + ": " + mib(logical) + " of data but only " + mib(stored) +
           " stored in the file (damaged dimensions or a truncated file)");
}

namespace {

void read_provenance_and_site(const h5::File& f, const Complaint& complain, Model& m) {
  m.scene_file = f.read_text("/provenance/scene_file");
  m.scene_hash = f.read_text("/provenance/scene_hash");
  m.settings_json = f.read_text("/provenance/settings");
  m.report_json = f.read_text("/provenance/report");
  const h5::Group site = f.open_group("/site");
  m.site.latitude = site.attribute<double>("latitude");
  m.site.longitude = site.attribute<double>("longitude");
  m.site.timezone = site.attribute<double>("timezone");
  m.site.elevation = site.attribute<double>("elevation");
  m.ground_reflectance = site.attribute<double>("ground_reflectance");
  check_values(complain, "/site latitude", std::span<const double>(&m.site.latitude, 1), 0, 1,
               kLatitude);
  check_values(complain, "/site longitude", std::span<const double>(&m.site.longitude, 1), 0, 1,
               kLongitude);
  check_values(complain, "/site timezone", std::span<const double>(&m.site.timezone, 1), 0, 1,
               kTimezone);
  check_values(complain, "/site elevation", std::span<const double>(&m.site.elevation, 1), 0, 1,
               kCoordinate);
  check_values(complain, "/site ground_reflectance",
               std::span<const double>(&m.ground_reflectance, 1), 0, 1, kUnit);
  const std::int64_t editable = site.attribute<std::int64_t>("ground_editable");
  if (editable != 0 && editable != 1)
    complain("/site", "ground_editable is " + std::to_string(editable) + ", not 0 or 1");
  m.ground_editable = editable == 1;
}

void read_geometry(const h5::File& f, const Complaint& complain, Model& m) {
  const std::vector<double> vertices = f.read<double>("/geometry/vertices");
  check_values(complain, "/geometry/vertices", vertices, 3, kCoordinate);
  m.vertices = vec3s(vertices);
  const std::vector<std::uint32_t> corners = f.read<std::uint32_t>("/geometry/patch_vertices");
  m.patch_vertices.resize(corners.size() / 3);
  for (std::size_t p = 0; p < m.patch_vertices.size(); ++p)
    std::copy_n(&corners[3 * p], 3, m.patch_vertices[p].begin());
  m.patch_material = f.read<std::uint32_t>("/geometry/patch_material");
  m.patch_area = f.read<double>("/geometry/patch_area");
  check_values(complain, "/geometry/patch_area", m.patch_area, 1, kPositive);
  const std::vector<double> normals = f.read<double>("/geometry/patch_normal");
  check_unit_vectors(complain, "/geometry/patch_normal", normals);
  m.patch_normal = vec3s(normals);
  const std::vector<double> centroids = f.read<double>("/geometry/patch_centroid");
  check_values(complain, "/geometry/patch_centroid", centroids, 3, kCoordinate);
  m.patch_centroid = vec3s(centroids);
}

// A u8 column whose values must be below `count`; `names` lists them for the message.
std::vector<std::uint8_t> read_enum(const h5::File& f, const Complaint& complain,
                                    const std::string& dataset, unsigned count,
                                    std::string_view names) {
  std::vector<std::uint8_t> values = f.read<std::uint8_t>(dataset);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] >= count)
      complain(dataset,
               "row " + str(i) + " is " + str(values[i]) + ", not one of " + std::string(names));
  }
  return values;
}

void read_materials(const h5::File& f, const Complaint& complain, Model& m) {
  const std::vector<std::string> names = f.read_strings("/materials/name");
  const auto kinds =
      read_enum(f, complain, "/materials/kind", 3, "0 diffuse, 1 glazing, 2 emitter");
  const auto editable = read_enum(f, complain, "/materials/editable", 2, "0, 1");
  const auto reflectance = f.read<double>("/materials/reflectance");
  const auto transmittance = f.read<double>("/materials/transmittance");
  const auto exitance = f.read<double>("/materials/exitance");
  const auto refl_var = f.read<std::int32_t>("/materials/reflectance_variable");
  const auto trans_var = f.read<std::int32_t>("/materials/transmittance_variable");
  const auto area = f.read<double>("/materials/area_m2");
  check_values(complain, "/materials/reflectance", reflectance, 3, kUnit);
  check_values(complain, "/materials/transmittance", transmittance, 1, kUnit);
  check_values(complain, "/materials/exitance", exitance, 3, kNonNegative);
  check_values(complain, "/materials/area_m2", area, 1, kNonNegative);
  const auto patch_count = f.read<std::uint32_t>("/materials/patch_count");
  constexpr std::array<MaterialKind, 3> kKinds{MaterialKind::Diffuse, MaterialKind::Glazing,
                                               MaterialKind::Emitter};
  m.materials.resize(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    m.materials[i] = {
        names[i],         kKinds[kinds[i]],    editable[i] == 1, rgb_at(reflectance, i),
        transmittance[i], rgb_at(exitance, i), refl_var[i],      trans_var[i],
        area[i],          patch_count[i]};
  }
}

// Variables, monomials and light variables.
void read_symbols(const h5::File& f, const Complaint& complain, Equations& eq) {
  const auto var_material = f.read<std::uint32_t>("/variables/material");
  const auto var_kind =
      read_enum(f, complain, "/variables/kind", 2, "0 reflectance, 1 transmittance");
  eq.variables.resize(var_material.size());
  for (std::size_t i = 0; i < eq.variables.size(); ++i)
    eq.variables[i] = {MaterialId(var_material[i]), static_cast<VariableKind>(var_kind[i])};
  for (std::uint64_t key : f.read<std::uint64_t>("/monomials/key"))
    eq.monomials.push_back(Monomial::from_key(key));
  const auto light_kind =
      read_enum(f, complain, "/lights/kind", 4, "0 sky node, 1 ground, 2 emitter, 3 point light");
  const auto light_ref = f.read<std::uint32_t>("/lights/ref");
  eq.lights.resize(light_kind.size());
  for (std::size_t i = 0; i < eq.lights.size(); ++i)
    eq.lights[i] = {static_cast<LightKind>(light_kind[i]), light_ref[i]};
}

void read_points(const h5::File& f, const Complaint& complain, Model& m) {
  const std::vector<std::string> light_names = f.read_strings("/point_lights/name");
  const std::vector<double> light_position = f.read<double>("/point_lights/position");
  check_values(complain, "/point_lights/position", light_position, 3, kCoordinate);
  const auto position = vec3s(light_position);
  const auto flux = f.read<double>("/point_lights/flux_lm");
  check_values(complain, "/point_lights/flux_lm", flux, 1, kNonNegative);
  const auto colour = f.read<double>("/point_lights/colour");
  check_values(complain, "/point_lights/colour", colour, 3, kNonNegative);
  for (std::size_t i = 0; i < light_names.size(); ++i)
    m.point_lights.push_back({light_names[i], position[i], flux[i], rgb_at(colour, i)});

  const std::vector<std::string> sensor_names = f.read_strings("/sensors/name");
  const std::vector<double> sensor_positions = f.read<double>("/sensors/position");
  check_values(complain, "/sensors/position", sensor_positions, 3, kCoordinate);
  const auto sensor_position = vec3s(sensor_positions);
  const std::vector<double> sensor_normals = f.read<double>("/sensors/normal");
  check_unit_vectors(complain, "/sensors/normal", sensor_normals);
  const auto sensor_normal = vec3s(sensor_normals);
  for (std::size_t i = 0; i < sensor_names.size(); ++i)
    m.sensors.push_back({sensor_names[i], sensor_position[i], sensor_normal[i]});
}

}  // namespace

void ModelFile::read_tables() {
  const Complaint complain(path_.string(), true);
  read_provenance_and_site(file_, complain, tables_);
  read_geometry(file_, complain, tables_);
  read_materials(file_, complain, tables_);
  Equations& eq = tables_.equations;
  eq.sky_leaf_level = layout_.sky_leaf_level;
  eq.transfer_level = layout_.transfer_level;
  eq.exact_bounces = layout_.exact_bounces;
  read_symbols(file_, complain, eq);
  eq.patches.bounce_groups = layout_.patch_rows.bounce_groups;
  eq.sensors.bounce_groups = layout_.sensor_rows.bounce_groups;
  read_points(file_, complain, tables_);
  check_tables(complain, tables_);
}

void ModelFile::check_offsets() const {
  const Complaint complain(path_.string(), true);
  auto check = [&](const std::string& dataset, std::uint64_t end, const std::string& target) {
    const h5::Dataset d = file_.open_dataset(dataset);
    const std::uint64_t rows = d.rows();
    std::vector<std::uint64_t> block;
    std::uint64_t previous = 0;
    for (std::uint64_t first = 0; first < rows; first += kReadBlock) {
      block.resize(std::min(kReadBlock, rows - first));
      read_rows(dataset, first, std::span<std::uint64_t>(block));
      check_offsets_block(complain, dataset, block, first, rows, end, target, &previous);
    }
  };
  for (Receivers which : kReceiverSets) {
    const ReceiverLayout& r = layout_.receivers(which);
    check(eq_path(which, "sky_offsets"), r.sky_entries, eq_path(which, "sky_node"));
    check(eq_path(which, "term_offsets"), r.terms, eq_path(which, "term_light"));
    if (layout_.transport)
      check(tr_path(which, "offsets"), r.transport_entries, tr_path(which, "target"));
  }
}

std::uint64_t ModelFile::receiver_count(Receivers which) const {
  return layout_.receivers(which).receivers;
}
int ModelFile::bounce_groups(Receivers which) const {
  return layout_.receivers(which).bounce_groups;
}
std::uint64_t ModelFile::sky_entry_count(Receivers which) const {
  return layout_.receivers(which).sky_entries;
}
std::uint64_t ModelFile::term_count(Receivers which) const {
  return layout_.receivers(which).terms;
}
std::uint64_t ModelFile::transport_entry_count(Receivers which) const {
  return layout_.transport ? layout_.receivers(which).transport_entries : 0;
}

void ModelFile::read_offsets(const std::string& dataset, std::uint64_t first,
                             std::span<std::uint64_t> out) const {
  read_rows(dataset, first, out);
}

template <class T>
void ModelFile::read_rows(const std::string& dataset, std::uint64_t first, std::span<T> out) const {
  try {
    file_.open_dataset(dataset).read_rows_into(first, out);
  } catch (const h5::Error& e) {  // damaged chunks, rows the file does not have
    refuse(e.what());
  }
}

void ModelFile::read_sky_offsets(Receivers which, std::uint64_t first,
                                 std::span<std::uint64_t> out) const {
  read_offsets(eq_path(which, "sky_offsets"), first, out);
}
void ModelFile::read_term_offsets(Receivers which, std::uint64_t first,
                                  std::span<std::uint64_t> out) const {
  read_offsets(eq_path(which, "term_offsets"), first, out);
}
void ModelFile::read_transport_offsets(Receivers which, std::uint64_t first,
                                       std::span<std::uint64_t> out) const {
  CA_CHECK(layout_.transport);
  read_offsets(tr_path(which, "offsets"), first, out);
}

void ModelFile::read_sky_fields(Receivers which, std::uint64_t first, std::span<std::uint32_t> node,
                                std::span<std::uint32_t> monomial,
                                std::span<float> fraction) const {
  CA_CHECK_EQ(monomial.size(), node.size());
  CA_CHECK_EQ(fraction.size(), node.size());
  const Complaint complain(path_.string(), true);
  const std::string node_path = eq_path(which, "sky_node");
  const std::string monomial_path = eq_path(which, "sky_monomial");
  read_rows(node_path, first, node);
  read_rows(monomial_path, first, monomial);
  read_rows(eq_path(which, "sky_fraction"), first, fraction);
  check_below(complain, node_path, node, first, sky_node_count(layout_.sky_leaf_level),
              dome_nodes(layout_.sky_leaf_level));
  check_values(complain, eq_path(which, "sky_fraction"), std::span<const float>(fraction), first, 1,
               kFraction);
  check_below(complain, monomial_path, monomial, first, layout_.monomials, "monomials");
}

void ModelFile::read_term_fields(Receivers which, std::uint64_t first,
                                 std::span<std::uint32_t> light, std::span<std::uint32_t> monomial,
                                 std::span<float> coefficient) const {
  CA_CHECK_EQ(monomial.size(), light.size());
  CA_CHECK_EQ(coefficient.size(), 3 * light.size());
  const Complaint complain(path_.string(), true);
  const std::string light_path = eq_path(which, "term_light");
  const std::string monomial_path = eq_path(which, "term_monomial");
  read_rows(light_path, first, light);
  read_rows(monomial_path, first, monomial);
  read_rows(eq_path(which, "term_coefficient"), first, coefficient);
  check_below(complain, light_path, light, first, layout_.lights, "light variables");
  check_values(complain, eq_path(which, "term_coefficient"), std::span<const float>(coefficient),
               first, 3, kFinite);
  check_below(complain, monomial_path, monomial, first, layout_.monomials, "monomials");
}

void ModelFile::read_sky_entries(Receivers which, std::uint64_t first,
                                 std::span<SkyTreeEntry> out) const {
  std::vector<std::uint32_t> node, monomial;
  std::vector<float> fraction;
  for (std::size_t done = 0; done < out.size();) {
    const std::size_t n = std::min<std::size_t>(kReadBlock, out.size() - done);
    node.resize(n);
    monomial.resize(n);
    fraction.resize(n);
    read_sky_fields(which, first + done, node, monomial, fraction);
    for (std::size_t i = 0; i < n; ++i)
      out[done + i] = {SkyNodeId(node[i]), monomial[i], fraction[i]};
    done += n;
  }
}

void ModelFile::read_terms(Receivers which, std::uint64_t first, std::span<Term> out) const {
  std::vector<std::uint32_t> light, monomial;
  std::vector<float> coefficient;
  for (std::size_t done = 0; done < out.size();) {
    const std::size_t n = std::min<std::size_t>(kReadBlock, out.size() - done);
    light.resize(n);
    monomial.resize(n);
    coefficient.resize(3 * n);
    read_term_fields(which, first + done, light, monomial, coefficient);
    for (std::size_t i = 0; i < n; ++i) {
      Term& t = out[done + i];
      t.light = light[i];
      t.monomial = monomial[i];
      std::copy_n(&coefficient[3 * i], 3, t.coefficient.begin());
    }
    done += n;
  }
}

void ModelFile::read_transport(Receivers which, std::uint64_t first,
                               std::span<TransportEntry> out) const {
  CA_CHECK(layout_.transport);
  const Complaint complain(path_.string(), true);
  const std::string target_path = tr_path(which, "target");
  const std::string glazing_path = tr_path(which, "glazing");
  std::vector<std::uint32_t> target, glazing;
  std::vector<float> factor;
  for (std::size_t done = 0; done < out.size();) {
    const std::size_t n = std::min<std::size_t>(kReadBlock, out.size() - done);
    target.resize(n);
    glazing.resize(n);
    factor.resize(3 * n);
    read_rows(target_path, first + done, std::span<std::uint32_t>(target));
    read_rows(glazing_path, first + done, std::span<std::uint32_t>(glazing));
    read_rows(tr_path(which, "factor"), first + done, std::span<float>(factor));
    check_below(complain, target_path, target, first + done, layout_.patches, "patches");
    check_below(complain, glazing_path, glazing, first + done, layout_.monomials, "monomials");
    check_values(complain, tr_path(which, "factor"), std::span<const float>(factor), first + done,
                 3, kUnit);
    for (std::size_t i = 0; i < n; ++i) {
      TransportEntry& e = out[done + i];
      e.target = target[i];
      e.glazing = glazing[i];
      std::copy_n(&factor[3 * i], 3, e.factor.begin());
    }
    done += n;
  }
}

ReceiverEquations ModelFile::read_equations(Receivers which) const {
  const ReceiverLayout& r = layout_.receivers(which);
  ReceiverEquations eq;
  eq.bounce_groups = r.bounce_groups;
  eq.sky_offsets.resize(r.receivers + 1);
  read_sky_offsets(which, 0, eq.sky_offsets);
  eq.sky_entries.resize(r.sky_entries);
  read_sky_entries(which, 0, eq.sky_entries);
  eq.term_offsets.resize(r.receivers * static_cast<std::uint64_t>(r.bounce_groups) + 1);
  read_term_offsets(which, 0, eq.term_offsets);
  eq.terms.resize(r.terms);
  read_terms(which, 0, eq.terms);
  return eq;
}

TransportRows ModelFile::read_transport_rows(Receivers which) const {
  TransportRows rows;
  if (!layout_.transport) return rows;
  const ReceiverLayout& r = layout_.receivers(which);
  rows.offsets.resize(r.receivers + 1);
  read_transport_offsets(which, 0, rows.offsets);
  rows.entries.resize(r.transport_entries);
  read_transport(which, 0, rows.entries);
  return rows;
}

Model read_model(const std::filesystem::path& path) {
  ModelFile file(path);
  try {
    Model model = file.tables();
    model.equations.patches = file.read_equations(Receivers::Patches);
    model.equations.sensors = file.read_equations(Receivers::Sensors);
    model.patch_transport = file.read_transport_rows(Receivers::Patches);
    model.sensor_transport = file.read_transport_rows(Receivers::Sensors);
    return model;
  } catch (const h5::Error& e) {
    throw InputError(FileLoc{path.string(), 0}, e.what());
  }
}

}  // namespace ca
