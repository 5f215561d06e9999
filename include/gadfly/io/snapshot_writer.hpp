/// @file snapshot_writer.hpp  Writes HDF5 snapshots in the GADGET profile of formats.md 1.9 from
/// all ranks, into one file or NumFilesPerSnapshot files (DESIGN.md section 10).
///
/// HDF5 is serial here: the writer rank of each file creates it (header, groups, full-size
/// datasets), then ranks write their rows in turns separated by collective error agreement, so
/// at most one process has a file open at a time. Files are written as ".<name>.tmp" in the
/// target directory and renamed once every rank has succeeded; on failure the temporary files
/// are removed and an existing snapshot of the same name is left untouched.
#pragma once

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/base/units.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::io {

/// Failure while writing output (disk full, unwritable directory, ...), agreed by all ranks.
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One attribute of /Parameters or /Config: int64, double, fixed-length string or double array.
struct Attribute {
  using Value = std::variant<long long, double, std::string, std::vector<double>>;
  std::string name;
  Value value;
};

/// Everything a snapshot needs besides the particles.
struct SnapshotSpec {
  std::string output_dir = ".";   ///< OutputDir
  std::string base = "snapshot";  ///< SnapshotFileBase (no dots)
  int number = 0;                 ///< NNN
  int num_files = 1;              ///< NumFilesPerSnapshot (>= 1)
  int max_concurrent_io = 0;      ///< MaxFilesWithConcurrentIO (0: no limit)
  double time = 0;                ///< code time, or scale factor a when comoving
  double redshift = 0;            ///< 1/a - 1 (0 when not comoving)
  Box box;                        ///< Header/BoxSize = largest side if any axis is periodic
  UnitSystem units;               ///< for to_cgs and Time_GYR
  bool comoving = false;          ///< ComovingIntegrationOn
  double velocity_factor = 1;     ///< Velocities are written as the store's vel times this
  double omega0 = 0, omega_lambda = 0, omega_baryon = 0, hubble_param = 1;
  std::optional<double> time_gyr;     ///< age in Gyr; computed as time * unit time if not comoving
  int flag_ic_info = 0;               ///< Header/Flag_IC_Info
  std::vector<Attribute> parameters;  ///< the used parameter values -> /Parameters
  std::vector<Attribute> config;      ///< build options -> /Config
  /// Registry fields not written by default that this run asks for (OutputPotential,
  /// OutputAcceleration: "Potential", "Acceleration").
  std::vector<std::string> optional_fields;
  /// Test hook: called on each rank with the file index just before it writes its rows.
  std::function<void(int file)> before_write_rows;
};

/// Path of file k of a snapshot: <dir>/<base>_NNN.hdf5, or <dir>/snapdir_NNN/<base>_NNN.<k>.hdf5.
std::string snapshot_path(const SnapshotSpec& spec, int k);
/// Temporary name under which file k is written before the rename.
std::string snapshot_temp_path(const SnapshotSpec& spec, int k);
/// Hidden temporary name of an output: ".<name>.tmp" in the folder of final_path (snapshots and
/// restart files are written there and renamed when complete).
std::string temporary_path(const std::string& final_path);
/// Rename a complete temporary file onto final_path (atomically replacing an older file of that
/// name); throws OutputError naming both paths and the system's reason.
void rename_into_place(const std::string& tmp, const std::string& final_path);

/// Write a snapshot collectively: particles in global order (rank order of the local stores, per
/// type), identical whatever the number of ranks. Throws OutputError on every rank on failure.
void write_snapshot(const mpi::Communicator& comm, const SnapshotSpec& spec,
                    particles::ParticleStore& p);

/// The build options of this binary as /Config attributes (GADFLY_DIM, GADFLY_KERNEL, ...).
std::vector<Attribute> build_config_attributes();

}  // namespace gadfly::io
