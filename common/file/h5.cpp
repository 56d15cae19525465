#include "common/file/h5.h"

#include <algorithm>
#include <cstring>
#include <system_error>

#include "common/base/error.h"
#include "common/file/atomic_write.h"

namespace ca::h5 {

// --- errors -------------------------------------------------------------------------------

namespace {

herr_t append_entry(unsigned /*n*/, const H5E_error2_t* entry, void* data) {
  auto* text = static_cast<std::string*>(data);
  char minor[160] = "";
  if (H5Eget_msg(entry->min_num, nullptr, minor, sizeof minor) < 0) minor[0] = '\0';
  const std::string desc = entry->desc != nullptr ? entry->desc : "";
  text->append("\n  ").append(entry->func_name != nullptr ? entry->func_name : "?").append("(): ");
  text->append(desc.empty() ? minor : desc);
  if (!desc.empty() && minor[0] != '\0' && desc != minor)
    text->append(" [").append(minor).append("]");
  return 0;
}

}  // namespace

void init_library() {
  // Function-local static: once per process, thread-safe initialisation.
  static const bool initialised = [] {
    if (H5open() < 0) throw Error("initialising the HDF5 library");
    // Our exceptions carry the stack; HDF5 printing it too would only duplicate it on stderr.
    if (H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr) < 0)
      throw Error("switching off HDF5's automatic error printing");
    return true;
  }();
  (void)initialised;
}

std::string error_stack() {
  std::string text;
  if (H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, append_entry, &text) < 0)
    text += "\n  (HDF5 error stack unreadable)";
  H5Eclear2(H5E_DEFAULT);
  return text;
}

void fail(const std::string& what) {
  const std::string stack = error_stack();
  throw Error(stack.empty() ? what : what + ":" + stack);
}

herr_t check(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
  return status;
}

hid_t check_id(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}

std::string type_name(hid_t type) {
  const std::size_t bytes = H5Tget_size(type);
  switch (H5Tget_class(type)) {
    case H5T_INTEGER:
      return (H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(8 * bytes);
    case H5T_FLOAT:
      return "float" + std::to_string(8 * bytes);
    case H5T_STRING:
      return H5Tis_variable_str(type) > 0 ? "string(variable)"
                                          : "string(" + std::to_string(bytes) + ")";
    default:
      return "HDF5 type class " + std::to_string(static_cast<int>(H5Tget_class(type)));
  }
}

namespace {

// Only lossless conversions: widening within a class, or unsigned into a wider signed.
void check_readable(hid_t stored, hid_t memory, const std::string& what) {
  const H5T_class_t sc = H5Tget_class(stored);
  const H5T_class_t mc = H5Tget_class(memory);
  const std::size_t ss = H5Tget_size(stored);
  const std::size_t ms = H5Tget_size(memory);
  bool ok = false;
  if (sc == H5T_FLOAT && mc == H5T_FLOAT) {
    ok = ms >= ss;
  } else if (sc == H5T_INTEGER && mc == H5T_INTEGER) {
    const H5T_sign_t sg = H5Tget_sign(stored);
    const H5T_sign_t mg = H5Tget_sign(memory);
    ok = (sg == mg && ms >= ss) || (sg == H5T_SGN_NONE && mg == H5T_SGN_2 && ms > ss);
  }
  if (!ok)
    throw Error(what + ": stored as " + type_name(stored) + ", which cannot be read as " +
                type_name(memory) + " without loss");
}

Handle own_type(hid_t id, const std::string& what) { return Handle(check_id(id, what), H5Tclose); }

// Fixed-length, NUL-padded UTF-8 string type of `bytes` bytes (at least 1).
Handle fixed_string_type(std::size_t bytes, const std::string& what) {
  Handle type = own_type(H5Tcopy(H5T_C_S1), what);
  check(H5Tset_size(type.id(), std::max<std::size_t>(bytes, 1)), what);
  check(H5Tset_strpad(type.id(), H5T_STR_NULLPAD), what);
  check(H5Tset_cset(type.id(), H5T_CSET_UTF8), what);
  return type;
}

std::string string_from_fixed(const char* bytes, std::size_t size, H5T_str_t pad) {
  std::size_t n = 0;
  while (n < size && bytes[n] != '\0') ++n;
  if (pad == H5T_STR_SPACEPAD)
    while (n > 0 && bytes[n - 1] == ' ') --n;
  return std::string(bytes, n);
}

// Reads `count` strings stored with type `stored` through `read(mem_type, buffer)`; `space`
// is the dataspace of what is read (needed to free variable-length buffers).
template <class ReadFn>
std::vector<std::string> read_string_values(hid_t stored, hid_t space, hsize_t count,
                                            const std::string& what, ReadFn read) {
  if (H5Tget_class(stored) != H5T_STRING)
    throw Error(what + ": stored as " + type_name(stored) + ", not as strings");
  std::vector<std::string> out;
  out.reserve(count);
  if (count == 0) return out;
  const htri_t variable = check(H5Tis_variable_str(stored), what);
  if (variable > 0) {
    Handle mem = own_type(H5Tcopy(H5T_C_S1), what);
    check(H5Tset_size(mem.id(), H5T_VARIABLE), what);
    check(H5Tset_cset(mem.id(), H5Tget_cset(stored)), what);
    std::vector<char*> pointers(count, nullptr);
    read(mem.id(), pointers.data());
    for (const char* p : pointers) out.emplace_back(p != nullptr ? p : "");
    check(H5Dvlen_reclaim(mem.id(), space, H5P_DEFAULT, pointers.data()), what);
    return out;
  }
  const std::size_t size = H5Tget_size(stored);
  const H5T_str_t pad = H5Tget_strpad(stored);
  Handle mem = own_type(H5Tcopy(stored), what);
  std::vector<char> buffer(count * size);
  read(mem.id(), buffer.data());
  for (hsize_t i = 0; i < count; ++i)
    out.push_back(string_from_fixed(&buffer[i * size], size, pad));
  return out;
}

// Packs values into `size`-byte NUL-padded records; Error for a value that does not fit.
std::vector<char> pack_fixed(std::span<const std::string> values, std::size_t size,
                             const std::string& what) {
  std::vector<char> buffer(std::max<std::size_t>(values.size() * size, 1), '\0');
  for (std::size_t i = 0; i < values.size(); ++i) {
    const std::string& v = values[i];
    if (v.size() > size)
      throw Error(what + ": value " + std::to_string(i) + " is " + std::to_string(v.size()) +
                  " bytes, the dataset holds at most " + std::to_string(size));
    if (v.find('\0') != std::string::npos)
      throw Error(what + ": value " + std::to_string(i) + " contains a NUL byte");
    std::memcpy(&buffer[i * size], v.data(), v.size());
  }
  return buffer;
}

PropertyList link_creation() {
  PropertyList lcpl = PropertyList::create(H5P_LINK_CREATE, "link creation");
  check(H5Pset_create_intermediate_group(lcpl.id(), 1), "setting intermediate group creation");
  return lcpl;
}

hsize_t product(const std::vector<hsize_t>& dims, std::size_t from) {
  hsize_t p = 1;
  for (std::size_t i = from; i < dims.size(); ++i) p *= dims[i];
  return p;
}

std::string row_range(hsize_t first, hsize_t count) {
  return "rows [" + std::to_string(first) + ", " + std::to_string(first + count) + ")";
}

}  // namespace

namespace detail {
hsize_t rows_of(hsize_t size, hsize_t cols) {
  CA_CHECK_GT(cols, hsize_t{0});
  CA_CHECK_EQ(size % cols, hsize_t{0});
  return size / cols;
}
}  // namespace detail

// --- handles ------------------------------------------------------------------------------

Handle::Handle(Handle&& other) noexcept
    : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    close_quietly();
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
    close_ = other.close_;
  }
  return *this;
}

Handle::~Handle() { close_quietly(); }

void Handle::close_quietly() noexcept {
  if (valid() && close_ != nullptr && close_(id_) < 0) H5Eclear2(H5E_DEFAULT);
  id_ = H5I_INVALID_HID;
}

void Handle::close(const std::string& what) {
  if (!valid()) return;
  const hid_t id = std::exchange(id_, H5I_INVALID_HID);
  check(close_(id), what);
}

PropertyList PropertyList::create(hid_t cls, const std::string& what) {
  init_library();
  PropertyList list;
  list.handle_ = Handle(check_id(H5Pcreate(cls), "creating " + what + " property list"), H5Pclose);
  return list;
}

PropertyList PropertyList::copy(const PropertyList& other, hid_t cls, const std::string& what) {
  if (other.is_default()) return create(cls, what);
  init_library();
  PropertyList list;
  list.handle_ =
      Handle(check_id(H5Pcopy(other.id()), "copying " + what + " property list"), H5Pclose);
  return list;
}

PropertyList checksummed_file_access(const PropertyList& base) {
  PropertyList fapl = PropertyList::copy(base, H5P_FILE_ACCESS, "checksummed file access");
  check(H5Pset_libver_bounds(fapl.id(), H5F_LIBVER_V110, H5F_LIBVER_V110),
        "selecting the HDF5 1.10 file format (checksummed metadata)");
  return fapl;
}

unsigned superblock_version(hid_t file) {
  H5F_info2_t info;
  check(H5Fget_info2(file, &info), "reading the superblock version");
  return info.super.version;
}

// --- dataspaces ---------------------------------------------------------------------------

Dataspace Dataspace::scalar() {
  init_library();
  return adopt(H5Screate(H5S_SCALAR), "creating a scalar dataspace");
}

Dataspace Dataspace::simple(const std::vector<hsize_t>& dims,
                            const std::vector<hsize_t>& max_dims) {
  init_library();
  if (dims.empty()) return scalar();
  CA_CHECK(max_dims.empty() || max_dims.size() == dims.size());
  return adopt(H5Screate_simple(static_cast<int>(dims.size()), dims.data(),
                                max_dims.empty() ? nullptr : max_dims.data()),
               "creating a dataspace of rank " + std::to_string(dims.size()));
}

Dataspace Dataspace::adopt(hid_t id, const std::string& what) {
  Dataspace space;
  space.handle_ = Handle(check_id(id, what), H5Sclose);
  return space;
}

int Dataspace::rank() const {
  return check(H5Sget_simple_extent_ndims(id()), "querying a dataspace's rank");
}

std::vector<hsize_t> Dataspace::dims() const {
  std::vector<hsize_t> d(static_cast<std::size_t>(rank()));
  check(H5Sget_simple_extent_dims(id(), d.data(), nullptr), "querying a dataspace's shape");
  return d;
}

std::vector<hsize_t> Dataspace::max_dims() const {
  std::vector<hsize_t> d(static_cast<std::size_t>(rank()));
  check(H5Sget_simple_extent_dims(id(), nullptr, d.data()), "querying a dataspace's shape");
  return d;
}

hsize_t Dataspace::element_count() const {
  const hssize_t n = H5Sget_simple_extent_npoints(id());
  if (n < 0) fail("counting a dataspace's elements");
  return static_cast<hsize_t>(n);
}

void Dataspace::select_rows(hsize_t first, hsize_t count) {
  if (count == 0) return select_none();
  std::vector<hsize_t> start(static_cast<std::size_t>(rank()), 0);
  CA_CHECK(!start.empty());
  std::vector<hsize_t> extent = dims();
  start[0] = first;
  extent[0] = count;
  check(H5Sselect_hyperslab(id(), H5S_SELECT_SET, start.data(), nullptr, extent.data(), nullptr),
        "selecting " + row_range(first, count) + " of a dataspace");
}

void Dataspace::select_none() { check(H5Sselect_none(id()), "clearing a dataspace selection"); }

// --- attributes ---------------------------------------------------------------------------

std::string Attribute::what(const std::string& doing) const {
  return doing + " attribute \"" + name_ + "\" of " + owner_;
}

std::vector<hsize_t> Attribute::shape() const {
  return Dataspace::adopt(H5Aget_space(id()), what("reading the shape of")).dims();
}

hsize_t Attribute::element_count() const {
  return Dataspace::adopt(H5Aget_space(id()), what("reading the shape of")).element_count();
}

void Attribute::read_raw(hid_t mem_type, void* out) const {
  const std::string w = what("reading");
  Handle stored = own_type(H5Aget_type(id()), w);
  check_readable(stored.id(), mem_type, w);
  if (element_count() == 0) return;
  check(H5Aread(id(), mem_type, out), w);
}

std::string Attribute::read_string() const {
  const std::string w = what("reading");
  Handle stored = own_type(H5Aget_type(id()), w);
  Dataspace space = Dataspace::adopt(H5Aget_space(id()), w);
  const hsize_t n = space.element_count();
  if (n != 1) throw Error(w + ": it holds " + std::to_string(n) + " values, not one string");
  return read_string_values(stored.id(), space.id(), n, w, [&](hid_t mem, void* buffer) {
    check(H5Aread(id(), mem, buffer), w);
  })[0];
}

// --- objects ------------------------------------------------------------------------------

std::string Object::child_path(std::string_view name) const {
  if (name.empty() || name == ".") return path_;
  if (name.front() == '/') return std::string(name);
  return path_ == "/" ? "/" + std::string(name) : path_ + "/" + std::string(name);
}

bool Object::has_attribute(std::string_view name) const {
  const std::string n(name);
  return check(H5Aexists(id(), n.c_str()), "checking for attribute \"" + n + "\" of " + where()) >
         0;
}

std::vector<std::string> Object::attribute_names() const {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* attr_name, const H5A_info_t*, void* data) -> herr_t {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(attr_name);
      return 0;
    } catch (...) {
      return -1;
    }
  };
  check(H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names),
        "listing the attributes of " + where());
  return names;
}

Attribute Object::open_attribute(std::string_view name) const {
  const std::string n(name);
  const std::string what = "reading attribute \"" + n + "\" of " + where();
  if (!has_attribute(n)) throw Error(what + ": no such attribute");
  return Attribute(Handle(check_id(H5Aopen(id(), n.c_str(), H5P_DEFAULT), what), H5Aclose), n,
                   where());
}

void Object::write_attribute_raw(std::string_view name, hid_t type, const void* data,
                                 const std::vector<hsize_t>& dims) const {
  const std::string n(name);
  const std::string what = "writing attribute \"" + n + "\" of " + where();
  if (has_attribute(n)) check(H5Adelete(id(), n.c_str()), what);
  Dataspace space = dims.empty() ? Dataspace::scalar() : Dataspace::simple(dims);
  Handle attr(
      check_id(H5Acreate2(id(), n.c_str(), type, space.id(), H5P_DEFAULT, H5P_DEFAULT), what),
      H5Aclose);
  if (space.element_count() > 0) check(H5Awrite(attr.id(), type, data), what);
  attr.close(what);
}

void Object::set_attribute(std::string_view name, std::string_view text) const {
  const std::string what = "writing attribute \"" + std::string(name) + "\" of " + where();
  Handle type = fixed_string_type(text.size(), what);
  const std::string value(text);
  const std::vector<char> packed =
      pack_fixed(std::span<const std::string>(&value, 1), H5Tget_size(type.id()), what);
  write_attribute_raw(name, type.id(), packed.data(), {});
}

std::string Object::string_attribute(std::string_view name) const {
  return open_attribute(name).read_string();
}

void Object::fail_not_one(std::string_view name, std::size_t n) const {
  throw Error("reading attribute \"" + std::string(name) + "\" of " + where() + ": it holds " +
              std::to_string(n) + " values, not one");
}

// --- groups -------------------------------------------------------------------------------

namespace {

Kind kind_of_existing(hid_t location, const std::string& path, const std::string& what) {
  Handle object(check_id(H5Oopen(location, path.empty() ? "." : path.c_str(), H5P_DEFAULT), what),
                H5Oclose);
  switch (H5Iget_type(object.id())) {
    case H5I_GROUP:
      return Kind::Group;
    case H5I_DATASET:
      return Kind::Dataset;
    default:
      return Kind::Other;
  }
}

}  // namespace

bool Group::exists(std::string_view path) const {
  std::string prefix = !path.empty() && path.front() == '/' ? "/" : "";
  std::size_t pos = 0;
  while (pos < path.size()) {
    const std::size_t end = std::min(path.find('/', pos), path.size());
    const std::string_view part = path.substr(pos, end - pos);
    pos = end + 1;
    if (part.empty() || part == ".") continue;
    if (!prefix.empty() && prefix.back() != '/') prefix += '/';
    prefix += part;
    const htri_t e = check(H5Lexists(id(), prefix.c_str(), H5P_DEFAULT),
                           "checking whether " + child_path(prefix) + " exists in " + file_name());
    if (e == 0) return false;
    // A link below a dataset is not there; asking HDF5 would be an error, not "no".
    if (pos < path.size() &&
        kind_of_existing(id(), prefix, "opening " + child_path(prefix) + " in " + file_name()) !=
            Kind::Group)
      return false;
  }
  return true;
}

Kind Group::kind(std::string_view path) const {
  if (!exists(path)) return Kind::Missing;
  return kind_of_existing(id(), std::string(path),
                          "opening " + child_path(path) + " in " + file_name());
}

std::vector<std::string> Group::list() const {
  std::vector<std::string> names;
  auto collect = [](hid_t, const char* link_name, const H5L_info_t*, void* data) -> herr_t {
    try {
      static_cast<std::vector<std::string>*>(data)->emplace_back(link_name);
      return 0;
    } catch (...) {
      return -1;
    }
  };
  check(H5Literate(id(), H5_INDEX_NAME, H5_ITER_INC, nullptr, collect, &names),
        "listing group " + where());
  return names;
}

Group Group::create_group(std::string_view name) const {
  const std::string path = child_path(name);
  const std::string what = "creating group " + path + " in " + file_name();
  PropertyList lcpl = link_creation();
  const std::string n(name);
  return Group(
      Handle(check_id(H5Gcreate2(id(), n.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), what),
             H5Gclose),
      file_name(), path);
}

Group Group::open_group(std::string_view name) const {
  const std::string path = child_path(name);
  const std::string what = "opening group " + path + " in " + file_name();
  if (!exists(name)) throw Error(what + ": no such group");
  const std::string n(name);
  return Group(Handle(check_id(H5Gopen2(id(), n.c_str(), H5P_DEFAULT), what), H5Gclose),
               file_name(), path);
}

namespace {

// Chunking and filters for a new dataset of shape `dims`.
PropertyList dataset_creation(const std::vector<hsize_t>& dims, const DatasetOptions& options,
                              const std::string& what) {
  CA_CHECK(options.deflate_level >= -1 && options.deflate_level <= 9);
  // Compression and growth both need chunked storage; asking for them without is a bug.
  CA_CHECK(options.chunk_rows > 0 || (options.deflate_level < 0 && !options.extendible));
  if (options.chunk_rows == 0) return {};
  CA_CHECK(!dims.empty());
  std::vector<hsize_t> chunk = dims;
  chunk[0] = options.chunk_rows;
  if (!options.extendible) chunk[0] = std::min(chunk[0], dims[0]);
  // HDF5 refuses zero-sized chunks; an empty fixed dataset has nothing to chunk.
  if (std::find(chunk.begin(), chunk.end(), hsize_t{0}) != chunk.end()) return {};
  PropertyList dcpl = PropertyList::create(H5P_DATASET_CREATE, "dataset creation");
  check(H5Pset_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data()), what);
  if (options.deflate_level >= 0) {
    check(H5Pset_shuffle(dcpl.id()), what);
    check(H5Pset_deflate(dcpl.id(), static_cast<unsigned>(options.deflate_level)), what);
  }
  return dcpl;
}

}  // namespace

Dataset Group::create_dataset(std::string_view name, hid_t type, const std::vector<hsize_t>& shape,
                              const DatasetOptions& options) const {
  const std::string path = child_path(name);
  const std::string what = "creating dataset " + path + " in " + file_name();
  std::vector<hsize_t> max_dims;
  if (options.extendible) {
    CA_CHECK(!shape.empty());
    max_dims = shape;
    max_dims[0] = H5S_UNLIMITED;
  }
  Dataspace space = Dataspace::simple(shape, max_dims);
  PropertyList dcpl = dataset_creation(shape, options, what);
  PropertyList lcpl = link_creation();
  const std::string n(name);
  return Dataset(Handle(check_id(H5Dcreate2(id(), n.c_str(), type, space.id(), lcpl.id(), dcpl.id(),
                                            H5P_DEFAULT),
                                 what),
                        H5Dclose),
                 file_name(), path);
}

Dataset Group::open_dataset(std::string_view name) const {
  const std::string path = child_path(name);
  const std::string what = "opening dataset " + path + " in " + file_name();
  if (!exists(name)) throw Error(what + ": no such dataset");
  const std::string n(name);
  return Dataset(Handle(check_id(H5Dopen2(id(), n.c_str(), H5P_DEFAULT), what), H5Dclose),
                 file_name(), path);
}

Dataset Group::create_strings(std::string_view name, hsize_t count, std::size_t max_bytes,
                              const DatasetOptions& options) const {
  Handle type = fixed_string_type(
      max_bytes, "creating string dataset " + child_path(name) + " in " + file_name());
  return create_dataset(name, type.id(), {count}, options);
}

Dataset Group::create_text(std::string_view name, std::size_t bytes) const {
  Handle type =
      fixed_string_type(bytes, "creating text dataset " + child_path(name) + " in " + file_name());
  return create_dataset(name, type.id(), {}, {});
}

Dataset Group::write_strings(std::string_view name, std::span<const std::string> values,
                             const DatasetOptions& options) const {
  std::size_t longest = 0;
  for (const std::string& v : values) longest = std::max(longest, v.size());
  Dataset d = create_strings(name, values.size(), longest, options);
  d.write_strings(values);
  return d;
}

std::vector<std::string> Group::read_strings(std::string_view name) const {
  return open_dataset(name).read_strings();
}

Dataset Group::write_text(std::string_view name, std::string_view text) const {
  Dataset d = create_text(name, text.size());
  d.write_text(text);
  return d;
}

std::string Group::read_text(std::string_view name) const { return open_dataset(name).read_text(); }

// --- files --------------------------------------------------------------------------------

File File::create(const std::filesystem::path& path, const PropertyList& fapl) {
  init_library();
  const std::string name = path.string();
  // The root group is created with the file: without timestamps, which HDF5 would otherwise
  // record in its header (the same content written a second later would differ in bytes).
  const PropertyList fcpl = PropertyList::create(H5P_FILE_CREATE, "file creation of " + name);
  check(H5Pset_obj_track_times(fcpl.id(), 0), "creating HDF5 file " + name + ": root timestamps");
  return File(Handle(check_id(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, fcpl.id(), fapl.id()),
                              "creating HDF5 file " + name),
                     H5Fclose),
              name);
}

File File::open(const std::filesystem::path& path, Access access, const PropertyList& fapl) {
  init_library();
  const std::string name = path.string();
  const bool write = access == Access::ReadWrite;
  const std::string what =
      std::string("opening HDF5 file ") + name + (write ? " for writing" : " for reading");
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(what + ": no such file");
  return File(
      Handle(
          check_id(H5Fopen(name.c_str(), write ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.id()), what),
          H5Fclose),
      name);
}

void File::flush() const {
  check(H5Fflush(id(), H5F_SCOPE_LOCAL), "flushing HDF5 file " + file_name());
}

void File::close() {
  if (!is_open()) return;
  const std::string what = "closing HDF5 file " + file_name();
  const ssize_t open_objects =
      H5Fget_obj_count(id(), H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR);
  if (open_objects < 0) fail(what);
  if (open_objects > 0)
    throw Error(what + ": " + std::to_string(open_objects) +
                " of its datasets, groups or attributes are still open; close them first");
  close_handle(what);
}

// --- datasets -----------------------------------------------------------------------------

Dataspace Dataset::space() const {
  return Dataspace::adopt(H5Dget_space(id()), "reading the shape of dataset " + where());
}

std::vector<hsize_t> Dataset::shape() const { return space().dims(); }
std::vector<hsize_t> Dataset::max_shape() const { return space().max_dims(); }
int Dataset::rank() const { return space().rank(); }
hsize_t Dataset::element_count() const { return space().element_count(); }

hsize_t Dataset::rows() const {
  const std::vector<hsize_t> d = shape();
  return d.empty() ? 1 : d[0];
}

hsize_t Dataset::row_width() const { return product(shape(), 1); }

hsize_t Dataset::chunk_rows() const {
  const std::string what = "reading the layout of dataset " + where();
  Handle dcpl(check_id(H5Dget_create_plist(id()), what), H5Pclose);
  const H5D_layout_t layout = H5Pget_layout(dcpl.id());
  if (layout < 0) fail(what);
  if (layout != H5D_CHUNKED) return 0;
  std::vector<hsize_t> chunk(static_cast<std::size_t>(rank()));
  check(H5Pget_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data()), what);
  return chunk.at(0);
}

bool Dataset::is_compressed() const {
  const std::string what = "reading the filters of dataset " + where();
  Handle dcpl(check_id(H5Dget_create_plist(id()), what), H5Pclose);
  const int n = check(H5Pget_nfilters(dcpl.id()), what);
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0;
    std::size_t cd_count = 0;
    unsigned config = 0;
    const H5Z_filter_t filter = H5Pget_filter2(dcpl.id(), static_cast<unsigned>(i), &flags,
                                               &cd_count, nullptr, 0, nullptr, &config);
    if (filter < 0) fail(what);
    if (filter == H5Z_FILTER_DEFLATE) return true;
  }
  return false;
}

hsize_t Dataset::storage_bytes() const { return H5Dget_storage_size(id()); }

Handle Dataset::stored_type() const {
  return own_type(H5Dget_type(id()), "reading the type of dataset " + where());
}

void Dataset::read_rows_raw(hsize_t first_row, hsize_t count, hid_t mem_type, void* out,
                            hsize_t out_elements, const PropertyList& xfer, bool whole) const {
  const std::string what =
      whole ? "reading dataset " + where()
            : "reading " + row_range(first_row, count) + " of dataset " + where();
  Handle stored = stored_type();
  check_readable(stored.id(), mem_type, what);
  if (whole) {
    CA_CHECK_EQ(out_elements, element_count());
    if (out_elements > 0) check(H5Dread(id(), mem_type, H5S_ALL, H5S_ALL, xfer.id(), out), what);
    return;
  }
  Dataspace file_space = space();
  const std::vector<hsize_t> dims = file_space.dims();
  if (dims.empty()) throw Error(what + ": it is a scalar, it has no rows");
  CA_CHECK_EQ(out_elements, count * product(dims, 1));
  if (first_row > dims[0] || count > dims[0] - first_row)
    throw Error(what + ": it has " + std::to_string(dims[0]) + " rows");
  file_space.select_rows(first_row, count);
  Dataspace memory = Dataspace::simple({std::max<hsize_t>(out_elements, 1)});
  if (out_elements == 0) memory.select_none();
  char dummy = 0;
  check(H5Dread(id(), mem_type, memory.id(), file_space.id(), xfer.id(),
                out != nullptr ? out : &dummy),
        what);
}

void Dataset::write_rows_raw(hsize_t first_row, hid_t mem_type, const void* data, hsize_t elements,
                             const PropertyList& xfer, bool whole) const {
  if (whole) {
    const std::string what = "writing dataset " + where();
    CA_CHECK_EQ(elements, element_count());
    if (elements > 0) check(H5Dwrite(id(), mem_type, H5S_ALL, H5S_ALL, xfer.id(), data), what);
    return;
  }
  Dataspace file_space = space();
  const std::vector<hsize_t> dims = file_space.dims();
  const hsize_t width = product(dims, 1);
  CA_CHECK(!dims.empty());
  CA_CHECK(width > 0 ? elements % width == 0 : elements == 0);
  const hsize_t count = width > 0 ? elements / width : 0;
  const std::string what = "writing " + row_range(first_row, count) + " of dataset " + where();
  if (first_row > dims[0] || count > dims[0] - first_row)
    throw Error(what + ": it has " + std::to_string(dims[0]) + " rows");
  // A dataset of no elements has no storage: a (collective) write of nothing to it fails
  // under MPI-IO. Every rank sees the same shape, so all ranks skip it alike.
  if (dims[0] == 0 || width == 0) return;
  file_space.select_rows(first_row, count);
  Dataspace memory = Dataspace::simple({std::max<hsize_t>(elements, 1)});
  if (elements == 0) memory.select_none();
  const char dummy = 0;
  check(H5Dwrite(id(), mem_type, memory.id(), file_space.id(), xfer.id(),
                 data != nullptr ? data : &dummy),
        what);
}

void Dataset::write_nothing(const PropertyList& xfer) const {
  const std::string what = "taking part in a write of dataset " + where();
  if (element_count() == 0) return;  // see write_rows_raw
  Handle stored = stored_type();
  Dataspace file_space = space();
  file_space.select_none();
  Dataspace memory = Dataspace::simple({1});
  memory.select_none();
  const char dummy[16] = {};
  check(H5Dwrite(id(), stored.id(), memory.id(), file_space.id(), xfer.id(), dummy), what);
}

hsize_t Dataset::grow_for_append(hsize_t elements) const {
  std::vector<hsize_t> dims = shape();
  const std::vector<hsize_t> max_dims = max_shape();
  const std::string what = "appending to dataset " + where();
  if (dims.empty() || max_dims[0] != H5S_UNLIMITED)
    throw Error(what + ": it is not extendible (create it with DatasetOptions::extendible)");
  const hsize_t first = dims[0];
  dims[0] += detail::rows_of(elements, product(dims, 1));
  check(H5Dset_extent(id(), dims.data()), what);
  return first;
}

void Dataset::resize_rows(hsize_t new_rows) const {
  std::vector<hsize_t> dims = shape();
  CA_CHECK(!dims.empty());
  dims[0] = new_rows;
  check(H5Dset_extent(id(), dims.data()),
        "resizing dataset " + where() + " to " + std::to_string(new_rows) + " rows");
}

std::vector<std::string> Dataset::read_strings() const {
  const std::string what = "reading strings from dataset " + where();
  Handle stored = stored_type();
  Dataspace all = space();
  return read_string_values(
      stored.id(), all.id(), all.element_count(), what, [&](hid_t mem, void* buffer) {
        check(H5Dread(id(), mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer), what);
      });
}

std::string Dataset::read_text() const {
  std::vector<std::string> values = read_strings();
  if (values.size() != 1)
    throw Error("reading text from dataset " + where() + ": it holds " +
                std::to_string(values.size()) + " strings, not one");
  return values[0];
}

void Dataset::write_strings(std::span<const std::string> values, hsize_t first_row,
                            const PropertyList& xfer) const {
  const std::string what = "writing strings to dataset " + where();
  Handle stored = stored_type();
  if (H5Tget_class(stored.id()) != H5T_STRING || H5Tis_variable_str(stored.id()) != 0)
    throw Error(what + ": stored as " + type_name(stored.id()) + ", not fixed-length strings");
  const std::vector<char> packed = pack_fixed(values, H5Tget_size(stored.id()), what);
  write_rows_raw(first_row, stored.id(), packed.data(), values.size(), xfer, false);
}

void Dataset::write_text(std::string_view text, const PropertyList& xfer) const {
  const std::string what = "writing text to dataset " + where();
  Handle stored = stored_type();
  if (H5Tget_class(stored.id()) != H5T_STRING || H5Tis_variable_str(stored.id()) != 0)
    throw Error(what + ": stored as " + type_name(stored.id()) + ", not a fixed-length string");
  const std::string value(text);
  const std::vector<char> packed =
      pack_fixed(std::span<const std::string>(&value, 1), H5Tget_size(stored.id()), what);
  write_rows_raw(0, stored.id(), packed.data(), 1, xfer, true);
}

// --- atomic files -------------------------------------------------------------------------

namespace {

// The caller's temporary, or a unique one beside the final path. An MPI-IO file needs one
// shared by every rank (each would pick a different unique name and the create would hang).
std::filesystem::path temporary_for(const std::filesystem::path& final_path,
                                    std::filesystem::path temp_path, const PropertyList& fapl) {
  if (!temp_path.empty()) return temp_path;
#ifdef H5_HAVE_PARALLEL
  if (H5Pget_driver(fapl.id()) == H5FD_MPIO)
    throw Error("AtomicFile " + final_path.string() +
                ": an MPI-IO file needs a temporary path shared by every rank");
#else
  (void)fapl;
#endif
  return unique_temp_path(final_path);
}

}  // namespace

AtomicFile::AtomicFile(std::filesystem::path final_path, const PropertyList& fapl, bool owner,
                       std::filesystem::path temp_path)
    : final_path_(std::move(final_path)),
      temp_path_(temporary_for(final_path_, std::move(temp_path), fapl)),
      owner_(owner) {
  file_ = File::create(temp_path_, fapl);
}

AtomicFile::~AtomicFile() {
  if (committed_) return;
  file_ = File();  // closes quietly
  if (owner_) {
    std::error_code ec;
    std::filesystem::remove(temp_path_, ec);  // nothing to report from a destructor
  }
}

void AtomicFile::close() { file_.close(); }

void AtomicFile::commit() {
  if (committed_) return;
  close();
  if (owner_) {
    std::error_code ec;
    std::filesystem::rename(temp_path_, final_path_, ec);
    if (ec)
      throw Error("renaming " + temp_path_.string() + " to " + final_path_.string() + ": " +
                  ec.message());
  }
  committed_ = true;
}

}  // namespace ca::h5
