// Building and refreshing the gravity tree (tree_nodes.hpp; design in gravity_tree.hpp): the
// global bounding cube, the local key sort, the collectively refined top, the local subtrees
// and the moments of every node, combined child by child in Morton order.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <tuple>

#include "gadfly/base/error.hpp"
#include "gadfly/base/threads.hpp"
#include "tree_nodes.hpp"

namespace gadfly::gravity::detail {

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
                      const std::vector<double>* xi, const std::vector<std::uint64_t>* keys) {
  if (keys && keys->size() != p.size())
    GADFLY_FATAL("gravity tree rebuild: the saved topology holds another number of particles");
  const std::size_t n = p.size();
  std::vector<Source> unsorted(n);
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < n; ++i)
    unsorted[i] = {p.pos[i],  p.mass[i],
                   h_soft[i], xi ? (*xi)[i] : -1.0,
                   p.id[i],   keys ? (*keys)[i] : cube_.key_of(p.pos[i])};
  // (key, ID): the same order on any number of ranks; the store index last makes the order
  // total, so the threads' sort is std::sort's (IDs are unique, so it never decides).
  order_.resize(n);
  for (std::size_t i = 0; i < n; ++i) order_[i] = std::uint32_t(i);
  threads::sort_total(order_, [&](std::uint32_t a, std::uint32_t b) {
    const Source &x = unsorted[a], &y = unsorted[b];
    return x.key < y.key || (x.key == y.key && (x.id < y.id || (x.id == y.id && a < b)));
  });
  local_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n; ++k) local_[k] = unsorted[order_[k]];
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
  // Skip pointers and moments, children before parents (reverse pre-order); the leaves, which
  // hold the particle work, first and on threads (each on its own).
  const std::int32_t n_end = std::int32_t(nodes_.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (std::int32_t i = root; i < n_end; ++i) {
    LocalNode& nd = nodes_[i];
    if (!nd.leaf) continue;
    nd.next = i + 1;
    nd.m = leaf_moments(local_, nd.begin, nd.end, nd.cell.center);
  }
  std::vector<Moments> parts;
  for (std::int32_t i = n_end - 1; i >= root; --i) {
    LocalNode& nd = nodes_[i];
    if (!nd.leaf) {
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

void Tree::share_leaves_and_roots(bool grow) {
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
      if (grow)
        for (std::uint32_t k = nd.shared_begin; k < nd.shared_end; ++k)
          nd.cell.hold(shared_[k].pos);
    } else if (nd.kind == TopKind::Internal) {
      parts.clear();
      nd.cell = cube_.cell_of(nd.prefix << 3 * (kBits - nd.level),
                              ((nd.prefix + 1) << 3 * (kBits - nd.level)) - 1);
      for (int c = 0; c < nd.num_children; ++c) parts.push_back(top_[nd.first_child + c].m);
      nd.m = combine(parts, nd.cell.center);
      if (grow)
        for (int c = 0; c < nd.num_children; ++c) nd.cell.hold(top_[nd.first_child + c].cell);
    }
  }
}

void Tree::refresh(const particles::ParticleStore& p, const std::vector<double>& h_soft,
                   const std::vector<double>* xi) {
  // The topology (and the keys, hence every key range) stays that of the build; only what
  // drifts or changes is read again. A store that was re-sorted or exchanged since the build
  // would pair nodes with the wrong particles, so that is an error, not a silent rebuild.
  bool same = p.size() == local_.size();
  for (std::size_t k = 0; same && k < local_.size(); ++k) same = p.id[order_[k]] == local_[k].id;
  if (!same)
    GADFLY_FATAL("gravity tree refresh: the particle store changed since the tree was built");
  const std::size_t n = local_.size();
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t i = order_[k];
    local_[k].pos = p.pos[i];
    local_[k].mass = p.mass[i];
    local_[k].h = h_soft[i];
    local_[k].xi = xi ? (*xi)[i] : -1.0;
  }
  // Local subtrees, children before parents, combined in the build's (Morton) order; each cell
  // keeps its centre and grows to hold its particles or its children's cells. The leaves first,
  // on threads (each on its own), then the internal nodes.
  const std::ptrdiff_t n_nodes = std::ptrdiff_t(nodes_.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (std::ptrdiff_t i = 0; i < n_nodes; ++i) {
    LocalNode& nd = nodes_[std::size_t(i)];
    if (!nd.leaf) continue;
    nd.cell = cube_.cell_of(local_[nd.begin].key, local_[nd.end - 1].key);
    nd.m = leaf_moments(local_, nd.begin, nd.end, nd.cell.center);
    for (std::uint32_t k = nd.begin; k < nd.end; ++k) nd.cell.hold(local_[k].pos);
  }
  std::vector<Moments> parts;
  for (std::size_t i = nodes_.size(); i-- > 0;) {
    LocalNode& nd = nodes_[i];
    if (nd.leaf) continue;
    nd.cell = cube_.cell_of(local_[nd.begin].key, local_[nd.end - 1].key);
    parts.clear();
    for (std::int32_t c = std::int32_t(i) + 1; c < nd.next; c = nodes_[c].next)
      parts.push_back(nodes_[c].m);
    nd.m = combine(parts, nd.cell.center);
    for (std::int32_t c = std::int32_t(i) + 1; c < nd.next; c = nodes_[c].next)
      nd.cell.hold(nodes_[c].cell);
  }
  const int me = comm_.rank();
  for (TopNode& nd : top_)
    if (nd.kind == TopKind::LocalRoot && nd.owner == me) {
      nd.m = nodes_[nd.local].m;
      nd.cell = nodes_[nd.local].cell;
    }
  share_leaves_and_roots(true);
}

}  // namespace gadfly::gravity::detail
