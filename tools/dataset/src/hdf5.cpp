#include "aeroact/dataset/hdf5.hpp"

#include <hdf5.h>

#include <algorithm>

namespace aeroact::dataset {
namespace {

// libhdf5 prints its own error stack on every failed call; we report ours instead.
struct QuietErrors {
  QuietErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const QuietErrors quiet_errors;

hid_t native(Element e) {
  switch (e) {
    case Element::U8:
      return H5T_NATIVE_UINT8;
    case Element::I64:
      return H5T_NATIVE_INT64;
    case Element::F32:
      return H5T_NATIVE_FLOAT;
    case Element::F64:
      return H5T_NATIVE_DOUBLE;
  }
  return H5T_NATIVE_DOUBLE;
}

// Closes an HDF5 handle of the given kind at scope exit.
struct Handle {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Handle() {
    if (id >= 0) close(id);
  }
};

void check(bool ok, const std::string& what) {
  if (!ok) throw Hdf5Error("HDF5: " + what);
}

std::string join(const std::string& path, const std::string& name) {
  return path == "/" ? "/" + name : path + "/" + name;
}

Handle write_attr_raw(hid_t obj, const std::string& path, const std::string& name, hid_t type, hid_t space) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  const hid_t a = H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT);
  check(a >= 0, "cannot create attribute " + name + " of " + path);
  return {a, H5Aclose};
}

}  // namespace

Group::~Group() {
  if (id_ >= 0) H5Gclose(id_);
}

Group::Group(Group&& other) noexcept : id_(other.id_), path_(std::move(other.path_)) {
  other.id_ = -1;
}

Group& Group::operator=(Group&& other) noexcept {
  if (this != &other) {
    if (id_ >= 0) H5Gclose(id_);
    id_ = other.id_, path_ = std::move(other.path_);
    other.id_ = -1;
  }
  return *this;
}

Group Group::create_group(const std::string& name) const {
  const hid_t g = H5Gcreate2(id_, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  check(g >= 0, "cannot create group " + join(path_, name));
  return {g, join(path_, name)};
}

Group Group::open_group(const std::string& name) const {
  const hid_t g = H5Gopen2(id_, name.c_str(), H5P_DEFAULT);
  check(g >= 0, "no group " + join(path_, name));
  return {g, join(path_, name)};
}

bool Group::has(const std::string& name) const {
  return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> Group::children() const {
  std::vector<std::string> names;
  H5Literate(
      id_, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->push_back(name);
        return 0;
      },
      &names);
  return names;
}

void Group::remove(const std::string& name) const {
  check(H5Ldelete(id_, name.c_str(), H5P_DEFAULT) >= 0, "cannot remove " + join(path_, name));
}

void Group::rename(const std::string& from, const std::string& to) const {
  check(H5Lmove(id_, from.c_str(), id_, to.c_str(), H5P_DEFAULT, H5P_DEFAULT) >= 0,
        "cannot rename " + join(path_, from) + " to " + to);
}

void Group::write(const std::string& name, Element type, const std::vector<uint64_t>& dims, const void* data) const {
  const std::string where = join(path_, name);
  std::vector<hsize_t> d(dims.begin(), dims.end());
  Handle space{H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), H5Sclose};
  check(space.id >= 0, "cannot make the dataspace of " + where);
  Handle props{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  const bool empty = std::any_of(d.begin(), d.end(), [](hsize_t n) { return n == 0; });
  if (!d.empty() && !empty) {
    auto chunk = d;
    chunk[0] = std::min<hsize_t>(d[0], 64);
    H5Pset_chunk(props.id, static_cast<int>(chunk.size()), chunk.data());
    H5Pset_deflate(props.id, 4);
  }
  Handle set{H5Dcreate2(id_, name.c_str(), native(type), space.id, H5P_DEFAULT, props.id, H5P_DEFAULT), H5Dclose};
  check(set.id >= 0, "cannot create dataset " + where);
  if (!empty) check(H5Dwrite(set.id, native(type), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0, "cannot write " + where);
}

void Group::write_bytes(const std::string& name, const std::vector<std::vector<uint8_t>>& rows) const {
  const std::string where = join(path_, name);
  std::vector<hvl_t> vl(rows.size());
  for (size_t i = 0; i < rows.size(); ++i)
    vl[i] = {rows[i].size(), const_cast<uint8_t*>(rows[i].data())};  // H5Dwrite only reads it
  const hsize_t n = rows.size();
  Handle space{H5Screate_simple(1, &n, nullptr), H5Sclose};
  Handle type{H5Tvlen_create(H5T_NATIVE_UINT8), H5Tclose};
  Handle props{H5Pcreate(H5P_DATASET_CREATE), H5Pclose};
  if (n > 0) {
    const hsize_t chunk = std::min<hsize_t>(n, 64);
    H5Pset_chunk(props.id, 1, &chunk);
  }
  Handle set{H5Dcreate2(id_, name.c_str(), type.id, space.id, H5P_DEFAULT, props.id, H5P_DEFAULT), H5Dclose};
  check(set.id >= 0, "cannot create dataset " + where);
  if (n > 0) check(H5Dwrite(set.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, vl.data()) >= 0, "cannot write " + where);
}

std::vector<uint64_t> Group::dims(const std::string& name) const {
  Handle set{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  check(set.id >= 0, "no dataset " + join(path_, name));
  Handle space{H5Dget_space(set.id), H5Sclose};
  std::vector<hsize_t> d(static_cast<size_t>(std::max(0, H5Sget_simple_extent_ndims(space.id))));
  H5Sget_simple_extent_dims(space.id, d.data(), nullptr);
  return {d.begin(), d.end()};
}

std::vector<double> Group::read_f64(const std::string& name) const {
  Handle set{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  check(set.id >= 0, "no dataset " + join(path_, name));
  size_t n = 1;
  for (auto d : dims(name)) n *= d;
  std::vector<double> out(n);
  if (n > 0)
    check(H5Dread(set.id, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0,
          "cannot read " + join(path_, name));
  return out;
}

std::vector<std::vector<uint8_t>> Group::read_bytes(const std::string& name) const {
  Handle set{H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose};
  check(set.id >= 0, "no dataset " + join(path_, name));
  const auto d = dims(name);
  check(d.size() == 1, join(path_, name) + " is not one row of bytes per element");
  std::vector<hvl_t> vl(d[0]);
  Handle type{H5Tvlen_create(H5T_NATIVE_UINT8), H5Tclose};
  Handle space{H5Dget_space(set.id), H5Sclose};
  std::vector<std::vector<uint8_t>> out(d[0]);
  if (d[0] == 0) return out;
  check(H5Dread(set.id, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, vl.data()) >= 0, "cannot read " + join(path_, name));
  for (size_t i = 0; i < vl.size(); ++i) {
    const auto* p = static_cast<const uint8_t*>(vl[i].p);
    out[i].assign(p, p + vl[i].len);
  }
  H5Dvlen_reclaim(type.id, space.id, H5P_DEFAULT, vl.data());  // 1.10 (H5Treclaim from 1.12)
  return out;
}

void Group::attr(const std::string& name, const std::string& value) const {
  Handle type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, std::max<size_t>(1, value.size()));
  H5Tset_strpad(type.id, H5T_STR_NULLPAD);
  H5Tset_cset(type.id, H5T_CSET_UTF8);
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  const auto a = write_attr_raw(id_, path_, name, type.id, space.id);
  const std::string padded = value.empty() ? std::string(1, '\0') : value;
  check(H5Awrite(a.id, type.id, padded.data()) >= 0, "cannot write attribute " + name + " of " + path_);
}

void Group::attr(const std::string& name, int64_t value) const {
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  const auto a = write_attr_raw(id_, path_, name, H5T_NATIVE_INT64, space.id);
  check(H5Awrite(a.id, H5T_NATIVE_INT64, &value) >= 0, "cannot write attribute " + name + " of " + path_);
}

void Group::attr(const std::string& name, double value) const {
  Handle space{H5Screate(H5S_SCALAR), H5Sclose};
  const auto a = write_attr_raw(id_, path_, name, H5T_NATIVE_DOUBLE, space.id);
  check(H5Awrite(a.id, H5T_NATIVE_DOUBLE, &value) >= 0, "cannot write attribute " + name + " of " + path_);
}

void Group::attr(const std::string& name, const std::vector<double>& values) const {
  const hsize_t n = values.size();
  Handle space{H5Screate_simple(1, &n, nullptr), H5Sclose};
  const auto a = write_attr_raw(id_, path_, name, H5T_NATIVE_DOUBLE, space.id);
  check(H5Awrite(a.id, H5T_NATIVE_DOUBLE, values.data()) >= 0, "cannot write attribute " + name + " of " + path_);
}

bool Group::has_attr(const std::string& name) const {
  return H5Aexists(id_, name.c_str()) > 0;
}

std::string Group::attr_string(const std::string& name) const {
  Handle a{H5Aopen(id_, name.c_str(), H5P_DEFAULT), H5Aclose};
  check(a.id >= 0, "no attribute " + name + " on " + path_);
  Handle type{H5Aget_type(a.id), H5Tclose};
  check(H5Tget_class(type.id) == H5T_STRING && !H5Tis_variable_str(type.id),
        "attribute " + name + " of " + path_ + " is not a fixed-length string");
  std::string out(H5Tget_size(type.id), '\0');
  check(H5Aread(a.id, type.id, out.data()) >= 0, "cannot read attribute " + name + " of " + path_);
  out.erase(std::find(out.begin(), out.end(), '\0'), out.end());
  return out;
}

namespace {
// One scalar attribute read as `type` (the file's own type is converted).
template <class T>
T read_scalar_attr(hid_t obj, const std::string& path, const std::string& name, hid_t type) {
  Handle a{H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose};
  check(a.id >= 0, "no attribute " + name + " on " + path);
  T v{};
  check(H5Aread(a.id, type, &v) >= 0, "cannot read attribute " + name + " of " + path);
  return v;
}
}  // namespace

int64_t Group::attr_int(const std::string& name) const {
  return read_scalar_attr<int64_t>(id_, path_, name, H5T_NATIVE_INT64);
}

double Group::attr_double(const std::string& name) const {
  return read_scalar_attr<double>(id_, path_, name, H5T_NATIVE_DOUBLE);
}

File::File(const std::string& filename, Mode mode) {
  path_ = "/";
  switch (mode) {
    case Mode::Create:
      id_ = H5Fcreate(filename.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
      break;
    case Mode::Truncate:
      id_ = H5Fcreate(filename.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      break;
    case Mode::ReadWrite:
      id_ = H5Fopen(filename.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
      break;
    case Mode::ReadOnly:
      id_ = H5Fopen(filename.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      break;
  }
  if (id_ < 0)
    throw Hdf5Error(
        "HDF5: cannot open " + filename +
        (mode == Mode::ReadOnly || mode == Mode::ReadWrite ? " (missing, or not an HDF5 file)" : " for writing"));
}

File::~File() {
  if (id_ >= 0) H5Fclose(id_);
  id_ = -1;
}

void File::flush() const {
  H5Fflush(id_, H5F_SCOPE_GLOBAL);
}

}  // namespace aeroact::dataset
