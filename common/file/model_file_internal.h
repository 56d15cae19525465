// Shared by the three parts of the model file (common/file/model_file.h, docs/file-format.md):
// model_file_layout.cpp (names, the table of datasets, creating a layout),
// model_file_writer.cpp (writing tables and rows) and model_file.cpp (reading, and the checks
// that the writer and the reader both make). Not for use outside them.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/error.h"
#include "common/file/model_file.h"

namespace ca::model_file_detail {

// Rows per hyperslab when the reader streams an array (offsets checks, AoS assembly).
constexpr std::uint64_t kReadBlock = 65536;
constexpr int kMaxBounceGroups = 1024;
constexpr int kMaxLeafLevel = 10;  // SkyDome::kMaxLeafLevel

constexpr std::array<Receivers, 2> kReceiverSets{Receivers::Patches, Receivers::Sensors};

inline std::string str(std::uint64_t v) { return std::to_string(v); }

// --- failures (model_file.cpp) ------------------------------------------------------------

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
                 std::uint64_t limit, std::string_view what);
// Rows [first_row, first_row + values.size()) of an offsets array of `rows` rows that must
// start at 0, never decrease and end at `end` (the row count of `target`). `previous` carries
// the last value between blocks.
void check_offsets_block(const Complaint& complain, std::string_view dataset,
                         std::span<const std::uint64_t> values, std::uint64_t first_row,
                         std::uint64_t rows, std::uint64_t end, std::string_view target,
                         std::uint64_t* previous);
// A whole in-memory offsets array.
void check_offsets(const Complaint& complain, std::string_view dataset,
                   std::span<const std::uint64_t> values, std::uint64_t end,
                   std::string_view target);
// What is wrong with a monomial key over `variables` variables; empty if nothing.
std::string monomial_problem(std::uint64_t key, std::uint64_t variables);

// --- names and the dataset table (model_file_layout.cpp) ----------------------------------

std::string equations_group(Receivers which);
std::string transport_group(Receivers which);
std::string eq_path(Receivers which, std::string_view field);
std::string tr_path(Receivers which, std::string_view field);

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

// Every group of a layout, parents first.
std::vector<std::string> group_paths(const ModelLayout& l);
// Every dataset of a layout: path, type, shape, storage.
std::vector<Spec> dataset_specs(const ModelLayout& l);
std::vector<hsize_t> spec_dims(const Spec& spec);
std::string shape_text(const std::vector<hsize_t>& dims);

// --- checks shared by the writer and the reader (model_file.cpp) --------------------------

// The first node id of a dome level.
inline std::uint64_t first_node(int level) {
  return 4 * ((std::uint64_t{1} << (2 * level)) - 1) / 3;
}

void check_variable_ref(const Complaint& complain, const Model& model, std::string_view dataset,
                        std::size_t m, int v, VariableKind kind);
void check_lights(const Complaint& complain, const Model& model);
// Everything but the per-receiver rows: indices between the tables.
void check_tables(const Complaint& complain, const Model& model);
// What a sky node id must be below, for messages.
std::string dome_nodes(int leaf_level);
// Local rows of a range about to be written: offsets consistent with its entries.
void check_local_offsets(const Complaint& complain, const std::string& dataset,
                         std::span<const std::uint64_t> offsets, std::uint64_t expected_size,
                         std::uint64_t entries, std::string_view target);

// --- the model's rows by receiver set -----------------------------------------------------

inline const ReceiverEquations& equations_of(const Model& model, Receivers which) {
  return which == Receivers::Patches ? model.equations.patches : model.equations.sensors;
}
inline const TransportRows& transport_of(const Model& model, Receivers which) {
  return which == Receivers::Patches ? model.patch_transport : model.sensor_transport;
}

}  // namespace ca::model_file_detail
