/// @file restart_file.hpp  Restart files (GADGET-4's RestartFlag 1): one HDF5 file per rank.
///
/// A file holds that rank's particles: every column that
/// ParticleStore::for_each_column and for_each_gas_column name, as a dataset of that name in
/// its own element type (so a column added to the store is saved and restored without anyone
/// listing it again), plus a format version, the build configuration and the store's optional
/// column sets. The file is written under a hidden temporary name and renamed onto its final
/// name only once complete, and the attribute `Complete` is its last write: a crash inside a
/// write leaves the previous file of that name intact and the new one recognisably unfinished.
/// The rest of the run's state (timeline, schedules, counters, the kept trees) is a RunRecord
/// of named arrays that core/ fills and reads back (group Run).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "gadfly/particles/particle_store.hpp"

namespace gadfly::io {

/// Format version of restart files; a reader refuses any other.
inline constexpr int kRestartFormatVersion = 1;

/// The writer's rank and rank count, recorded in each file.
struct RestartOrigin {
  int rank = 0;
  int num_ranks = 1;
};

/// The run's state besides the particles, as named arrays (each a dataset of group Run, stored
/// little-endian like the columns): numbers, integers and byte strings (texts).
struct RunRecord {
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;
  std::map<std::string, std::string> texts;

  /// The array of that name; throws InputError naming `where` if the file has none.
  const std::vector<double>& real(const std::string& name, const std::string& where) const;
  const std::vector<std::int64_t>& integer(const std::string& name, const std::string& where) const;
  const std::string& text(const std::string& name, const std::string& where) const;
};

/// Write every column of p and the record run to path: first under a hidden temporary name in
/// the same folder, `Complete` last, then renamed onto path. Throws io::OutputError naming the
/// file.
void write_restart_file(const std::string& path, particles::ParticleStore& p,
                        const RestartOrigin& origin, const RunRecord& run = {});

/// Read a file written by write_restart_file into p (and its record into *run, if given); p's
/// optional column sets (with_pm, with_rho_sync, with_velocity_gradient) must be those of the
/// writer. Throws InputError naming the file and what is wrong: missing or not HDF5,
/// incomplete, another format version, another build configuration or column set, a column
/// absent or of another shape or type.
RestartOrigin read_restart_file(const std::string& path, particles::ParticleStore& p,
                                RunRecord* run = nullptr);

}  // namespace gadfly::io
