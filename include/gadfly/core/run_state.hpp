/// @file run_state.hpp  The evolving scalars of a run: where it stands on the timeline, its
/// output counters, TreePM's step and the run's totals.
///
/// Together with the particles, the kept gravity tree, the domain decomposition and the log
/// files, this is everything a run resumed from restart files needs to continue exactly as it
/// would have (core/restart.cpp). Every field is 8 bytes and visited by for_each_field, which the
/// restart files use; unit test test_run_state fails if a field is added but not visited.
#pragma once

#include <cstdint>

#include "gadfly/base/types.hpp"
#include "gadfly/gravity/gravity_tree.hpp"

namespace gadfly {

/// The run's scalars (Simulation::run_).
struct RunState {
  // The segment of the timeline, [segment_begin, segment_end], and the tick the run is at.
  double segment_begin = 0, segment_end = 0;
  IntTime ti_current = 0;
  std::int64_t step = 0;
  // Outputs.
  std::int64_t snapshot_number = 0;  ///< NNN of the next snapshot file
  double last_snapshot_time = -1e300;
  std::int64_t next_statistics = 0;  ///< index of the next energy.txt entry
  double last_log_time = 0;          ///< time of the last progress line (its dt)
  // TreePM's own step (numerics.md 6.3): [pm_ti_begin, pm_ti_end] on the segment's timeline;
  // the long-range kicks are paid up to pm_ti_paid, the step's midpoint.
  IntTime pm_ti_begin = 0, pm_ti_end = 0, pm_ti_paid = 0;
  // The gravity tree and the mesh.
  std::int64_t forces_on_kept_tree =
      0;  ///< all ranks: forces on the refreshed tree since its build
  std::int64_t tree_builds = 0, tree_refreshes = 0;  ///< the run's builds and refreshes
  double tree_refresh_seconds = 0;                   ///< wall seconds of the refreshes (this rank)
  double pm_seconds = 0;                             ///< wall seconds of the PM forces (this rank)
  std::int64_t pm_computations = 0;                  ///< PM force computations of the run
  gravity::GravityStats grav_totals;                 ///< the run's tree-gravity work
  // Gas.
  std::int64_t gas_initialised = 0;        ///< entropic function set from the ICs' u
  std::int64_t has_smoothing_lengths = 0;  ///< H known (from the ICs or a density loop)
  std::int64_t floor_events = 0;           ///< MinEgySpec / MinGasTemp floor, whole run
  double floor_energy = 0;                 ///< energy the floor added, whole run
  std::int64_t wake_ups = 0;               ///< wake-ups at the current sync point
  double frozen_work = 0;                  ///< kinetic energy the frozen particles absorbed

  /// f(name, field) for every field, nested ones included (double or 64-bit integer fields).
  template <class F>
  void for_each_field(F&& f) {
    f("SegmentBegin", segment_begin);
    f("SegmentEnd", segment_end);
    f("TiCurrent", ti_current);
    f("Step", step);
    f("SnapshotNumber", snapshot_number);
    f("LastSnapshotTime", last_snapshot_time);
    f("NextStatistics", next_statistics);
    f("LastLogTime", last_log_time);
    f("PmTiBegin", pm_ti_begin);
    f("PmTiEnd", pm_ti_end);
    f("PmTiPaid", pm_ti_paid);
    f("ForcesOnKeptTree", forces_on_kept_tree);
    f("TreeBuilds", tree_builds);
    f("TreeRefreshes", tree_refreshes);
    f("TreeRefreshSeconds", tree_refresh_seconds);
    f("PmSeconds", pm_seconds);
    f("PmComputations", pm_computations);
    f("GravTargets", grav_totals.targets);
    f("GravNodeTerms", grav_totals.node_terms);
    f("GravParticleTerms", grav_totals.particle_terms);
    f("GravExported", grav_totals.exported);
    f("GravBuildSeconds", grav_totals.build_seconds);
    f("GravWalkSeconds", grav_totals.walk_seconds);
    f("GasInitialised", gas_initialised);
    f("HasSmoothingLengths", has_smoothing_lengths);
    f("FloorEvents", floor_events);
    f("FloorEnergy", floor_energy);
    f("WakeUps", wake_ups);
    f("FrozenWork", frozen_work);
  }
};

}  // namespace gadfly
