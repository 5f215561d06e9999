/// @file ic_layout.hpp  Internal to the IC reader: the file set and the per-file counts that rank
/// 0 reads from the headers and broadcasts to every rank.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "gadfly/io/ic_reader.hpp"

namespace gadfly::io::detail {

/// The IC file set as found on disk and described by its headers.
struct IcLayout {
  IcHeader header;
  std::vector<std::string> files;                              ///< file k of the set
  std::vector<std::array<std::uint64_t, kNumTypes>> per_file;  ///< NumPart_ThisFile of file k
};

/// Find the files (with/without .hdf5, multi-file <base>.<k>.hdf5) and read and cross-check all
/// headers. Runs on one rank; throws InputError naming the file and attribute on bad input.
IcLayout read_ic_layout(const std::string& init_cond_file, int dim);

/// Flatten a layout into bytes for Communicator::broadcast.
std::string serialize(const IcLayout& layout);
/// Inverse of serialize.
IcLayout deserialize(const std::string& bytes);

}  // namespace gadfly::io::detail
