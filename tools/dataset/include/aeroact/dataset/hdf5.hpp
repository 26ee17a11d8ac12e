#pragma once
// A small RAII layer over libhdf5's C API: files, groups, numeric datasets of any shape,
// variable-length byte datasets (JPEG frames) and attributes. hdf5.h stays in hdf5.cpp.
// Every failure throws Hdf5Error naming the file and the object.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace aeroact::dataset {

class Hdf5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Element { U8, I64, F32, F64 };

class Group {
 public:
  Group() = default;
  Group(int64_t id, std::string path) : id_(id), path_(std::move(path)) {}
  ~Group();
  Group(Group&& other) noexcept;
  Group& operator=(Group&& other) noexcept;
  Group(const Group&) = delete;
  Group& operator=(const Group&) = delete;

  Group create_group(const std::string& name) const;
  Group open_group(const std::string& name) const;
  bool has(const std::string& name) const;
  std::vector<std::string> children() const;  // link names, in name order
  void remove(const std::string& name) const;
  void rename(const std::string& from, const std::string& to) const;

  // A dataset of `dims` elements, row-major (gzip level 4 when chunked; chunk = the first
  // dimension's rows).
  void write(const std::string& name, Element type, const std::vector<uint64_t>& dims, const void* data) const;
  void write(const std::string& name, const std::vector<uint64_t>& dims, const std::vector<float>& data) const {
    write(name, Element::F32, dims, data.data());
  }
  void write(const std::string& name, const std::vector<uint64_t>& dims, const std::vector<double>& data) const {
    write(name, Element::F64, dims, data.data());
  }
  void write(const std::string& name, const std::vector<uint64_t>& dims, const std::vector<uint8_t>& data) const {
    write(name, Element::U8, dims, data.data());
  }
  // One variable-length uint8 sequence per row (h5py reads an object array of uint8 arrays).
  void write_bytes(const std::string& name, const std::vector<std::vector<uint8_t>>& rows) const;

  // Read back (tests, resume): the dims and the data converted to the requested element type.
  std::vector<uint64_t> dims(const std::string& name) const;
  std::vector<double> read_f64(const std::string& name) const;
  std::vector<std::vector<uint8_t>> read_bytes(const std::string& name) const;

  void attr(const std::string& name, const std::string& value) const;
  void attr(const std::string& name, int64_t value) const;
  void attr(const std::string& name, double value) const;
  void attr(const std::string& name, const std::vector<double>& values) const;
  bool has_attr(const std::string& name) const;
  std::string attr_string(const std::string& name) const;
  int64_t attr_int(const std::string& name) const;
  double attr_double(const std::string& name) const;

  const std::string& path() const { return path_; }

 protected:
  int64_t id_ = -1;  // hid_t
  std::string path_;
};

class File : public Group {
 public:
  enum class Mode { Create, Truncate, ReadWrite, ReadOnly };
  File(const std::string& filename, Mode mode);
  ~File();
  File(File&&) = delete;
  void flush() const;
};

}  // namespace aeroact::dataset
