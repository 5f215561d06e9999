/// @file ic_binary.hpp  Internal to the IC reader: GADGET's legacy binary initial conditions,
/// ICFormat 1 (unformatted Fortran records, GADGET-2 user guide section 6.3) and ICFormat 2 (the
/// same with a 4-character label record before each block, section 6.4), in GADGET-4's meaning
/// (src/io/snap_io.cc and src/io/io.cc, read_file for FILEFORMAT_LEGACY1/2).
///
/// Rank 0 finds the file set, reads every header and walks every file's record markers once
/// (read_binary_ic_set); the result, with the byte offset and value width of each block, is
/// broadcast, and then every rank reads its own rows (read_binary_rows) straight from the files.
#pragma once

#include <array>
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "gadfly/particles/particle_store.hpp"
#include "ic_layout.hpp"

namespace gadfly::io::detail {

/// The blocks gadfly reads from a binary IC file, in GADGET's order.
enum class BinaryBlock : int { Pos = 0, Vel, Id, Mass, U, Rho, Hsml };
constexpr int kNumBinaryBlocks = 7;

/// GADGET's 4-character label of a block ("POS ", "ID  ", ...), without the trailing blanks.
std::string binary_label(BinaryBlock b);
/// The block label of a field registry name ("Coordinates" -> "POS"); empty if none.
std::string binary_label_of_field(const std::string& field_name);

/// Where one block lies in one file.
struct BinaryBlockPlace {
  std::uint64_t data_offset = 0;  ///< byte offset of the first value (after the leading marker)
  std::uint32_t value_bytes = 0;  ///< bytes per scalar value (4 or 8; IDs 4, 6 or 8); 0 = absent
};

/// One file of a binary set: its byte order and its blocks.
struct BinaryFile {
  bool swapped = false;  ///< the file's byte order is the opposite of this machine's
  std::array<BinaryBlockPlace, kNumBinaryBlocks> blocks{};
};

/// A binary IC file set as found on disk.
struct BinaryIcSet {
  IcLayout layout;          ///< header, file names and per-file counts, as for HDF5
  int format = 1;           ///< ICFormat: 1 or 2
  std::string header_kind;  ///< "GADGET-2" (256-byte header) or "GADGET-4" (192-byte header)
  std::vector<BinaryFile> files;
};

/// Find the files (InitCondFile as given, or <InitCondFile>.0 ... .<n-1> for a multi-file set,
/// tried first as GADGET does), read and cross-check all headers and locate every block. Runs on
/// one rank; throws InputError naming the file, the block, the byte offset, what was found and
/// what was expected.
BinaryIcSet read_binary_ic_set(const std::string& init_cond_file, int format);

/// Flatten a binary set into bytes for Communicator::broadcast.
std::string serialize(const BinaryIcSet& set);
/// Inverse of serialize(const BinaryIcSet&).
BinaryIcSet deserialize_binary(const std::string& bytes);

/// Read rows [row0, row0 + n) of type `type` in file `file` of the set into the store, starting
/// at store index `offset`: positions, velocities, IDs, masses (those of types with a MassTable
/// entry are left to the caller), and for gas u and the smoothing length if the file has it.
/// Returns the field registry names that were filled; throws InputError on a read failure.
std::set<std::string> read_binary_rows(const BinaryIcSet& set, int file, int type,
                                       std::uint64_t row0, std::uint64_t n, std::size_t offset,
                                       particles::ParticleStore& store);

}  // namespace gadfly::io::detail
