/// @file neighbour_batch.hpp  One query's neighbours gathered in structure-of-arrays form, so
/// that a neighbour loop's pair arithmetic runs over vector lanes instead of once per tree
/// callback: the search fills the batch (index, separation, r^2), then the loop evaluates it in
/// blocks of kLanes with one partial sum per lane, summed over the lanes in a fixed order at the
/// end. The result depends on the neighbours and their order only, not on threads or ranks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "gadfly/base/types.hpp"

namespace gadfly::hydro {

/// Lanes of the neighbour loops' blocks: one AVX-512 vector of doubles, or two AVX2 vectors.
inline constexpr std::size_t kLanes = 8;

/// The neighbours of one query, padded to a whole number of kLanes-blocks (padded_size()).
/// The pad entries repeat the first neighbour's index with dx = 0 and r^2 = pad_r2, so that
/// their loads are valid; a loop masks them out with lane_weight(). Grows as needed and keeps
/// its storage, so a loop that reuses one batch per thread allocates only while it grows.
template <int Dim>
class NeighbourBatch {
 public:
  /// Empty the batch (keeps the storage).
  void clear() { n_ = 0; }
  /// Append neighbour j at separation dx = x_query - x_j, r2 = |dx|^2.
  void push(std::uint32_t j, const Vec3& dx, double r2) {
    if (n_ + kLanes > j_.size()) grow();
    j_[n_] = j;
    for (int a = 0; a < Dim; ++a) dx_[a][n_] = dx[a];
    r2_[n_] = r2;
    ++n_;
  }
  /// Fill the entries [size(), padded_size()) with the pad entry (see the class brief).
  void pad(double pad_r2) {
    if (j_.size() < kLanes) grow();
    for (std::size_t v = n_; v < padded_size(); ++v) {
      j_[v] = n_ > 0 ? j_[0] : 0;
      for (int a = 0; a < Dim; ++a) dx_[a][v] = 0.0;
      r2_[v] = pad_r2;
    }
  }
  /// Number of neighbours.
  std::size_t size() const { return n_; }
  /// size() rounded up to a multiple of kLanes.
  std::size_t padded_size() const { return (n_ + kLanes - 1) / kLanes * kLanes; }
  /// 1 for a neighbour, 0 for a pad entry.
  double lane_weight(std::size_t v) const { return v < n_ ? 1.0 : 0.0; }
  /// Index of entry v.
  std::uint32_t j(std::size_t v) const { return j_[v]; }
  /// Component a of entry v's separation x_query - x_j.
  double dx(int a, std::size_t v) const { return dx_[a][v]; }
  /// Entry v's squared separation.
  double r2(std::size_t v) const { return r2_[v]; }
  /// The index array (for loops that read it directly).
  const std::uint32_t* indices() const { return j_.data(); }

 private:
  void grow() {
    const std::size_t cap = j_.empty() ? 256 : 2 * j_.size();
    j_.resize(cap);
    for (auto& d : dx_) d.resize(cap);
    r2_.resize(cap);
  }

  std::size_t n_ = 0;
  std::vector<std::uint32_t> j_;
  std::vector<double> dx_[Dim];
  std::vector<double> r2_;
};

}  // namespace gadfly::hydro
