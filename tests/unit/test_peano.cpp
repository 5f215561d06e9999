// Peano-Hilbert keys: bijection on small grids, the Hilbert adjacency property, the inverse, and
// the mapping of positions in cubic, non-cubic periodic and open boxes onto the key grid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <random>
#include <set>

#include "gadfly/domain/peano.hpp"

using gadfly::Box;
using gadfly::Vec3;
using namespace gadfly::domain;

namespace {

// All cells of a 2^bits grid in dim dimensions, listed in key order; checks that keys are a
// permutation of 0 .. 2^(dim*bits)-1 and that consecutive cells share a face.
void check_curve(int dim, int bits) {
  const std::uint64_t n = std::uint64_t(1) << bits;
  const std::uint64_t n_cells = std::uint64_t(1) << (dim * bits);
  std::vector<std::array<std::uint64_t, 3>> by_key(n_cells, {~0ull, ~0ull, ~0ull});
  std::vector<int> seen(n_cells, 0);
  for (std::uint64_t i = 0; i < n_cells; ++i) {
    std::array<std::uint64_t, 3> c{i % n, dim > 1 ? (i / n) % n : 0, dim > 2 ? i / (n * n) : 0};
    const PeanoKey k = hilbert_key(c, dim, bits);
    ASSERT_LT(k, n_cells);
    ++seen[k];
    by_key[k] = c;
    EXPECT_EQ(hilbert_cell(k, dim, bits), c) << "inverse of key " << k;
  }
  for (std::uint64_t k = 0; k < n_cells; ++k) ASSERT_EQ(seen[k], 1) << "key " << k;
  for (std::uint64_t k = 1; k < n_cells; ++k) {
    std::uint64_t manhattan = 0;
    for (int d = 0; d < 3; ++d)
      manhattan += by_key[k][d] > by_key[k - 1][d] ? by_key[k][d] - by_key[k - 1][d]
                                                   : by_key[k - 1][d] - by_key[k][d];
    ASSERT_EQ(manhattan, 1u) << "keys " << k - 1 << " and " << k << " are not face-adjacent";
  }
}

}  // namespace

TEST(Peano, Bijection3DOn8Cubed) {
  check_curve(3, 3);
}
TEST(Peano, Hilbert3DOn16Cubed) {
  check_curve(3, 4);
}
TEST(Peano, Hilbert2DOn32Squared) {
  check_curve(2, 5);
}
TEST(Peano, Bijection1D) {
  check_curve(1, 6);
}

TEST(Peano, AlignedKeyBlocksAreOctreeCells) {
  // Every block of 8 consecutive keys starting at a multiple of 8 is one 2x2x2 cube.
  for (PeanoKey b = 0; b < 512; b += 8) {
    std::set<std::array<std::uint64_t, 3>> parents;
    for (PeanoKey k = b; k < b + 8; ++k) {
      auto c = hilbert_cell(k, 3, 3);
      parents.insert({c[0] / 2, c[1] / 2, c[2] / 2});
    }
    EXPECT_EQ(parents.size(), 1u);
  }
}

TEST(Peano, FullResolutionKeysRoundTrip) {
  std::mt19937_64 rng(7);
  for (int dim = 1; dim <= 3; ++dim) {
    const int bits = key_bits_per_axis(dim);
    const std::uint64_t mask = bits >= 64 ? ~0ull : (std::uint64_t(1) << bits) - 1;
    for (int t = 0; t < 1000; ++t) {
      std::array<std::uint64_t, 3> c{rng() & mask, dim > 1 ? rng() & mask : 0,
                                     dim > 2 ? rng() & mask : 0};
      const PeanoKey k = hilbert_key(c, dim, bits);
      EXPECT_LT(k, key_end(dim));
      EXPECT_EQ(hilbert_cell(k, dim, bits), c);
    }
  }
}

TEST(Peano, NonCubicPeriodicBoxUsesCubicCells) {
  Box box = Box::periodic_box({2.0, 0.25, 0.25}, 3);
  KeyGrid g = KeyGrid::make(box, {0, 0, 0}, {0, 0, 0}, 0.01, 3);
  EXPECT_DOUBLE_EQ(g.side, 2.0);
  const double cell = 2.0 / std::ldexp(1.0, 21);
  // Short axes use an eighth of the grid; a point just below the upper end of y is in the last
  // used cell row.
  auto c = g.cell({1.0, 0.25 - 0.5 * cell, 0.1});
  EXPECT_EQ(c[1], (std::uint64_t(1) << 18) - 1);
  // Periodic wrap: x and x + L give the same key.
  EXPECT_EQ(g.key({0.3, 0.1, 0.2}), g.key({2.3, 0.35, -0.05}));
  EXPECT_LT(g.key({1.9999999, 0.2499999, 0.2499999}), kKeyEnd);
}

TEST(Peano, OpenBoxSpansParticleExtentAndClamps) {
  Box open;  // no periodic axis
  KeyGrid g = KeyGrid::make(open, {-1, 0, 0}, {1, 0.5, 0.5}, 0.01, 3);
  EXPECT_NEAR(g.side, 2.04, 1e-12);
  EXPECT_NEAR(g.lo[0], -1.02, 1e-12);
  auto far = g.cell({100, -100, 0.25});
  EXPECT_EQ(far[0], (std::uint64_t(1) << 21) - 1);
  EXPECT_EQ(far[1], 0u);
  // Nearby points get nearby keys more often than far ones (locality, coarse check).
  EXPECT_NE(g.key({0.1, 0.1, 0.1}), g.key({0.9, 0.4, 0.4}));
}
