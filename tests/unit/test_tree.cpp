// Octree and neighbour searches against brute force (DESIGN.md 7): uniform and strongly clustered
// points (Gaussian clumps of sigma = 1e-3 box, exact duplicates), open and periodic boxes (cubic,
// 2 x 0.25 x 0.25, 140 x 1 x 1), 1D/2D/3D; node bounding boxes, hmax and mass moments.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "gadfly/base/threads.hpp"
#include "gadfly/mpi/communicator.hpp"
#include "gadfly/tree/geometry.hpp"
#include "gadfly/tree/grouped_search.hpp"
#include "gadfly/tree/octree.hpp"

using gadfly::Vec3;
using gadfly::tree::Box;
using gadfly::tree::Octree;

namespace {

enum class Distribution { kUniform, kClustered };
enum class BoxKind { kOpen, kPeriodicCube, kPeriodicSlab, kPeriodicTube };

template <int Dim>
Box make_box(BoxKind kind) {
  Box box;
  box.len = {1.0, 1.0, 1.0};  // unit sides unless the case says otherwise
  switch (kind) {
    case BoxKind::kOpen:
      box.lo = {-1.5, 2.0, 0.25};
      break;
    case BoxKind::kPeriodicCube:
      box.periodic = {true, true, true};
      break;
    case BoxKind::kPeriodicSlab:
      box.len = {2.0, 0.25, 0.25};
      box.periodic = {true, true, true};
      break;
    case BoxKind::kPeriodicTube:
      box.lo = {-70.0, 0.0, 0.0};
      box.len = {140.0, 1.0, 1.0};
      box.periodic = {true, true, true};
      break;
  }
  for (int a = Dim; a < 3; ++a) {  // unused axes: collapsed, open
    box.lo[a] = 0.0;
    box.periodic[a] = false;
  }
  return box;
}

template <int Dim>
double box_volume(const Box& box) {
  double v = 1.0;
  for (int a = 0; a < Dim; ++a) v *= box.len[a];
  return v;
}

// Wrap positions on periodic axes into [lo, lo + len).
template <int Dim>
void wrap_into_box(Vec3& x, const Box& box) {
  for (int a = 0; a < Dim; ++a)
    if (box.periodic[a]) x[a] -= box.len[a] * std::floor((x[a] - box.lo[a]) / box.len[a]);
}

struct Cloud {
  std::vector<Vec3> x;
  std::vector<double> H, m;
};

// n points; clustered = 5 Gaussian clumps (sigma = 1e-3 of each box side, 60%), a uniform
// background (28%), exact duplicates of earlier points (10%) and a block of 40 copies of one
// point (more than a leaf). Support radii are log-uniform in [0.3, 2] H0, H0 = 2.5 mean
// spacings, capped below half the smallest periodic side.
template <int Dim>
Cloud make_cloud(std::size_t n, Distribution dist, const Box& box, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto uniform_point = [&] {
    Vec3 x{0.0, 0.0, 0.0};
    for (int a = 0; a < Dim; ++a) x[a] = box.lo[a] + box.len[a] * u01(rng);
    return x;
  };
  Cloud c;
  c.x.reserve(n);
  if (dist == Distribution::kUniform) {
    for (std::size_t i = 0; i < n; ++i) c.x.push_back(uniform_point());
  } else {
    std::vector<Vec3> centres;
    for (int k = 0; k < 5; ++k) centres.push_back(uniform_point());
    const std::size_t n_clump = 6 * n / 10, n_dup = n / 10, n_block = 40;
    for (std::size_t i = 0; i < n_clump; ++i) {
      Vec3 x = centres[i % 5];
      for (int a = 0; a < Dim; ++a) x[a] += 1e-3 * box.len[a] * gauss(rng);
      wrap_into_box<Dim>(x, box);
      c.x.push_back(x);
    }
    while (c.x.size() + n_dup + n_block < n) c.x.push_back(uniform_point());
    for (std::size_t i = 0; i < n_dup; ++i) c.x.push_back(c.x[rng() % c.x.size()]);
    const Vec3 block = c.x[rng() % c.x.size()];
    while (c.x.size() < n) c.x.push_back(block);
    std::shuffle(c.x.begin(), c.x.end(), rng);
  }
  const double spacing = std::pow(box_volume<Dim>(box) / double(n), 1.0 / Dim);
  const double cap = 0.99 * gadfly::tree::max_search_radius<Dim>(box);
  for (std::size_t i = 0; i < n; ++i) {
    const double H = 2.5 * spacing * 0.3 * std::pow(2.0 / 0.3, u01(rng));
    c.H.push_back(std::min(H, cap));
    c.m.push_back(0.5 + u01(rng));
  }
  return c;
}

struct Hit {
  std::size_t j;
  Vec3 dx;
  double r2;
  bool operator<(const Hit& o) const { return j < o.j; }
};

// Brute-force neighbours of x within radius H (or max(H, H_j) when Hj is given).
template <int Dim>
std::vector<Hit> brute_force(const Cloud& c, const Box& box, const Vec3& x, double H,
                             const double* Hj) {
  std::vector<Hit> hits;
  for (std::size_t j = 0; j < c.x.size(); ++j) {
    Vec3 d{0.0, 0.0, 0.0};
    for (int a = 0; a < Dim; ++a) d[a] = x[a] - c.x[j][a];
    d = gadfly::tree::nearest_image(d, box);
    double r2 = 0.0;
    for (int a = 0; a < Dim; ++a) r2 += d[a] * d[a];
    if (r2 < H * H || (Hj && r2 < Hj[j] * Hj[j])) hits.push_back({j, d, r2});
  }
  return hits;
}

// Compare tree hits with brute force; returns the number of pairs checked.
template <int Dim>
std::size_t expect_same(std::vector<Hit> tree_hits, const std::vector<Hit>& brute,
                        const std::string& what) {
  std::sort(tree_hits.begin(), tree_hits.end());
  EXPECT_EQ(tree_hits.size(), brute.size()) << what;
  if (tree_hits.size() != brute.size()) return 0;
  for (std::size_t k = 0; k < brute.size(); ++k) {
    EXPECT_EQ(tree_hits[k].j, brute[k].j) << what;
    EXPECT_EQ(tree_hits[k].r2, brute[k].r2) << what;
    for (int a = 0; a < 3; ++a) EXPECT_EQ(tree_hits[k].dx[a], brute[k].dx[a]) << what;
    if (::testing::Test::HasFailure()) return 0;
  }
  return brute.size();
}

// Structural invariants, bounding boxes, hmax and mass moments of every node.
template <int Dim>
void check_nodes(const Octree<Dim>& tree, const Cloud& c) {
  const auto& order = tree.order();
  const std::size_t n = c.x.size();
  std::vector<std::size_t> sorted(order);
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k) << "order() is not a permutation";
  ASSERT_GT(tree.num_nodes(), 0u);
  EXPECT_EQ(tree.node(0).begin, 0u);
  EXPECT_EQ(tree.node(0).end, n);
  EXPECT_EQ(tree.node(0).next, std::int32_t(tree.num_nodes()));
  std::uint32_t leaf_cursor = 0;
  const double root_side = tree.node(0).side * std::ldexp(1.0, tree.node(0).depth);
  for (std::size_t i = 0; i < tree.num_nodes(); ++i) {
    const auto& nd = tree.node(i);
    ASSERT_LT(nd.begin, nd.end);
    // Subtree size from next matches the number of descendants.
    std::size_t desc = 0;
    for (std::size_t l = i + 1; l < tree.num_nodes(); ++l) {
      std::int32_t p = tree.node(l).parent;
      while (p > std::int32_t(i)) p = tree.node(p).parent;
      if (p == std::int32_t(i)) ++desc;
    }
    EXPECT_EQ(std::size_t(nd.next), i + 1 + desc);
    if (nd.leaf) {
      EXPECT_EQ(nd.begin, leaf_cursor) << "leaves must tile the tree order";
      leaf_cursor = nd.end;
      if (nd.end - nd.begin > std::uint32_t(tree.leaf_size())) {
        EXPECT_EQ(nd.depth, Octree<Dim>::kKeyBits) << "oversized leaf above the finest level";
      }
    } else {
      int n_children = 0;
      std::uint32_t cursor = nd.begin;
      tree.for_each_child(i, [&](std::int32_t ch) {
        ++n_children;
        EXPECT_EQ(tree.node(ch).parent, std::int32_t(i));
        EXPECT_EQ(tree.node(ch).begin, cursor);
        EXPECT_GT(tree.node(ch).depth, nd.depth);
        cursor = tree.node(ch).end;
      });
      EXPECT_EQ(cursor, nd.end);
      EXPECT_GE(n_children, 2);
      EXPECT_LE(n_children, Octree<Dim>::kChildren);
    }
    EXPECT_DOUBLE_EQ(nd.side, root_side / std::ldexp(1.0, nd.depth));
    // Tight bounding box, cell containment, hmax, mass and centre of mass.
    Vec3 lo{0, 0, 0}, hi{0, 0, 0}, mx{0, 0, 0};
    for (int a = 0; a < Dim; ++a) lo[a] = HUGE_VAL, hi[a] = -HUGE_VAL;
    double hmax = 0.0, mass = 0.0;
    for (std::uint32_t k = nd.begin; k < nd.end; ++k) {
      const std::size_t j = order[k];
      for (int a = 0; a < Dim; ++a) {
        lo[a] = std::min(lo[a], c.x[j][a]);
        hi[a] = std::max(hi[a], c.x[j][a]);
        mx[a] += c.m[j] * c.x[j][a];
        EXPECT_LE(std::fabs(c.x[j][a] - nd.center[a]),
                  0.5 * nd.side * (1 + 1e-9) + 1e-12 * root_side);
      }
      hmax = std::max(hmax, c.H[j]);
      mass += c.m[j];
    }
    EXPECT_EQ(nd.lo, lo);
    EXPECT_EQ(nd.hi, hi);
    EXPECT_EQ(nd.hmax, hmax);
    EXPECT_NEAR(nd.mass, mass, 1e-12 * mass);
    for (int a = 0; a < Dim; ++a)
      EXPECT_NEAR(nd.com[a], mx[a] / mass, 1e-12 * (root_side + std::fabs(lo[a])));
    if (::testing::Test::HasFailure()) return;
  }
  EXPECT_EQ(leaf_cursor, n);
}

// Build, check nodes, and compare gather and symmetric searches with brute force from every
// particle and from 100 random points.
template <int Dim>
void run_case(Distribution dist, BoxKind kind, std::size_t n, unsigned seed) {
  const Box box = make_box<Dim>(kind);
  const Cloud c = make_cloud<Dim>(n, dist, box, seed);
  const std::string what = "Dim=" + std::to_string(Dim) + " dist=" + std::to_string(int(dist)) +
                           " box=" + std::to_string(int(kind));
  Octree<Dim> tree(c.x.data(), n, box);
  tree.update_hmax(c.H.data());
  tree.update_mass(c.m.data());
  check_nodes(tree, c);
  if (::testing::Test::HasFailure()) {
    ADD_FAILURE() << what;
    return;
  }
  std::mt19937_64 rng(seed + 1);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Hit> hits;
  auto collect = [&hits](std::size_t j, const Vec3& dx, double r2) { hits.push_back({j, dx, r2}); };
  std::size_t pairs = 0;
  for (std::size_t q = 0; q < n + 100; ++q) {
    Vec3 x{0, 0, 0};
    double H;
    if (q < n) {
      x = c.x[q];
      H = c.H[q];
    } else {  // random point, possibly just outside the nominal (open) box
      for (int a = 0; a < Dim; ++a) x[a] = box.lo[a] + box.len[a] * (1.1 * u01(rng) - 0.05);
      H = c.H[q % n];
    }
    hits.clear();
    tree.for_each_gather(x, H, collect);
    pairs += expect_same<Dim>(hits, brute_force<Dim>(c, box, x, H, nullptr), what + " gather");
    if (q < n) {
      ASSERT_FALSE(hits.empty()) << "gather must include the particle itself";
      EXPECT_EQ(tree.count_gather(x, H), hits.size());
    }
    hits.clear();
    tree.for_each_symmetric(x, H, collect);
    pairs +=
        expect_same<Dim>(hits, brute_force<Dim>(c, box, x, H, c.H.data()), what + " symmetric");
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << what << " query " << q;
      return;
    }
  }
  // The searches found real neighbour sets: over gather and symmetric queries, more than 5 per
  // particle (measured 8.2 in the sparsest case, the 2D tube with the sanitizer builds' 500
  // points; above 10 with 1500).
  EXPECT_GT(pairs, 5 * n) << what;
}

#ifdef NDEBUG
constexpr std::size_t kPoints = 1500;
#else
constexpr std::size_t kPoints = 500;  // sanitizer builds: same paths, fewer points
#endif

template <class T>
class TreeTest : public ::testing::Test {};
using Dims = ::testing::Types<std::integral_constant<int, 1>, std::integral_constant<int, 2>,
                              std::integral_constant<int, 3>>;
TYPED_TEST_SUITE(TreeTest, Dims);

}  // namespace

TYPED_TEST(TreeTest, UniformMatchesBruteForce) {
  constexpr int D = TypeParam::value;
  for (BoxKind kind :
       {BoxKind::kOpen, BoxKind::kPeriodicCube, BoxKind::kPeriodicSlab, BoxKind::kPeriodicTube})
    run_case<D>(Distribution::kUniform, kind, kPoints, 11 + int(kind));
}

TYPED_TEST(TreeTest, ClusteredMatchesBruteForce) {
  constexpr int D = TypeParam::value;
  for (BoxKind kind :
       {BoxKind::kOpen, BoxKind::kPeriodicCube, BoxKind::kPeriodicSlab, BoxKind::kPeriodicTube})
    run_case<D>(Distribution::kClustered, kind, kPoints, 23 + int(kind));
}

// Grouped searches (Octree::collect_group, tree::for_each_grouped) give the walk's callbacks
// exactly: the same j in the same order with bitwise the same dx and r2, for queries in tree
// order (compact groups) and in random order (groups that break at once), with radii that vary
// around H_j.
template <int Dim>
void check_grouped(Distribution dist, BoxKind kind, unsigned seed) {
  const Box box = make_box<Dim>(kind);
  const Cloud c = make_cloud<Dim>(kPoints, dist, box, seed);
  const std::string what = "Dim=" + std::to_string(Dim) + " dist=" + std::to_string(int(dist)) +
                           " box=" + std::to_string(int(kind));
  Octree<Dim> tree(c.x.data(), c.x.size(), box);
  tree.update_hmax(c.H.data());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> factor(0.7, 1.4);
  struct Query {
    Vec3 pos;
    double radius;
  };
  std::vector<Hit> direct, grouped;
  auto into = [](std::vector<Hit>& v) {
    return [&v](std::size_t j, const Vec3& dx, double r2) { v.push_back({j, dx, r2}); };
  };
  typename Octree<Dim>::Group group;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::size_t> order = tree.order();
    if (pass == 1) std::shuffle(order.begin(), order.end(), rng);
    std::vector<Query> q;
    for (std::size_t i : order)
      q.push_back({c.x[i], std::min(c.H[i] * factor(rng), tree.max_search_radius())});
    for (int symmetric = 0; symmetric < 2; ++symmetric) {
      std::size_t visited = 0, pairs = 0;
      auto visit = [&](std::size_t t, auto&& search) {
        ASSERT_EQ(t, visited++) << "queries are visited in order";
        direct.clear();
        grouped.clear();
        if (symmetric)
          tree.for_each_symmetric(q[t].pos, q[t].radius, into(direct));
        else
          tree.for_each_gather(q[t].pos, q[t].radius, into(direct));
        search(into(grouped));
        ASSERT_EQ(direct.size(), grouped.size()) << what << " query " << t;
        for (std::size_t k = 0; k < direct.size(); ++k) {
          ASSERT_EQ(direct[k].j, grouped[k].j) << what;
          ASSERT_EQ(direct[k].r2, grouped[k].r2) << what;
          for (int a = 0; a < 3; ++a) ASSERT_EQ(direct[k].dx[a], grouped[k].dx[a]) << what;
        }
        pairs += direct.size();
      };
      if (symmetric)
        gadfly::tree::for_each_grouped<true>(tree, q.data(), q.size(), group, visit);
      else
        gadfly::tree::for_each_grouped<false>(tree, q.data(), q.size(), group, visit);
      ASSERT_EQ(visited, q.size()) << what;
      // Real neighbour sets, beyond the query itself: measured at least 2.4 per query (the 3D
      // tube with the sanitizer builds' 500 points), above 10 with 1500.
      EXPECT_GT(pairs, 2 * q.size()) << what;
    }
  }
}

TYPED_TEST(TreeTest, GroupedSearchesMatchTheWalk) {
  constexpr int D = TypeParam::value;
  for (Distribution dist : {Distribution::kUniform, Distribution::kClustered})
    for (BoxKind kind :
         {BoxKind::kOpen, BoxKind::kPeriodicCube, BoxKind::kPeriodicSlab, BoxKind::kPeriodicTube})
      check_grouped<D>(dist, kind, 31 + int(kind) + 7 * int(dist));
}

// On threads (for_each_grouped_parallel): every query is visited once, by one thread, with the
// serial search's callbacks; each thread's queries form one block, the blocks in thread order,
// so per-thread buffers joined in thread order are in query order. 1, 2 and 3 threads.
TYPED_TEST(TreeTest, ThreadedGroupsKeepQueryOrder) {
  constexpr int D = TypeParam::value;
  const Box box = make_box<D>(BoxKind::kPeriodicCube);
  const Cloud c = make_cloud<D>(kPoints, Distribution::kClustered, box, 77);
  Octree<D> tree(c.x.data(), c.x.size(), box);
  tree.update_hmax(c.H.data());
  struct Query {
    Vec3 pos;
    double radius;
  };
  std::vector<Query> q;
  for (std::size_t i : tree.order()) q.push_back({c.x[i], c.H[i]});
  std::vector<std::size_t> serial(q.size(), 0);  // neighbour count of each query, serial
  typename Octree<D>::Group group;
  gadfly::tree::for_each_grouped<true>(
      tree, q.data(), q.size(), group, [&](std::size_t t, auto&& search) {
        search([&](std::size_t, const Vec3&, double) { ++serial[t]; });
      });
  for (int n : {1, 2, 3}) {
    gadfly::threads::set_count(n);
    std::vector<std::vector<std::size_t>> by_thread(
        static_cast<std::size_t>(gadfly::threads::count()));
    std::vector<std::size_t> count(q.size(), 0), visits(q.size(), 0);
    gadfly::tree::for_each_grouped_parallel<true>(
        tree, q.data(), q.size(), [&](std::size_t t, auto&& search, int thread) {
          ++visits[t];
          by_thread[std::size_t(thread)].push_back(t);
          search([&](std::size_t, const Vec3&, double) { ++count[t]; });
        });
    std::vector<std::size_t> joined;
    for (const auto& b : by_thread) joined.insert(joined.end(), b.begin(), b.end());
    ASSERT_EQ(joined.size(), q.size()) << n << " threads";
    for (std::size_t t = 0; t < q.size(); ++t) {
      ASSERT_EQ(joined[t], t) << n << " threads: blocks in thread order";
      ASSERT_EQ(visits[t], 1u);
      ASSERT_EQ(count[t], serial[t]);
    }
  }
  gadfly::threads::set_count(1);
}

// The tree build sorts and fills on threads: the same order and nodes on 1, 2 and 3 threads.
TYPED_TEST(TreeTest, BuildDoesNotDependOnTheThreadCount) {
  constexpr int D = TypeParam::value;
  const Box box = make_box<D>(BoxKind::kPeriodicCube);
  // Above threads::sort_total's serial cut (4096), so the build's sort runs on the threads.
  const Cloud c = make_cloud<D>(5000, Distribution::kClustered, box, 5);
  Octree<D> ref(c.x.data(), c.x.size(), box);
  ref.update_hmax(c.H.data());
  for (int n : {2, 3}) {
    gadfly::threads::set_count(n);
    Octree<D> tree(c.x.data(), c.x.size(), box);
    tree.update_hmax(c.H.data());
    ASSERT_EQ(tree.order(), ref.order()) << n << " threads";
    ASSERT_EQ(tree.num_nodes(), ref.num_nodes()) << n << " threads";
    for (std::size_t i = 0; i < ref.num_nodes(); ++i) {
      ASSERT_EQ(tree.node(i).begin, ref.node(i).begin);
      ASSERT_EQ(tree.node(i).end, ref.node(i).end);
      ASSERT_EQ(tree.node(i).hmax, ref.node(i).hmax);
    }
  }
  gadfly::threads::set_count(1);
}

TYPED_TEST(TreeTest, AllDuplicatesFormOneLeaf) {
  constexpr int D = TypeParam::value;
  const Box box = make_box<D>(BoxKind::kPeriodicCube);
  std::vector<Vec3> x(100, Vec3{0.3, D > 1 ? 0.7 : 0.0, D > 2 ? 0.1 : 0.0});
  Octree<D> tree(x.data(), x.size(), box);
  ASSERT_EQ(tree.num_nodes(), 1u);
  EXPECT_TRUE(tree.node(0).leaf);
  std::size_t found = 0;
  tree.for_each_gather(x[0], 1e-6, [&](std::size_t, const Vec3& dx, double r2) {
    EXPECT_EQ(r2, 0.0);
    ++found;
  });
  EXPECT_EQ(found, 100u);
}

TYPED_TEST(TreeTest, EmptyAndSingle) {
  constexpr int D = TypeParam::value;
  const Box box = make_box<D>(BoxKind::kOpen);
  Octree<D> empty(nullptr, 0, box);
  EXPECT_EQ(empty.num_nodes(), 0u);
  EXPECT_EQ(empty.count_gather(Vec3{0, 0, 0}, 1.0), 0u);
  const Vec3 p{0.25, 0.0, 0.0};
  Octree<D> one(&p, 1, box);
  EXPECT_EQ(one.num_nodes(), 1u);
  EXPECT_EQ(one.count_gather(Vec3{0, 0, 0}, 0.3), 1u);
  EXPECT_EQ(one.count_gather(Vec3{0, 0, 0}, 0.2), 0u);
}

TYPED_TEST(TreeTest, RefitAfterDriftMatchesBruteForce) {
  constexpr int D = TypeParam::value;
  const Box box = make_box<D>(BoxKind::kPeriodicCube);
  Cloud c = make_cloud<D>(800, Distribution::kUniform, box, 5);
  Octree<D> tree(c.x.data(), c.x.size(), box);
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> u(-0.02, 0.02);
  // Drift without re-wrapping: some particles end up just outside the periodic box.
  for (auto& x : c.x)
    for (int a = 0; a < D; ++a) x[a] += u(rng);
  tree.refit(c.x.data());
  tree.update_hmax(c.H.data());
  tree.update_mass(c.m.data());
  // Boxes stay tight after the refit; cells may no longer contain their particles.
  for (std::size_t i = 0; i < tree.num_nodes(); ++i) {
    const auto& nd = tree.node(i);
    Vec3 lo{0, 0, 0}, hi{0, 0, 0};
    for (int a = 0; a < D; ++a) lo[a] = HUGE_VAL, hi[a] = -HUGE_VAL;
    for (std::uint32_t k = nd.begin; k < nd.end; ++k)
      for (int a = 0; a < D; ++a) {
        lo[a] = std::min(lo[a], c.x[tree.order()[k]][a]);
        hi[a] = std::max(hi[a], c.x[tree.order()[k]][a]);
      }
    ASSERT_EQ(nd.lo, lo);
    ASSERT_EQ(nd.hi, hi);
  }
  std::vector<Hit> hits;
  for (std::size_t q = 0; q < c.x.size(); ++q) {
    hits.clear();
    tree.for_each_symmetric(c.x[q], c.H[q], [&](std::size_t j, const Vec3& dx, double r2) {
      hits.push_back({j, dx, r2});
    });
    expect_same<D>(hits, brute_force<D>(c, box, c.x[q], c.H[q], c.H.data()), "refit");
    if (::testing::Test::HasFailure()) return;
  }
}

TYPED_TEST(TreeTest, MarkReorderedSwitchesToTreeIndices) {
  constexpr int D = TypeParam::value;
  const Box box = make_box<D>(BoxKind::kOpen);
  const Cloud c = make_cloud<D>(500, Distribution::kClustered, box, 9);
  Octree<D> tree(c.x.data(), c.x.size(), box);
  const std::vector<std::size_t> order = tree.order();
  Cloud r;  // the caller's arrays permuted into tree order
  for (std::size_t k = 0; k < order.size(); ++k) {
    r.x.push_back(c.x[order[k]]);
    r.H.push_back(c.H[order[k]]);
    r.m.push_back(c.m[order[k]]);
  }
  tree.mark_reordered();
  tree.update_hmax(r.H.data());
  for (std::size_t k = 0; k < order.size(); ++k) EXPECT_EQ(tree.order()[k], k);
  std::vector<Hit> hits;
  for (std::size_t q = 0; q < r.x.size(); q += 7) {
    hits.clear();
    tree.for_each_symmetric(r.x[q], r.H[q], [&](std::size_t j, const Vec3& dx, double r2) {
      hits.push_back({j, dx, r2});
    });
    expect_same<D>(hits, brute_force<D>(r, box, r.x[q], r.H[q], r.H.data()), "reordered");
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(TreeGeometry, NearestImageAndBoxDistance) {
  Box box;
  box.len = {2.0, 0.25, 0.25};
  box.periodic = {true, true, false};
  const Vec3 d = gadfly::tree::nearest_image(Vec3{1.5, -0.2, 0.2}, box);
  EXPECT_DOUBLE_EQ(d[0], -0.5);
  EXPECT_DOUBLE_EQ(d[1], 0.05);
  EXPECT_DOUBLE_EQ(d[2], 0.2);                                              // open axis untouched
  const Vec3 far = gadfly::tree::nearest_image(Vec3{-2.9, 0.0, 0.0}, box);  // |d| < 3L/2
  EXPECT_NEAR(far[0], -0.9, 1e-14);
  // Box [1.8, 1.9] in x seen from x = 0.05: nearest image distance 0.15 through the boundary.
  const Vec3 lo{1.8, 0.0, 0.0}, hi{1.9, 0.1, 0.1};
  EXPECT_NEAR(gadfly::tree::distance2_to_box(Vec3{0.05, 0.05, 0.05}, lo, hi, box), 0.15 * 0.15,
              1e-14);
  EXPECT_EQ(gadfly::tree::distance2_to_box(Vec3{1.85, 0.05, 0.05}, lo, hi, box), 0.0);
  // y wraps (0.2 -> image at -0.05: gap 0.05), z is open (gap 0.1).
  EXPECT_NEAR(gadfly::tree::distance2_to_box(Vec3{1.85, 0.2 + 0.0, 0.2}, lo, hi, box),
              0.05 * 0.05 + 0.1 * 0.1, 1e-14);
  EXPECT_DOUBLE_EQ(gadfly::tree::max_search_radius<3>(box), 0.125);
  EXPECT_DOUBLE_EQ(gadfly::tree::max_search_radius<1>(box), 1.0);
  EXPECT_EQ(gadfly::tree::max_search_radius<3>(Box{}), HUGE_VAL);
}

TEST(TreeTiming, DensityLoopUniform3D) {
  // Informational only (no timed assertion): 1e5 particles, periodic unit cube, ~32 neighbours.
#ifndef NDEBUG
  GTEST_SKIP() << "timing is meaningless in a debug build";
#endif
  const std::size_t n = 100000;
  const Box box = make_box<3>(BoxKind::kPeriodicCube);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Vec3> x(n);
  for (auto& p : x) p = {u01(rng), u01(rng), u01(rng)};
  const double H = std::cbrt(32.0 / (4.18879020478639 * double(n)));
  std::vector<double> Hs(n, H);
  for (int leaf : {8, Octree<3>::kDefaultLeafSize}) {
    const auto t0 = std::chrono::steady_clock::now();
    Octree<3> tree(x.data(), n, box, leaf);
    tree.update_hmax(Hs.data());
    const auto t1 = std::chrono::steady_clock::now();
    std::size_t total = 0;
    for (std::size_t k = 0; k < n; ++k) total += tree.count_gather(x[tree.order()[k]], H);
    const auto t2 = std::chrono::steady_clock::now();
    std::size_t total_sym = 0;
    for (std::size_t k = 0; k < n; ++k)
      tree.for_each_symmetric(x[tree.order()[k]], H,
                              [&](std::size_t, const Vec3&, double) { ++total_sym; });
    const auto t3 = std::chrono::steady_clock::now();
    EXPECT_EQ(total, total_sym);
    EXPECT_NEAR(double(total) / n, 33.0, 1.0);  // 32 + the particle itself
    auto us = [](auto a, auto b) {
      return std::chrono::duration<double, std::micro>(b - a).count();
    };
    if (gadfly::mpi::Communicator().rank() == 0)
      std::printf(
          "[ timing ] leaf %d: build %.1f ms, gather %.3f us/particle, symmetric %.3f "
          "us/particle, %.1f neighbours, %zu nodes\n",
          leaf, us(t0, t1) * 1e-3, us(t1, t2) / n, us(t2, t3) / n, double(total) / n,
          tree.num_nodes());
  }
}

// threads::sort_total: std::sort's result for a total order, for block counts that do and do
// not divide the size, and below the size where it sorts serially.
TEST(ThreadsSort, EqualsStdSortForATotalOrder) {
  std::mt19937_64 rng(3);
  for (std::size_t n : {std::size_t(100), std::size_t(5000), std::size_t(100003)}) {
    std::vector<std::pair<std::uint64_t, std::size_t>> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = {rng() % (n / 3 + 1), i};  // repeated keys
    std::vector<std::pair<std::uint64_t, std::size_t>> ref = v;
    std::sort(ref.begin(), ref.end());
    for (int t : {1, 2, 3, 5}) {
      gadfly::threads::set_count(t);
      auto w = v;
      gadfly::threads::sort_total(w, std::less<>());
      ASSERT_EQ(w, ref) << n << " elements, " << t << " threads";
    }
  }
  gadfly::threads::set_count(1);
}
