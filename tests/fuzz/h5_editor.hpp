/// @file h5_editor.hpp  Structure-aware fuzzing of HDF5 inputs: the fuzzer's bytes are a list
/// of edits applied to a valid file through the HDF5 library, so that every input is a valid
/// HDF5 file whose content is hostile (attributes and datasets deleted, or replaced by others of
/// another type, shape or value; stray objects added).
///
/// Why not mutate the file's bytes: Debian's HDF5 1.10.8 itself reads freed memory on such
/// files within seconds (heap-use-after-free in H5O__msg_iterate_real under H5Aexists), which
/// no reader above it can prevent; gadfly's part is what it does with what HDF5 returns.
#pragma once

#include <fuzzer/FuzzedDataProvider.h>
#include <hdf5.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace gadfly::fuzz {

namespace detail {

struct Objects {
  std::vector<std::string> groups{"/"};
  std::vector<std::string> datasets;
};

inline herr_t collect(hid_t, const char* name, const H5O_info_t* info, void* out) {
  auto* o = static_cast<Objects*>(out);
  if (std::string(name) == ".") return 0;
  if (info->type == H5O_TYPE_GROUP) o->groups.push_back(name);
  if (info->type == H5O_TYPE_DATASET) o->datasets.push_back(name);
  return 0;
}

inline herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->push_back(name);
  return 0;
}

/// A number the readers must survive: ordinary, zero, negative, huge, NaN or infinite.
inline double hostile_number(FuzzedDataProvider& f) {
  switch (f.ConsumeIntegralInRange<int>(0, 7)) {
    case 0:
      return 0.0;
    case 1:
      return -1.0;
    case 2:
      return 1e300;
    case 3:
      return std::numeric_limits<double>::quiet_NaN();
    case 4:
      return std::numeric_limits<double>::infinity();
    case 5:
      return double(std::int64_t(1) << 40);
    case 6:
      return f.ConsumeIntegralInRange<int>(-3, 64);
    default:
      return f.ConsumeFloatingPoint<double>();
  }
}

/// One of the element types the files hold (and some they should not).
inline hid_t file_type(FuzzedDataProvider& f, hid_t* native) {
  switch (f.ConsumeIntegralInRange<int>(0, 5)) {
    case 0:
      *native = H5T_NATIVE_FLOAT;
      return H5T_IEEE_F32LE;
    case 1:
      *native = H5T_NATIVE_INT32;
      return H5T_STD_I32LE;
    case 2:
      *native = H5T_NATIVE_UINT32;
      return H5T_STD_U32LE;
    case 3:
      *native = H5T_NATIVE_INT64;
      return H5T_STD_I64LE;
    case 4:
      *native = H5T_NATIVE_INT8;
      return H5T_STD_I8LE;
    default:
      *native = H5T_NATIVE_DOUBLE;
      return H5T_IEEE_F64LE;
  }
}

/// Values of `n` elements of `native` type from hostile numbers, converted by HDF5.
inline std::vector<double> values(FuzzedDataProvider& f, std::size_t n) {
  std::vector<double> v(n);
  const double fill = hostile_number(f);
  for (std::size_t k = 0; k < n; ++k) v[k] = f.remaining_bytes() ? hostile_number(f) : fill;
  return v;
}

/// Write doubles as a space of `dims` in file type `ft` (HDF5 converts, clamping integers).
inline void write_values(hid_t loc, const std::string& name, bool attribute,
                         const std::vector<hsize_t>& dims, hid_t ft, const std::vector<double>& v) {
  const hid_t space = dims.empty() ? H5Screate(H5S_SCALAR)
                                   : H5Screate_simple(int(dims.size()), dims.data(), nullptr);
  const hid_t obj =
      attribute ? H5Acreate2(loc, name.c_str(), ft, space, H5P_DEFAULT, H5P_DEFAULT)
                : H5Dcreate2(loc, name.c_str(), ft, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (obj >= 0 && !v.empty()) {
    // Conversion exceptions (NaN or out of range into integers) clamp instead of failing.
    const hid_t xfer = H5Pcreate(H5P_DATASET_XFER);
    if (attribute)
      H5Awrite(obj, H5T_NATIVE_DOUBLE, v.data());
    else
      H5Dwrite(obj, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, xfer, v.data());
    H5Pclose(xfer);
  }
  if (obj >= 0) attribute ? H5Aclose(obj) : H5Dclose(obj);
  H5Sclose(space);
}

}  // namespace detail

/// Apply the edits that the bytes describe to the HDF5 file at path (which must be valid).
inline void edit_hdf5(const std::string& path, const std::uint8_t* data, std::size_t size) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  FuzzedDataProvider f(data, size);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) return;
  for (int edit = 0; edit < 8 && f.remaining_bytes() > 0; ++edit) {
    detail::Objects o;
    H5Ovisit(file, H5_INDEX_NAME, H5_ITER_INC, detail::collect, &o);
    const int op = f.ConsumeIntegralInRange<int>(0, 5);
    const bool on_group = o.datasets.empty() || f.ConsumeBool();
    const std::string& object =
        on_group ? o.groups[f.ConsumeIntegralInRange<std::size_t>(0, o.groups.size() - 1)]
                 : o.datasets[f.ConsumeIntegralInRange<std::size_t>(0, o.datasets.size() - 1)];
    const hid_t loc = H5Oopen(file, object.c_str(), H5P_DEFAULT);
    if (loc < 0) continue;
    std::vector<std::string> attrs;
    H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, nullptr, detail::collect_attribute, &attrs);
    const std::string attr =
        attrs.empty() ? "Stray" : attrs[f.ConsumeIntegralInRange<std::size_t>(0, attrs.size() - 1)];
    hid_t native = 0;
    switch (op) {
      case 0:  // delete an attribute
        H5Adelete(loc, attr.c_str());
        break;
      case 1:    // replace an attribute: another type, shape and values
      case 2: {  // (twice as likely: the headers are read from attributes)
        H5Adelete(loc, attr.c_str());
        const hid_t ft = detail::file_type(f, &native);
        std::vector<hsize_t> dims;
        if (f.ConsumeBool()) dims.push_back(f.ConsumeIntegralInRange<hsize_t>(0, 8));
        std::size_t n = 1;
        for (hsize_t d : dims) n *= std::size_t(d);
        detail::write_values(loc, attr, true, dims, ft, detail::values(f, n));
        break;
      }
      case 3:  // delete a dataset
        if (!on_group) H5Ldelete(file, object.c_str(), H5P_DEFAULT);
        break;
      case 4: {  // replace a dataset: another type, rows and components
        if (on_group) break;
        H5Oclose(loc);
        H5Ldelete(file, object.c_str(), H5P_DEFAULT);
        const hid_t ft = detail::file_type(f, &native);
        std::vector<hsize_t> dims{f.ConsumeIntegralInRange<hsize_t>(0, 64)};
        if (f.ConsumeBool()) dims.push_back(f.ConsumeIntegralInRange<hsize_t>(1, 4));
        const std::size_t n = std::size_t(dims[0]) * (dims.size() > 1 ? std::size_t(dims[1]) : 1);
        detail::write_values(file, object, false, dims, ft, detail::values(f, n));
        continue;
      }
      default: {  // a stray group or dataset beside the expected ones
        const std::string name = "Stray" + std::to_string(edit);
        if (f.ConsumeBool()) {
          const hid_t g = H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
          if (g >= 0) H5Gclose(g);
        } else {
          const hid_t ft = detail::file_type(f, &native);
          detail::write_values(loc, name, false, {3}, ft, detail::values(f, 3));
        }
      }
    }
    H5Oclose(loc);
  }
  H5Fclose(file);
}

}  // namespace gadfly::fuzz
