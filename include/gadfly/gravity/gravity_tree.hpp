/// @file gravity_tree.hpp  Tree gravity (numerics.md 6.1-6.2): a Barnes & Hut (1986) oct-tree
/// with monopole and quadrupole moments and the largest softening of every node, GADGET's
/// relative opening criterion (with the 0.6 l rule) or the geometric one, and the spline
/// softening of softening.hpp, for particles of every type on any number of ranks.
///
/// Rank independence. The tree is the one a single rank would build over all particles: its
/// cells are those of one cube (the global bounding cube), a cell with more than leaf_size
/// particles is split, and a node is the smallest cell that holds its particles. Cells whose
/// particles live on several ranks form the top of the tree, which every rank holds: it is
/// refined collectively (allreduced child counts), down to cells owned by one rank ("local
/// roots", whose subtrees their owner builds) or to leaves shared by several ranks (whose few
/// particles every rank gathers). Moments are combined child by child in Morton order, so every
/// node's moments, and hence every opening decision, are bitwise the same whatever the number
/// of ranks; forces differ only by the order of the final sums (home rank first, then the
/// other ranks in order).
///
/// A particle walks the top nodes on its own rank and is exported (mpi::import_export_routed)
/// to every rank that owns a local root it has to open; that rank walks those subtrees only.
///
/// Between rebuilds (GravityTree::refresh) the topology stays and the moments are recomputed
/// from the drifted particles; every cell keeps its centre and grows to hold its particles, so
/// the opening criteria (which read the cell's side) stay conservative. A refresh is as rank
/// independent as a build: the same nodes combine the same children in the same order.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"

namespace gadfly::gravity {

class EwaldTable;

/// How a node is accepted (TypeOfOpeningCriterion).
enum class Opening { Geometric = 0, Relative = 1 };

/// Settings of the tree walk.
struct TreeSettings {
  double G = 1;                         ///< gravitational constant in internal units
  Opening opening = Opening::Relative;  ///< TypeOfOpeningCriterion
  double theta = 0.7;                   ///< ErrTolTheta (geometric criterion)
  double alpha = 0.0025;                ///< ErrTolForceAcc (relative criterion)
  bool quadrupole = true;               ///< quadrupole moments in accepted nodes
  int leaf_size = 8;                    ///< particles above which a cell is split
  /// The targets in the largest node with at most this many particles share one walk
  /// (64: fastest of 8-128 on the 1e5 Plummer sphere, docs/benchmarks.md).
  int group_size = 64;
  /// Side of the periodic cube the particles fill (nearest images); 0: open boundaries.
  double box = 0;
  /// Periodic cube without PM: the Ewald correction of this table (ewald.hpp, same side).
  const EwaldTable* ewald = nullptr;
  /// TreePM (pm.hpp): the split scale r_s > 0 of the short-range force the tree sums, the
  /// Newtonian force times erfc(r / 2 r_s) + r / (r_s sqrt(pi)) exp(-r^2 / 4 r_s^2); 0: no PM.
  double pm_split = 0;
  /// TreePM: nodes farther than pm_cut r_s from every member of a group are left out (RCUT;
  /// GADGET-4's 7, where the short-range force has fallen to 2e-5 of Newton's; numerics.md's
  /// GADGET-2 value 4.5 leaves 1.7 %, whose one-sided truncation gave a lattice 2 % forces).
  double pm_cut = 7.0;
};

/// Statistics of one force computation (global over ranks).
struct GravityStats {
  long long targets = 0;         ///< particles whose force was computed
  long long node_terms = 0;      ///< accepted nodes (multipole interactions)
  long long particle_terms = 0;  ///< particle-particle interactions
  long long exported = 0;        ///< queries sent to other ranks
  double build_seconds = 0;      ///< tree build (this rank)
  double walk_seconds = 0;       ///< walks and exchanges (this rank)
};

/// Gravitational acceleration and potential of the listed local particles from all particles
/// on all ranks (collective): fills p.acc_grav and p.potential of the targets.
///  - h_soft[i]: spline support 2.8 eps of local particle i (pair softening: the larger one);
///  - a_old[i]: |a| of the particle's last step, for the relative criterion (0: geometric
///    for that particle, as GADGET's first force computation).
///  - xi: nullptr, or PM07's xi of every local particle for adaptive gas softening (-1 where the
///    softening is fixed; gravity/adaptive_softening.hpp): pairs of two particles with xi >= 0
///    use the mean of both kernels and the correction terms.
/// Open boundaries unless s.box > 0 (then the positions lie in that periodic cube, and either
/// s.ewald or s.pm_split gives the force of the images).
GravityStats compute_tree_gravity(const mpi::Communicator& comm, particles::ParticleStore& p,
                                  const std::vector<double>& h_soft,
                                  const std::vector<double>& a_old,
                                  const std::vector<std::size_t>& targets, const TreeSettings& s,
                                  const std::vector<double>* xi = nullptr);

namespace detail {
class Tree;
}

/// What fixes a tree's topology: its bounding cube and the key of every local particle, in the
/// store's order. A tree rebuilt from it and then refreshed equals the kept tree refreshed, so
/// a run resumed from restart files goes on with the tree it had.
struct TreeTopology {
  Vec3 lo{0, 0, 0};
  double side = 0;
  std::vector<std::uint64_t> keys;
};

/// A tree kept between force computations: built over all particles, then refreshed as they
/// drift (GADGET-2's node updates between TreeDomainUpdateFrequency rebuilds), and walked for
/// the active ones. The store must keep its particles and their order on every rank between a
/// build and the refreshes that follow (no domain exchange in between).
class GravityTree {
 public:
  GravityTree();
  ~GravityTree();
  GravityTree(const GravityTree&) = delete;
  GravityTree& operator=(const GravityTree&) = delete;

  /// Build over all local particles of all ranks (collective); returns its wall seconds.
  double build(const mpi::Communicator& comm, const particles::ParticleStore& p,
               const std::vector<double>& h_soft, const std::vector<double>* xi,
               const TreeSettings& s);
  /// Build on a saved topology (collective; the same store, in the same order, as when it was
  /// saved); returns its wall seconds.
  double rebuild(const mpi::Communicator& comm, const particles::ParticleStore& p,
                 const std::vector<double>& h_soft, const std::vector<double>* xi,
                 const TreeSettings& s, const TreeTopology& topology);
  /// The topology of the current tree (fatal before any build).
  TreeTopology topology() const;
  /// Moments and cells from the current positions, masses, softenings and xi, on the topology
  /// of the last build (collective); returns its wall seconds. Fatal if the store no longer
  /// holds the build's particles in the build's order.
  double refresh(const particles::ParticleStore& p, const std::vector<double>& h_soft,
                 const std::vector<double>* xi);
  /// Whether a tree has been built (and not dropped since).
  bool built() const { return tree_ != nullptr; }
  /// Drop the tree (the store is about to change).
  void clear();
  /// As compute_tree_gravity, on this tree (walk settings from s; leaf size of the build).
  GravityStats compute(const mpi::Communicator& comm, particles::ParticleStore& p,
                       const std::vector<double>& h_soft, const std::vector<double>& a_old,
                       const std::vector<std::size_t>& targets, const TreeSettings& s,
                       const std::vector<double>* xi = nullptr);

 private:
  std::unique_ptr<detail::Tree> tree_;
};

/// Direct summation with the same softening, for tests: acceleration and potential at local
/// particle targets from all particles on all ranks (collective; O(N^2), allgathers all).
void direct_gravity(const mpi::Communicator& comm, const particles::ParticleStore& p,
                    const std::vector<double>& h_soft, const std::vector<std::size_t>& targets,
                    double G, std::vector<Vec3>& acc, std::vector<double>& pot,
                    const std::vector<double>* xi = nullptr);

}  // namespace gadfly::gravity
