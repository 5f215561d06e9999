/// @file ic_test_support.hpp  What the IC-reader tests share (test_ic.cpp, test_ic_binary.cpp):
/// names, a message matcher, a deterministic hash to [0, 1), and the HDF5 C API writers of an
/// attribute and a dataset with which they make their IC files.
#pragma once

#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "expect_contains.hpp"
#include "gadfly/base/error.hpp"
#include "gadfly/io/hdf5_helpers.hpp"
#include "gadfly/io/ic_reader.hpp"
#include "gadfly/mpi/communicator.hpp"

namespace fs = std::filesystem;
using gadfly::InputError;
using gadfly::Vec3;
using gadfly::io::IcData;
using gadfly::io::IcReadOptions;
using gadfly::io::h5::H5Handle;
using gadfly::mpi::Communicator;
using gadfly::particles::ParticleStore;
using Counts = std::array<std::uint64_t, 6>;

namespace ic_test {

/// A value in [0, 1) from x (splitmix64), the same on every rank and run.
inline double uniform(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return ((x ^ (x >> 31)) >> 11) * 0x1.0p-53;
}

/// Write attribute `name` of n values (or a scalar) on loc.
inline void attr(hid_t loc, const char* name, hid_t ftype, hid_t mtype, const void* v, hsize_t n,
                 bool scalar = false) {
  H5Handle s(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  H5Handle a(H5Acreate2(loc, name, ftype, s.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(a.get(), mtype, v);
}

/// Write dataset `name` of shape dims on loc (nothing written when dims[0] is 0).
inline void dataset(hid_t loc, const std::string& name, hid_t ftype, hid_t mtype, const void* v,
                    std::vector<hsize_t> dims) {
  H5Handle s(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  H5Handle d(H5Dcreate2(loc, name.c_str(), ftype, s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
             H5Dclose);
  if (dims[0] > 0) H5Dwrite(d.get(), mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v);
}

}  // namespace ic_test
