#include <algorithm>
#include <cmath>

#include "gadfly/domain/peano.hpp"
#include "gadfly/tree/morton.hpp"  // the bit interleave of the Morton keys

namespace gadfly::domain {

namespace {

// All ones where bit q of x is set, else zero.
std::uint64_t mask_if(std::uint64_t x, std::uint64_t q) {
  return std::uint64_t(0) - std::uint64_t((x & q) != 0);
}

}  // namespace

// Skilling (2004): axes -> transposed Hilbert index, then interleave the bits, most significant
// level first, axis 0 first within a level. Without branches: the bit that picks a step is
// random from particle to particle (the branches cost a mispredict each, 60 per key); no step
// of level q changes a bit at or above q, so the picking bits can be read as the words change.
PeanoKey hilbert_key(std::array<std::uint64_t, 3> x, int dim, int bits) {
  if (dim == 1) return x[0];
  const std::uint64_t top = std::uint64_t(1) << (bits - 1);
  // Inverse undo: reflect (bit set) or swap (clear) lower bits so each level's sub-curve has
  // the same orientation.
  for (std::uint64_t q = top; q > 1; q >>= 1) {
    const std::uint64_t p = q - 1;
    for (int i = 0; i < dim; ++i) {
      const std::uint64_t set = mask_if(x[i], q);
      const std::uint64_t t = (x[0] ^ x[i]) & p & ~set;  // 0 for i = 0
      x[0] ^= (p & set) | t;
      x[i] ^= t;
    }
  }
  // Gray encode.
  for (int i = 1; i < dim; ++i) x[i] ^= x[i - 1];
  std::uint64_t t = 0;
  for (std::uint64_t q = top; q > 1; q >>= 1) t ^= (q - 1) & mask_if(x[dim - 1], q);
  for (int i = 0; i < dim; ++i) x[i] ^= t;
  const std::uint64_t below = (std::uint64_t(1) << bits) - 1;
  if (dim == 3 && bits <= 21)
    return tree::spread3(x[0] & below) << 2 | tree::spread3(x[1] & below) << 1 |
           tree::spread3(x[2] & below);
  if (dim == 2 && bits <= 32) return tree::spread2(x[0] & below) << 1 | tree::spread2(x[1] & below);
  PeanoKey key = 0;
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < dim; ++i) key = (key << 1) | ((x[i] >> b) & 1);
  return key;
}

std::array<std::uint64_t, 3> hilbert_cell(PeanoKey key, int dim, int bits) {
  std::array<std::uint64_t, 3> x{0, 0, 0};
  if (dim == 1) {
    x[0] = key;
    return x;
  }
  // De-interleave into the transposed index.
  for (int b = bits - 1; b >= 0; --b)
    for (int i = 0; i < dim; ++i) {
      const int shift = b * dim + (dim - 1 - i);
      x[i] |= ((key >> shift) & 1) << b;
    }
  const std::uint64_t n = std::uint64_t(2) << (bits - 1);
  // Gray decode.
  std::uint64_t t = x[dim - 1] >> 1;
  for (int i = dim - 1; i > 0; --i) x[i] ^= x[i - 1];
  x[0] ^= t;
  // Undo excess work.
  for (std::uint64_t q = 2; q != n; q <<= 1) {
    const std::uint64_t p = q - 1;
    for (int i = dim - 1; i >= 0; --i) {
      if (x[i] & q) {
        x[0] ^= p;
      } else {
        t = (x[0] ^ x[i]) & p;
        x[0] ^= t;
        x[i] ^= t;
      }
    }
  }
  return x;
}

KeyGrid KeyGrid::make(const Box& box, const Vec3& ext_lo, const Vec3& ext_hi, double pad, int dim) {
  KeyGrid g;
  g.dim = dim;
  g.bits = key_bits_per_axis(dim);
  Vec3 span{0, 0, 0};
  for (int d = 0; d < dim; ++d) {
    if (box.periodic[d] && box.len[d] > 0) {
      g.lo[d] = box.lo[d];
      span[d] = box.len[d];
      g.period[d] = box.len[d];
    } else {
      g.lo[d] = ext_lo[d];
      span[d] = std::max(0.0, ext_hi[d] - ext_lo[d]);
    }
  }
  double side = 0.0;
  for (int d = 0; d < dim; ++d) side = std::max(side, span[d]);
  if (!(side > 0)) side = 1.0;  // all particles at one point (or none): any grid works
  // Open axes get a margin so that particles drifting a little stay on distinct cells.
  double grow = 0.0;
  for (int d = 0; d < dim; ++d)
    if (g.period[d] == 0.0) {
      g.lo[d] -= pad * side;
      grow = 2 * pad * side;
    }
  g.side = side + grow;
  return g;
}

std::array<std::uint64_t, 3> KeyGrid::cell(const Vec3& x) const {
  std::array<std::uint64_t, 3> c{0, 0, 0};
  const double n_cells = std::ldexp(1.0, bits);
  const std::uint64_t max_cell = (bits >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << bits) - 1);
  for (int d = 0; d < dim; ++d) {
    double t = x[d] - lo[d];
    if (period[d] > 0) {
      t = std::fmod(t, period[d]);
      if (t < 0) t += period[d];
    }
    const double f = t / side * n_cells;
    if (!(f > 0)) {
      c[d] = 0;  // also catches NaN
    } else if (f >= n_cells) {
      c[d] = max_cell;
    } else {
      c[d] = std::min(static_cast<std::uint64_t>(f), max_cell);
    }
  }
  return c;
}

PeanoKey KeyGrid::key(const Vec3& x) const {
  return hilbert_key(cell(x), dim, bits);
}

std::vector<PeanoKey> compute_keys(const KeyGrid& grid, const std::vector<Vec3>& positions) {
  std::vector<PeanoKey> keys(positions.size());
#pragma omp parallel for schedule(static)
  for (std::size_t i = 0; i < positions.size(); ++i) keys[i] = grid.key(positions[i]);
  return keys;
}

}  // namespace gadfly::domain
