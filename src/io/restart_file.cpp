// Restart files: every named column of the store and the run's record, one file per rank.
#include "gadfly/io/restart_file.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <type_traits>
#include <utility>

#include "gadfly/base/config_info.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/io/snapshot_writer.hpp"

namespace gadfly::io {
namespace {

namespace fs = std::filesystem;

/// The HDF5 element types and components of a column's element type T.
template <class T>
struct ColumnElement {
  using Scalar = T;
  static constexpr int components = 1;
};
template <class S, std::size_t N>
struct ColumnElement<std::array<S, N>> {
  using Scalar = typename ColumnElement<S>::Scalar;
  static constexpr int components = int(N) * ColumnElement<S>::components;
};

/// The native (memory) and little-endian file types of scalar S: the files read the same on
/// any machine (HDF5 converts).
template <class S>
std::pair<hid_t, hid_t> hdf5_types() {
  if constexpr (std::is_same_v<S, double>) return {H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE};
  if constexpr (std::is_same_v<S, float>) return {H5T_NATIVE_FLOAT, H5T_IEEE_F32LE};
  if constexpr (std::is_same_v<S, std::uint64_t>) return {H5T_NATIVE_UINT64, H5T_STD_U64LE};
  if constexpr (std::is_same_v<S, std::int64_t>) return {H5T_NATIVE_INT64, H5T_STD_I64LE};
  if constexpr (std::is_same_v<S, std::int8_t>) return {H5T_NATIVE_INT8, H5T_STD_I8LE};
}

/// The build configuration as one line, compared on reading: what fixes the columns and their
/// meaning (dimension, precision, scheme, kernel, solver, ...), not the build's name, type,
/// version or commit (the format version covers the layout), so that a debug or sanitizer build
/// resumes a release build's run.
std::string configuration_line() {
  std::string s;
  for (const auto& [name, value] : build_configuration())
    if (name != "GADFLY_GIT_HASH" && name != "GADFLY_CONFIG_NAME" && name != "GADFLY_BUILD_TYPE" &&
        name != "GADFLY_VERSION")
      s += name + "=" + value + " ";
  return s;
}

std::string column_sets(const particles::ParticleStore& p) {
  return std::string("with_pm=") + (p.with_pm ? "1" : "0") +
         " with_rho_sync=" + (p.with_rho_sync ? "1" : "0") +
         " with_velocity_gradient=" + (p.with_velocity_gradient ? "1" : "0");
}

template <class Column>
void write_column(hid_t group, const char* name, const Column& column) {
  using E = ColumnElement<typename Column::value_type>;
  static_assert(sizeof(typename Column::value_type) == E::components * sizeof(typename E::Scalar),
                "a column element must be a packed array of one scalar type");
  const auto [native, file] = hdf5_types<typename E::Scalar>();
  h5::H5Handle d = h5::create_dataset(group, name, file, column.size(), E::components);
  if (!column.empty())
    h5::write_rows(d.get(), native, column.data(), 0, column.size(), E::components);
}

template <class Column>
void read_column(hid_t group, const char* name, Column& column, std::size_t rows,
                 const std::string& where) {
  using E = ColumnElement<typename Column::value_type>;
  using S = typename E::Scalar;
  if (!h5::has_object(group, name))
    throw InputError(where + ": column '" + name + "' is missing (written by another version?)");
  h5::H5Handle d = h5::open_dataset(group, name);
  const h5::ObjectShape shape = h5::dataset_shape(d.get());
  const bool floating = std::is_floating_point_v<S>;
  const std::vector<hsize_t> dims = E::components == 1
                                        ? std::vector<hsize_t>{rows}
                                        : std::vector<hsize_t>{rows, hsize_t(E::components)};
  if (shape.dims != dims || shape.type_size != sizeof(S) ||
      (shape.type_class == H5T_FLOAT) != floating ||
      (!floating && shape.is_signed != std::is_signed_v<S>))
    throw InputError(where + ": column '" + name + "' has another shape or element type than " +
                     std::to_string(rows) + " x " + std::to_string(E::components) + " of " +
                     std::to_string(sizeof(S)) + "-byte " + (floating ? "floats" : "integers"));
  column.resize(rows);
  if (rows > 0)
    h5::read_rows(d.get(), hdf5_types<S>().first, column.data(), 0, rows, E::components);
}

template <class S>
void write_array(hid_t group, const std::string& name, const std::vector<S>& v) {
  const auto [native, file] = hdf5_types<S>();
  h5::H5Handle d = h5::create_dataset(group, name, file, v.size(), 1);
  if (!v.empty()) h5::write_rows(d.get(), native, v.data(), 0, v.size(), 1);
}

template <class S>
std::vector<S> read_array(hid_t group, const std::string& name, const h5::ObjectShape& shape) {
  std::vector<S> v(shape.elements());
  h5::H5Handle d = h5::open_dataset(group, name);
  if (!v.empty()) h5::read_rows(d.get(), hdf5_types<S>().first, v.data(), 0, v.size(), 1);
  return v;
}

void write_record(hid_t file, const RunRecord& run) {
  h5::H5Handle g = h5::create_group(file, "Run");
  for (const auto& [name, v] : run.reals) write_array(g.get(), name, v);
  for (const auto& [name, v] : run.integers) write_array(g.get(), name, v);
  for (const auto& [name, text] : run.texts)
    write_array(g.get(), name, std::vector<std::int8_t>(text.begin(), text.end()));
}

// The dataset's element type says which kind of array it is: f64, i64 or i8 (a text).
void read_record(hid_t file, RunRecord& run, const std::string& where) {
  if (!h5::has_object(file, "Run")) throw InputError(where + ": group 'Run' is missing");
  h5::H5Handle g = h5::open_group(file, "Run");
  for (const std::string& name : h5::child_names(g.get())) {
    h5::ObjectShape shape;
    {
      h5::H5Handle d = h5::open_dataset(g.get(), name);
      shape = h5::dataset_shape(d.get());
    }
    if (shape.dims.size() != 1)
      throw InputError(where + ": Run/" + name + " is not a one-dimensional array");
    if (shape.type_class == H5T_FLOAT && shape.type_size == 8)
      run.reals[name] = read_array<double>(g.get(), name, shape);
    else if (shape.type_class == H5T_INTEGER && shape.type_size == 8 && shape.is_signed)
      run.integers[name] = read_array<std::int64_t>(g.get(), name, shape);
    else if (shape.type_class == H5T_INTEGER && shape.type_size == 1) {
      const std::vector<std::int8_t> bytes = read_array<std::int8_t>(g.get(), name, shape);
      run.texts[name].assign(bytes.begin(), bytes.end());
    } else
      throw InputError(where + ": Run/" + name +
                       " has an element type other than 8-byte floats, 8-byte signed integers "
                       "or bytes");
  }
}

// A file attribute that must hold one integer (a damaged file may hold none, or several).
long long one_integer(hid_t file, const char* name, const std::string& where) {
  if (!h5::has_attribute(file, name))
    throw InputError(where + ": attribute '" + name + "' is missing");
  const std::vector<long long> v = h5::read_attribute_int64(file, name);
  if (v.size() != 1)
    throw InputError(where + ": attribute '" + name + "' holds " + std::to_string(v.size()) +
                     " values, expected one integer");
  return v[0];
}

std::string text_attribute(hid_t file, const char* name, const std::string& where) {
  if (!h5::has_attribute(file, name))
    throw InputError(where + ": attribute '" + name + "' is missing");
  return h5::read_attribute_string(file, name);
}

template <class Map>
const typename Map::mapped_type& find_in(const Map& m, const std::string& name,
                                         const std::string& where) {
  const auto it = m.find(name);
  if (it == m.end())
    throw InputError(where + ": Run/" + name + " is missing (written by another version?)");
  return it->second;
}

}  // namespace

const std::vector<double>& RunRecord::real(const std::string& name,
                                           const std::string& where) const {
  return find_in(reals, name, where);
}
const std::vector<std::int64_t>& RunRecord::integer(const std::string& name,
                                                    const std::string& where) const {
  return find_in(integers, name, where);
}
const std::string& RunRecord::text(const std::string& name, const std::string& where) const {
  return find_in(texts, name, where);
}

void write_restart_file(const std::string& path, particles::ParticleStore& p,
                        const RestartOrigin& origin, const RunRecord& run) {
  const std::string tmp = temporary_path(path);
  try {
    h5::H5Handle file = h5::create_file(tmp);
    h5::write_attribute(file.get(), "FormatVersion", kRestartFormatVersion);
    h5::write_attribute_string(file.get(), "BuildConfiguration", configuration_line());
    h5::write_attribute_string(file.get(), "ColumnSets", column_sets(p));
    h5::write_attribute(file.get(), "Rank", origin.rank);
    h5::write_attribute(file.get(), "NumRanks", origin.num_ranks);
    h5::write_attribute(file.get(), "NumPart", static_cast<long long>(p.size()));
    h5::write_attribute(file.get(), "NumGas", static_cast<long long>(p.n_gas()));
    {
      h5::H5Handle all = h5::create_group(file.get(), "Particles");
      p.for_each_column([&](const char* name, auto& c) { write_column(all.get(), name, c); });
      h5::H5Handle gas = h5::create_group(file.get(), "Gas");
      p.for_each_gas_column([&](const char* name, auto& c) { write_column(gas.get(), name, c); });
    }
    write_record(file.get(), run);
    h5::write_attribute(file.get(), "Complete", 1);  // the last write: the file is whole
    h5::close_file(file, tmp);
  } catch (const h5::H5Error& e) {
    std::remove(tmp.c_str());
    throw OutputError("restart file '" + path + "': " + e.what());
  }
  rename_into_place(tmp, path);
}

RestartOrigin read_restart_file(const std::string& path, particles::ParticleStore& p,
                                RunRecord* run) {
  const std::string where = "restart file '" + path + "'";
  if (!fs::exists(path)) throw InputError(where + " does not exist");
  if (!h5::is_hdf5_file(path)) throw InputError(where + " is not an HDF5 file");
  try {
    h5::H5Handle file = h5::open_file(path, false);
    if (!h5::has_attribute(file.get(), "Complete"))
      throw InputError(where + " is incomplete (its writer stopped before the end)");
    const long long version = one_integer(file.get(), "FormatVersion", where);
    if (version != kRestartFormatVersion)
      throw InputError(where + ": format version " + std::to_string(version) + ", expected " +
                       std::to_string(kRestartFormatVersion));
    const std::string config = text_attribute(file.get(), "BuildConfiguration", where);
    if (config != configuration_line())
      throw InputError(where + " belongs to another build configuration: '" + config +
                       "', this build is '" + configuration_line() + "'");
    const std::string sets = text_attribute(file.get(), "ColumnSets", where);
    if (sets != column_sets(p))
      throw InputError(where + " holds the column sets '" + sets + "', this run needs '" +
                       column_sets(p) + "' (other parameters?)");
    const long long n = one_integer(file.get(), "NumPart", where);
    const long long n_gas = one_integer(file.get(), "NumGas", where);
    if (n < 0 || n_gas < 0 || n_gas > n)
      throw InputError(where + ": NumPart " + std::to_string(n) + " and NumGas " +
                       std::to_string(n_gas) + " are inconsistent");
    RestartOrigin origin;
    origin.rank = int(one_integer(file.get(), "Rank", where));
    origin.num_ranks = int(one_integer(file.get(), "NumRanks", where));
    h5::H5Handle all = h5::open_group(file.get(), "Particles");
    p.for_each_column(
        [&](const char* name, auto& c) { read_column(all.get(), name, c, std::size_t(n), where); });
    h5::H5Handle gas = h5::open_group(file.get(), "Gas");
    p.for_each_gas_column([&](const char* name, auto& c) {
      read_column(gas.get(), name, c, std::size_t(n_gas), where);
    });
    if (run) read_record(file.get(), *run, where);
    return origin;
  } catch (const h5::H5Error& e) {
    throw InputError(where + ": " + e.what());
  }
}

}  // namespace gadfly::io
