// Writing a model file: the tables, the rows of a range of receivers, the `complete` mark,
// and write_model() (common/file/model_file.h, steps 3 to 5).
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

namespace {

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

}  // namespace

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

}  // namespace ca
