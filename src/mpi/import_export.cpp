#include "gadfly/mpi/import_export.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gadfly::mpi {

double distance2_to_extent(const Box& box, const RankExtent& ext, const Vec3& x) {
  double d2 = 0.0;
  for (int d = 0; d < kDim; ++d) {
    double dist = 0.0;
    if (box.periodic[d] && box.len[d] > 0) {
      // Offset of x above the interval's lower end, wrapped into [0, L): x is inside when the
      // offset is within the interval's width, else the nearer of the two ends is the distance.
      const double len = box.len[d];
      const double width = ext.hi[d] - ext.lo[d];
      double t = std::fmod(x[d] - ext.lo[d], len);
      if (t < 0) t += len;
      if (width >= len || t <= width) continue;
      dist = std::min(t - width, len - t);
    } else if (x[d] < ext.lo[d]) {
      dist = ext.lo[d] - x[d];
    } else if (x[d] > ext.hi[d]) {
      dist = x[d] - ext.hi[d];
    }
    d2 += dist * dist;
  }
  return d2;
}

DomainExtents DomainExtents::gather(const Communicator& comm, const std::vector<Vec3>& positions,
                                    const std::vector<double>* hsml, const Box& box) {
  RankExtent mine;
  const double inf = std::numeric_limits<double>::infinity();
  mine.lo = {inf, inf, inf};
  mine.hi = {-inf, -inf, -inf};
  for (const Vec3& p : positions)
    for (int d = 0; d < 3; ++d) {
      mine.lo[d] = std::min(mine.lo[d], p[d]);
      mine.hi[d] = std::max(mine.hi[d], p[d]);
    }
  mine.empty = positions.empty() ? 1 : 0;
  if (mine.empty) mine.lo = mine.hi = {0, 0, 0};
  if (hsml)
    for (double h : *hsml) mine.hmax = std::max(mine.hmax, h);
  DomainExtents out;
  out.extents_ = comm.allgather(mine);
  out.box_ = box;
  out.self_ = comm.rank();
  return out;
}

bool DomainExtents::reaches(int r, const Vec3& center, double radius, bool symmetric) const {
  const RankExtent& e = extents_[r];
  if (e.empty) return false;
  const double reach = symmetric ? std::max(radius, e.hmax) : radius;
  return distance2_to_extent(box_, e, center) <= reach * reach;
}

void DomainExtents::ranks_reached(const Vec3& center, double radius, bool symmetric,
                                  std::vector<int>& out) const {
  out.clear();
  for (int r = 0; r < static_cast<int>(extents_.size()); ++r)
    if (r != self_ && reaches(r, center, radius, symmetric)) out.push_back(r);
}

}  // namespace gadfly::mpi
