/// @file restart_file.hpp  The particle part of restart files (GADGET-4's RestartFlag 1).
///
/// One HDF5 file per rank holds that rank's particles: every column that
/// ParticleStore::for_each_column and for_each_gas_column name, as a dataset of that name in
/// its own element type (so a column added to the store is saved and restored without anyone
/// listing it again), plus a format version, the build configuration and the store's optional
/// column sets. The file is written under a hidden temporary name and renamed onto its final
/// name only once complete, and the attribute `Complete` is its last write: a crash inside a
/// write leaves the previous file of that name intact and the new one recognisably unfinished.
/// The rest of a run's state (timeline, schedules, logs) and the run control that writes and
/// reads these files come with issue 13's next steps.
#pragma once

#include <string>

#include "gadfly/particles/particle_store.hpp"

namespace gadfly::io {

/// Format version of restart files; a reader refuses any other.
inline constexpr int kRestartFormatVersion = 1;

/// The writer's rank and rank count, recorded in each file.
struct RestartOrigin {
  int rank = 0;
  int num_ranks = 1;
};

/// Write every column of p to path: first under a hidden temporary name in the same folder,
/// `Complete` last, then renamed onto path. Throws io::OutputError naming the file.
void write_restart_particles(const std::string& path, particles::ParticleStore& p,
                             const RestartOrigin& origin);

/// Read a file written by write_restart_particles into p, whose optional column sets
/// (with_pm, with_rho_sync, with_velocity_gradient) must be those of the writer. Throws
/// InputError naming the file and what is wrong: missing or not HDF5, incomplete, another
/// format version, another build configuration or column set, a column absent or of another
/// shape or type.
RestartOrigin read_restart_particles(const std::string& path, particles::ParticleStore& p);

}  // namespace gadfly::io
