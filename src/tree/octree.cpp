/// @file octree.cpp  Octree build (Morton sort + top-down range splitting) and bottom-up passes
/// for bounding boxes, hmax and mass moments; explicit instantiations for Dim = 1, 2, 3.
#include "gadfly/tree/octree.hpp"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "gadfly/base/error.hpp"
#include "gadfly/base/threads.hpp"
#include "gadfly/tree/morton.hpp"

namespace gadfly::tree {

namespace {

// Morton key: bit b of axis a goes to key bit Dim*b + a.
template <int Dim>
inline std::uint64_t morton_key(const std::array<std::uint64_t, Dim>& u) {
  if constexpr (Dim == 1) return u[0];
  if constexpr (Dim == 2) return spread2(u[0]) | spread2(u[1]) << 1;
  if constexpr (Dim == 3) return spread3(u[0]) | spread3(u[1]) << 1 | spread3(u[2]) << 2;
}
// Integer coordinate of axis a from a Morton key.
template <int Dim>
inline std::uint64_t morton_coord(std::uint64_t key, int a) {
  if constexpr (Dim == 1) return key;
  if constexpr (Dim == 2) return compact2(key >> a);
  if constexpr (Dim == 3) return compact3(key >> a);
}

inline int highest_bit(std::uint64_t x) {
  return 63 - __builtin_clzll(x);
}

}  // namespace

template <int Dim>
void Octree<Dim>::build(const Vec3* pos, std::size_t n, const Box& box, int leaf_size) {
  constexpr int B = kKeyBits;
  if (n >= std::size_t(std::numeric_limits<std::uint32_t>::max()))
    GADFLY_FATAL("Octree: too many particles for 32-bit node ranges");
  box_ = box;
  wrap_ = PeriodicWrap(box);
  max_radius_ = tree::max_search_radius<Dim>(box);
  any_periodic_ = false;
  for (int a = 0; a < Dim; ++a) any_periodic_ = any_periodic_ || box.periodic[a];
  leaf_size_ = std::max(1, leaf_size);
  nodes_.clear();
  snodes_.clear();
  h_.clear();
  order_.resize(n);
  for (int a = 0; a < Dim; ++a) coord_[a].resize(n);
  if (n == 0) return;

  // Root cube: origin at the particles' minimum, side slightly above their largest extent.
  Point lo, hi;
  lo.fill(HUGE_VAL);
  hi.fill(-HUGE_VAL);
  for (std::size_t j = 0; j < n; ++j)
    for (int a = 0; a < Dim; ++a) {
      lo[a] = std::min(lo[a], pos[j][a]);
      hi[a] = std::max(hi[a], pos[j][a]);
    }
  check_wrapped(lo, hi);
  double extent = 0.0;
  for (int a = 0; a < Dim; ++a) extent = std::max(extent, hi[a] - lo[a]);
  const double side = extent > 0.0 ? extent * (1.0 + 1e-9) : 1.0;
  const double cells = std::ldexp(1.0, B);  // 2^B cells per axis at the finest level
  const double scale = cells / side;
  const std::uint64_t max_coord = (std::uint64_t(1) << B) - 1;

  // Sort by (key, caller index): deterministic tree order.
  struct Keyed {
    std::uint64_t key;
    std::size_t index;
  };
  std::vector<Keyed> keyed(n);
#pragma omp parallel for schedule(static)
  for (std::size_t j = 0; j < n; ++j) {
    std::array<std::uint64_t, Dim> u;
    for (int a = 0; a < Dim; ++a) {
      const double c = (pos[j][a] - lo[a]) * scale;
      u[a] = c <= 0.0 ? 0 : std::min(max_coord, std::uint64_t(c));
    }
    keyed[j] = {morton_key<Dim>(u), j};
  }
  // Indices are unique: a total order, so the threads' sort is std::sort's.
  threads::sort_total(keyed, [](const Keyed& x, const Keyed& y) {
    return x.key < y.key || (x.key == y.key && x.index < y.index);
  });
  std::vector<std::uint64_t> keys(n);
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n; ++k) {
    keys[k] = keyed[k].key;
    order_[k] = keyed[k].index;
    for (int a = 0; a < Dim; ++a) coord_[a][k] = pos[keyed[k].index][a];
  }
  keyed.clear();
  keyed.shrink_to_fit();

  // Top-down splitting of key ranges with an explicit stack; children are pushed in reverse so
  // nodes come out in depth-first pre-order. A range's level is the first key digit where its
  // first and last keys differ (all keys between share the digits above).
  struct Pending {
    std::uint32_t begin, end;
    std::int32_t parent;
  };
  std::vector<Pending> stack;
  stack.reserve(std::size_t(kChildren) * (B + 1));
  stack.push_back({0, std::uint32_t(n), -1});
  nodes_.reserve(2 * n / std::size_t(leaf_size_) + 8);
  while (!stack.empty()) {
    const Pending p = stack.back();
    stack.pop_back();
    const std::int32_t idx = std::int32_t(nodes_.size());
    const std::uint64_t diff = keys[p.begin] ^ keys[p.end - 1];
    const int level = diff ? B - 1 - highest_bit(diff) / Dim : B;

    Node nd;
    nd.begin = p.begin;
    nd.end = p.end;
    nd.parent = p.parent;
    nd.depth = level;
    nd.side = side / std::ldexp(1.0, level);
    for (int a = 0; a < Dim; ++a) {
      const std::uint64_t ix = level == 0 ? 0 : morton_coord<Dim>(keys[p.begin], a) >> (B - level);
      nd.center[a] = lo[a] + (double(ix) + 0.5) * nd.side;
    }
    nd.leaf = diff == 0 || p.end - p.begin <= std::uint32_t(leaf_size_);
    nodes_.push_back(nd);
    if (nd.leaf) continue;

    // Child boundaries by binary search on the digit at this level.
    const int shift = (B - 1 - level) * Dim;
    auto digit = [&](std::uint64_t key) { return int(key >> shift) & (kChildren - 1); };
    std::array<std::uint32_t, kChildren + 1> bound;
    bound[0] = p.begin;
    bound[kChildren] = p.end;
    for (int c = 1; c < kChildren; ++c) {
      bound[c] =
          std::uint32_t(std::partition_point(keys.begin() + bound[c - 1], keys.begin() + p.end,
                                             [&](std::uint64_t key) { return digit(key) < c; }) -
                        keys.begin());
    }
    for (int c = kChildren - 1; c >= 0; --c)
      if (bound[c + 1] > bound[c]) stack.push_back({bound[c], bound[c + 1], idx});
  }

  // Skip pointers from subtree sizes (children follow their parent in pre-order).
  const std::size_t nn = nodes_.size();
  std::vector<std::int32_t> subtree(nn, 1);
  for (std::size_t i = nn - 1; i > 0; --i) subtree[nodes_[i].parent] += subtree[i];
  for (std::size_t i = 0; i < nn; ++i) nodes_[i].next = std::int32_t(i) + subtree[i];

  snodes_.resize(nn);
  compute_boxes();
  for (Node& nd : nodes_)
    for (int a = 0; a < Dim; ++a) nd.com[a] = 0.5 * (nd.lo[a] + nd.hi[a]);
}

template <int Dim>
void Octree<Dim>::compute_boxes() {
  const std::size_t nn = nodes_.size();
  for (std::size_t i = 0; i < nn; ++i) {
    Node& nd = nodes_[i];
    nd.lo = {0.0, 0.0, 0.0};
    nd.hi = {0.0, 0.0, 0.0};
    for (int a = 0; a < Dim; ++a) {
      nd.lo[a] = HUGE_VAL;
      nd.hi[a] = -HUGE_VAL;
    }
    if (!nd.leaf) continue;
    for (std::uint32_t k = nd.begin; k < nd.end; ++k)
      for (int a = 0; a < Dim; ++a) {
        nd.lo[a] = std::min(nd.lo[a], coord_[a][k]);
        nd.hi[a] = std::max(nd.hi[a], coord_[a][k]);
      }
  }
  // Reverse pre-order visits every child before its parent.
  for (std::size_t i = nn - 1; i > 0; --i) {
    Node& parent = nodes_[nodes_[i].parent];
    for (int a = 0; a < Dim; ++a) {
      parent.lo[a] = std::min(parent.lo[a], nodes_[i].lo[a]);
      parent.hi[a] = std::max(parent.hi[a], nodes_[i].hi[a]);
    }
  }
  sync_search_nodes();
}

template <int Dim>
void Octree<Dim>::sync_search_nodes() {
  if (nodes_.empty()) return;
  // Rounding margin: the box test computes |wrap(x - c)| - h with a few roundings of size
  // ~ulp(coordinate scale); widening h by 1e-12 of that scale keeps pruning conservative.
  Point margin;
  for (int a = 0; a < Dim; ++a) {
    const double scale =
        std::max(std::fabs(nodes_[0].lo[a]), std::fabs(nodes_[0].hi[a])) + wrap_.L[a];
    margin[a] = 1e-12 * scale + std::numeric_limits<double>::min();
  }
  // Periodic images of the particles' extent, shrunk by the margin (needs_wrap stays
  // conservative); open axes never reach an image.
  for (int a = 0; a < Dim; ++a) {
    image_lo_[a] = box_.periodic[a] ? nodes_[0].hi[a] - wrap_.L[a] + margin[a] : -HUGE_VAL;
    image_hi_[a] = box_.periodic[a] ? nodes_[0].lo[a] + wrap_.L[a] - margin[a] : HUGE_VAL;
  }
  for (std::size_t i = 0; i < nodes_.size(); ++i) {
    const Node& nd = nodes_[i];
    SearchNode& s = snodes_[i];
    for (int a = 0; a < Dim; ++a) {
      s.c[a] = 0.5 * (nd.lo[a] + nd.hi[a]);
      s.h[a] = 0.5 * (nd.hi[a] - nd.lo[a]) + margin[a];
    }
    s.hmax = nd.hmax;
    s.next = nd.next;
    s.leaf = nd.leaf ? 1 : 0;
    s.begin = nd.begin;
    s.end = nd.end;
  }
}

template <int Dim>
void Octree<Dim>::refit(const Vec3* pos) {
  for (std::size_t k = 0; k < order_.size(); ++k)
    for (int a = 0; a < Dim; ++a) coord_[a][k] = pos[order_[k]][a];
  if (nodes_.empty()) return;
  compute_boxes();
  Point lo, hi;
  for (int a = 0; a < Dim; ++a) lo[a] = nodes_[0].lo[a], hi[a] = nodes_[0].hi[a];
  check_wrapped(lo, hi);
}

template <int Dim>
void Octree<Dim>::check_wrapped(const Point& lo, const Point& hi) const {
  // wrap_component needs |x_i - x_j| < 3L/2: positions within L/4 of the box.
  for (int a = 0; a < Dim; ++a) {
    if (!box_.periodic[a]) continue;
    const double L = box_.len[a];
    if (!(L > 0.0) || lo[a] < box_.lo[a] - 0.25 * L || hi[a] > box_.lo[a] + 1.25 * L)
      GADFLY_FATAL("Octree: positions on periodic axis " + std::to_string(a) + " span [" +
                   std::to_string(lo[a]) + ", " + std::to_string(hi[a]) +
                   "], more than L/4 outside the box; wrap them into the box first");
  }
}

template <int Dim>
void Octree<Dim>::update_hmax(const double* H) {
  const std::size_t n = order_.size();
  h_.resize(n);
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n; ++k) h_[k] = H[order_[k]];
  const std::size_t nn = nodes_.size();
  if (nn == 0) return;
  for (Node& nd : nodes_) {
    nd.hmax = 0.0;
    if (nd.leaf)
      for (std::uint32_t k = nd.begin; k < nd.end; ++k) nd.hmax = std::max(nd.hmax, h_[k]);
  }
  for (std::size_t i = nn - 1; i > 0; --i) {
    double& parent = nodes_[nodes_[i].parent].hmax;
    parent = std::max(parent, nodes_[i].hmax);
  }
  if (nodes_[0].hmax > max_radius_)
    GADFLY_FATAL("Octree: support radius H = " + std::to_string(nodes_[0].hmax) +
                 " exceeds half a periodic box side (" + std::to_string(max_radius_) +
                 "); the nearest-image search would miss neighbours");
  for (std::size_t i = 0; i < nn; ++i) snodes_[i].hmax = nodes_[i].hmax;
}

template <int Dim>
void Octree<Dim>::update_mass(const double* m) {
  const std::size_t nn = nodes_.size();
  if (nn == 0) return;
  // Accumulate M and sum m x (in com), then divide.
  for (Node& nd : nodes_) {
    nd.mass = 0.0;
    nd.com = {0.0, 0.0, 0.0};
    if (!nd.leaf) continue;
    for (std::uint32_t k = nd.begin; k < nd.end; ++k) {
      const double mk = m[order_[k]];
      nd.mass += mk;
      for (int a = 0; a < Dim; ++a) nd.com[a] += mk * coord_[a][k];
    }
  }
  for (std::size_t i = nn - 1; i > 0; --i) {
    Node& parent = nodes_[nodes_[i].parent];
    parent.mass += nodes_[i].mass;
    for (int a = 0; a < Dim; ++a) parent.com[a] += nodes_[i].com[a];
  }
  for (Node& nd : nodes_)
    for (int a = 0; a < Dim; ++a)
      nd.com[a] = nd.mass > 0.0 ? nd.com[a] / nd.mass : 0.5 * (nd.lo[a] + nd.hi[a]);
}

// One walk for the group: the distance from the queries' bounding box to a node's box is a
// lower bound of every query's distance to it (per axis, nearest images), so a node out of reach
// of the box (with the largest H, or the node's hmax) is out of reach of each query. Rounding is
// covered as in walk(): the node boxes carry the rounding margin, and the group box is widened
// by the same relative amount.
template <int Dim>
void Octree<Dim>::collect_group(const Vec3* x, const double* H, std::size_t n, bool symmetric,
                                Group& g) const {
  g.leaves.clear();
  for (int a = 0; a < Dim; ++a) {
    g.box_c[a].clear();
    g.box_h[a].clear();
  }
  g.box_hmax.clear();
  g.hmax = 0.0;
  g.periodic = false;
  if (n == 0 || snodes_.empty()) return;
  Point lo, hi;
  lo.fill(HUGE_VAL);
  hi.fill(-HUGE_VAL);
  double h_max = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    for (int a = 0; a < Dim; ++a) {
      lo[a] = std::min(lo[a], x[t][a]);
      hi[a] = std::max(hi[a], x[t][a]);
    }
    h_max = std::max(h_max, H[t]);
  }
  Point c, half;
  for (int a = 0; a < Dim; ++a) {
    c[a] = 0.5 * (lo[a] + hi[a]);
    half[a] = 0.5 * (hi[a] - lo[a]) * (1.0 + 1e-12) +
              1e-12 * (std::fabs(lo[a]) + std::fabs(hi[a])) + std::numeric_limits<double>::min();
  }
  // A wrap is needed if the group's reach, the box widened by the largest radius any query
  // searches with (symmetric: or the root's hmax), touches a periodic image (needs_wrap()).
  const double reach = symmetric ? std::max(h_max, snodes_[0].hmax) : h_max;
  if (any_periodic_)
    for (int a = 0; a < Dim; ++a)
      if (lo[a] - reach < image_lo_[a] || hi[a] + reach > image_hi_[a]) g.periodic = true;
  const double H2 = h_max * h_max;
  const std::int32_t n_nodes = std::int32_t(snodes_.size());
  for (std::int32_t i = 0; i < n_nodes;) {
    const SearchNode& nd = snodes_[i];
    double d2 = 0.0;
    for (int a = 0; a < Dim; ++a) {
      const double d = g.periodic ? wrap_.wrap(c[a] - nd.c[a], a) : c[a] - nd.c[a];
      const double gap = std::fabs(d) - nd.h[a] - half[a];
      d2 += gap > 0.0 ? gap * gap : 0.0;
    }
    const bool out = symmetric ? d2 >= H2 && d2 >= nd.hmax * nd.hmax : d2 >= H2;
    if (out) {
      i = nd.next;
      continue;
    }
    if (!nd.leaf) {
      ++i;
      continue;
    }
    g.leaves.push_back(i);
    for (int a = 0; a < Dim; ++a) {
      g.box_c[a].push_back(nd.c[a]);
      g.box_h[a].push_back(nd.h[a]);
    }
    g.box_hmax.push_back(nd.hmax);
    g.hmax = std::max(g.hmax, nd.hmax);
    i = nd.next;
  }
}

template <int Dim>
void Octree<Dim>::mark_reordered() {
  std::iota(order_.begin(), order_.end(), std::size_t(0));
}

template class Octree<1>;
template class Octree<2>;
template class Octree<3>;

}  // namespace gadfly::tree
