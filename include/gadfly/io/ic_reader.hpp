/// @file ic_reader.hpp  Reads initial conditions, HDF5 (GADGET or SWIFT flavour) or GADGET's
/// legacy binary formats 1 and 2, one or many files, into the local ParticleStore of every rank,
/// with thorough validation (formats.md 1.9 "Reading ICs", DESIGN.md section 10).
///
/// Every check ends in Communicator::agree_on_error, so all ranks throw the same InputError and
/// no rank is left waiting in a collective while another has thrown.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/base/types.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::io {

/// What the IC header says (after merging the files of a multi-file set).
struct IcHeader {
  std::array<std::uint64_t, kNumTypes> num_total{};  ///< particles per type, all files
  std::array<double, kNumTypes> mass_table{};        ///< Header/MassTable (zeros if absent)
  double time = 0;                                   ///< Header/Time (ignored by the run)
  double redshift = 0;                               ///< Header/Redshift
  /// Box from Header/BoxSize (scalar = cube, or [3]) or /Parameters/BoxSize[3] if present;
  /// empty when the file gives none or zero.
  std::optional<Vec3> box_sides;
  std::string box_source;           ///< where box_sides came from, e.g. "'ics.hdf5' Header/BoxSize"
  bool box_is_scalar = false;       ///< from a scalar BoxSize: a cube, or the largest side (GADGET)
  int num_files = 1;                ///< NumFilesPerSnapshot
  bool entropy_ics = false;         ///< Flag_Entropy_ICs[0] != 0: InternalEnergy holds entropy A
  std::string flavour;              ///< "GADGET" or "SWIFT"
  std::uint64_t ignored_type6 = 0;  ///< SWIFT neutrinos (type 6) found and skipped
  int format = 3;                   ///< ICFormat of the files: 1, 2 (GADGET binary) or 3 (HDF5)
};

/// Options of the reader, taken from the parameter file by the caller.
struct IcReadOptions {
  /// BoxSize from the parameter file: empty (not given, or 0), 1 value (cube) or 3 sides.
  std::vector<double> box_size;
  /// Axes with a box are periodic (coordinates are wrapped into [0, L)).
  bool periodic = true;
  int dim = kDim;  ///< spatial dimension of the build
  /// ICFormat (GADGET-4 meaning): 1 = binary Fortran records (GADGET-2 user guide 6.3), 2 = the
  /// same with 4-character block labels (6.4), 3 = HDF5. Binary headers map onto IcHeader:
  /// npart -> NumPart_ThisFile, npartTotal (+ high word) -> NumPart_Total, massarr ->
  /// MassTable, flag_entropy_instead_u -> Flag_Entropy_ICs, BoxSize -> a scalar BoxSize.
  int format = 3;
};

/// Result of reading the ICs (particles go to the store passed in).
struct IcData {
  IcHeader header;
  Box box;                            ///< resolved box (open if neither source gives one)
  bool has_smoothing_length = false;  ///< every gas particle got SmoothingLength from the file
  std::uint64_t wrapped_count = 0;    ///< coordinates wrapped into the periodic box, all ranks
  std::vector<std::string> files;     ///< the files that were read, in order
};

/// Read initial conditions collectively. HDF5: init_cond_file may be given with or without
/// ".hdf5"; multi-file sets <base>.<k>.hdf5 are found from <base> and NumFilesPerSnapshot.
/// Binary (GADGET naming): the file as given, or the set <base>.0 ... <base>.<n-1> from <base>
/// (tried first) or <base>.0 and the header's num_files. Each rank gets a balanced contiguous
/// share of each type, gas first; throws the same InputError on all ranks.
IcData read_initial_conditions(const mpi::Communicator& comm, const std::string& init_cond_file,
                               const IcReadOptions& opts, particles::ParticleStore& out);

/// Resolve the BoxSize of the parameter file against that of the ICs (1e-10 relative); throws
/// InputError naming both values and sources if they disagree. Empty result: open box.
std::optional<Vec3> resolve_box_sides(const std::vector<double>& param_box, const IcHeader& ic,
                                      int dim);

}  // namespace gadfly::io
