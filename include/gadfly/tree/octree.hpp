/// @file octree.hpp  Octree (2^Dim children: binary tree in 1D, quadtree in 2D) over particle
/// positions, with tight node bounding boxes, hmax and mass moments, and gather / symmetric
/// neighbour searches with nearest-image periodic wrap (DESIGN.md 7).
///
/// Layout. Build sorts the particles by Morton key of a cube enclosing them (kKeyBits bits per
/// axis) and splits key ranges top-down; a node whose particles all share the next key digit is
/// not created (no single-child chains), so a node's `depth` is the level of the smallest cell
/// holding all its particles. Nodes live in one flat vector in depth-first pre-order: an internal
/// node's first child is the next node, `next` skips the whole subtree, so a walk is a loop with
/// no stack. A leaf holds at most leaf_size particles unless they all share one finest-level
/// cell (duplicates), in which case it holds them all. The default, 32, gives leaves of ~15
/// particles on average in 3D (a split shares a range among up to 8 children); it was the
/// fastest of 8/16/32/64 for 32-295 neighbours (test_tree prints a timing). Particles of a node are
/// the contiguous range [begin, end) of the tree order, order()[k] being the caller's index of the
/// k-th one.
///
/// Indices. Callbacks receive j as the caller's index (into the arrays given to build(), H and m
/// arrays alike). A caller that has permuted its arrays into tree order with order() calls
/// mark_reordered(); from then on j (and the H, m arrays) are tree-order indices.
///
/// Sign convention. Callbacks receive dx = x - x_j wrapped to the nearest image, i.e.
/// x_ij = x_i - x_j of numerics.md 0.2 with i the query; components >= Dim are zero.
///
/// Periodic boxes. Only the nearest image is searched, which is complete while every search
/// radius is at most half the box length of each periodic axis (max_search_radius()); searches
/// assert it and update_hmax() aborts if some H exceeds it. Positions and query points on
/// periodic axes must lie within L/4 of the box (build() and refit() abort otherwise). Queries
/// whose sphere cannot reach a periodic image (most of them) run a walk without wrapping.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/tree/geometry.hpp"

namespace gadfly::tree {

template <int Dim>
class Octree {
  static_assert(Dim >= 1 && Dim <= 3, "Dim must be 1, 2 or 3");

 public:
  static constexpr int kChildren = 1 << Dim;
  /// Morton key bits per axis (63, 31, 21 for Dim 1, 2, 3); also the maximum node depth.
  static constexpr int kKeyBits = Dim == 1 ? 63 : Dim == 2 ? 31 : 21;
  static constexpr int kDefaultLeafSize = 32;
  /// Particles a leaf scan handles per pass (walk()); leaves of duplicates may hold more.
  static constexpr std::uint32_t kLeafChunk = 32;  // one bit each in scan_leaf()'s mask

  /// One node; all geometry in the caller's (unwrapped) coordinates.
  struct Node {
    Vec3 lo{};                 ///< tight bounding box of the node's particles: minimum
    Vec3 hi{};                 ///< tight bounding box of the node's particles: maximum
    Vec3 center{};             ///< geometric centre of the node's cubic cell
    double side = 0.0;         ///< side length of the node's cubic cell
    double hmax = 0.0;         ///< largest H of the node's particles (update_hmax)
    double mass = 0.0;         ///< total mass (update_mass)
    Vec3 com{};                ///< centre of mass (update_mass); bounding-box centre if mass is 0
    std::uint32_t begin = 0;   ///< first particle (tree order)
    std::uint32_t end = 0;     ///< one past the last particle (tree order)
    std::int32_t parent = -1;  ///< parent node, -1 for the root
    std::int32_t next = 0;     ///< node after this subtree in pre-order (num_nodes() at the end)
    std::int32_t depth = 0;    ///< cell level; the root cube is level 0, side = root side/2^depth
    bool leaf = true;          ///< no children; internal nodes' first child is this index + 1
  };

  Octree() = default;
  /// Build over n positions (see build()).
  Octree(const Vec3* pos, std::size_t n, const Box& box, int leaf_size = kDefaultLeafSize) {
    build(pos, n, box, leaf_size);
  }

  /// Build the tree over pos[0..n) in box: O(N log N), no recursion. Resets hmax and masses.
  /// Positions on periodic axes must lie within L/4 of the box (aborts otherwise).
  void build(const Vec3* pos, std::size_t n, const Box& box, int leaf_size = kDefaultLeafSize);
  /// Refresh positions (same particles, same caller indexing) and bounding boxes, keeping the
  /// topology: for small drifts between rebuilds. Cell centres and sides are not changed.
  void refit(const Vec3* pos);
  /// Set particle support radii H[j] and node hmax (after the density loop; no rebuild).
  void update_hmax(const double* H);
  /// Set node masses and centres of mass from particle masses m[j].
  void update_mass(const double* m);
  /// The caller has permuted its arrays with order(): from now on indices are tree order.
  void mark_reordered();

  /// Call f(j, dx, r2) for every particle j with r = |x - x_j| < H (nearest image, j at r = 0
  /// included); dx = x - x_j (numerics.md 0.2 x_ij with i the query), r2 = |dx|^2.
  template <class F>
  void for_each_gather(const Vec3& x, double H, F&& f) const;
  /// Call f(j, dx, r2) for every j with r < max(H, H_j), H_j from update_hmax(); as gather.
  template <class F>
  void for_each_symmetric(const Vec3& x, double H, F&& f) const;
  /// The leaves that a group of nearby queries can reach, found by one walk for all of them
  /// (GADGET-4's grouped tree walk): the queries then skip the upper levels of the tree and test
  /// only these leaves. Filled by collect_group(); reusable (no allocation once grown).
  struct Group {
    std::vector<std::int32_t> leaves;  ///< in pre-order
    bool periodic = false;             ///< whether a query of the group may need a wrap
    double hmax = 0.0;                 ///< largest hmax of the leaves
    /// The leaves' search boxes (centre, half-width, hmax) as structure-of-arrays, so that a
    /// query tests all of them in one vectorised loop.
    std::array<std::vector<double>, Dim> box_c, box_h;
    std::vector<double> box_hmax;
    std::vector<std::uint32_t>
        out_of_reach;  ///< scratch: whether leaf k is out of the query's reach
  };
  /// Fill g with the leaves within reach of any of n queries at centres x[0..n) with radii
  /// H[0..n): within max(H) of the queries' bounding box, or (symmetric) within max(max(H), hmax
  /// of the leaf) of it.
  void collect_group(const Vec3* x, const double* H, std::size_t n, bool symmetric, Group& g) const;
  /// for_each_gather of a query of a group collected with symmetric false: the same callbacks,
  /// in the same order, with bitwise the same dx and r2.
  /// g's scratch is overwritten.
  template <class F>
  void for_each_gather(Group& g, const Vec3& x, double H, F&& f) const;
  /// for_each_symmetric of a query of a group collected with symmetric true: the same callbacks.
  template <class F>
  void for_each_symmetric(Group& g, const Vec3& x, double H, F&& f) const;

  /// Number of particles within H of x (gather).
  std::size_t count_gather(const Vec3& x, double H) const {
    std::size_t c = 0;
    for_each_gather(x, H, [&c](std::size_t, const Vec3&, double) { ++c; });
    return c;
  }

  /// Tree order: order()[k] is the caller's index of the k-th particle in tree order.
  const std::vector<std::size_t>& order() const { return order_; }
  /// Number of particles.
  std::size_t size() const { return order_.size(); }
  /// Number of nodes (0 for an empty tree; node 0 is the root otherwise).
  std::size_t num_nodes() const { return nodes_.size(); }
  /// Node i.
  const Node& node(std::size_t i) const { return nodes_[i]; }
  /// All nodes in pre-order.
  const std::vector<Node>& nodes() const { return nodes_; }
  /// Call f(c) for each child index c of node i (none for a leaf).
  template <class F>
  void for_each_child(std::size_t i, F&& f) const {
    if (nodes_[i].leaf) return;
    for (std::int32_t c = std::int32_t(i) + 1; c < nodes_[i].next; c = nodes_[c].next) f(c);
  }
  /// The box given to build().
  const Box& box() const { return box_; }
  /// Largest search radius the nearest-image search supports (max_search_radius<Dim>(box)).
  double max_search_radius() const { return max_radius_; }
  /// Maximum leaf occupancy requested at build (duplicates may exceed it).
  int leaf_size() const { return leaf_size_; }
  /// Whether update_hmax() has been called since the last build.
  bool has_hmax() const { return !h_.empty() || order_.empty(); }

 private:
  using Point = std::array<double, Dim>;
  /// The part of a node the searches read, packed: bounding-box centre and half-widths (widened
  /// by a rounding margin so pruning never drops a particle the exact test would keep).
  struct SearchNode {
    Point c;
    Point h;
    double hmax;
    std::int32_t next;
    std::int32_t leaf;
    std::uint32_t begin;
    std::uint32_t end;
  };

  /// Nearest image of separation component d on axis a (compiled out for open boxes).
  template <bool kPeriodic>
  double wrap(double d, int a) const {
    if constexpr (kPeriodic) return wrap_.wrap(d, a);
    return d;
  }
  /// Whether a sphere of radius R about x reaches a periodic image of the particles; if not,
  /// direct separations are the nearest images for every pair closer than R.
  bool needs_wrap(const Vec3& x, double R) const {
    if (!any_periodic_) return false;
    for (int a = 0; a < Dim; ++a)
      if (x[a] - R < image_lo_[a] || x[a] + R > image_hi_[a]) return true;
    return false;
  }
  /// The search loop shared by gather (kSymmetric false) and symmetric searches.
  template <bool kPeriodic, bool kSymmetric, class F>
  void walk(const Vec3& x, double H, F& f) const;
  /// One query over the leaves of a group (walk() restricted to them).
  template <bool kPeriodic, bool kSymmetric, class F>
  void walk_leaves(Group& g, const Vec3& x, double H, F& f) const;
  /// Axis a's part of the squared distance from coordinate x to the nearest image of a box of
  /// centre c and half-width h on that axis (0 inside it).
  template <bool kPeriodic>
  double gap2(double x, double c, double h, int a) const {
    const double g = std::fabs(wrap<kPeriodic>(x - c, a)) - h;
    return g > 0.0 ? g * g : 0.0;
  }
  /// walk()'s pruning rule: a node at squared box distance d2 is out of reach of a query with
  /// radius^2 H2 (symmetric: and of the node's particles, up to its hmax).
  template <bool kSymmetric>
  static bool beyond(double d2, double H2, double hmax) {
    return kSymmetric ? (d2 >= H2) & (d2 >= hmax * hmax) : d2 >= H2;
  }
  /// Whether node nd is out of reach of a query at x with radius H (walk()'s pruning test).
  template <bool kPeriodic, bool kSymmetric>
  bool out_of_reach(const SearchNode& nd, const Vec3& x, double H2) const {
    double d2 = 0.0;
    for (int a = 0; a < Dim; ++a) d2 += gap2<kPeriodic>(x[a], nd.c[a], nd.h[a], a);
    return beyond<kSymmetric>(d2, H2, nd.hmax);
  }
  /// The callbacks for the particles of leaf nd inside the query's reach, in tree order.
  template <bool kPeriodic, bool kSymmetric, class F>
  void scan_leaf(const SearchNode& nd, const Vec3& x, double H2, F& f) const;

  void compute_boxes();
  void check_wrapped(const Point& lo, const Point& hi) const;
  void sync_search_nodes();

  Box box_{};
  PeriodicWrap wrap_{};
  bool any_periodic_ = false;  // some axis < Dim is periodic
  Point image_lo_{};           // per axis: highest coordinate of the left periodic image
  Point image_hi_{};           // per axis: lowest coordinate of the right periodic image
  double max_radius_ = HUGE_VAL;
  int leaf_size_ = kDefaultLeafSize;
  std::vector<std::size_t> order_;              // tree order -> caller index
  std::array<std::vector<double>, Dim> coord_;  // positions in tree order, one array per axis
  std::vector<double> h_;                       // H in tree order (after update_hmax)
  std::vector<Node> nodes_;
  std::vector<SearchNode> snodes_;
};

template <int Dim>
template <class F>
void Octree<Dim>::for_each_gather(const Vec3& x, double H, F&& f) const {
  assert(H <= max_radius_ && "search radius exceeds half a periodic box side");
  if (needs_wrap(x, H))
    walk<true, false>(x, H, f);
  else
    walk<false, false>(x, H, f);
}

template <int Dim>
template <class F>
void Octree<Dim>::for_each_symmetric(const Vec3& x, double H, F&& f) const {
  assert(H <= max_radius_ && "search radius exceeds half a periodic box side");
  assert(has_hmax() && "for_each_symmetric needs update_hmax()");
  const double reach = snodes_.empty() ? H : std::max(H, snodes_[0].hmax);
  if (needs_wrap(x, reach))
    walk<true, true>(x, H, f);
  else
    walk<false, true>(x, H, f);
}

// Pre-order walk with skip pointers (kPeriodic false: the query does not reach any periodic
// image, needs_wrap(), so separations need no wrap): a node out of reach (nearest image of its box
// at distance
// >= H, and >= its hmax for the symmetric search) is skipped with `next`; an internal node in
// reach descends to its first child (the next index); a leaf tests each particle. The boxes'
// rounding margin keeps the pruning conservative, so the sets match brute force exactly.
template <int Dim>
template <bool kPeriodic, bool kSymmetric, class F>
void Octree<Dim>::walk(const Vec3& x, double H, F& f) const {
  const double H2 = H * H;
  const std::int32_t n_nodes = std::int32_t(snodes_.size());
  for (std::int32_t i = 0; i < n_nodes;) {
    const SearchNode& nd = snodes_[i];
    if (out_of_reach<kPeriodic, kSymmetric>(nd, x, H2)) {
      i = nd.next;
      continue;
    }
    if (!nd.leaf) {
      ++i;
      continue;
    }
    scan_leaf<kPeriodic, kSymmetric>(nd, x, H2, f);
    i = nd.next;
  }
}

// A leaf in three passes: the squared distances of a chunk of its particles in a branch-free
// loop over the coordinate arrays (vectorised), a bit mask of those inside (without branches: a
// branch per particle, taken at random, costs about what the distances cost; a list written at
// a running count costs a dependent store per candidate), then the callback for the set bits,
// in tree order; dx is recomputed for those only, with the same operations, so r2 and dx are
// bitwise those of a one-pass loop.
template <int Dim>
template <bool kPeriodic, bool kSymmetric, class F>
void Octree<Dim>::scan_leaf(const SearchNode& nd, const Vec3& x, double H2, F& f) const {
  Vec3 dx{0.0, 0.0, 0.0};
  const Vec3& cdx = dx;
  for (std::uint32_t k0 = nd.begin; k0 < nd.end; k0 += kLeafChunk) {
    const std::uint32_t m = std::min<std::uint32_t>(kLeafChunk, nd.end - k0);
    double r2v[kLeafChunk];
    for (std::uint32_t t = 0; t < m; ++t) {
      double r2 = 0.0;
      for (int a = 0; a < Dim; ++a) {
        const double d = wrap<kPeriodic>(x[a] - coord_[a][k0 + t], a);
        r2 += d * d;
      }
      r2v[t] = r2;
    }
    std::uint32_t inside = 0;  // bit t: particle k0 + t is inside
    for (std::uint32_t t = 0; t < m; ++t) {
      const double r2 = r2v[t];
      std::uint32_t in;
      if constexpr (kSymmetric) {
        const double hk = h_[k0 + t];
        in = (r2 < H2) | (r2 < hk * hk);
      } else {
        in = r2 < H2;
      }
      inside |= in << t;
    }
    for (; inside != 0; inside &= inside - 1) {
      const std::uint32_t t = static_cast<std::uint32_t>(__builtin_ctz(inside));
      const std::uint32_t k = k0 + t;
      for (int a = 0; a < Dim; ++a) dx[a] = wrap<kPeriodic>(x[a] - coord_[a][k], a);
      f(order_[k], cdx, r2v[t]);
    }
  }
}

template <int Dim>
template <class F>
void Octree<Dim>::for_each_gather(Group& g, const Vec3& x, double H, F&& f) const {
  assert(H <= max_radius_ && "search radius exceeds half a periodic box side");
  if (g.periodic && needs_wrap(x, H))
    walk_leaves<true, false>(g, x, H, f);
  else
    walk_leaves<false, false>(g, x, H, f);
}

template <int Dim>
template <class F>
void Octree<Dim>::for_each_symmetric(Group& g, const Vec3& x, double H, F&& f) const {
  assert(H <= max_radius_ && "search radius exceeds half a periodic box side");
  assert(has_hmax() && "for_each_symmetric needs update_hmax()");
  // Every candidate lies in a leaf of the group, so max(H, the leaves' hmax) bounds its reach.
  if (g.periodic && needs_wrap(x, std::max(H, g.hmax)))
    walk_leaves<true, true>(g, x, H, f);
  else
    walk_leaves<false, true>(g, x, H, f);
}

// The group's leaves hold every leaf that walk() would scan for this query, in pre-order, and
// the test (out_of_reach()'s, on the leaves' boxes copied into the group, one vectorised loop
// over all of them) and the scan are walk()'s: the callbacks are walk()'s. A query that reaches
// no periodic image (needs_wrap false) takes direct separations, which are then the nearest
// images of every particle within its reach, as for walk<false>.
template <int Dim>
template <bool kPeriodic, bool kSymmetric, class F>
void Octree<Dim>::walk_leaves(Group& g, const Vec3& x, double H, F& f) const {
  const double H2 = H * H;
  const std::size_t n = g.leaves.size();
  g.out_of_reach.resize(n);
  // Local copies, so that the flags' stores cannot alias what the loop reads (it vectorises).
  std::uint32_t* out = g.out_of_reach.data();
  const double* c[Dim];
  const double* h[Dim];
  double xq[Dim];
  for (int a = 0; a < Dim; ++a) {
    c[a] = g.box_c[a].data();
    h[a] = g.box_h[a].data();
    xq[a] = x[a];
  }
  const double* hmax = g.box_hmax.data();
  for (std::size_t k = 0; k < n; ++k) {
    double d2 = 0.0;
    for (int a = 0; a < Dim; ++a) d2 += gap2<kPeriodic>(xq[a], c[a][k], h[a][k], a);
    out[k] = beyond<kSymmetric>(d2, H2, hmax[k]);
  }
  for (std::size_t k = 0; k < n; ++k)
    if (!out[k]) scan_leaf<kPeriodic, kSymmetric>(snodes_[g.leaves[k]], x, H2, f);
}

extern template class Octree<1>;
extern template class Octree<2>;
extern template class Octree<3>;

}  // namespace gadfly::tree
