// Thin RAII layer over HDF5's C API (1.10), after HighFive's ideas: every C call is
// checked, a failure throws h5::Error with what was attempted plus HDF5's own error stack,
// handles close themselves and their destructors never throw, and HDF5's automatic error
// printing is switched off once per process.
//
// Serial only: common/ never calls MPI. precompute/h5_parallel.h builds the MPI-IO file-access
// and collective transfer property lists and passes them in through the PropertyList
// parameters below.
//
// Conventions (the file format relies on them):
// - Numbers are the <cstdint> fixed-width types plus float/double (see Number). They are
//   stored with the matching H5T_NATIVE_* type (little-endian on our machines).
// - Reads convert only losslessly (same class, same signedness or unsigned into a wider
//   signed type, never narrower): reading a float32 dataset as double works, reading int64
//   as int32 throws. Writes into an existing dataset convert to its stored type.
// - Strings are stored FIXED-LENGTH, UTF-8 tagged, NUL-padded (H5T_STR_NULLPAD), size = the
//   longest value in bytes (at least 1). Fixed length keeps string datasets chunkable,
//   compressible and writable under MPI-IO, which variable-length data is not. Bytes are
//   stored as given (not validated as UTF-8); a value may not contain NUL. Readers accept
//   both fixed- and variable-length strings.
// - Text (the JSON report) is a scalar string dataset, not an attribute: attributes live in
//   the object header, which caps them at 64 KiB.
// - Link creation makes missing intermediate groups: write("equations/offsets", ...) on the
//   root creates /equations if needed.
// - Rows: dimension 0 of a dataset. A 1-D dataset has rows of one element; an n x 3 dataset
//   has rows of 3. Hyperslab reads/writes, appends and chunk sizes count rows.
// - Not thread-safe (the Debian build is not): one thread at a time uses HDF5.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <ranges>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ca::h5 {

// A failed HDF5 call or an unusable file. what(): "<what was attempted>", then (when HDF5 has
// one) ":" and its error stack, one "\n  function(): description [minor]" line per entry,
// API call first, innermost last:
//   creating dataset /x in room.h5:
//     H5Dcreate2(): unable to create dataset [Unable to initialize object]
//     ...
//     H5L__link_cb(): name already exists [Object already exists]
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Switches HDF5's automatic error printing off (once per process) and opens the library.
// Every factory below calls it; call it yourself before raw C calls that precede them.
void init_library();

// HDF5's current error stack as text (one line per entry) and clears it. Empty if none.
std::string error_stack();
// Throws Error(what + error stack). Call right after the failing call: the next HDF5 call
// clears the stack.
[[noreturn]] void fail(const std::string& what);
// Return their argument; throw through fail() when it is negative (HDF5's failure signal).
herr_t check(herr_t status, const std::string& what);
hid_t check_id(hid_t id, const std::string& what);

// --- numbers ------------------------------------------------------------------------------

template <class T>
struct NativeType;  // undefined for unsupported types
template <>
struct NativeType<float> {
  static hid_t id() { return H5T_NATIVE_FLOAT; }
};
template <>
struct NativeType<double> {
  static hid_t id() { return H5T_NATIVE_DOUBLE; }
};
template <>
struct NativeType<std::int32_t> {
  static hid_t id() { return H5T_NATIVE_INT32; }
};
template <>
struct NativeType<std::uint32_t> {
  static hid_t id() { return H5T_NATIVE_UINT32; }
};
template <>
struct NativeType<std::int64_t> {
  static hid_t id() { return H5T_NATIVE_INT64; }
};
template <>
struct NativeType<std::uint64_t> {
  static hid_t id() { return H5T_NATIVE_UINT64; }
};
template <>
struct NativeType<std::uint8_t> {
  static hid_t id() { return H5T_NATIVE_UINT8; }
};

template <class T>
concept Number = requires {
  NativeType<T>::id();
};

// A contiguous range of numbers we can hand to HDF5 (std::vector, std::array, std::span).
template <class R>
concept NumberRange = std::ranges::contiguous_range<R> && std::ranges::sized_range<R> &&
    Number<std::remove_cv_t<std::ranges::range_value_t<R>>>;
// The same, writable (a read destination).
template <class R>
concept MutableNumberRange =
    NumberRange<R> && !std::is_const_v<std::remove_reference_t<std::ranges::range_reference_t<R>>>;

template <NumberRange R>
using RangeValue = std::remove_cv_t<std::ranges::range_value_t<R>>;

// "int32", "float64", "string(12)", ... for messages.
std::string type_name(hid_t type);

// --- handles ------------------------------------------------------------------------------

using CloseFunction = herr_t (*)(hid_t);

// Owns one HDF5 id and the H5*close that releases it. Move-only.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, CloseFunction closer) noexcept : id_(id), close_(closer) {}
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();  // closes; a failure is dropped (destructors never throw)

  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and throws Error(what + stack) on failure (closing a file flushes it).
  void close(const std::string& what);

 private:
  void close_quietly() noexcept;
  hid_t id_ = H5I_INVALID_HID;
  CloseFunction close_ = nullptr;
};

// A property list; default-constructed it stands for H5P_DEFAULT.
class PropertyList {
 public:
  PropertyList() = default;
  // A new list of class `cls` (H5P_FILE_ACCESS, H5P_DATASET_XFER, ...); `what` names it in
  // errors ("file access").
  static PropertyList create(hid_t cls, const std::string& what);
  // A copy of `other` (of class `cls` when `other` is the default list) to change.
  static PropertyList copy(const PropertyList& other, hid_t cls, const std::string& what);
  hid_t id() const { return handle_.valid() ? handle_.id() : H5P_DEFAULT; }
  bool is_default() const { return !handle_.valid(); }

 private:
  Handle handle_;
};

// File access that writes HDF5 1.10 metadata (superblock v3, object headers v2, checksummed
// chunk indices and heaps): every piece of metadata carries a checksum, which HDF5 verifies
// when it loads it, so damaged metadata is an error instead of being parsed. `base` is the
// list to extend (the MPI-IO one of a parallel writer), default: the POSIX driver.
PropertyList checksummed_file_access(const PropertyList& base = {});
// The superblock version of an open file (0, 1: no checksums; 2, 3: checksummed metadata).
unsigned superblock_version(hid_t file);

// A dataspace: its shape and a selection.
class Dataspace {
 public:
  static Dataspace scalar();
  // max_dims empty: fixed at dims. Use H5S_UNLIMITED in max_dims for an extendible dimension.
  static Dataspace simple(const std::vector<hsize_t>& dims,
                          const std::vector<hsize_t>& max_dims = {});
  // Takes ownership of an id returned by H5Dget_space/H5Aget_space.
  static Dataspace adopt(hid_t id, const std::string& what);

  hid_t id() const { return handle_.id(); }
  int rank() const;  // 0 for a scalar
  std::vector<hsize_t> dims() const;
  std::vector<hsize_t> max_dims() const;
  hsize_t element_count() const;
  // Selects rows [first, first + count) across all of dims 1.. (rank >= 1).
  void select_rows(hsize_t first, hsize_t count);
  void select_none();

 private:
  Handle handle_;
};

// An attribute (opened through Object::open_attribute).
class Attribute {
 public:
  const std::string& name() const { return name_; }
  hid_t id() const { return handle_.id(); }
  std::vector<hsize_t> shape() const;  // {} for a scalar
  hsize_t element_count() const;
  template <Number T>
  std::vector<T> read() const {
    std::vector<T> out(element_count());
    read_raw(NativeType<T>::id(), out.data());
    return out;
  }
  std::string read_string() const;  // fixed- or variable-length, one element

 private:
  friend class Object;
  Attribute(Handle handle, std::string name, std::string owner)
      : handle_(std::move(handle)), name_(std::move(name)), owner_(std::move(owner)) {}
  void read_raw(hid_t mem_type, void* out) const;
  std::string what(const std::string& doing) const;
  Handle handle_;
  std::string name_;
  std::string owner_;  // "/equations in room.h5"
};

// A file, group or dataset: something that has a path and carries attributes.
// Setting an attribute that exists replaces it.
class Object {
 public:
  hid_t id() const { return handle_.id(); }
  const std::string& file_name() const { return file_; }
  const std::string& path() const { return path_; }  // "/" for the file's root
  // "/equations/offsets in room.h5", as used in every message.
  std::string where() const { return path_ + " in " + file_; }

  bool has_attribute(std::string_view name) const;
  std::vector<std::string> attribute_names() const;  // in name order
  // Missing: Error "reading attribute \"name\" of <where>: no such attribute".
  Attribute open_attribute(std::string_view name) const;

  template <Number T>
  void set_attribute(std::string_view name, T value) const {
    write_attribute_raw(name, NativeType<T>::id(), &value, {});
  }
  template <NumberRange R>
  void set_attribute(std::string_view name, const R& values) const {
    write_attribute_raw(name, NativeType<RangeValue<R>>::id(), std::ranges::data(values),
                        {static_cast<hsize_t>(std::ranges::size(values))});
  }
  void set_attribute(std::string_view name, std::string_view text) const;

  // One number: the attribute must hold exactly one element.
  template <Number T>
  T attribute(std::string_view name) const {
    std::vector<T> v = open_attribute(name).read<T>();
    if (v.size() != 1) fail_not_one(name, v.size());
    return v[0];
  }
  template <Number T>
  std::vector<T> attribute_vector(std::string_view name) const {
    return open_attribute(name).read<T>();
  }
  std::string string_attribute(std::string_view name) const;

 protected:
  Object() = default;
  Object(Handle handle, std::string file, std::string path)
      : handle_(std::move(handle)), file_(std::move(file)), path_(std::move(path)) {}
  // For the explicit File::close: a checked close of the handle.
  void close_handle(const std::string& what) { handle_.close(what); }
  // The absolute path of `name` relative to this object.
  std::string child_path(std::string_view name) const;

 private:
  void write_attribute_raw(std::string_view name, hid_t type, const void* data,
                           const std::vector<hsize_t>& dims) const;
  [[noreturn]] void fail_not_one(std::string_view name, std::size_t n) const;
  Handle handle_;
  std::string file_;
  std::string path_;
};

// How a dataset is laid out on disk.
struct DatasetOptions {
  // Rows per chunk; 0: contiguous. Clamped to the row count for fixed-size datasets (a fixed
  // dataset with 0 rows is stored contiguous). 64 Ki rows is a good default for streaming.
  hsize_t chunk_rows = 0;
  // -1: no compression; 0..9: shuffle + deflate at that level. Needs chunk_rows > 0.
  int deflate_level = -1;
  // Unlimited rows, grown by Dataset::append. Needs chunk_rows > 0.
  bool extendible = false;
};

class Dataset;

enum class Kind { Missing, Group, Dataset, Other };

// A group (and, through File, the root group).
class Group : public Object {
 public:
  // Paths are relative to this group or absolute ("/a/b"). exists() checks every component,
  // so "a/b" is false (not an error) when "a" is missing or not a group.
  bool exists(std::string_view path) const;
  Kind kind(std::string_view path) const;
  std::vector<std::string> list() const;  // link names in this group, in name order

  Group create_group(std::string_view name) const;
  Group open_group(std::string_view name) const;  // missing: Error naming the path

  // A dataset of type T and `shape` ({rows} or {rows, cols, ...}); with options.extendible
  // the rows grow from shape[0] (may be 0).
  template <Number T>
  Dataset create_dataset(std::string_view name, const std::vector<hsize_t>& shape,
                         const DatasetOptions& options = {}) const;
  // Same with any HDF5 type (a string type, say).
  Dataset create_dataset(std::string_view name, hid_t type, const std::vector<hsize_t>& shape,
                         const DatasetOptions& options = {}) const;
  Dataset open_dataset(std::string_view name) const;  // missing: Error naming the path

  // Whole-dataset helpers. write(): 1-D of data.size(); write_matrix(): rows x cols,
  // row-major, data.size() a multiple of cols (vertices: n x 3).
  template <NumberRange R>
  Dataset write(std::string_view name, const R& data, const DatasetOptions& options = {}) const;
  template <NumberRange R>
  Dataset write_matrix(std::string_view name, const R& data, hsize_t cols,
                       const DatasetOptions& options = {}) const;
  // Everything, flattened row-major (any rank).
  template <Number T>
  std::vector<T> read(std::string_view name) const;

  // 1-D string dataset (material names); see the string convention above.
  Dataset write_strings(std::string_view name, std::span<const std::string> values,
                        const DatasetOptions& options = {}) const;
  std::vector<std::string> read_strings(std::string_view name) const;
  // Scalar string dataset (the JSON report).
  Dataset write_text(std::string_view name, std::string_view text) const;
  std::string read_text(std::string_view name) const;

  // The empty string datasets the two writers above make, for writing in parts (parallel).
  // max_bytes: the longest value in bytes; count: the number of values.
  Dataset create_strings(std::string_view name, hsize_t count, std::size_t max_bytes,
                         const DatasetOptions& options = {}) const;
  Dataset create_text(std::string_view name, std::size_t bytes) const;

 protected:
  Group() = default;
  Group(Handle handle, std::string file, std::string path)
      : Object(std::move(handle), std::move(file), std::move(path)) {}
};

enum class Access { ReadOnly, ReadWrite };

// An HDF5 file; as a Group it is the root group "/". `fapl`: file-access property list
// (default: the sec2 POSIX driver; precompute passes an MPI-IO one, and then every call that
// touches metadata is collective, see precompute/h5_parallel.h).
class File : public Group {
 public:
  File() = default;  // not open; is_open() is false
  // Creates or truncates `path`.
  static File create(const std::filesystem::path& path, const PropertyList& fapl = {});
  // A missing file, a non-HDF5 file or a truncated one: Error naming the file.
  static File open(const std::filesystem::path& path, Access access = Access::ReadOnly,
                   const PropertyList& fapl = {});

  void flush() const;
  // Closes now, checked (the destructor closes too, but cannot report a failed flush).
  // Datasets, groups and attributes of this file must be closed (destroyed) first: HDF5
  // would otherwise keep the file open behind our back. Throws Error if some are open.
  void close();
  bool is_open() const { return id() >= 0; }

 private:
  File(Handle handle, std::string file) : Group(std::move(handle), std::move(file), "/") {}
};

// A dataset. Shape queries reflect appends.
class Dataset : public Object {
 public:
  Dataspace space() const;
  std::vector<hsize_t> shape() const;      // {} for a scalar
  std::vector<hsize_t> max_shape() const;  // H5S_UNLIMITED in dim 0 when extendible
  int rank() const;
  hsize_t rows() const;       // shape[0]; 1 for a scalar
  hsize_t row_width() const;  // elements per row: product of shape[1..]
  hsize_t element_count() const;
  hsize_t chunk_rows() const;     // 0 when contiguous
  bool is_compressed() const;     // has the deflate filter
  hsize_t storage_bytes() const;  // bytes allocated in the file for the raw data
  // Copy of the stored datatype (type_name(d.stored_type().id()) says "float32", ...).
  Handle stored_type() const;

  // Whole dataset, flattened row-major.
  template <Number T>
  std::vector<T> read(const PropertyList& xfer = {}) const {
    std::vector<T> out(element_count());
    read_rows_raw(0, rows(), NativeType<T>::id(), out.data(), out.size(), xfer, true);
    return out;
  }
  // Hyperslab read of rows [first_row, first_row + count) into `out`, whose size must be
  // count * row_width() (count = out.size() / row_width()). Contract: reads only those rows
  // (touching only the chunks that hold them) and allocates nothing of the dataset's size,
  // so the viewer can stream a file of any size in fixed-size pieces. Rows past the end:
  // Error naming the range and the dataset.
  template <MutableNumberRange R>
  void read_rows_into(hsize_t first_row, R&& out, const PropertyList& xfer = {}) const {
    const hsize_t n = static_cast<hsize_t>(std::ranges::size(out));
    read_rows_raw(first_row, row_width() == 0 ? 0 : n / row_width(),
                  NativeType<RangeValue<R>>::id(), std::ranges::data(out), n, xfer, false);
  }
  template <Number T>
  std::vector<T> read_rows(hsize_t first_row, hsize_t count, const PropertyList& xfer = {}) const {
    std::vector<T> out(count * row_width());
    read_rows_into(first_row, out, xfer);
    return out;
  }

  // Whole dataset; data.size() must equal element_count().
  template <NumberRange R>
  void write(const R& data, const PropertyList& xfer = {}) const {
    write_rows_raw(0, NativeType<RangeValue<R>>::id(), std::ranges::data(data),
                   static_cast<hsize_t>(std::ranges::size(data)), xfer, true);
  }
  // Rows [first_row, first_row + data.size() / row_width()). data.size() must be a multiple
  // of row_width(). Empty data takes part in a collective write without contributing.
  template <NumberRange R>
  void write_rows(hsize_t first_row, const R& data, const PropertyList& xfer = {}) const {
    write_rows_raw(first_row, NativeType<RangeValue<R>>::id(), std::ranges::data(data),
                   static_cast<hsize_t>(std::ranges::size(data)), xfer, false);
  }
  // Grows an extendible dataset by data.size() / row_width() rows and writes them there.
  template <NumberRange R>
  void append(const R& data) const {
    const hsize_t n = static_cast<hsize_t>(std::ranges::size(data));
    const hsize_t first = grow_for_append(n);
    write_rows_raw(first, NativeType<RangeValue<R>>::id(), std::ranges::data(data), n, {}, false);
  }
  // Sets the row count of an extendible dataset.
  void resize_rows(hsize_t rows) const;
  // Takes part in a collective write (MPI-IO, collective transfer) with nothing selected.
  void write_nothing(const PropertyList& xfer = {}) const;

  // String datasets (1-D) and text (scalar string) datasets.
  std::vector<std::string> read_strings() const;
  std::string read_text() const;
  // Values into rows [first_row, first_row + values.size()); each at most the stored size.
  void write_strings(std::span<const std::string> values, hsize_t first_row = 0,
                     const PropertyList& xfer = {}) const;
  void write_text(std::string_view text, const PropertyList& xfer = {}) const;

 private:
  friend class Group;
  Dataset(Handle handle, std::string file, std::string path)
      : Object(std::move(handle), std::move(file), std::move(path)) {}
  void read_rows_raw(hsize_t first_row, hsize_t count, hid_t mem_type, void* out,
                     hsize_t out_elements, const PropertyList& xfer, bool whole) const;
  void write_rows_raw(hsize_t first_row, hid_t mem_type, const void* data, hsize_t elements,
                      const PropertyList& xfer, bool whole) const;
  hsize_t grow_for_append(hsize_t elements) const;
};

template <Number T>
Dataset Group::create_dataset(std::string_view name, const std::vector<hsize_t>& shape,
                              const DatasetOptions& options) const {
  return create_dataset(name, NativeType<T>::id(), shape, options);
}

template <NumberRange R>
Dataset Group::write(std::string_view name, const R& data, const DatasetOptions& options) const {
  Dataset d =
      create_dataset<RangeValue<R>>(name, {static_cast<hsize_t>(std::ranges::size(data))}, options);
  d.write(data);
  return d;
}

template <Number T>
std::vector<T> Group::read(std::string_view name) const {
  return open_dataset(name).read<T>();
}

namespace detail {
// Rows of a row-major rows x cols block of `size` elements; a size that is not a multiple
// of cols > 0 is a bug (CA_CHECK, InternalError).
hsize_t rows_of(hsize_t size, hsize_t cols);
}  // namespace detail

template <NumberRange R>
Dataset Group::write_matrix(std::string_view name, const R& data, hsize_t cols,
                            const DatasetOptions& options) const {
  const hsize_t rows = detail::rows_of(static_cast<hsize_t>(std::ranges::size(data)), cols);
  Dataset d = create_dataset<RangeValue<R>>(name, {rows, cols}, options);
  d.write(data);
  return d;
}

// Writes a file under a temporary name and moves it to its final name only on commit(), so
// an interrupted run never leaves a file at the final path that looks complete.
//
// - The temporary is `temp_path` (default: unique_temp_path(final_path) of
//   common/file/atomic_write.h, unique per process and call, in the same directory, so the rename
//   is atomic on POSIX and replaces an older final file).
// - Destroyed without commit(): the file is closed and the owner removes the temporary.
// - Several MPI ranks (fapl = MPI-IO, see precompute/h5_parallel.h): every rank constructs it
//   with the same paths (the create is collective; a per-rank unique name would not work:
//   rank 0 picks the temporary and broadcasts it) and
//   owner = (rank == 0). To finish, every rank calls close() (collective), the caller does
//   MPI_Barrier, then every rank calls commit(): only the owner renames. A rank that dies
//   mid-run leaves at most the temporary (abort with MPI_Abort; a collective close in the
//   destructor of one rank only would hang).
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path final_path, const PropertyList& fapl = {},
                      bool owner = true, std::filesystem::path temp_path = {});
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  File& file() { return file_; }
  const std::filesystem::path& final_path() const { return final_path_; }
  const std::filesystem::path& temp_path() const { return temp_path_; }
  // Closes the file, checked (see File::close). Idempotent.
  void close();
  // close() if still open, then (owner) renames the temporary onto the final path.
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path final_path_;
  std::filesystem::path temp_path_;
  bool owner_;
  bool committed_ = false;
  File file_;
};

}  // namespace ca::h5
