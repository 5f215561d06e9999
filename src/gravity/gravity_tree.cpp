// Tree gravity: the rank-independent tree (collective top, local subtrees, shared leaves), its
// moments, and the walk with import/export (see gravity_tree.hpp; numerics.md 6.1-6.2).
#include "gadfly/gravity/gravity_tree.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "gadfly/gravity/adaptive_softening.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gadfly/mpi/import_export.hpp"
#include "gadfly/tree/morton.hpp"
#include "interactions.hpp"

namespace gadfly::gravity {
namespace {

constexpr int kBits = 21;  // Morton key bits per axis (63-bit keys)

using tree::compact3;
using tree::spread3;

/// Mass moments of a node: mass, centre of mass, traceless quadrupole about it
/// (Q_ab = sum m (3 y_a y_b - y^2 delta_ab), y = x - com; xx, yy, zz, xy, xz, yz), largest h.
struct Moments {
  double mass = 0;
  Vec3 com{0, 0, 0};
  Sym3 quad{0, 0, 0, 0, 0, 0};
  double hmax = 0;
};

/// Combine the moments of parts (children in Morton order, or particles with zero
/// quadrupole): the parallel-axis theorem for the quadrupole.
Moments combine(const std::vector<Moments>& parts, const Vec3& fallback_com) {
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
  }
  return out;
}

/// Geometry of a node: the smallest cell holding its particles.
struct Cell {
  Vec3 center{0, 0, 0};
  double side = 0;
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
std::pair<std::uint32_t, std::uint32_t> key_range(const std::vector<Source>& v, int level,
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
Moments leaf_moments(const std::vector<Source>& v, std::uint32_t begin, std::uint32_t end,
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
  Tree(const mpi::Communicator& comm, const particles::ParticleStore& p,
       const std::vector<double>& h_soft, const std::vector<double>* xi, const TreeSettings& s)
      : comm_(comm), s_(s) {
    build_cube(p);
    sort_local(p, h_soft, xi);
    refine_top();
    build_local_roots();
    share_leaves_and_roots();
  }

  /// Walk for the group of query q into list L: home (the query's own rank) or remote; with
  /// ranks: only collect the ranks of the local roots to open.
  void walk(const Query& q, detail::InteractionList* L, std::vector<int>* ranks) const;

  /// The group of every target (its key and geometry; collective: the geometry of groups in the
  /// top of the tree, whose members may live on several ranks, is reduced over the ranks).
  void make_groups(const std::vector<std::size_t>& targets, const std::vector<double>& a_old,
                   std::vector<std::int64_t>& key, std::vector<Group>& geometry) const;
  /// Evaluate target q against the list of its group.
  void evaluate(const Query& q, const detail::InteractionList& L, Result& res) const;

 private:
  void build_cube(const particles::ParticleStore& p);
  void sort_local(const particles::ParticleStore& p, const std::vector<double>& h_soft,
                  const std::vector<double>* xi);
  std::pair<std::uint32_t, std::uint32_t> local_range(int level, std::uint64_t prefix) const {
    return key_range(local_, level, prefix);
  }
  void refine_top();
  void build_local_roots();
  void share_leaves_and_roots();
  std::int32_t build_subtree(std::uint32_t begin, std::uint32_t end);

  /// Whether the group must open a node: the criteria of numerics.md 6.2 for the member
  /// nearest to the node (for a group of one, the particle's own criteria).
  bool must_open(const Group& g, const Moments& m, const Cell& c) const {
    // Some member inside the node's cube enlarged by 10 % per side (GADGET's 0.6 l rule).
    const double reach = 0.6 * c.side;
    bool inside = true;
    double r2 = 0;  // from the centre of mass to the group's box
    for (int a = 0; a < 3; ++a) {
      inside = inside && g.lo[a] < c.center[a] + reach && g.hi[a] > c.center[a] - reach;
      const double d = std::max({0.0, g.lo[a] - m.com[a], m.com[a] - g.hi[a]});
      r2 += d * d;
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

  static void add_source(const Source& src, detail::InteractionList& L) {
    L.add_particle(src.pos, src.mass, src.h, src.xi, src.id);
  }

  void walk_local(const Group& g, std::int32_t root, detail::InteractionList& L) const;

  const mpi::Communicator& comm_;
  TreeSettings s_;
  Cube cube_;
  std::vector<Source> local_;         // local particles in key order
  std::vector<std::uint32_t> order_;  // local_[k] is particle order_[k] of the store
  std::vector<Source> shared_;  // particles of shared leaves, all ranks, in key order per leaf
  std::vector<TopNode> top_;
  std::vector<LocalNode> nodes_;
  mutable std::vector<int> stack_;  // the top walk's stack, reused by every query
};

void Tree::build_cube(const particles::ParticleStore& p) {
  double ext[6] = {HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL, HUGE_VAL};  // -hi, lo
  for (std::size_t i = 0; i < p.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      ext[a] = std::min(ext[a], p.pos[i][a]);
      ext[3 + a] = std::min(ext[3 + a], -p.pos[i][a]);
    }
  comm_.allreduce(ext, 6, mpi::Op::Min);
  double extent = 0;
  for (int a = 0; a < 3; ++a) extent = std::max(extent, -ext[3 + a] - ext[a]);
  cube_.side = extent > 0 ? extent * (1.0 + 1e-9) : 1.0;
  for (int a = 0; a < 3; ++a) cube_.lo[a] = ext[a] == HUGE_VAL ? 0.0 : ext[a];
}

void Tree::sort_local(const particles::ParticleStore& p, const std::vector<double>& h_soft,
                      const std::vector<double>* xi) {
  std::vector<Source> unsorted(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    unsorted[i] = {
        p.pos[i], p.mass[i], h_soft[i], xi ? (*xi)[i] : -1.0, p.id[i], cube_.key_of(p.pos[i])};
  // (key, ID): the same order on any number of ranks.
  order_.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) order_[i] = std::uint32_t(i);
  std::sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) {
    const Source &x = unsorted[a], &y = unsorted[b];
    return x.key < y.key || (x.key == y.key && x.id < y.id);
  });
  local_.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) local_[k] = unsorted[order_[k]];
}

void Tree::refine_top() {
  // Root: its global count and on how many ranks it has particles.
  long long root[2] = {static_cast<long long>(local_.size()), local_.empty() ? 0 : 1};
  comm_.allreduce(root, 2, mpi::Op::Sum);
  if (root[0] == 0) return;
  const int me = comm_.rank();
  // Classify a cell by its global count and number of ranks; returns true if it needs refining.
  auto classify = [&](TopNode& nd, long long ranks, bool mine) {
    if (ranks == 1) {
      nd.kind = TopKind::LocalRoot;
      nd.owner = mine ? me : -1;  // the others learn the owner with its moments
      return false;
    }
    if (nd.count <= s_.leaf_size || nd.level == kBits) {
      nd.kind = TopKind::SharedLeaf;
      return false;
    }
    nd.kind = TopKind::Internal;
    return true;
  };
  top_.push_back({});
  top_[0].count = root[0];
  std::vector<int> pending;
  if (classify(top_[0], root[1], !local_.empty())) pending.push_back(0);
  while (!pending.empty()) {
    // Children counts of every pending cell (8 each) and how many ranks hold each child.
    std::vector<long long> stats(16 * pending.size(), 0);
    for (std::size_t k = 0; k < pending.size(); ++k) {
      const TopNode& nd = top_[pending[k]];
      for (int c = 0; c < 8; ++c) {
        const auto r = local_range(nd.level + 1, nd.prefix * 8 + c);
        stats[16 * k + c] = r.second - r.first;
        stats[16 * k + 8 + c] = r.second > r.first ? 1 : 0;
      }
    }
    std::vector<long long> local_stats = stats;
    comm_.allreduce(stats.data(), int(stats.size()), mpi::Op::Sum);
    std::vector<int> next;
    for (std::size_t k = 0; k < pending.size(); ++k) {
      const int idx = pending[k];
      int nonempty = 0, only = -1;
      for (int c = 0; c < 8; ++c)
        if (stats[16 * k + c] > 0) ++nonempty, only = c;
      if (nonempty == 1) {  // no single-child chains: the cell shrinks to its child
        TopNode& nd = top_[idx];
        nd.level += 1;
        nd.prefix = nd.prefix * 8 + only;
        if (classify(nd, stats[16 * k + 8 + only], local_stats[16 * k + only] > 0))
          next.push_back(idx);
        continue;
      }
      top_[idx].first_child = int(top_.size());
      top_[idx].num_children = nonempty;
      for (int c = 0; c < 8; ++c) {
        if (stats[16 * k + c] == 0) continue;
        TopNode child;
        child.level = top_[idx].level + 1;
        child.prefix = top_[idx].prefix * 8 + c;
        child.count = stats[16 * k + c];
        const bool refine = classify(child, stats[16 * k + 8 + c], local_stats[16 * k + c] > 0);
        top_.push_back(child);
        if (refine) next.push_back(int(top_.size()) - 1);
      }
    }
    pending.swap(next);
  }
}

std::int32_t Tree::build_subtree(std::uint32_t begin, std::uint32_t end) {
  // Pre-order splitting of the key range [begin, end) as a single rank would (no chains).
  const std::int32_t root = std::int32_t(nodes_.size());
  struct Pending {
    std::uint32_t begin, end;
  };
  std::vector<Pending> stack{{begin, end}};
  std::vector<std::int32_t> built;
  while (!stack.empty()) {
    const Pending pd = stack.back();
    stack.pop_back();
    LocalNode nd;
    nd.begin = pd.begin;
    nd.end = pd.end;
    int level = 0;
    nd.cell = cube_.cell_of(local_[pd.begin].key, local_[pd.end - 1].key, &level);
    nd.leaf = level == kBits || pd.end - pd.begin <= std::uint32_t(s_.leaf_size);
    built.push_back(std::int32_t(nodes_.size()));
    nodes_.push_back(nd);
    if (nd.leaf) continue;
    const int shift = 3 * (kBits - 1 - level);
    std::array<std::uint32_t, 9> bound;
    bound[0] = pd.begin;
    bound[8] = pd.end;
    for (int c = 1; c < 8; ++c)
      bound[c] = std::uint32_t(
          std::partition_point(local_.begin() + bound[c - 1], local_.begin() + pd.end,
                               [&](const Source& s) { return int(s.key >> shift & 7) < c; }) -
          local_.begin());
    for (int c = 7; c >= 0; --c)
      if (bound[c + 1] > bound[c]) stack.push_back({bound[c], bound[c + 1]});
  }
  // Skip pointers and moments, children before parents (reverse pre-order).
  const std::int32_t n_end = std::int32_t(nodes_.size());
  std::vector<Moments> parts;
  for (std::int32_t i = n_end - 1; i >= root; --i) {
    LocalNode& nd = nodes_[i];
    if (nd.leaf) {
      nd.next = i + 1;
      nd.m = leaf_moments(local_, nd.begin, nd.end, nd.cell.center);
    } else {
      parts.clear();
      // The subtree ends where the range of the last particle's leaf ends: the first node after
      // i whose range starts at nd.end (or the end of this build).
      std::int32_t c = i + 1;
      while (c < n_end && nodes_[c].begin < nd.end) {
        parts.push_back(nodes_[c].m);
        c = nodes_[c].next;
      }
      nd.next = c;
      nd.m = combine(parts, nd.cell.center);
    }
  }
  return root;
}

void Tree::build_local_roots() {
  const int me = comm_.rank();
  for (TopNode& nd : top_) {
    if (nd.kind != TopKind::LocalRoot || nd.owner != me) continue;
    const auto r = local_range(nd.level, nd.prefix);
    nd.local = build_subtree(r.first, r.second);
    nd.m = nodes_[nd.local].m;
    nd.cell = nodes_[nd.local].cell;
  }
}

void Tree::share_leaves_and_roots() {
  const int me = comm_.rank();
  // Particles of shared leaves: every rank gathers them, then sorts each leaf by (key, ID).
  std::vector<Source> mine;
  std::vector<RootRecord> roots;
  for (std::size_t t = 0; t < top_.size(); ++t) {
    const TopNode& nd = top_[t];
    if (nd.kind == TopKind::SharedLeaf) {
      const auto r = local_range(nd.level, nd.prefix);
      mine.insert(mine.end(), local_.begin() + r.first, local_.begin() + r.second);
    } else if (nd.kind == TopKind::LocalRoot && nd.owner == me) {
      roots.push_back({int(t), nd.m, nd.cell});
    }
  }
  shared_ = comm_.allgatherv(mine);
  std::sort(shared_.begin(), shared_.end(), [](const Source& a, const Source& b) {
    return a.key < b.key || (a.key == b.key && a.id < b.id);
  });
  const std::vector<int> owners = comm_.allgatherv(std::vector<int>(roots.size(), me));
  const std::vector<RootRecord> all = comm_.allgatherv(roots);
  for (std::size_t k = 0; k < all.size(); ++k) {
    TopNode& nd = top_[all[k].top];
    nd.owner = owners[k];
    nd.m = all[k].m;
    nd.cell = all[k].cell;
  }
  // Shared leaves: their particle ranges and moments; internal nodes from their children,
  // children before parents (they are appended after their parent).
  std::vector<Moments> parts;
  for (std::size_t t = top_.size(); t-- > 0;) {
    TopNode& nd = top_[t];
    if (nd.kind == TopKind::SharedLeaf) {
      std::tie(nd.shared_begin, nd.shared_end) = key_range(shared_, nd.level, nd.prefix);
      nd.cell = cube_.cell_of(shared_[nd.shared_begin].key, shared_[nd.shared_end - 1].key);
      nd.m = leaf_moments(shared_, nd.shared_begin, nd.shared_end, nd.cell.center);
    } else if (nd.kind == TopKind::Internal) {
      parts.clear();
      nd.cell = cube_.cell_of(nd.prefix << 3 * (kBits - nd.level),
                              ((nd.prefix + 1) << 3 * (kBits - nd.level)) - 1);
      for (int c = 0; c < nd.num_children; ++c) parts.push_back(top_[nd.first_child + c].m);
      nd.m = combine(parts, nd.cell.center);
    }
  }
}

void Tree::walk_local(const Group& g, std::int32_t root, detail::InteractionList& L) const {
  const std::int32_t end = nodes_[root].next;
  for (std::int32_t i = root; i < end;) {
    const LocalNode& nd = nodes_[i];
    if (!must_open(g, nd.m, nd.cell)) {
      L.add_node(nd.m.mass, nd.m.com, nd.m.quad);
      i = nd.next;
    } else if (nd.leaf) {
      for (std::uint32_t k = nd.begin; k < nd.end; ++k) add_source(local_[k], L);
      i = nd.next;
    } else {
      ++i;
    }
  }
}

void Tree::walk(const Query& q, detail::InteractionList* L, std::vector<int>* ranks) const {
  if (top_.empty()) return;
  const int me = comm_.rank();
  const bool home = q.home == me;
  std::vector<int>& stack = stack_;
  stack.assign(1, 0);
  while (!stack.empty()) {
    const TopNode& nd = top_[stack.back()];
    stack.pop_back();
    if (!must_open(q.g, nd.m, nd.cell)) {
      if (home && !ranks) L->add_node(nd.m.mass, nd.m.com, nd.m.quad);
      continue;
    }
    switch (nd.kind) {
      case TopKind::Internal:
        for (int c = nd.num_children - 1; c >= 0; --c) stack.push_back(nd.first_child + c);
        break;
      case TopKind::SharedLeaf:
        if (home && !ranks)
          for (std::uint32_t k = nd.shared_begin; k < nd.shared_end; ++k)
            add_source(shared_[k], *L);
        break;
      case TopKind::LocalRoot:
        if (ranks) {
          if (nd.owner != me) ranks->push_back(nd.owner);
        } else if (nd.owner == me) {
          walk_local(q.g, nd.local, *L);
        }
        break;
    }
  }
  if (ranks) {
    std::sort(ranks->begin(), ranks->end());
    ranks->erase(std::unique(ranks->begin(), ranks->end()), ranks->end());
  }
}

void Tree::make_groups(const std::vector<std::size_t>& targets, const std::vector<double>& a_old,
                       std::vector<std::int64_t>& key, std::vector<Group>& geometry) const {
  // The group of every local particle: the largest node of the global tree with at most
  // group_size particles (or a leaf), a node of the local subtrees (key >= 0) or of the top
  // (key -1 - its top index; its members may live on several ranks).
  const long long group_size = std::max(s_.group_size, 1);
  std::vector<std::int64_t> group_of(local_.size(), 0);  // by position in local_
  auto mark_subtree = [&](std::int32_t root) {
    const std::int32_t end = nodes_[root].next;
    for (std::int32_t i = root; i < end;) {
      const LocalNode& nd = nodes_[i];
      if (nd.leaf || nd.end - nd.begin <= group_size) {
        for (std::uint32_t k = nd.begin; k < nd.end; ++k) group_of[k] = i;
        i = nd.next;
      } else {
        ++i;
      }
    }
  };
  std::vector<int> shared_slot(top_.size(), -1);
  int n_shared = 0;
  std::vector<int> stack;
  if (!top_.empty()) stack.push_back(0);
  while (!stack.empty()) {
    const int t = stack.back();
    stack.pop_back();
    const TopNode& nd = top_[t];
    if (nd.count <= group_size || nd.kind == TopKind::SharedLeaf) {
      shared_slot[t] = n_shared++;
      const auto r = local_range(nd.level, nd.prefix);
      for (std::uint32_t k = r.first; k < r.second; ++k) group_of[k] = -1 - std::int64_t(t);
    } else if (nd.kind == TopKind::Internal) {
      for (int c = nd.num_children - 1; c >= 0; --c) stack.push_back(nd.first_child + c);
    } else if (nd.owner == comm_.rank()) {
      mark_subtree(nd.local);
    }
  }
  std::vector<std::uint32_t> position(local_.size());
  for (std::size_t k = 0; k < order_.size(); ++k) position[order_[k]] = std::uint32_t(k);
  std::vector<Group> local_groups(nodes_.size());
  // Top groups: lo, -hi, a_min, -h_max of the members on this rank, then minimised over all.
  std::vector<double> shared(8 * std::size_t(n_shared), HUGE_VAL);
  key.resize(targets.size());
  for (std::size_t t = 0; t < targets.size(); ++t) {
    const std::uint32_t k = position[targets[t]];
    const Source& src = local_[k];
    key[t] = group_of[k];
    if (key[t] >= 0) {
      local_groups[std::size_t(key[t])].add(src.pos, a_old[targets[t]], src.h);
      continue;
    }
    double* g = &shared[8 * std::size_t(shared_slot[std::size_t(-1 - key[t])])];
    for (int a = 0; a < 3; ++a) {
      g[a] = std::min(g[a], src.pos[a]);
      g[3 + a] = std::min(g[3 + a], -src.pos[a]);
    }
    g[6] = std::min(g[6], a_old[targets[t]]);
    g[7] = std::min(g[7], -src.h);
  }
  if (n_shared > 0) comm_.allreduce(shared.data(), int(shared.size()), mpi::Op::Min);
  geometry.resize(targets.size());
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (key[t] >= 0) {
      geometry[t] = local_groups[std::size_t(key[t])];
      continue;
    }
    const double* g = &shared[8 * std::size_t(shared_slot[std::size_t(-1 - key[t])])];
    Group& out = geometry[t];
    for (int a = 0; a < 3; ++a) {
      out.lo[a] = g[a];
      out.hi[a] = -g[3 + a];
    }
    out.a_min = g[6];
    out.h_max = -g[7];
  }
}

void Tree::evaluate(const Query& q, const detail::InteractionList& L, Result& res) const {
  const detail::Sums n =
      s_.quadrupole ? detail::node_terms<true>(L, q.pos) : detail::node_terms<false>(L, q.pos);
  const detail::Sums p = q.xi >= 0
                             ? detail::adaptive_particle_terms(L, q.pos, q.h, q.xi, q.mass, q.id)
                             : detail::particle_terms(L, q.pos, q.h, q.id);
  res.acc = {s_.G * (n.ax + p.ax), s_.G * (n.ay + p.ay), s_.G * (n.az + p.az)};
  res.pot = s_.G * (n.pot + p.pot);
  res.nodes = static_cast<long long>(L.nm.size());
  res.particles = static_cast<long long>(L.pid.size()) -
                  static_cast<long long>(std::count(L.pid.begin(), L.pid.end(), q.id));
}

}  // namespace

GravityStats compute_tree_gravity(const mpi::Communicator& comm, particles::ParticleStore& p,
                                  const std::vector<double>& h_soft,
                                  const std::vector<double>& a_old,
                                  const std::vector<std::size_t>& targets, const TreeSettings& s,
                                  const std::vector<double>* xi) {
  GravityStats st;
  const auto t0 = std::chrono::steady_clock::now();
  const Tree tree(comm, p, h_soft, xi, s);
  const auto t1 = std::chrono::steady_clock::now();
  st.build_seconds = std::chrono::duration<double>(t1 - t0).count();
  const int me = comm.rank();
  // Groups: the targets of one leaf share one walk and one interaction list; they are visited
  // together (sorted by group), and each list is built once per rank that evaluates it.
  std::vector<std::int64_t> key;
  std::vector<Group> geometry;
  tree.make_groups(targets, a_old, key, geometry);
  std::vector<std::size_t> order(targets.size());
  for (std::size_t t = 0; t < order.size(); ++t) order[t] = t;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key[a] < key[b]; });
  std::vector<std::size_t> sorted(targets.size());
  std::vector<std::size_t> slot(p.size());
  for (std::size_t t = 0; t < order.size(); ++t) {
    sorted[t] = targets[order[t]];
    slot[sorted[t]] = order[t];
  }
  for (std::size_t i : targets) {
    p.acc_grav[i] = {0, 0, 0};
    p.potential[i] = 0;
  }
  long long counts[4] = {static_cast<long long>(targets.size()), 0, 0, 0};
  detail::InteractionList list;
  int list_home = -1;
  std::int64_t list_group = 0, route_group = 0;
  bool route_cached = false;
  std::vector<int> route_ranks;
  mpi::import_export_routed<Query, Result>(
      comm, sorted,
      [&](std::size_t i) {
        const std::size_t t = slot[i];
        return Query{p.pos[i], h_soft[i], xi ? (*xi)[i] : -1.0, p.mass[i], p.id[i], geometry[t],
                     key[t],   me};
      },
      [&](const Query& q, std::vector<int>& ranks) {
        if (!route_cached || q.group != route_group) {
          route_ranks.clear();
          tree.walk(q, nullptr, &route_ranks);
          route_group = q.group;
          route_cached = true;
        }
        ranks = route_ranks;
        counts[3] += static_cast<long long>(ranks.size());
      },
      [&](const Query& q) {
        if (q.home != list_home || q.group != list_group) {
          list.clear();
          tree.walk(q, &list, nullptr);
          list_home = q.home;
          list_group = q.group;
        }
        Result r;
        tree.evaluate(q, list, r);
        return r;
      },
      [&](std::size_t i, const Result& r) {
        for (int a = 0; a < 3; ++a) p.acc_grav[i][a] += r.acc[a];
        p.potential[i] += r.pot;
        counts[1] += r.nodes;
        counts[2] += r.particles;
      });
  comm.allreduce(counts, 4, mpi::Op::Sum);
  st.targets = counts[0];
  st.node_terms = counts[1];
  st.particle_terms = counts[2];
  st.exported = counts[3];
  st.walk_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  return st;
}

void direct_gravity(const mpi::Communicator& comm, const particles::ParticleStore& p,
                    const std::vector<double>& h_soft, const std::vector<std::size_t>& targets,
                    double G, std::vector<Vec3>& acc, std::vector<double>& pot,
                    const std::vector<double>* xi) {
  std::vector<Source> mine(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    mine[i] = {p.pos[i], p.mass[i], h_soft[i], xi ? (*xi)[i] : -1.0, p.id[i], 0};
  const std::vector<Source> all = comm.allgatherv(mine);
  acc.assign(targets.size(), {0, 0, 0});
  pot.assign(targets.size(), 0);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const std::size_t i = targets[k];
    const double xi_i = xi ? (*xi)[i] : -1.0;
    for (const Source& s : all) {
      if (s.id == p.id[i]) continue;
      const Vec3 x{p.pos[i][0] - s.pos[0], p.pos[i][1] - s.pos[1], p.pos[i][2] - s.pos[2]};
      const double r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
      double f, ph, c;
      detail::pair_terms(h_soft[i], xi_i, p.mass[i], s.h, s.xi, r2, f, ph, c);
      for (int a = 0; a < 3; ++a) acc[k][a] += G * (c - s.mass * f) * x[a];
      pot[k] += G * s.mass * ph;
    }
  }
}

}  // namespace gadfly::gravity
