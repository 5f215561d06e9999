#include "gadfly/io/hdf5_helpers.hpp"

#include <sys/stat.h>

#include <cstring>

namespace gadfly::io::h5 {
namespace {

[[noreturn]] void fail(const std::string& what) {
  std::string reason = hdf5_error_reason();
  throw H5Error(reason.empty() ? what : what + " (HDF5: " + reason + ")");
}

// Walking downward goes from the API call to the innermost function; the innermost entry is the
// specific one ("truncated file: eof = ...", "file signature not found"), so keep the last.
herr_t keep_deepest(unsigned /*n*/, const H5E_error2_t* err, void* data) {
  if (err->desc != nullptr && err->desc[0] != '\0') *static_cast<std::string*>(data) = err->desc;
  return 0;
}

H5Handle make_space(const std::vector<hsize_t>& dims) {
  hid_t s = dims.empty() ? H5Screate(H5S_SCALAR)
                         : H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  if (s < 0) fail("cannot create dataspace");
  return H5Handle(s, H5Sclose);
}

ObjectShape shape_of(hid_t type, hid_t space) {
  ObjectShape s;
  s.type_class = H5Tget_class(type);
  s.type_size = H5Tget_size(type);
  if (s.type_class == H5T_INTEGER) s.is_signed = H5Tget_sign(type) == H5T_SGN_2;
  int nd = H5Sget_simple_extent_ndims(space);
  if (nd < 0) fail("cannot query dataspace");
  s.dims.resize(static_cast<std::size_t>(nd));
  if (nd > 0) H5Sget_simple_extent_dims(space, s.dims.data(), nullptr);
  return s;
}

H5Handle open_attribute(hid_t loc, const std::string& name) {
  hid_t a = H5Aopen(loc, name.c_str(), H5P_DEFAULT);
  if (a < 0) fail("cannot open attribute '" + name + "'");
  return H5Handle(a, H5Aclose);
}

// Read a numeric attribute of any stored type, letting HDF5 convert it to mem_type.
template <class T>
std::vector<T> read_numeric(hid_t loc, const std::string& name, hid_t mem_type) {
  H5Handle a = open_attribute(loc, name);
  H5Handle type(H5Aget_type(a.get()), H5Tclose);
  H5Handle space(H5Aget_space(a.get()), H5Sclose);
  ObjectShape s = shape_of(type.get(), space.get());
  if (s.type_class != H5T_INTEGER && s.type_class != H5T_FLOAT)
    throw H5Error("attribute '" + name + "' is not numeric");
  std::vector<T> out(static_cast<std::size_t>(s.elements()));
  if (!out.empty() && H5Aread(a.get(), mem_type, out.data()) < 0)
    fail("cannot read attribute '" + name + "'");
  return out;
}

void write_attr(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                const void* values, const std::vector<hsize_t>& dims) {
  silence_hdf5_errors();
  if (H5Aexists(loc, name.c_str()) > 0) H5Adelete(loc, name.c_str());
  H5Handle space = make_space(dims);
  hid_t a = H5Acreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT);
  if (a < 0) fail("cannot create attribute '" + name + "'");
  H5Handle attr(a, H5Aclose);
  if (H5Awrite(attr.get(), mem_type, values) < 0) fail("cannot write attribute '" + name + "'");
}

H5Handle row_selection(hid_t dset, hsize_t row0, hsize_t nrows, int components, H5Handle& mem) {
  H5Handle fspace(H5Dget_space(dset), H5Sclose);
  if (!fspace.valid()) fail("cannot get dataset space");
  hsize_t start[2] = {row0, 0};
  hsize_t count[2] = {nrows, static_cast<hsize_t>(components)};
  int rank = H5Sget_simple_extent_ndims(fspace.get());
  if (H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0)
    fail("cannot select rows");
  mem = make_space(rank == 1 ? std::vector<hsize_t>{nrows}
                             : std::vector<hsize_t>{nrows, static_cast<hsize_t>(components)});
  return fspace;
}

}  // namespace

void silence_hdf5_errors() {
  static const bool done = [] {
    H5open();
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

std::string hdf5_error_reason() {
  std::string reason;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, keep_deepest, &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason;
}

bool is_hdf5_file(const std::string& path) {
  silence_hdf5_errors();
  struct stat st {};
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
  htri_t r = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

H5Handle open_file(const std::string& path, bool writable) {
  silence_hdf5_errors();
  hid_t f = H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) fail("cannot open HDF5 file '" + path + "'");
  return H5Handle(f, H5Fclose);
}

H5Handle create_file(const std::string& path) {
  silence_hdf5_errors();
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (f < 0) fail("cannot create HDF5 file '" + path + "'");
  return H5Handle(f, H5Fclose);
}

void close_file(H5Handle& file, const std::string& path) {
  if (!file.reset()) fail("cannot close HDF5 file '" + path + "'");
}

bool has_object(hid_t loc, const std::string& name) {
  silence_hdf5_errors();
  // H5Lexists only checks the last path component, so check every prefix of a nested name.
  std::size_t pos = 0;
  while (true) {
    std::size_t next = name.find('/', pos);
    std::string prefix = name.substr(0, next);
    if (!prefix.empty() && H5Lexists(loc, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (next == std::string::npos) break;
    pos = next + 1;
  }
  htri_t ok = H5Oexists_by_name(loc, name.c_str(), H5P_DEFAULT);
  H5Eclear2(H5E_DEFAULT);
  return ok > 0;
}

H5Handle open_group(hid_t loc, const std::string& name) {
  silence_hdf5_errors();
  hid_t g = H5Gopen2(loc, name.c_str(), H5P_DEFAULT);
  if (g < 0) fail("cannot open group '" + name + "'");
  return H5Handle(g, H5Gclose);
}

std::vector<std::string> child_names(hid_t group) {
  silence_hdf5_errors();
  H5G_info_t info;
  if (H5Gget_info(group, &info) < 0) fail("cannot list a group");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.nlinks; ++k) {
    const ssize_t len =
        H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
    if (len < 0) fail("cannot read a link name");
    std::string name(std::size_t(len) + 1, '\0');
    H5Lget_name_by_idx(group, ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(std::size_t(len));
    names.push_back(name);
  }
  return names;
}

H5Handle create_group(hid_t loc, const std::string& name) {
  silence_hdf5_errors();
  hid_t g = H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) fail("cannot create group '" + name + "'");
  return H5Handle(g, H5Gclose);
}

bool has_attribute(hid_t loc, const std::string& name) {
  silence_hdf5_errors();
  htri_t r = H5Aexists(loc, name.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

ObjectShape attribute_shape(hid_t loc, const std::string& name) {
  H5Handle a = open_attribute(loc, name);
  H5Handle type(H5Aget_type(a.get()), H5Tclose);
  H5Handle space(H5Aget_space(a.get()), H5Sclose);
  return shape_of(type.get(), space.get());
}

std::vector<double> read_attribute_doubles(hid_t loc, const std::string& name) {
  return read_numeric<double>(loc, name, H5T_NATIVE_DOUBLE);
}

std::vector<long long> read_attribute_int64(hid_t loc, const std::string& name) {
  if (attribute_shape(loc, name).type_class != H5T_INTEGER)
    throw H5Error("attribute '" + name + "' is not an integer");
  return read_numeric<long long>(loc, name, H5T_NATIVE_LLONG);
}

std::string read_attribute_string(hid_t loc, const std::string& name) {
  H5Handle a = open_attribute(loc, name);
  H5Handle type(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING)
    throw H5Error("attribute '" + name + "' is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    char* value = nullptr;
    H5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), H5T_VARIABLE);
    if (H5Aread(a.get(), mem.get(), &value) < 0) fail("cannot read attribute '" + name + "'");
    std::string out = value != nullptr ? value : "";
    H5free_memory(value);
    return out;
  }
  std::size_t n = H5Tget_size(type.get());
  std::string out(n, '\0');
  if (H5Aread(a.get(), type.get(), out.data()) < 0) fail("cannot read attribute '" + name + "'");
  out.resize(std::strlen(out.c_str()));  // drop NUL padding
  return out;
}

void write_attribute_scalar(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                            const void* value) {
  write_attr(loc, name, file_type, mem_type, value, {});
}

void write_attribute_array(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type,
                           const void* values, hsize_t n) {
  write_attr(loc, name, file_type, mem_type, values, {n});
}

void write_attribute_string(hid_t loc, const std::string& name, const std::string& value) {
  // Fixed-length ASCII, NUL-terminated: yt calls .decode() on string attributes, which fails for
  // variable-length strings (formats.md 1.5), and a fixed-length type must have size >= 1.
  H5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_ASCII);
  std::string buf = value;
  buf.push_back('\0');
  write_attr(loc, name, type.get(), type.get(), buf.data(), {});
}

void write_attribute(hid_t loc, const std::string& name, double value) {
  write_attribute_scalar(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}
void write_attribute(hid_t loc, const std::string& name, int value) {
  write_attribute_scalar(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, &value);
}
void write_attribute(hid_t loc, const std::string& name, long long value) {
  write_attribute_scalar(loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &value);
}
void write_attribute(hid_t loc, const std::string& name, const std::vector<double>& values) {
  write_attribute_array(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, values.data(), values.size());
}

H5Handle open_dataset(hid_t loc, const std::string& name) {
  silence_hdf5_errors();
  hid_t d = H5Dopen2(loc, name.c_str(), H5P_DEFAULT);
  if (d < 0) fail("cannot open dataset '" + name + "'");
  return H5Handle(d, H5Dclose);
}

ObjectShape dataset_shape(hid_t dset) {
  H5Handle type(H5Dget_type(dset), H5Tclose);
  H5Handle space(H5Dget_space(dset), H5Sclose);
  if (!type.valid() || !space.valid()) fail("cannot query dataset");
  return shape_of(type.get(), space.get());
}

H5Handle create_dataset(hid_t loc, const std::string& name, hid_t file_type, hsize_t rows,
                        int components) {
  silence_hdf5_errors();
  std::vector<hsize_t> dims{rows};
  if (components > 1) dims.push_back(static_cast<hsize_t>(components));
  H5Handle space = make_space(dims);
  H5Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  // Every element is written by exactly one rank, so writing fill values first is wasted I/O.
  H5Pset_fill_time(dcpl.get(), H5D_FILL_TIME_NEVER);
  H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY);
  hid_t d =
      H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT);
  if (d < 0) fail("cannot create dataset '" + name + "'");
  return H5Handle(d, H5Dclose);
}

void write_rows(hid_t dset, hid_t mem_type, const void* data, hsize_t row0, hsize_t nrows,
                int components) {
  if (nrows == 0) return;
  H5Handle mem;
  H5Handle fspace = row_selection(dset, row0, nrows, components, mem);
  if (H5Dwrite(dset, mem_type, mem.get(), fspace.get(), H5P_DEFAULT, data) < 0)
    fail("cannot write dataset rows");
}

void read_rows(hid_t dset, hid_t mem_type, void* data, hsize_t row0, hsize_t nrows,
               int components) {
  if (nrows == 0) return;
  H5Handle mem;
  H5Handle fspace = row_selection(dset, row0, nrows, components, mem);
  if (H5Dread(dset, mem_type, mem.get(), fspace.get(), H5P_DEFAULT, data) < 0)
    fail("cannot read dataset rows");
}

hid_t native_type(particles::ElementType e) {
  switch (e) {
    case particles::ElementType::Float64:
      return H5T_NATIVE_DOUBLE;
    case particles::ElementType::Float32:
      return H5T_NATIVE_FLOAT;
    case particles::ElementType::UInt64:
      return H5T_NATIVE_UINT64;
    case particles::ElementType::Int8:
      return H5T_NATIVE_INT8;
  }
  return H5T_NATIVE_DOUBLE;
}

hid_t file_type(particles::ElementType e) {
  switch (e) {
    case particles::ElementType::Float64:
      return H5T_IEEE_F64LE;
    case particles::ElementType::Float32:
      return H5T_IEEE_F32LE;
    case particles::ElementType::UInt64:
      return H5T_STD_U64LE;
    case particles::ElementType::Int8:
      return H5T_STD_I8LE;
  }
  return H5T_IEEE_F64LE;
}

std::size_t element_size(particles::ElementType e) {
  switch (e) {
    case particles::ElementType::Float64:
      return 8;
    case particles::ElementType::Float32:
      return 4;
    case particles::ElementType::UInt64:
      return 8;
    case particles::ElementType::Int8:
      return 1;
  }
  return 8;
}

}  // namespace gadfly::io::h5
