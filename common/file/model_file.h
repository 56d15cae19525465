// The HDF5 file of one precompute (docs/file-format.md): writer, whole-file reader
// and a streaming accessor for the viewer.
//
// Writing is split so that the parallel writer of precompute/ (MPI ranks that each own a
// contiguous range of patches) uses the same layout and the same row writers:
//
//   1. model_layout()        sizes of everything; a parallel writer sums the per-rank row
//                            counts (MPI_Allreduce) into ReceiverLayout.
//   2. create_model_layout() every group, dataset and attribute but `complete` (collective:
//                            every rank, same layout).
//   3. write_model_tables()  provenance, site, geometry, materials, variables, monomials,
//                            lights, point lights, sensors (every rank holds these; one rank
//                            contributes data, the others pass contribute = false).
//   4. write_equation_rows() / write_transport_rows()
//                            a contiguous range of receivers' rows at the offsets a prefix
//                            sum gave (EquationRowsAt / TransportRowsAt); exactly one range
//                            per receiver set has ends_set (it writes the closing offset).
//   5. mark_model_complete() the root attribute `complete = 1`, last, then commit the file.
//
// The file is created with h5::checksummed_file_access() (over the MPI-IO list in parallel):
// readers refuse a file without checksummed metadata.
//
// write_model() is exactly that with one range covering everything. With an MPI-IO file
// (precompute/h5_parallel.h) every call above is made by every rank, with a collective
// transfer list as `xfer` and RowWriteOptions::block_rows = 0 (one write call per dataset,
// so all ranks make the same calls). Objects are created without timestamps, so the same
// model always gives the same bytes.
//
// Reading: a file without `complete = 1`, of another format or version, or whose structure
// is inconsistent is refused with InputError naming the file and the dataset. ModelFile
// checks the structure (shapes, tables, every offsets array) when it opens, linear in the
// number of receivers; every row read checks the indices it returns (light, monomial, sky
// node, transport target), so rows are never used unchecked.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

#include "common/evaluation/model.h"
#include "common/file/h5.h"

namespace ca {

inline constexpr std::string_view kModelFormat = "colored-architecture-radiosity";
// 2: HDF5 1.10 metadata (checksummed) and a Fletcher-32 checksum on every array.
inline constexpr int kModelFormatVersion = 2;

// The two receiver sets of the equations: /equations/patches and /equations/sensors.
enum class Receivers { Patches, Sensors };
const char* to_string(Receivers which);  // "patches", "sensors"

struct ModelWriteOptions {
  std::uint64_t chunk_rows = 65536;  // rows per chunk of the big arrays
  int deflate_level = 4;             // shuffle + deflate; -1: uncompressed
  bool store_transport = true;       // write /transport (the exact reference needs it)
};

// Rows of one receiver set.
struct ReceiverLayout {
  std::uint64_t receivers = 0;
  int bounce_groups = 1;
  std::uint64_t sky_entries = 0;
  std::uint64_t terms = 0;
  std::uint64_t transport_entries = 0;  // used when ModelLayout::transport
};

// Sizes of everything in a file: what create_model_layout() makes the datasets from.
struct ModelLayout {
  std::uint64_t vertices = 0;
  std::uint64_t patches = 0;
  std::uint64_t materials = 0;
  std::uint64_t variables = 0;
  std::uint64_t monomials = 0;
  std::uint64_t lights = 0;
  std::uint64_t point_lights = 0;
  std::uint64_t sensors = 0;
  int sky_leaf_level = 6;
  int transfer_level = 2;
  int exact_bounces = 0;       // /equations attribute exact_bounces
  ReceiverLayout patch_rows;   // receivers == patches
  ReceiverLayout sensor_rows;  // receivers == sensors
  bool transport = true;
  // Bytes of the longest value: fixed-length strings are stored this wide (see h5.h).
  std::size_t scene_file_bytes = 0;
  std::size_t scene_hash_bytes = 0;
  std::size_t settings_bytes = 0;
  std::size_t report_bytes = 0;
  std::size_t material_name_bytes = 0;
  std::size_t point_light_name_bytes = 0;
  std::size_t sensor_name_bytes = 0;

  const ReceiverLayout& receivers(Receivers which) const;
  ReceiverLayout& receivers(Receivers which);
};

// Sky nodes of a dome down to `leaf_level`: 4·(4^(L+1) − 1)/3.
std::uint64_t sky_node_count(int leaf_level);

// The sizes of `model` (its receiver rows as they are: a rank's share in a parallel run).
ModelLayout model_layout(const Model& model, const ModelWriteOptions& options = {});

// The whole file, serially: under a unique temporary beside `path` (unique_temp_path), renamed onto
// `path` only when everything, `complete` last, is written. Throws h5::Error on I/O failure,
// InternalError (CA_CHECK) on an inconsistent model; either way nothing is left at `path` (an older
// file there stays).
void write_model(const Model& model, const std::filesystem::path& path,
                 const ModelWriteOptions& options = {});

// --- the parts of write_model(), for the parallel writer ----------------------------------

// Root attributes `format`, `format_version`, every group and dataset at its full size, and
// the attributes that come from the layout (levels, bounce_groups). CA_CHECKs the layout.
void create_model_layout(const h5::Group& root, const ModelLayout& layout,
                         const ModelWriteOptions& options = {});

// Provenance, site, geometry, materials, variables, monomials, lights, point lights and
// sensors, after checking them against each other (CA_CHECK: InternalError naming the
// dataset). contribute = false: takes part in every write with no data (parallel ranks
// other than the one writing these); attributes are written by every caller.
void write_model_tables(const h5::Group& root, const ModelLayout& layout, const Model& model,
                        bool contribute = true, const h5::PropertyList& xfer = {});

struct RowWriteOptions {
  // Rows per write call, which bounds the temporary copy of one field. 0: the whole range in
  // one call per dataset (required for collective writes, so that ranks make equal calls).
  std::uint64_t block_rows = 1 << 20;
};

// Where a range of receivers' equations goes: global indices from a prefix sum.
struct EquationRowsAt {
  std::uint64_t first_receiver = 0;
  std::uint64_t first_sky_entry = 0;
  std::uint64_t first_term = 0;
  bool ends_set = true;  // this range is the last one: it writes the closing offsets
};

// `rows` holds the range's receivers with local offsets (starting at 0); they are written
// shifted by `at`. CA_CHECKs the offsets, the indices against the layout and that the range
// fits, so an inconsistent model fails here, before `complete` is written.
void write_equation_rows(const h5::Group& root, const ModelLayout& layout, Receivers which,
                         const ReceiverEquations& rows, const EquationRowsAt& at = {},
                         const RowWriteOptions& options = {}, const h5::PropertyList& xfer = {});

struct TransportRowsAt {
  std::uint64_t first_receiver = 0;
  std::uint64_t first_entry = 0;
  bool ends_set = true;
};

// As write_equation_rows(), for the transport rows (layout.transport must be set).
void write_transport_rows(const h5::Group& root, const ModelLayout& layout, Receivers which,
                          const TransportRows& rows, const TransportRowsAt& at = {},
                          const RowWriteOptions& options = {}, const h5::PropertyList& xfer = {});

// The root attribute complete = 1. Last, after every row is written.
void mark_model_complete(const h5::Group& root);

// --- reading ------------------------------------------------------------------------------

// The whole file in memory, every part checked. InputError naming the file on any problem.
Model read_model(const std::filesystem::path& path);

// An open, checked file whose big arrays are read in row ranges (hyperslabs), so the viewer
// never holds the whole term array in memory. Move-only. Row reads: [first, first +
// out.size()); rows past the end, damaged chunks (a failed decompression), indices out of
// range and floats that are not finite or outside their range (docs/file-format.md, "What
// readers check") throw InputError naming the file, the dataset and the row.
class ModelFile {
 public:
  // Checks format, version, `complete`, every dataset's shape, the tables and every offsets
  // array. InputError naming the file (and the dataset) on any problem.
  explicit ModelFile(const std::filesystem::path& path);

  const std::filesystem::path& path() const { return path_; }
  const h5::File& file() const { return file_; }
  // Sizes as stored (string widths are left 0).
  const ModelLayout& layout() const { return layout_; }
  // Everything except the per-receiver rows: equations.patches and equations.sensors carry
  // only bounce_groups (their rows are empty), the transport rows are empty.
  const Model& tables() const { return tables_; }
  bool has_transport() const { return layout_.transport; }

  std::uint64_t receiver_count(Receivers which) const;
  int bounce_groups(Receivers which) const;
  std::uint64_t sky_entry_count(Receivers which) const;
  std::uint64_t term_count(Receivers which) const;
  std::uint64_t transport_entry_count(Receivers which) const;  // 0 without transport

  // Offsets arrays: receiver_count + 1 rows (sky, transport), receiver_count·G + 1 (terms).
  void read_sky_offsets(Receivers which, std::uint64_t first, std::span<std::uint64_t> out) const;
  void read_term_offsets(Receivers which, std::uint64_t first, std::span<std::uint64_t> out) const;
  void read_transport_offsets(Receivers which, std::uint64_t first,
                              std::span<std::uint64_t> out) const;

  void read_sky_entries(Receivers which, std::uint64_t first, std::span<SkyTreeEntry> out) const;
  void read_terms(Receivers which, std::uint64_t first, std::span<Term> out) const;
  void read_transport(Receivers which, std::uint64_t first, std::span<TransportEntry> out) const;

  // The same rows field by field, straight into buffers (GPU staging): all spans of the same
  // row count, coefficient/factor 3 floats per row.
  void read_sky_fields(Receivers which, std::uint64_t first, std::span<std::uint32_t> node,
                       std::span<std::uint32_t> monomial, std::span<float> fraction) const;
  void read_term_fields(Receivers which, std::uint64_t first, std::span<std::uint32_t> light,
                        std::span<std::uint32_t> monomial, std::span<float> coefficient) const;

  // One receiver set's rows, whole.
  ReceiverEquations read_equations(Receivers which) const;
  TransportRows read_transport_rows(Receivers which) const;  // {0}-offsets rows without transport

  // "/equations/patches/term_light" and the like: where a field lives.
  static std::string equations_dataset(Receivers which, std::string_view field);
  static std::string transport_dataset(Receivers which, std::string_view field);

 private:
  void open_checked();
  void read_layout();
  void check_storage(const h5::Dataset& d) const;
  void read_tables();
  void check_offsets() const;
  void read_offsets(const std::string& dataset, std::uint64_t first,
                    std::span<std::uint64_t> out) const;
  // One hyperslab; an HDF5 failure becomes InputError naming the file.
  template <class T>
  void read_rows(const std::string& dataset, std::uint64_t first, std::span<T> out) const;
  [[noreturn]] void refuse(const std::string& message) const;

  std::filesystem::path path_;
  h5::File file_;
  ModelLayout layout_;
  Model tables_;
};

}  // namespace ca
