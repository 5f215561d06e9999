/// @file hdf5_helpers.hpp  RAII handles and small typed helpers over the HDF5 C API.
///
/// Every hid_t lives in an H5Handle that closes it with the matching H5*close. The helpers throw
/// H5Error (a std::runtime_error) carrying the object name and the innermost message of the HDF5
/// error stack; the IC reader and the snapshot writer add the file name and turn them into
/// InputError or OutputError. Automatic printing of the HDF5 error stack is switched off.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "gadfly/particles/field_registry.hpp"

namespace gadfly::io::h5 {

/// Failure of an HDF5 call; what() names the object and quotes HDF5's own reason.
class H5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Owns one HDF5 identifier and closes it with the function given at construction.
class H5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  H5Handle() = default;
  /// Take ownership of id (negative ids are stored as invalid and never closed).
  H5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  H5Handle(const H5Handle&) = delete;
  H5Handle& operator=(const H5Handle&) = delete;
  /// Move: the source no longer owns the id.
  H5Handle(H5Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), closer_(o.closer_) {}
  /// Move-assign: closes the current id first.
  H5Handle& operator=(H5Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      closer_ = o.closer_;
    }
    return *this;
  }
  ~H5Handle() { reset(); }
  /// The raw identifier for C API calls.
  hid_t get() const { return id_; }
  /// True if the handle holds an open identifier.
  bool valid() const { return id_ >= 0; }
  /// Close now (idempotent); returns false if HDF5 reported a failure while closing.
  bool reset() {
    bool ok = true;
    if (id_ >= 0 && closer_ != nullptr) ok = closer_(id_) >= 0;
    id_ = -1;
    return ok;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

/// Switch off HDF5's automatic error printing (idempotent; called by every entry point).
void silence_hdf5_errors();
/// Innermost description on the current HDF5 error stack ("" if empty), then clear the stack.
std::string hdf5_error_reason();

// ---- files and groups ---------------------------------------------------------------------

/// True if path exists and HDF5 recognises it as an HDF5 file (false for text files).
bool is_hdf5_file(const std::string& path);
/// Open an existing file read-only, or read-write if writable is true.
H5Handle open_file(const std::string& path, bool writable);
/// Create (truncate) a file.
H5Handle create_file(const std::string& path);
/// Close a file, reporting failures (a failed close may mean the data did not reach the disk).
void close_file(H5Handle& file, const std::string& path);
/// True if loc has a link called name that resolves to an object.
bool has_object(hid_t loc, const std::string& name);
/// Open a group; throws if absent.
H5Handle open_group(hid_t loc, const std::string& name);
/// Create a group.
H5Handle create_group(hid_t loc, const std::string& name);
/// Names of the links in a group, in name order.
std::vector<std::string> child_names(hid_t group);

// ---- attributes ----------------------------------------------------------------------------

/// Shape and type class of an attribute or dataset.
struct ObjectShape {
  H5T_class_t type_class = H5T_NO_CLASS;
  std::size_t type_size = 0;
  bool is_signed = false;     ///< for integer types
  std::vector<hsize_t> dims;  ///< empty for a scalar dataspace
  /// Number of elements (1 for a scalar).
  hsize_t elements() const {
    hsize_t n = 1;
    for (hsize_t d : dims) n *= d;
    return n;
  }
};

/// True if loc has an attribute called name.
bool has_attribute(hid_t loc, const std::string& name);
/// Shape and type of an attribute (throws if absent).
ObjectShape attribute_shape(hid_t loc, const std::string& name);
/// Read any numeric attribute (scalar or 1-D) converted to double.
std::vector<double> read_attribute_doubles(hid_t loc, const std::string& name);
/// Read any integer attribute (scalar or 1-D) converted to int64; throws for non-integers.
std::vector<long long> read_attribute_int64(hid_t loc, const std::string& name);
/// Read a fixed- or variable-length string attribute.
std::string read_attribute_string(hid_t loc, const std::string& name);

/// Write a scalar attribute; file_type is the HDF5 type stored, mem_type that of *value.
void write_attribute_scalar(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                            const void* value);
/// Write a 1-D attribute of n elements.
void write_attribute_array(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                           const void* values, hsize_t n);
/// Write a fixed-length ASCII string attribute (size >= 1 even for an empty string).
void write_attribute_string(hid_t loc, const std::string& name, const std::string& value);
/// Write a scalar double attribute.
void write_attribute(hid_t loc, const std::string& name, double value);
/// Write a scalar int32 attribute.
void write_attribute(hid_t loc, const std::string& name, int value);
/// Write a scalar int64 attribute.
void write_attribute(hid_t loc, const std::string& name, long long value);
/// Write a 1-D double attribute.
void write_attribute(hid_t loc, const std::string& name, const std::vector<double>& values);

// ---- datasets ------------------------------------------------------------------------------

/// Open a dataset; throws if absent.
H5Handle open_dataset(hid_t loc, const std::string& name);
/// Shape and type of a dataset.
ObjectShape dataset_shape(hid_t dset);
/// Create a contiguous dataset of rows x components (components 1 gives a 1-D dataset) without
/// writing fill values, so that later hyperslab writes are the only writes.
H5Handle create_dataset(hid_t loc, const std::string& name, hid_t file_type, hsize_t rows,
                        int components);
/// Write rows [row0, row0 + nrows) of a dataset from a contiguous buffer of mem_type.
void write_rows(hid_t dset, hid_t mem_type, const void* data, hsize_t row0, hsize_t nrows,
                int components);
/// Read rows [row0, row0 + nrows) of a dataset into a contiguous buffer of mem_type.
void read_rows(hid_t dset, hid_t mem_type, void* data, hsize_t row0, hsize_t nrows, int components);

/// Native memory type of a registry element type.
hid_t native_type(particles::ElementType e);
/// Little-endian file type of a registry element type.
hid_t file_type(particles::ElementType e);
/// Size in bytes of one element.
std::size_t element_size(particles::ElementType e);

}  // namespace gadfly::io::h5
