// The gravity tree's nodes and the Tree class, private to src/gravity/ (gravity_tree.hpp has the
// interface and the design): tree_build.cpp builds and refreshes it, gravity_tree.cpp walks it.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/gravity/gravity_tree.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/particles/particle_store.hpp"
#include "gadfly/tree/morton.hpp"
#include "interactions.hpp"

namespace gadfly::gravity::detail {

constexpr int kBits = 21;  // Morton key bits per axis (63-bit keys)

using tree::compact3;
using tree::spread3;

/// Mass moments of a node: mass, centre of mass, traceless quadrupole about it
/// (Q_ab = sum m (3 y_a y_b - y^2 delta_ab), y = x - com; xx, yy, zz, xy, xz, yz), its trace
/// part sum m y^2 (for the Ewald correction's potential), largest h.
struct Moments {
  double mass = 0;
  Vec3 com{0, 0, 0};
  Sym3 quad{0, 0, 0, 0, 0, 0};
  double second = 0;  // sum m |y|^2
  double hmax = 0;
};

/// Combine the moments of parts (children in Morton order, or particles with zero
/// quadrupole): the parallel-axis theorem for the quadrupole.
inline Moments combine(const std::vector<Moments>& parts, const Vec3& fallback_com) {
  Moments out;
  Vec3 mx{0, 0, 0};
  for (const Moments& c : parts) {
    out.mass += c.mass;
    for (int a = 0; a < 3; ++a) mx[a] += c.mass * c.com[a];
    out.hmax = std::max(out.hmax, c.hmax);
  }
  for (int a = 0; a < 3; ++a) out.com[a] = out.mass > 0 ? mx[a] / out.mass : fallback_com[a];
  for (const Moments& c : parts) {
    const Vec3 d{c.com[0] - out.com[0], c.com[1] - out.com[1], c.com[2] - out.com[2]};
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    out.quad[0] += c.quad[0] + c.mass * (3 * d[0] * d[0] - d2);
    out.quad[1] += c.quad[1] + c.mass * (3 * d[1] * d[1] - d2);
    out.quad[2] += c.quad[2] + c.mass * (3 * d[2] * d[2] - d2);
    out.quad[3] += c.quad[3] + c.mass * 3 * d[0] * d[1];
    out.quad[4] += c.quad[4] + c.mass * 3 * d[0] * d[2];
    out.quad[5] += c.quad[5] + c.mass * 3 * d[1] * d[2];
    out.second += c.second + c.mass * d2;
  }
  return out;
}

/// Geometry of a node: the smallest cell holding its particles (at the build; a refresh grows
/// it about the same centre so that it still holds them after they drifted).
struct Cell {
  Vec3 center{0, 0, 0};
  double side = 0;
  /// Grow about the centre to hold point x.
  void hold(const Vec3& x) {
    for (int a = 0; a < 3; ++a) side = std::max(side, 2 * std::abs(x[a] - center[a]));
  }
  /// Grow about the centre to hold cell c.
  void hold(const Cell& c) {
    for (int a = 0; a < 3; ++a)
      side = std::max(side, 2 * std::abs(c.center[a] - center[a]) + c.side);
  }
};

/// The global bounding cube and the cell of a key range.
struct Cube {
  Vec3 lo{0, 0, 0};
  double side = 1;
  std::uint64_t key_of(const Vec3& x) const {
    const double scale = std::ldexp(1.0, kBits) / side;
    const std::uint64_t max_coord = (std::uint64_t(1) << kBits) - 1;
    std::uint64_t u[3];
    for (int a = 0; a < 3; ++a) {
      const double c = (x[a] - lo[a]) * scale;
      u[a] = c <= 0.0 ? 0 : std::min(max_coord, std::uint64_t(c));
    }
    return spread3(u[0]) | spread3(u[1]) << 1 | spread3(u[2]) << 2;
  }
  /// Level of the smallest cell holding keys first..last (sorted), and that cell.
  Cell cell_of(std::uint64_t first, std::uint64_t last, int* level_out = nullptr) const {
    const std::uint64_t diff = first ^ last;
    const int level = diff ? kBits - 1 - (63 - __builtin_clzll(diff)) / 3 : kBits;
    Cell c;
    c.side = side / std::ldexp(1.0, level);
    for (int a = 0; a < 3; ++a) {
      const std::uint64_t ix = level == 0 ? 0 : compact3(first >> a) >> (kBits - level);
      c.center[a] = lo[a] + (double(ix) + 0.5) * c.side;
    }
    if (level_out) *level_out = level;
    return c;
  }
};

enum class TopKind : int { Internal, SharedLeaf, LocalRoot };

struct TopNode {
  int level = 0;
  std::uint64_t prefix = 0;  // key >> 3 (kBits - level)
  long long count = 0;
  TopKind kind = TopKind::Internal;
  int owner = -1;        // LocalRoot: the rank holding its particles
  int first_child = -1;  // Internal: children are first_child .. first_child + n - 1
  int num_children = 0;
  std::uint32_t shared_begin = 0, shared_end = 0;  // SharedLeaf: range in shared particles
  std::int32_t local = -1;  // LocalRoot owned here: its node in the local subtree arrays
  Moments m;
  Cell cell;
};

struct LocalNode {
  Moments m;
  Cell cell;
  std::uint32_t begin = 0, end = 0;  // particles in tree order
  std::int32_t next = 0;             // pre-order skip pointer
  bool leaf = true;
};

/// A particle as the walk reads it (64 bytes).
struct Source {
  Vec3 pos;
  double mass, h;
  double xi;  // adaptive gas softening: PM07's xi (>= 0); -1: fixed softening
  ParticleId id;
  std::uint64_t key;
};

/// The range of the key-sorted particles v that lies in the cell (level, prefix).
inline std::pair<std::uint32_t, std::uint32_t> key_range(const std::vector<Source>& v, int level,
                                                         std::uint64_t prefix) {
  if (level == 0) return {0, std::uint32_t(v.size())};
  const int shift = 3 * (kBits - level);
  const std::uint64_t lo = prefix << shift, hi = (prefix + 1) << shift;
  auto key_less = [](const Source& s, std::uint64_t k) { return s.key < k; };
  const auto b = std::lower_bound(v.begin(), v.end(), lo, key_less) - v.begin();
  const auto e = std::lower_bound(v.begin(), v.end(), hi, key_less) - v.begin();
  return {std::uint32_t(b), std::uint32_t(e)};
}

/// Moments of the particles v[begin, end) (a leaf), combined in their (key, ID) order.
inline Moments leaf_moments(const std::vector<Source>& v, std::uint32_t begin, std::uint32_t end,
                            const Vec3& fallback_com) {
  std::vector<Moments> parts(end - begin);
  for (std::uint32_t k = begin; k < end; ++k) {
    parts[k - begin].mass = v[k].mass;
    parts[k - begin].com = v[k].pos;
    parts[k - begin].hmax = v[k].h;
  }
  return combine(parts, fallback_com);
}

/// Record of a local root, sent by its owner to all ranks.
struct RootRecord {
  int top;
  Moments m;
  Cell cell;
};

/// The targets of one walk: the active particles of one group node, the largest node of the
/// global tree with at most TreeSettings::group_size particles. Opening decisions use the
/// group's bounding box, the smallest |a_old| and the largest support of its members, so they do
/// not depend on the rank count; a group of one particle decides exactly as that particle alone.
struct Group {
  Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  double a_min = HUGE_VAL;  // 0: a member has no |a_old|: geometric criterion
  double h_max = 0;
  void add(const Vec3& x, double a_old, double h) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], x[a]);
      hi[a] = std::max(hi[a], x[a]);
    }
    a_min = std::min(a_min, a_old);
    h_max = std::max(h_max, h);
  }
};

struct Query {
  Vec3 pos;
  double h;   // spline support of the target
  double xi;  // as Source::xi
  double mass;
  ParticleId id;
  Group g;             // the target's group
  std::int64_t group;  // its key, unique on the home rank
  int home;
};
struct Result {
  Vec3 acc{0, 0, 0};
  double pot = 0;
  long long nodes = 0, particles = 0;
};

/// The whole tree as one rank holds it.
class Tree {
 public:
  /// Build over all particles on all ranks (collective).
  /// Build over all particles on all ranks (collective); with a topology, on its cube and keys.
  Tree(const mpi::Communicator& comm, const particles::ParticleStore& p,
       const std::vector<double>& h_soft, const std::vector<double>* xi, const TreeSettings& s,
       const TreeTopology* topology = nullptr)
      : comm_(comm), s_(s) {
    update_short_range();
    if (topology) {
      cube_.lo = topology->lo;
      cube_.side = topology->side;
    } else {
      build_cube(p);
    }
    sort_local(p, h_soft, xi, topology ? &topology->keys : nullptr);
    refine_top();
    build_local_roots();
    share_leaves_and_roots(false);
  }

  /// Moments and cells from the particles' current positions, masses and softenings, on the
  /// topology of the build (collective; see GravityTree::refresh).
  void refresh(const particles::ParticleStore& p, const std::vector<double>& h_soft,
               const std::vector<double>* xi);

  /// The walk's settings (criterion, G, multipole order, group size); the leaf size stays
  /// that of the build.
  void set_walk_settings(const TreeSettings& s) {
    const int leaf_size = s_.leaf_size;
    s_ = s;
    s_.leaf_size = leaf_size;
    update_short_range();
  }

  /// Walk for the group of query q into list L: home (the query's own rank) or remote; with
  /// ranks: only collect the ranks of the local roots to open.
  void walk(const Query& q, InteractionList* L, std::vector<int>* ranks) const;

  /// The group of every target (its key and geometry; collective: the geometry of groups in the
  /// top of the tree, whose members may live on several ranks, is reduced over the ranks).
  void make_groups(const std::vector<std::size_t>& targets, const std::vector<double>& a_old,
                   std::vector<std::int64_t>& key, std::vector<Group>& geometry) const;
  /// Evaluate target q against the list of its group.
  void evaluate(const Query& q, const InteractionList& L, Result& res) const;

 private:
  void build_cube(const particles::ParticleStore& p);
  void sort_local(const particles::ParticleStore& p, const std::vector<double>& h_soft,
                  const std::vector<double>* xi, const std::vector<std::uint64_t>* keys);

 public:
  /// The cube and the local keys in store order.
  TreeTopology topology() const {
    TreeTopology t{cube_.lo, cube_.side, std::vector<std::uint64_t>(local_.size())};
    for (std::size_t k = 0; k < local_.size(); ++k) t.keys[order_[k]] = local_[k].key;
    return t;
  }

 private:
  std::pair<std::uint32_t, std::uint32_t> local_range(int level, std::uint64_t prefix) const {
    return key_range(local_, level, prefix);
  }
  void refine_top();
  void build_local_roots();
  /// Gather the shared leaves' particles and the local roots' records, then the moments and
  /// cells of the top; grow: cells grown to hold their drifted contents (refresh).
  void share_leaves_and_roots(bool grow);
  std::int32_t build_subtree(std::uint32_t begin, std::uint32_t end);

  /// Whether the group must open a node: the criteria of numerics.md 6.2 for the member
  /// nearest to the node (for a group of one, the particle's own criteria).
  bool must_open(const Group& g, const Moments& m, const Cell& c) const {
    // Some member inside the node's cube enlarged by 10 % per side (GADGET's 0.6 l rule).
    const double reach = 0.6 * c.side;
    bool inside = true;
    double r2 = 0;  // from the centre of mass to the group's box
    if (s_.box > 0) {
      // Periodic cube: offsets from the group's centre to the nearest images.
      const double box = s_.box;
      if (c.side > 0.5 * box) return true;
      for (int a = 0; a < 3; ++a) {
        const double mid = 0.5 * (g.lo[a] + g.hi[a]), half = 0.5 * (g.hi[a] - g.lo[a]);
        inside = inside &&
                 std::abs(tree::wrap_component(c.center[a] - mid, box, 0.5 * box)) < reach + half;
        const double d =
            std::max(0.0, std::abs(tree::wrap_component(m.com[a] - mid, box, 0.5 * box)) - half);
        r2 += d * d;
      }
    } else {
      for (int a = 0; a < 3; ++a) {
        inside = inside && g.lo[a] < c.center[a] + reach && g.hi[a] > c.center[a] - reach;
        const double d = std::max({0.0, g.lo[a] - m.com[a], m.com[a] - g.hi[a]});
        r2 += d * d;
      }
    }
    if (inside) return true;
    // A node within the softening of a member or of its own particles is opened.
    const double hs = std::max(g.h_max, m.hmax);
    if (r2 < hs * hs) return true;
    const double l2 = c.side * c.side;
    if (s_.opening == Opening::Relative && g.a_min > 0)
      return s_.G * m.mass * l2 > s_.alpha * g.a_min * r2 * r2;  // G M l^2 / r^4 > alpha |a|
    return l2 > s_.theta * s_.theta * r2;                        // l / r > theta
  }

  /// TreePM: whether every member of the group is farther than the cut from the node's cell.
  bool beyond_cut(const Group& g, const Cell& c) const {
    if (s_.pm_split <= 0) return false;
    const double cut = s_.pm_cut * s_.pm_split;
    double r2 = 0;
    for (int a = 0; a < 3; ++a) {
      const double mid = 0.5 * (g.lo[a] + g.hi[a]), half = 0.5 * (g.hi[a] - g.lo[a]);
      const double d = std::abs(tree::wrap_component(c.center[a] - mid, s_.box, 0.5 * s_.box)) -
                       half - 0.5 * c.side;
      if (d > 0) r2 += d * d;
    }
    return r2 > cut * cut;
  }

  static void add_source(const Source& src, InteractionList& L) {
    L.add_particle(src.pos, src.mass, src.h, src.xi, src.id);
  }

  void walk_local(const Group& g, std::int32_t root, InteractionList& L) const;

  /// TreePM: the short-range table of the current split scale.
  void update_short_range() {
    if (s_.pm_split > 0 && short_range_.r_s() != s_.pm_split)
      short_range_ = ShortRangeTable(s_.pm_split);
  }

  const mpi::Communicator& comm_;
  TreeSettings s_;
  Cube cube_;
  std::vector<Source> local_;         // local particles in key order
  std::vector<std::uint32_t> order_;  // local_[k] is particle order_[k] of the store
  std::vector<Source> shared_;  // particles of shared leaves, all ranks, in key order per leaf
  std::vector<TopNode> top_;
  std::vector<LocalNode> nodes_;
  ShortRangeTable short_range_;  // TreePM's erfc and exp factors (pm_split > 0)
};

}  // namespace gadfly::gravity::detail
