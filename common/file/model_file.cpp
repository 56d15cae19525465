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

namespace ca {

namespace {

namespace fs = std::filesystem;

// Rows per hyperslab when the reader streams an array (offsets checks, AoS assembly).
constexpr std::uint64_t kReadBlock = 65536;
constexpr int kMaxBounceGroups = 1024;
constexpr int kMaxLeafLevel = 10;  // SkyDome::kMaxLeafLevel

constexpr std::array<Receivers, 2> kReceiverSets{Receivers::Patches, Receivers::Sensors};

std::string str(std::uint64_t v) { return std::to_string(v); }

// --- failures -----------------------------------------------------------------------------

// Where a failed check goes: while writing it is a bug of whoever built the model
// (InternalError); while reading it is a bad file (InputError naming it). Both name the
// dataset.
class Complaint {
 public:
  Complaint(std::string file, bool reading) : file_(std::move(file)), reading_(reading) {}
  [[noreturn]] void operator()(std::string_view dataset, const std::string& message) const {
    if (reading_) throw InputError(FileLoc{file_, 0}, std::string(dataset) + ": " + message);
    throw InternalError("writing " + file_ + ": " + std::string(dataset) + ": " + message);
  }

 private:
  std::string file_;
  bool reading_;
};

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

enum class Storage {
  Table,    // small, one chunk (for its checksum)
  Big,      // chunked and compressed
  Strings,  // 1-D fixed-length strings, one chunk
  Text,     // scalar fixed-length string, contiguous (a scalar cannot be chunked)
};

struct Spec {
  std::string path;
  hid_t type = H5I_INVALID_HID;  // numbers
  std::uint64_t rows = 0;
  std::uint64_t cols = 0;  // 0: 1-D
  Storage storage = Storage::Table;
  std::string rows_are;  // "one per patch", for messages
  std::size_t string_bytes = 0;
};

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

// --- writing rows -------------------------------------------------------------------------

// Rows [first_row, first_row + count) of `path`, `width` values per row, in calls of at most
// `block_rows` rows (0: one call). fill(local_first_row, out) fills a block. Always at least
// one call, so an empty range still takes part in a collective write.
template <class T, class Fill>
void write_blocks(const h5::Group& root, const std::string& path, std::uint64_t first_row,
                  std::uint64_t count, std::size_t width, std::uint64_t block_rows,
                  const h5::PropertyList& xfer, Fill fill) {
  const h5::Dataset dataset = root.open_dataset(path);
  const std::uint64_t step = block_rows == 0 ? std::max<std::uint64_t>(count, 1) : block_rows;
  std::vector<T> buffer;
  std::uint64_t done = 0;
  do {
    const std::uint64_t n = std::min(step, count - done);
    buffer.resize(n * width);
    fill(done, std::span<T>(buffer));
    dataset.write_rows(first_row + done, buffer, xfer);
    done += n;
  } while (done < count);
}

// Offsets of a local range, shifted to their global rows: the first `count` values (and the
// closing one when `ends_set`), plus `base`.
void write_offsets(const h5::Group& root, const std::string& path, std::uint64_t first_row,
                   std::span<const std::uint64_t> local, std::uint64_t base, bool ends_set,
                   const RowWriteOptions& options, const h5::PropertyList& xfer) {
  const std::uint64_t count = local.size() - (ends_set ? 0 : 1);
  write_blocks<std::uint64_t>(root, path, first_row, count, 1, options.block_rows, xfer,
                              [&](std::uint64_t first, std::span<std::uint64_t> out) {
                                for (std::size_t i = 0; i < out.size(); ++i)
                                  out[i] = local[first + i] + base;
                              });
}

class TableWriter {
 public:
  TableWriter(const h5::Group& root, bool contribute, const h5::PropertyList& xfer)
      : root_(root), contribute_(contribute), xfer_(xfer) {}

  template <class T>
  void rows(const std::string& path, const std::vector<T>& data) const {
    const std::span<const T> part = contribute_ ? std::span<const T>(data) : std::span<const T>();
    root_.open_dataset(path).write_rows(0, part, xfer_);
  }
  void strings(const std::string& path, const std::vector<std::string>& values) const {
    const std::span<const std::string> part =
        contribute_ ? std::span<const std::string>(values) : std::span<const std::string>();
    root_.open_dataset(path).write_strings(part, 0, xfer_);
  }
  void text(const std::string& path, std::string_view value) const {
    const h5::Dataset dataset = root_.open_dataset(path);
    if (contribute_) {
      dataset.write_text(value, xfer_);
    } else {
      dataset.write_nothing(xfer_);
    }
  }

 private:
  const h5::Group& root_;
  bool contribute_;
  const h5::PropertyList& xfer_;
};

template <class S, class F>
auto column(const std::vector<S>& items, F get) {
  std::vector<std::invoke_result_t<F, const S&>> out;
  out.reserve(items.size());
  for (const S& item : items) out.push_back(get(item));
  return out;
}

std::vector<double> flat(const std::vector<Vec3>& v) {
  std::vector<double> out;
  out.reserve(3 * v.size());
  for (const Vec3& p : v) out.insert(out.end(), {p.x, p.y, p.z});
  return out;
}

template <class S, class F>
std::vector<double> flat_rgb(const std::vector<S>& items, F get) {
  std::vector<double> out;
  out.reserve(3 * items.size());
  for (const S& item : items) {
    const Rgb c = get(item);
    out.insert(out.end(), {c.r, c.g, c.b});
  }
  return out;
}

std::uint8_t encode(MaterialKind kind) {
  switch (kind) {
    case MaterialKind::Diffuse:
      return 0;
    case MaterialKind::Glazing:
      return 1;
    case MaterialKind::Emitter:
      return 2;
  }
  CA_CHECK(false);
  return 0;
}

// --- checks shared by the writer and the reader -------------------------------------------

std::uint64_t first_node(int level) { return 4 * ((std::uint64_t{1} << (2 * level)) - 1) / 3; }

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

// --- writing ------------------------------------------------------------------------------

namespace {

const ReceiverEquations& equations_of(const Model& model, Receivers which) {
  return which == Receivers::Patches ? model.equations.patches : model.equations.sensors;
}
const TransportRows& transport_of(const Model& model, Receivers which) {
  return which == Receivers::Patches ? model.patch_transport : model.sensor_transport;
}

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

namespace {

void write_provenance_and_site(const h5::Group& root, const TableWriter& w, const Model& model) {
  w.text("/provenance/scene_file", model.scene_file);
  w.text("/provenance/scene_hash", model.scene_hash);
  w.text("/provenance/settings", model.settings_json);
  w.text("/provenance/report", model.report_json);

  const h5::Group site = root.open_group("/site");
  site.set_attribute("latitude", model.site.latitude);
  site.set_attribute("longitude", model.site.longitude);
  site.set_attribute("timezone", model.site.timezone);
  site.set_attribute("elevation", model.site.elevation);
  site.set_attribute("ground_reflectance", model.ground_reflectance);
  site.set_attribute("ground_editable", std::uint8_t{model.ground_editable});
}

void write_geometry(const TableWriter& w, const Model& model) {
  w.rows("/geometry/vertices", flat(model.vertices));
  std::vector<std::uint32_t> corners;
  corners.reserve(3 * model.patch_vertices.size());
  for (const auto& tri : model.patch_vertices)
    corners.insert(corners.end(), tri.begin(), tri.end());
  w.rows("/geometry/patch_vertices", corners);
  w.rows("/geometry/patch_material", model.patch_material);
  w.rows("/geometry/patch_area", model.patch_area);
  w.rows("/geometry/patch_normal", flat(model.patch_normal));
  w.rows("/geometry/patch_centroid", flat(model.patch_centroid));
}

void write_materials(const TableWriter& w, const Model& model) {
  const auto& mats = model.materials;
  w.strings("/materials/name", column(mats, [](const ModelMaterial& m) { return m.name; }));
  w.rows("/materials/kind", column(mats, [](const ModelMaterial& m) { return encode(m.kind); }));
  w.rows("/materials/editable",
         column(mats, [](const ModelMaterial& m) { return std::uint8_t{m.editable}; }));
  w.rows("/materials/reflectance",
         flat_rgb(mats, [](const ModelMaterial& m) { return m.reflectance; }));
  w.rows("/materials/transmittance",
         column(mats, [](const ModelMaterial& m) { return m.transmittance; }));
  w.rows("/materials/exitance", flat_rgb(mats, [](const ModelMaterial& m) { return m.exitance; }));
  w.rows("/materials/reflectance_variable", column(mats, [](const ModelMaterial& m) {
           return static_cast<std::int32_t>(m.reflectance_variable);
         }));
  w.rows("/materials/transmittance_variable", column(mats, [](const ModelMaterial& m) {
           return static_cast<std::int32_t>(m.transmittance_variable);
         }));
  w.rows("/materials/area_m2", column(mats, [](const ModelMaterial& m) { return m.area_m2; }));
  w.rows("/materials/patch_count",
         column(mats, [](const ModelMaterial& m) { return m.patch_count; }));
}

// Variables, monomials and light variables: the symbols of the equations.
void write_symbols(const TableWriter& w, const Model& model) {
  const Equations& eq = model.equations;
  w.rows("/variables/material",
         column(eq.variables, [](const Variable& v) { return v.material.value; }));
  w.rows("/variables/kind",
         column(eq.variables, [](const Variable& v) { return static_cast<std::uint8_t>(v.kind); }));
  w.rows("/monomials/key", column(eq.monomials, [](const Monomial& m) { return m.key(); }));
  w.rows("/lights/kind", column(eq.lights, [](const LightVariable& l) {
           return static_cast<std::uint8_t>(l.kind);
         }));
  w.rows("/lights/ref", column(eq.lights, [](const LightVariable& l) { return l.ref; }));
}

void write_points(const TableWriter& w, const Model& model) {
  const auto& pls = model.point_lights;
  w.strings("/point_lights/name", column(pls, [](const ModelPointLight& p) { return p.name; }));
  w.rows("/point_lights/position",
         flat(column(pls, [](const ModelPointLight& p) { return p.position; })));
  w.rows("/point_lights/flux_lm", column(pls, [](const ModelPointLight& p) { return p.flux_lm; }));
  w.rows("/point_lights/colour", flat_rgb(pls, [](const ModelPointLight& p) { return p.colour; }));

  const auto& sensors = model.sensors;
  w.strings("/sensors/name", column(sensors, [](const ModelSensor& s) { return s.name; }));
  w.rows("/sensors/position",
         flat(column(sensors, [](const ModelSensor& s) { return s.position; })));
  w.rows("/sensors/normal", flat(column(sensors, [](const ModelSensor& s) { return s.normal; })));
}

}  // namespace

void write_model_tables(const h5::Group& root, const ModelLayout& layout, const Model& model,
                        bool contribute, const h5::PropertyList& xfer) {
  CA_CHECK_EQ(model.vertices.size(), layout.vertices);
  CA_CHECK_EQ(model.patch_count(), layout.patches);
  CA_CHECK_EQ(model.patch_vertices.size(), layout.patches);
  CA_CHECK_EQ(model.patch_material.size(), layout.patches);
  CA_CHECK_EQ(model.patch_normal.size(), layout.patches);
  CA_CHECK_EQ(model.patch_centroid.size(), layout.patches);
  CA_CHECK_EQ(model.materials.size(), layout.materials);
  CA_CHECK_EQ(model.equations.variables.size(), layout.variables);
  CA_CHECK_EQ(model.equations.monomials.size(), layout.monomials);
  CA_CHECK_EQ(model.equations.lights.size(), layout.lights);
  CA_CHECK_EQ(model.point_lights.size(), layout.point_lights);
  CA_CHECK_EQ(model.sensors.size(), layout.sensors);
  CA_CHECK_EQ(model.equations.sky_leaf_level, layout.sky_leaf_level);
  CA_CHECK_EQ(model.equations.transfer_level, layout.transfer_level);
  check_tables(Complaint(root.file_name(), false), model);

  const TableWriter w(root, contribute, xfer);
  write_provenance_and_site(root, w, model);
  write_geometry(w, model);
  write_materials(w, model);
  write_symbols(w, model);
  write_points(w, model);
}

namespace {

// Writes one field of a range of records (`rows`), `Width` values of type T per record.
// get(record, out) fills a record's values; check(block, first_row) sees every block before it
// is written.
template <class T, std::size_t Width, class Row, class Get, class Check>
void write_field(const h5::Group& root, const std::string& path, std::uint64_t first_row,
                 const std::vector<Row>& rows, Get get, Check check, const RowWriteOptions& options,
                 const h5::PropertyList& xfer) {
  write_blocks<T>(root, path, first_row, rows.size(), Width, options.block_rows, xfer,
                  [&](std::uint64_t first, std::span<T> out) {
                    for (std::size_t i = 0; i < out.size() / Width; ++i)
                      get(rows[first + i], &out[Width * i]);
                    check(std::span<const T>(out), first_row + first);
                  });
}

// An index field, every value below `limit` (`what` names what it counts).
template <class Row, class Get>
void write_index_field(const h5::Group& root, const Complaint& complain, const std::string& path,
                       std::uint64_t first_row, const std::vector<Row>& rows, Get get,
                       std::uint64_t limit, const std::string& what, const RowWriteOptions& options,
                       const h5::PropertyList& xfer) {
  write_field<std::uint32_t, 1>(
      root, path, first_row, rows, [&](const Row& row, std::uint32_t* out) { *out = get(row); },
      [&](std::span<const std::uint32_t> block, std::uint64_t first) {
        check_below(complain, path, block, first, limit, what);
      },
      options, xfer);
}

template <std::size_t Width, class Row, class Get>
void write_float_field(const h5::Group& root, const std::string& path, std::uint64_t first_row,
                       const std::vector<Row>& rows, Get get, const RowWriteOptions& options,
                       const h5::PropertyList& xfer) {
  write_field<float, Width>(
      root, path, first_row, rows, get, [](std::span<const float>, std::uint64_t) {}, options,
      xfer);
}

// The range's local rows fit the layout where `at` puts them.
void check_range(const ReceiverLayout& r, const ReceiverEquations& rows, const EquationRowsAt& at) {
  CA_CHECK(!rows.sky_offsets.empty());
  CA_CHECK_EQ(rows.bounce_groups, r.bounce_groups);
  const std::uint64_t n = rows.size();
  CA_CHECK_LE(at.first_receiver + n, r.receivers);
  CA_CHECK_LE(at.first_sky_entry + rows.sky_entries.size(), r.sky_entries);
  CA_CHECK_LE(at.first_term + rows.terms.size(), r.terms);
  if (at.ends_set) {
    CA_CHECK_EQ(at.first_receiver + n, r.receivers);
    CA_CHECK_EQ(at.first_sky_entry + rows.sky_entries.size(), r.sky_entries);
    CA_CHECK_EQ(at.first_term + rows.terms.size(), r.terms);
  }
}

}  // namespace

void write_equation_rows(const h5::Group& root, const ModelLayout& layout, Receivers which,
                         const ReceiverEquations& rows, const EquationRowsAt& at,
                         const RowWriteOptions& options, const h5::PropertyList& xfer) {
  const Complaint complain(root.file_name(), false);
  const ReceiverLayout& r = layout.receivers(which);
  check_range(r, rows, at);
  const std::uint64_t n = rows.size();
  const std::uint64_t groups = static_cast<std::uint64_t>(r.bounce_groups);
  auto path = [&](std::string_view field) { return eq_path(which, field); };
  check_local_offsets(complain, path("sky_offsets"), rows.sky_offsets, n + 1,
                      rows.sky_entries.size(), path("sky_node"));
  check_local_offsets(complain, path("term_offsets"), rows.term_offsets, n * groups + 1,
                      rows.terms.size(), path("term_light"));
  write_offsets(root, path("sky_offsets"), at.first_receiver, rows.sky_offsets, at.first_sky_entry,
                at.ends_set, options, xfer);
  write_offsets(root, path("term_offsets"), at.first_receiver * groups, rows.term_offsets,
                at.first_term, at.ends_set, options, xfer);

  const std::uint64_t sky = at.first_sky_entry;
  write_index_field(
      root, complain, path("sky_node"), sky, rows.sky_entries,
      [](const SkyTreeEntry& e) { return e.node.value; }, sky_node_count(layout.sky_leaf_level),
      dome_nodes(layout.sky_leaf_level), options, xfer);
  write_index_field(
      root, complain, path("sky_monomial"), sky, rows.sky_entries,
      [](const SkyTreeEntry& e) { return e.monomial; }, layout.monomials, "monomials", options,
      xfer);
  write_float_field<1>(
      root, path("sky_fraction"), sky, rows.sky_entries,
      [](const SkyTreeEntry& e, float* out) { *out = e.fraction; }, options, xfer);

  write_index_field(
      root, complain, path("term_light"), at.first_term, rows.terms,
      [](const Term& t) { return t.light; }, layout.lights, "light variables", options, xfer);
  write_index_field(
      root, complain, path("term_monomial"), at.first_term, rows.terms,
      [](const Term& t) { return t.monomial; }, layout.monomials, "monomials", options, xfer);
  write_float_field<3>(
      root, path("term_coefficient"), at.first_term, rows.terms,
      [](const Term& t, float* out) { std::copy_n(t.coefficient.begin(), 3, out); }, options, xfer);
}

void write_transport_rows(const h5::Group& root, const ModelLayout& layout, Receivers which,
                          const TransportRows& rows, const TransportRowsAt& at,
                          const RowWriteOptions& options, const h5::PropertyList& xfer) {
  CA_CHECK(layout.transport);
  const Complaint complain(root.file_name(), false);
  const ReceiverLayout& r = layout.receivers(which);
  auto path = [&](std::string_view field) { return tr_path(which, field); };
  if (rows.offsets.empty())
    complain(path("offsets"), "no offsets (a range of no receivers has the one offset 0)");
  const std::uint64_t n = rows.offsets.size() - 1;
  if (at.first_receiver + n > r.receivers || (at.ends_set && at.first_receiver + n != r.receivers))
    complain(path("offsets"),
             "rows for receivers [" + str(at.first_receiver) + ", " + str(at.first_receiver + n) +
                 ") of " + str(r.receivers) +
                 " (without transport rows, set ModelWriteOptions::store_transport = false)");
  CA_CHECK_LE(at.first_entry + rows.entries.size(), r.transport_entries);
  if (at.ends_set) CA_CHECK_EQ(at.first_entry + rows.entries.size(), r.transport_entries);
  check_offsets(complain, path("offsets"), rows.offsets, rows.entries.size(), path("target"));

  write_offsets(root, path("offsets"), at.first_receiver, rows.offsets, at.first_entry, at.ends_set,
                options, xfer);
  write_index_field(
      root, complain, path("target"), at.first_entry, rows.entries,
      [](const TransportEntry& e) { return e.target; }, layout.patches, "patches", options, xfer);
  write_index_field(
      root, complain, path("glazing"), at.first_entry, rows.entries,
      [](const TransportEntry& e) { return e.glazing; }, layout.monomials, "monomials", options,
      xfer);
  write_float_field<3>(
      root, path("factor"), at.first_entry, rows.entries,
      [](const TransportEntry& e, float* out) { std::copy_n(e.factor.begin(), 3, out); }, options,
      xfer);
}

void mark_model_complete(const h5::Group& root) { root.set_attribute("complete", std::int32_t{1}); }

void write_model(const Model& model, const std::filesystem::path& path,
                 const ModelWriteOptions& options) {
  const ModelLayout layout = model_layout(model, options);
  h5::AtomicFile out(path, h5::checksummed_file_access());
  const h5::File& file = out.file();
  create_model_layout(file, layout, options);
  write_model_tables(file, layout, model);
  for (Receivers which : kReceiverSets)
    write_equation_rows(file, layout, which, equations_of(model, which));
  if (layout.transport) {
    for (Receivers which : kReceiverSets)
      write_transport_rows(file, layout, which, transport_of(model, which));
  }
  mark_model_complete(file);
  out.commit();
}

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
