// The model file's layout: dataset names, the table of every dataset, and creating the
// groups, datasets and attributes of a layout (common/file/model_file.h, steps 1 and 2).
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
#include "common/file/model_file.h"
#include "common/file/model_file_internal.h"

namespace ca {

using namespace model_file_detail;

namespace model_file_detail {

// --- names and the dataset table ----------------------------------------------------------

std::string equations_group(Receivers which) {
  return std::string("/equations/") + to_string(which);
}
std::string transport_group(Receivers which) {
  return std::string("/transport/") + to_string(which);
}
std::string eq_path(Receivers which, std::string_view field) {
  return ModelFile::equations_dataset(which, field);
}
std::string tr_path(Receivers which, std::string_view field) {
  return ModelFile::transport_dataset(which, field);
}

std::vector<std::string> group_paths(const ModelLayout& l) {
  std::vector<std::string> groups = {"/provenance", "/site",      "/geometry", "/materials",
                                     "/variables",  "/monomials", "/lights",   "/point_lights",
                                     "/sensors",    "/equations"};
  for (Receivers which : kReceiverSets) groups.push_back(equations_group(which));
  if (l.transport) {
    groups.push_back("/transport");
    for (Receivers which : kReceiverSets) groups.push_back(transport_group(which));
  }
  return groups;
}

std::vector<Spec> dataset_specs(const ModelLayout& l) {
  const hid_t f32 = H5T_NATIVE_FLOAT, f64 = H5T_NATIVE_DOUBLE, u8 = H5T_NATIVE_UINT8,
              i32 = H5T_NATIVE_INT32, u32 = H5T_NATIVE_UINT32, u64 = H5T_NATIVE_UINT64;
  std::vector<Spec> s;
  auto text = [&](std::string path, std::size_t bytes) {
    s.push_back({std::move(path), H5I_INVALID_HID, 0, 0, Storage::Text, "", bytes});
  };
  auto add = [&](std::string path, hid_t type, std::uint64_t rows, std::uint64_t cols,
                 Storage storage, std::string rows_are) {
    s.push_back({std::move(path), type, rows, cols, storage, std::move(rows_are), 0});
  };
  auto strings = [&](std::string path, std::uint64_t rows, std::size_t bytes,
                     std::string rows_are) {
    s.push_back(
        {std::move(path), H5I_INVALID_HID, rows, 0, Storage::Strings, std::move(rows_are), bytes});
  };
  const Storage big = Storage::Big, table = Storage::Table;

  text("/provenance/scene_file", l.scene_file_bytes);
  text("/provenance/scene_hash", l.scene_hash_bytes);
  text("/provenance/settings", l.settings_bytes);
  text("/provenance/report", l.report_bytes);

  add("/geometry/vertices", f64, l.vertices, 3, big, "one per vertex");
  add("/geometry/patch_vertices", u32, l.patches, 3, big, "one per patch");
  add("/geometry/patch_material", u32, l.patches, 0, big, "one per patch");
  add("/geometry/patch_area", f64, l.patches, 0, big, "one per patch");
  add("/geometry/patch_normal", f64, l.patches, 3, big, "one per patch");
  add("/geometry/patch_centroid", f64, l.patches, 3, big, "one per patch");

  const std::string per_material = "one per material";
  strings("/materials/name", l.materials, l.material_name_bytes, per_material);
  add("/materials/kind", u8, l.materials, 0, table, per_material);
  add("/materials/editable", u8, l.materials, 0, table, per_material);
  add("/materials/reflectance", f64, l.materials, 3, table, per_material);
  add("/materials/transmittance", f64, l.materials, 0, table, per_material);
  add("/materials/exitance", f64, l.materials, 3, table, per_material);
  add("/materials/reflectance_variable", i32, l.materials, 0, table, per_material);
  add("/materials/transmittance_variable", i32, l.materials, 0, table, per_material);
  add("/materials/area_m2", f64, l.materials, 0, table, per_material);
  add("/materials/patch_count", u32, l.materials, 0, table, per_material);

  add("/variables/material", u32, l.variables, 0, table, "one per variable");
  add("/variables/kind", u8, l.variables, 0, table, "one per variable");
  add("/monomials/key", u64, l.monomials, 0, table, "one per monomial");
  add("/lights/kind", u8, l.lights, 0, table, "one per light variable");
  add("/lights/ref", u32, l.lights, 0, table, "one per light variable");

  strings("/point_lights/name", l.point_lights, l.point_light_name_bytes, "one per point light");
  add("/point_lights/position", f64, l.point_lights, 3, table, "one per point light");
  add("/point_lights/flux_lm", f64, l.point_lights, 0, table, "one per point light");
  add("/point_lights/colour", f64, l.point_lights, 3, table, "one per point light");

  strings("/sensors/name", l.sensors, l.sensor_name_bytes, "one per sensor");
  add("/sensors/position", f64, l.sensors, 3, table, "one per sensor");
  add("/sensors/normal", f64, l.sensors, 3, table, "one per sensor");

  for (Receivers which : kReceiverSets) {
    const ReceiverLayout& r = l.receivers(which);
    const std::string per = which == Receivers::Patches ? "patch" : "sensor";
    const std::uint64_t groups = static_cast<std::uint64_t>(r.bounce_groups);
    add(eq_path(which, "sky_offsets"), u64, r.receivers + 1, 0, big,
        "one per " + per + ", plus one");
    add(eq_path(which, "sky_node"), u32, r.sky_entries, 0, big, "one per sky entry");
    add(eq_path(which, "sky_monomial"), u32, r.sky_entries, 0, big, "one per sky entry");
    add(eq_path(which, "sky_fraction"), f32, r.sky_entries, 0, big, "one per sky entry");
    add(eq_path(which, "term_offsets"), u64, r.receivers * groups + 1, 0, big,
        "one per " + per + " and bounce group, plus one");
    add(eq_path(which, "term_light"), u32, r.terms, 0, big, "one per term");
    add(eq_path(which, "term_monomial"), u32, r.terms, 0, big, "one per term");
    add(eq_path(which, "term_coefficient"), f32, r.terms, 3, big, "one per term");
  }
  if (l.transport) {
    for (Receivers which : kReceiverSets) {
      const ReceiverLayout& r = l.receivers(which);
      const std::string per = which == Receivers::Patches ? "patch" : "sensor";
      add(tr_path(which, "offsets"), u64, r.receivers + 1, 0, big, "one per " + per + ", plus one");
      add(tr_path(which, "target"), u32, r.transport_entries, 0, big, "one per transport entry");
      add(tr_path(which, "glazing"), u32, r.transport_entries, 0, big, "one per transport entry");
      add(tr_path(which, "factor"), f32, r.transport_entries, 3, big, "one per transport entry");
    }
  }
  return s;
}

std::vector<hsize_t> spec_dims(const Spec& spec) {
  if (spec.storage == Storage::Text) return {};
  if (spec.cols == 0) return {spec.rows};
  return {spec.rows, spec.cols};
}

std::string shape_text(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string s;
  for (std::size_t i = 0; i < dims.size(); ++i) s += (i > 0 ? " x " : "") + str(dims[i]);
  return s;
}

}  // namespace model_file_detail

namespace {

// --- creation without timestamps ----------------------------------------------------------

// HDF5 records creation and modification times in every group and dataset header by default,
// so two writes of one model would differ. The h5 layer leaves them on; objects are created
// here with them off and then opened through the layer.
h5::PropertyList untimed(hid_t cls, const std::string& what) {
  h5::PropertyList list = h5::PropertyList::create(cls, what);
  h5::check(H5Pset_obj_track_times(list.id(), 0), what + ": switching timestamps off");
  return list;
}

void create_group(const h5::Group& root, const std::string& path) {
  const std::string what = "creating group " + path + " in " + root.file_name();
  h5::PropertyList gcpl = untimed(H5P_GROUP_CREATE, what);
  h5::Handle group(
      h5::check_id(H5Gcreate2(root.id(), path.c_str(), H5P_DEFAULT, gcpl.id(), H5P_DEFAULT), what),
      H5Gclose);
  group.close(what);
}

// Fixed-length NUL-padded UTF-8, as the h5 layer stores strings (h5.h).
h5::Handle string_type(std::size_t bytes, const std::string& what) {
  h5::Handle type(h5::check_id(H5Tcopy(H5T_C_S1), what), H5Tclose);
  h5::check(H5Tset_size(type.id(), std::max<std::size_t>(bytes, 1)), what);
  h5::check(H5Tset_strpad(type.id(), H5T_STR_NULLPAD), what);
  h5::check(H5Tset_cset(type.id(), H5T_CSET_UTF8), what);
  return type;
}

void create_dataset(const h5::Group& root, const Spec& spec, const ModelWriteOptions& options) {
  const std::string what = "creating dataset " + spec.path + " in " + root.file_name();
  const std::vector<hsize_t> dims = spec_dims(spec);
  h5::PropertyList dcpl = untimed(H5P_DATASET_CREATE, what);
  // Every array with rows is chunked (tables in one chunk) so that it can carry a Fletcher-32
  // checksum: damaged data is refused when it is read, not used. The big arrays are
  // shuffled and deflated too.
  const bool big = spec.storage == Storage::Big && options.chunk_rows > 0;
  if (spec.storage != Storage::Text && spec.rows > 0) {
    std::vector<hsize_t> chunk = dims;
    chunk[0] = big ? std::min<hsize_t>(options.chunk_rows, spec.rows) : spec.rows;
    h5::check(H5Pset_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data()), what);
    if (big && options.deflate_level >= 0) {
      h5::check(H5Pset_shuffle(dcpl.id()), what);
      h5::check(H5Pset_deflate(dcpl.id(), static_cast<unsigned>(options.deflate_level)), what);
    }
    h5::check(H5Pset_fletcher32(dcpl.id()), what);
  }
  h5::Handle strings;
  hid_t type = spec.type;
  if (spec.storage == Storage::Strings || spec.storage == Storage::Text) {
    strings = string_type(spec.string_bytes, what);
    type = strings.id();
  }
  h5::Dataspace space = h5::Dataspace::simple(dims);
  h5::Handle dataset(h5::check_id(H5Dcreate2(root.id(), spec.path.c_str(), type, space.id(),
                                             H5P_DEFAULT, dcpl.id(), H5P_DEFAULT),
                                  what),
                     H5Dclose);
  dataset.close(what);
}

}  // namespace

// --- public helpers -----------------------------------------------------------------------

const char* to_string(Receivers which) {
  return which == Receivers::Patches ? "patches" : "sensors";
}

const ReceiverLayout& ModelLayout::receivers(Receivers which) const {
  return which == Receivers::Patches ? patch_rows : sensor_rows;
}
ReceiverLayout& ModelLayout::receivers(Receivers which) {
  return which == Receivers::Patches ? patch_rows : sensor_rows;
}

std::uint64_t sky_node_count(int leaf_level) { return first_node(leaf_level + 1); }

std::string ModelFile::equations_dataset(Receivers which, std::string_view field) {
  return equations_group(which) + "/" + std::string(field);
}
std::string ModelFile::transport_dataset(Receivers which, std::string_view field) {
  return transport_group(which) + "/" + std::string(field);
}

// --- sizes and creation -------------------------------------------------------------------

namespace {

template <class S, class F>
std::size_t longest(const std::vector<S>& items, F get) {
  std::size_t n = 0;
  for (const S& item : items) n = std::max(n, get(item).size());
  return n;
}

}  // namespace

ModelLayout model_layout(const Model& model, const ModelWriteOptions& options) {
  ModelLayout l;
  l.vertices = model.vertices.size();
  l.patches = model.patch_count();
  l.materials = model.materials.size();
  l.variables = model.equations.variables.size();
  l.monomials = model.equations.monomials.size();
  l.lights = model.equations.lights.size();
  l.point_lights = model.point_lights.size();
  l.sensors = model.sensors.size();
  l.sky_leaf_level = model.equations.sky_leaf_level;
  l.transfer_level = model.equations.transfer_level;
  l.exact_bounces = model.equations.exact_bounces;
  l.transport = options.store_transport;
  for (Receivers which : kReceiverSets) {
    const ReceiverEquations& eq = equations_of(model, which);
    ReceiverLayout& r = l.receivers(which);
    r.receivers = eq.sky_offsets.empty() ? 0 : eq.size();
    r.bounce_groups = eq.bounce_groups;
    r.sky_entries = eq.sky_entries.size();
    r.terms = eq.terms.size();
    r.transport_entries = transport_of(model, which).entries.size();
  }
  l.scene_file_bytes = model.scene_file.size();
  l.scene_hash_bytes = model.scene_hash.size();
  l.settings_bytes = model.settings_json.size();
  l.report_bytes = model.report_json.size();
  l.material_name_bytes = longest(model.materials, [](const ModelMaterial& m) { return m.name; });
  l.point_light_name_bytes =
      longest(model.point_lights, [](const ModelPointLight& p) { return p.name; });
  l.sensor_name_bytes = longest(model.sensors, [](const ModelSensor& s) { return s.name; });
  return l;
}

void create_model_layout(const h5::Group& root, const ModelLayout& layout,
                         const ModelWriteOptions& options) {
  CA_CHECK(options.deflate_level >= -1 && options.deflate_level <= 9);
  CA_CHECK(options.chunk_rows > 0 || options.deflate_level < 0);
  CA_CHECK_EQ(layout.patch_rows.receivers, layout.patches);
  CA_CHECK_EQ(layout.sensor_rows.receivers, layout.sensors);
  CA_CHECK(layout.sky_leaf_level >= 0 && layout.sky_leaf_level <= kMaxLeafLevel);
  CA_CHECK(layout.transfer_level >= 0 && layout.transfer_level <= layout.sky_leaf_level);
  CA_CHECK(layout.exact_bounces == 0 || layout.transport);
  CA_CHECK(layout.exact_bounces >= 0 && layout.exact_bounces < kMaxBounceGroups);
  for (Receivers which : kReceiverSets) {
    const int g = layout.receivers(which).bounce_groups;
    CA_CHECK(g >= 1 && g <= kMaxBounceGroups);
  }
  root.set_attribute("format", kModelFormat);
  root.set_attribute("format_version", std::int32_t{kModelFormatVersion});
  for (const std::string& group : group_paths(layout)) create_group(root, group);
  for (const Spec& spec : dataset_specs(layout)) create_dataset(root, spec, options);
  const h5::Group equations = root.open_group("/equations");
  equations.set_attribute("sky_leaf_level", std::int32_t{layout.sky_leaf_level});
  equations.set_attribute("transfer_level", std::int32_t{layout.transfer_level});
  equations.set_attribute("exact_bounces", std::int32_t{layout.exact_bounces});
  for (Receivers which : kReceiverSets) {
    root.open_dataset(eq_path(which, "term_offsets"))
        .set_attribute("bounce_groups", std::int32_t{layout.receivers(which).bounce_groups});
  }
}

}  // namespace ca
