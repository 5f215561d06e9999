/// @file density.hpp  The density loop shared by all hydro schemes (numerics.md 2.1-2.5).
///
/// For every active gas particle it finds the kernel support radius H_i with the h solver
/// (h_solver.hpp), iterating neighbour loops with MPI import/export for the particles still
/// unconverged, and stores rho_i = sum_j m_j W_ij(H_i), the grad-h factor, the effective
/// neighbour number, div v and curl v. Particles that do not converge are reported with ID,
/// position and neighbour number, and the loop throws RunError on every rank.
#pragma once

#include <cstddef>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::hydro {

/// Settings of one density computation.
struct DensityOptions {
  double des_num_ngb = 32;              ///< DesNumNgb, the effective neighbour number N_t
  double max_num_ngb_deviation = 0.05;  ///< Delta N
  double max_hsml = 0;                  ///< MaxHsml (0: limited only by half the periodic box)
  double min_hsml = 0;                  ///< lower clamp on H
  bool guess_hsml = false;              ///< ignore the stored H and start from a density guess
  /// MFM: rho_i = m_i omega_i from the particle's own mass (numerics.md 4.2); SPH (false):
  /// rho_i = sum_j m_j W_ij.
  bool own_mass_density = false;
  /// MFM (numerics.md 2.3, GIZMO): raise each particle's target N_t and tolerance by f_N from
  /// its condition number and face-closure error of the last gradient loop (p.n_cond, p.fce).
  bool mfm_neighbour_control = false;
  int max_iterations = 150;  ///< numerics.md 2.2 item 7
  /// SPH (ViscosityReconstruction): the least-squares velocity gradient into p.grad_vel.
  bool velocity_gradient = false;
};

/// Statistics of one density computation (global over ranks).
struct DensityStats {
  long long particles = 0;    ///< active gas particles
  int iterations = 0;         ///< neighbour-loop passes
  long long evaluations = 0;  ///< particle evaluations summed over passes
  long long at_limit = 0;     ///< particles that stopped at h_min or h_max
  long long raised = 0;       ///< particles whose target was raised (MFM, f_N > 1)
  double tree_seconds = 0;    ///< wall time of the tree build (this rank)
  double loop_seconds = 0;    ///< wall time of the neighbour loops and h iteration (this rank)
};

/// Run the density loop for the listed local gas particles (collective).
DensityStats compute_density(const mpi::Communicator& comm, const Box& box,
                             particles::ParticleStore& p, const std::vector<std::size_t>& active,
                             const DensityOptions& opts);

}  // namespace gadfly::hydro
