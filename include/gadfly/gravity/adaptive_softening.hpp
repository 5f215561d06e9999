/// @file adaptive_softening.hpp  Adaptive gravitational softening of the gas (AdaptiveGasSoftening;
/// Price & Monaghan 2007, "PM07"; numerics.md 6.1): a gas particle's spline support is its kernel
/// support H_i (at least the fixed support h_min of its softening class), gas-gas pairs use the
/// symmetrised kernel 1/2 [phi(r, h_i) + phi(r, h_j)], and the force carries the terms that make
/// it the exact gradient of the softened potential energy when H follows the density:
///
///   a_i += (G / m_i) sum_j [xi_i dW/dr(r_ij, H_i) + xi_j dW/dr(r_ij, H_j)] x_ij / r_ij,
///   xi_i  = 1/2 m_i Z_i f_i H_i / (D n_i),   Z_i = sum_{j != i} m_j d phi(r_ij, h) / dh at H_i,
///
/// with W the hydro kernel, n_i = sum_j W_ij(H_i) the number density and f_i the grad-h factor of
/// the number-density constraint (numerics.md 2.1) — PM07 eqs. 30-34 written for the constraint
/// N = V_D H^D n that gadfly uses instead of PM07's mass density. xi_i >= 0; xi_i = 0 where the
/// support sits at h_min (it does not change with H there). Pairs with a collisionless particle
/// keep the larger of the two supports (GADGET), without correction terms.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::gravity {

/// Spline support of a gas particle with kernel support H under adaptive softening.
inline double adaptive_support(double H, double h_min) {
  return std::max(H, h_min);
}

/// PM07's xi_i (above) of the listed local gas particles, into p.grav_xi (collective: gas
/// neighbours within H_i on every rank). Needs H, omega (f_i) and num_ngb of the targets from
/// this sync point's density loop.
void compute_adaptive_xi(const mpi::Communicator& comm, const Box& box, particles::ParticleStore& p,
                         const std::vector<std::size_t>& targets, double h_min);

/// The PM07 correction of one gas-gas pair: c with a_i += G c x_ij / r_ij (c <= 0: attractive),
/// from xi and H of both members and the mass of i.
double adaptive_pair_correction(double r, double xi_i, double H_i, double xi_j, double H_j,
                                double m_i);

}  // namespace gadfly::gravity
