/// @file peano.hpp  Peano-Hilbert keys (DESIGN.md 6, domain decomposition).
///
/// A key orders space-filling-curve cells so that cells with nearby keys are nearby in space:
/// consecutive keys are face-adjacent cells. 3D: 21 bits per axis, 63-bit keys; 2D: 31 bits per
/// axis, 62-bit keys; 1D: the cell index itself (63 bits). Aligned key intervals of 3 bits (3D)
/// or 2 bits (2D) per level are the cubes / squares of an octree / quadtree over the grid.
///
/// The curve is computed with Skilling's transposition method (J. Skilling, "Programming the
/// Hilbert curve", AIP Conf. Proc. 707, 381 (2004)): the axes are turned into the "transposed"
/// Hilbert index by inverse undo plus Gray coding, then its bits are interleaved.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "gadfly/base/box.hpp"
#include "gadfly/base/types.hpp"

namespace gadfly::domain {

using PeanoKey = std::uint64_t;

/// Bits per axis of the key grid in dim dimensions (21, 31 or 63).
constexpr int key_bits_per_axis(int dim) {
  return dim == 3 ? 21 : (dim == 2 ? 31 : 63);
}
/// Total number of key bits in dim dimensions (63, 62 or 63).
constexpr int key_bits(int dim) {
  return dim * key_bits_per_axis(dim);
}
/// One past the largest key in dim dimensions.
constexpr PeanoKey key_end(int dim) {
  return PeanoKey(1) << key_bits(dim);
}

inline constexpr int kKeyBitsPerAxis = key_bits_per_axis(kDim);  ///< this build's bits per axis
inline constexpr int kKeyBits = key_bits(kDim);                  ///< this build's key bits
inline constexpr PeanoKey kKeyEnd = key_end(kDim);               ///< this build's key range end

/// Hilbert key of the integer cell coordinates cell[0..dim-1] (each below 2^bits) on a grid of
/// 2^bits cells per axis; keys run over 0 .. 2^(dim*bits)-1. dim 1 returns cell[0].
PeanoKey hilbert_key(std::array<std::uint64_t, 3> cell, int dim, int bits);
/// Inverse of hilbert_key: the cell coordinates of key.
std::array<std::uint64_t, 3> hilbert_cell(PeanoKey key, int dim, int bits);

/// Maps positions onto the key grid: a cube of side `side` from `lo` cut into 2^bits cells per
/// axis. For a non-cubic box the cube is the largest side, so cells stay cubes and the shorter
/// axes use only part of the grid.
struct KeyGrid {
  Vec3 lo{0, 0, 0};            ///< lower corner of the grid cube
  double side = 1.0;           ///< side of the grid cube
  Vec3 period{0, 0, 0};        ///< wrap length per axis (0: open axis)
  int dim = kDim;              ///< dimensions used
  int bits = kKeyBitsPerAxis;  ///< bits per axis

  /// Grid for a box: periodic axes span the box; open axes (or an open box) span
  /// [ext_lo, ext_hi] (the particles' extent) padded by pad times the largest side on each end.
  static KeyGrid make(const Box& box, const Vec3& ext_lo, const Vec3& ext_hi, double pad = 0.01,
                      int dim = kDim);
  /// Key of a position: periodic axes wrap, positions outside an open grid are clamped onto its
  /// boundary cells.
  PeanoKey key(const Vec3& x) const;
  /// Integer cell coordinates of a position (same wrapping and clamping as key()).
  std::array<std::uint64_t, 3> cell(const Vec3& x) const;
};

/// Keys of all positions.
std::vector<PeanoKey> compute_keys(const KeyGrid& grid, const std::vector<Vec3>& positions);

}  // namespace gadfly::domain
