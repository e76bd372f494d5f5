#include "uq/store/hdf5_file.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <type_traits>

namespace rdea::uq {

static_assert(std::is_same_v<hid_t, std::int64_t>, "hid_t is expected to be int64_t (HDF5 >= 1.10)");

namespace {

/// The innermost message of HDF5's error stack, which says what went wrong.
std::string hdf5_message() {
  std::string message;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
        auto* out = static_cast<std::string*>(data);
        if (n == 0 && err->desc != nullptr) *out = err->desc;
        return 0;
      },
      &message);
  H5Eclear2(H5E_DEFAULT);
  return message.empty() ? std::string("unknown HDF5 error") : message;
}

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw std::runtime_error("HDF5: " + what + ": " + hdf5_message());
  return id;
}

void check_status(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: " + what + ": " + hdf5_message());
}

/// Closes an HDF5 handle with the right close function when it goes out of scope.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(Handle&& other) noexcept : id_(other.id_), close_(other.close_) { other.id_ = -1; }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle& operator=(Handle&&) = delete;
  operator hid_t() const { return id_; }  // NOLINT: used as the C handle

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void disable_auto_print() {
  static const bool done = [] {
    // HDF5's exit handler closes files left open; a file whose close failed (a write past a full
    // disk) is left half-closed and that handler then crashes (HDF5 1.10, seen in faults_test).
    // rdea closes its files itself and writes results through a temporary + rename, so nothing
    // is lost without it. Must precede any other HDF5 call.
    H5dont_atexit();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

template <class T>
void write_1d(hid_t file, const std::string& path, hid_t type, const std::vector<T>& values) {
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace for " + path), H5Sclose);
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), "property list"), H5Pclose);
  H5Pset_create_intermediate_group(lcpl, 1);
  Handle set(check(H5Dcreate2(file, path.c_str(), type, space, lcpl, H5P_DEFAULT, H5P_DEFAULT),
                   "create " + path),
             H5Dclose);
  if (n > 0) check_status(H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write " + path);
}

template <class T>
std::vector<T> read_1d(hid_t file, const std::string& path, hid_t type) {
  Handle set(check(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose);
  Handle space(check(H5Dget_space(set), "dataspace of " + path), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  std::vector<T> values(static_cast<std::size_t>(n));
  if (n > 0) check_status(H5Dread(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "read " + path);
  return values;
}

Handle string_type() {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  check_status(H5Tset_size(type, H5T_VARIABLE), "string type");
  check_status(H5Tset_cset(type, H5T_CSET_UTF8), "string type");
  return type;
}

template <class Setter>
void write_attribute(hid_t file, const std::string& object, const std::string& name, hid_t type,
                     Setter&& write) {
  Handle obj(check(H5Oopen(file, object.c_str(), H5P_DEFAULT), "open " + object), H5Oclose);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  Handle space(check(H5Screate(H5S_SCALAR), "scalar dataspace"), H5Sclose);
  Handle attr(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT),
                    "create attribute " + name + " of " + object),
              H5Aclose);
  check_status(write(attr), "write attribute " + name + " of " + object);
}

}  // namespace

Hdf5File::Hdf5File(const std::filesystem::path& path, Mode mode) : path_(path.string()) {
  disable_auto_print();
  if (mode == Mode::create_truncate) {
    // A new file, never one reached through whatever sits at the name: what is there (an old
    // file, a stale temporary, a planted symlink — unlink removes the link, not its target) goes,
    // and H5F_ACC_EXCL is open(O_CREAT | O_EXCL), which refuses to follow a symlink.
    ::unlink(path_.c_str());
    id_ = H5Fcreate(path_.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  } else {
    id_ = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  check(id_, (mode == Mode::create_truncate ? "cannot create '" : "cannot open '") + path_ + "'");
}

Hdf5File::~Hdf5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void Hdf5File::close() {
  const hid_t id = id_;
  id_ = -1;  // a failed close cannot be retried: HDF5 has already given the file up
  if (id >= 0) check_status(H5Fclose(id), "cannot write '" + path_ + "'");
}

void Hdf5File::create_group(const std::string& path) {
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), "property list"), H5Pclose);
  H5Pset_create_intermediate_group(lcpl, 1);
  Handle group(check(H5Gcreate2(id_, path.c_str(), lcpl, H5P_DEFAULT, H5P_DEFAULT), "create group " + path),
               H5Gclose);
}

void Hdf5File::write(const std::string& path, const std::vector<double>& values) {
  write_1d(id_, path, H5T_NATIVE_DOUBLE, values);
}
void Hdf5File::write(const std::string& path, const std::vector<std::uint64_t>& values) {
  write_1d(id_, path, H5T_NATIVE_UINT64, values);
}
void Hdf5File::write(const std::string& path, const std::vector<std::uint32_t>& values) {
  write_1d(id_, path, H5T_NATIVE_UINT32, values);
}
void Hdf5File::write(const std::string& path, const std::vector<std::int8_t>& values) {
  write_1d(id_, path, H5T_NATIVE_INT8, values);
}
void Hdf5File::write(const std::string& path, const std::vector<std::string>& values) {
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const auto& v : values) pointers.push_back(v.c_str());
  Handle type = string_type();
  write_1d(id_, path, type, pointers);
}

namespace {
// A rows × cols double dataset: chunks of whole rows (samples' curves), about 64 KiB each,
// byte-shuffled and deflated, NaN where nothing is written. Rows are padded with NaN to the
// longest curve and pending samples are all NaN, which then cost almost nothing on disk; whole
// rows of at least 64 KiB because a chunk per short row costs HDF5 ~2 kB of bookkeeping per chunk
// while writing (480 MB for 100,000 samples of a 2-point curve).
hid_t create_matrix(hid_t file, const std::string& path, std::size_t rows, std::size_t cols) {
  const hsize_t dims[2] = {rows, cols};
  Handle space(check(H5Screate_simple(2, dims, nullptr), "dataspace for " + path), H5Sclose);
  Handle lcpl(check(H5Pcreate(H5P_LINK_CREATE), "property list"), H5Pclose);
  H5Pset_create_intermediate_group(lcpl, 1);
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "property list"), H5Pclose);
  const double nan = std::nan("");
  check_status(H5Pset_fill_value(dcpl, H5T_NATIVE_DOUBLE, &nan), "fill value of " + path);
  if (rows > 0 && cols > 0 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    const hsize_t rows_per_chunk = std::clamp<hsize_t>(65536 / (8 * cols), 1, rows);
    const hsize_t chunk[2] = {rows_per_chunk, cols};
    check_status(H5Pset_chunk(dcpl, 2, chunk), "chunking of " + path);
    check_status(H5Pset_shuffle(dcpl), "shuffle filter of " + path);
    check_status(H5Pset_deflate(dcpl, 1), "deflate filter of " + path);
  }
  return check(H5Dcreate2(file, path.c_str(), H5T_NATIVE_DOUBLE, space, lcpl, dcpl, H5P_DEFAULT), "create " + path);
}
}  // namespace

void Hdf5File::write_matrix(const std::string& path, const std::vector<double>& values,
                            std::size_t rows, std::size_t cols) {
  if (values.size() != rows * cols) throw std::logic_error("write_matrix: size mismatch for " + path);
  Handle set(create_matrix(id_, path, rows, cols), H5Dclose);
  if (!values.empty()) {
    check_status(H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
                 "write " + path);
  }
}

Hdf5File::Rows Hdf5File::create_rows(const std::string& path, std::size_t rows, std::size_t cols) {
  return Rows(create_matrix(id_, path, rows, cols), path, cols);
}

Hdf5File::Rows::Rows(Rows&& other) noexcept : set_(other.set_), path_(std::move(other.path_)), cols_(other.cols_) {
  other.set_ = -1;
}

Hdf5File::Rows::~Rows() {
  if (set_ >= 0) H5Dclose(set_);
}

void Hdf5File::Rows::write(std::size_t row, std::span<const double> values) {
  if (values.empty()) return;
  if (values.size() > cols_) throw std::logic_error("Rows::write: a row longer than the matrix in " + path_);
  Handle file_space(check(H5Dget_space(set_), "dataspace of " + path_), H5Sclose);
  const hsize_t start[2] = {row, 0};
  const hsize_t count[2] = {1, values.size()};
  check_status(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr), "select a row of " + path_);
  const hsize_t n = values.size();
  Handle memory(check(H5Screate_simple(1, &n, nullptr), "row dataspace"), H5Sclose);
  check_status(H5Dwrite(set_, H5T_NATIVE_DOUBLE, memory, file_space, H5P_DEFAULT, values.data()), "write a row of " + path_);
}

void Hdf5File::set_attribute(const std::string& object, const std::string& name, const std::string& value) {
  Handle type = string_type();
  const char* text = value.c_str();
  write_attribute(id_, object, name, type, [&](hid_t attr) { return H5Awrite(attr, type, &text); });
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name, double value) {
  write_attribute(id_, object, name, H5T_NATIVE_DOUBLE,
                  [&](hid_t attr) { return H5Awrite(attr, H5T_NATIVE_DOUBLE, &value); });
}
void Hdf5File::set_attribute(const std::string& object, const std::string& name, std::uint64_t value) {
  write_attribute(id_, object, name, H5T_NATIVE_UINT64,
                  [&](hid_t attr) { return H5Awrite(attr, H5T_NATIVE_UINT64, &value); });
}

bool Hdf5File::exists(const std::string& path) const {
  // H5Lexists needs each parent to exist: walk the path one link at a time.
  std::string partial;
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = path.find('/', start);
    partial = path.substr(0, end);
    if (H5Lexists(id_, partial.c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return true;
}

std::vector<double> Hdf5File::read_doubles(const std::string& path) const {
  return read_1d<double>(id_, path, H5T_NATIVE_DOUBLE);
}
std::vector<std::uint64_t> Hdf5File::read_uint64(const std::string& path) const {
  return read_1d<std::uint64_t>(id_, path, H5T_NATIVE_UINT64);
}

std::vector<std::string> Hdf5File::read_strings(const std::string& path) const {
  Handle type = string_type();
  std::vector<char*> pointers = read_1d<char*>(id_, path, type);
  std::vector<std::string> out;
  for (char* p : pointers) {
    out.emplace_back(p == nullptr ? "" : p);
    H5free_memory(p);
  }
  return out;
}

std::string Hdf5File::read_string_attribute(const std::string& object, const std::string& name) const {
  Handle attr(check(H5Aopen_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                    "open attribute " + name + " of " + object),
              H5Aclose);
  Handle type = string_type();
  char* text = nullptr;
  check_status(H5Aread(attr, type, &text), "read attribute " + name);
  std::string value = text == nullptr ? "" : text;
  H5free_memory(text);
  return value;
}

bool Hdf5File::has_attribute(const std::string& object, const std::string& name) const {
  return check(H5Aexists_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT), "look for attribute " + name) > 0;
}

double Hdf5File::read_double_attribute(const std::string& object, const std::string& name) const {
  Handle attr(check(H5Aopen_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                    "open attribute " + name + " of " + object),
              H5Aclose);
  double value = 0.0;
  check_status(H5Aread(attr, H5T_NATIVE_DOUBLE, &value), "read attribute " + name);
  return value;
}

std::vector<std::string> Hdf5File::list(const std::string& group) const {
  std::vector<std::string> names;
  check_status(H5Literate_by_name(
                   id_, group.c_str(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
                   [](hid_t, const char* name, const H5L_info_t*, void* data) -> herr_t {
                     static_cast<std::vector<std::string>*>(data)->emplace_back(name);
                     return 0;
                   },
                   &names, H5P_DEFAULT),
               "list " + group);
  return names;
}

}  // namespace rdea::uq
