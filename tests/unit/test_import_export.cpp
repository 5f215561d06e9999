// Import/export engine against brute force over the allgathered global set, on 1, 2 and 3 ranks:
// uniform and clustered points, a periodic non-cubic box (2 x 0.25 x 0.25) and an open box,
// gather (neighbours within r) and symmetric (r_ij < max(H_i, H_j)) queries, with updates of the
// touched particles, and a tiny memory budget that forces many rounds.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gadfly/mpi/import_export.hpp"

using gadfly::Box;
using gadfly::Vec3;
using gadfly::mpi::Communicator;
using gadfly::mpi::DomainExtents;
using gadfly::mpi::import_export;

namespace {

struct Point {
  Vec3 pos;
  double mass;
  double h;
  long long id;
};

struct Query {
  Vec3 pos;
  double radius;
};

struct Result {
  long long count;
  double mass;
};

double dist2(const Box& box, const Vec3& a, const Vec3& b) {
  double d2 = 0;
  for (int d = 0; d < 3; ++d) {
    double dx = a[d] - b[d];
    if (box.periodic[d]) {
      const double l = box.len[d];
      dx -= l * std::round(dx / l);
    }
    d2 += dx * dx;
  }
  return d2;
}

// The same global set on every rank; the caller keeps a share.
std::vector<Point> make_points(const Box& box, bool clustered, int n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 span = box.any_periodic() ? box.len : Vec3{1.0, 0.6, 0.3};
  std::vector<Vec3> centres;
  for (int c = 0; c < 4; ++c)
    centres.push_back({u(rng) * span[0], u(rng) * span[1], u(rng) * span[2]});
  std::vector<Point> pts(n);
  for (int i = 0; i < n; ++i) {
    Vec3 x;
    if (clustered && i % 5 != 0) {
      const Vec3& c = centres[i % centres.size()];
      for (int d = 0; d < 3; ++d) x[d] = c[d] + 0.03 * span[0] * g(rng);
    } else {
      for (int d = 0; d < 3; ++d) x[d] = u(rng) * span[d];
    }
    for (int d = 0; d < 3; ++d)
      if (box.periodic[d]) x[d] -= box.len[d] * std::floor(x[d] / box.len[d]);
    pts[i] = {x, 0.5 + u(rng), 0.02 + 0.1 * u(rng), i};
  }
  return pts;
}

// Rank of a point: slabs in x (spatially coherent domains) or round robin (overlapping ones).
int owner(const Point& p, const Box& box, bool slabs, int size) {
  if (!slabs) return static_cast<int>(p.id % size);
  const double lo = box.any_periodic() ? 0.0 : -0.2, len = box.any_periodic() ? box.len[0] : 1.4;
  int r = static_cast<int>((p.pos[0] - lo) / len * size);
  return std::min(std::max(r, 0), size - 1);
}

struct Case {
  bool periodic, clustered, symmetric, slabs;
  std::size_t budget;
};

void run_case(const Case& c) {
  Communicator comm;
  Box box = c.periodic ? Box::periodic_box({2.0, 0.25, 0.25}, 3) : Box{};
  const double r_gather = 0.08;
  std::vector<Point> all = make_points(box, c.clustered, 700, 1234);
  std::vector<Point> mine;
  for (const Point& p : all)
    if (owner(p, box, c.slabs, comm.size()) == comm.rank()) mine.push_back(p);
  std::vector<Vec3> pos;
  std::vector<double> h;
  for (const Point& p : mine) {
    pos.push_back(p.pos);
    h.push_back(p.h);
  }
  DomainExtents ext = DomainExtents::gather(comm, pos, c.symmetric ? &h : nullptr, box);
  std::vector<std::size_t> targets;
  for (std::size_t i = 0; i < mine.size(); ++i)
    if (i % 4 != 3) targets.push_back(i);  // a subset: not every particle is a target

  std::vector<Result> got(mine.size(), Result{0, 0.0});
  std::vector<long long> touched(mine.size(), 0);
  std::vector<int> merges(mine.size(), 0);
  long long evals = 0, bad_evals = 0;
  auto make = [&](std::size_t i) { return Query{mine[i].pos, c.symmetric ? mine[i].h : r_gather}; };
  auto eval = [&](const Query& q) {
    ++evals;
    if (!ext.reaches(comm.rank(), q.pos, q.radius, c.symmetric)) ++bad_evals;
    Result res{0, 0.0};
    for (std::size_t j = 0; j < mine.size(); ++j) {
      const double r2 = dist2(box, q.pos, mine[j].pos);
      const double hh = c.symmetric ? std::max(q.radius, mine[j].h) : q.radius;
      if (r2 < hh * hh) {
        ++res.count;
        res.mass += mine[j].mass;
        ++touched[j];
      }
    }
    return res;
  };
  auto merge = [&](std::size_t i, const Result& r) {
    got[i].count += r.count;
    got[i].mass += r.mass;
    ++merges[i];
  };
  const std::size_t budget = c.budget ? c.budget : gadfly::mpi::kDefaultImportExportBytes;
  import_export<Query, Result>(comm, ext, box, targets, make, eval, merge, c.symmetric, budget);

  EXPECT_EQ(bad_evals, 0) << "eval called on a rank the query cannot reach";
  std::vector<char> is_target(mine.size(), 0);
  for (std::size_t i : targets) is_target[i] = 1;
  long long expected_evals = static_cast<long long>(targets.size());
  std::vector<int> reached;
  for (std::size_t i = 0; i < mine.size(); ++i) {
    Result want{0, 0.0};
    const double hi = c.symmetric ? mine[i].h : r_gather;
    for (const Point& q : all) {
      const double hh = c.symmetric ? std::max(hi, q.h) : hi;
      const double r2 = dist2(box, mine[i].pos, q.pos);
      if (r2 < hh * hh) {
        ++want.count;
        want.mass += q.mass;
      }
    }
    if (!is_target[i]) {
      EXPECT_EQ(got[i].count, 0);
      EXPECT_EQ(merges[i], 0);
      continue;
    }
    EXPECT_EQ(got[i].count, want.count) << "particle " << mine[i].id;
    EXPECT_NEAR(got[i].mass, want.mass, 1e-12 * want.mass) << "particle " << mine[i].id;
    ext.ranks_reached(mine[i].pos, hi, c.symmetric, reached);
    EXPECT_EQ(merges[i], 1 + static_cast<int>(reached.size()));
    expected_evals += static_cast<long long>(reached.size());
  }
  // Global number of evaluations = targets + exports.
  EXPECT_EQ(comm.sum(evals), comm.sum(expected_evals));
  // The test means something: queries are exported, and with slab domains most are not sent to
  // every other rank.
  const long long exports = comm.sum(expected_evals - static_cast<long long>(targets.size()));
  const long long n_targets = comm.sum(static_cast<long long>(targets.size()));
  if (comm.size() > 1) {
    EXPECT_GT(exports, 0);
    if (c.slabs) {
      EXPECT_LT(exports, n_targets * (comm.size() - 1) / 2);
    }
  }
  // Every particle is touched once by each target query whose neighbourhood holds it.
  std::vector<long long> target_ids;
  for (std::size_t i : targets) target_ids.push_back(mine[i].id);
  std::vector<long long> all_targets = comm.allgatherv(target_ids);
  std::vector<char> global_target(all.size(), 0);
  for (long long g : all_targets) global_target[g] = 1;
  for (std::size_t j = 0; j < mine.size(); ++j) {
    long long want = 0;
    for (const Point& q : all) {
      if (!global_target[q.id]) continue;
      const double hq = c.symmetric ? q.h : r_gather;
      const double hh = c.symmetric ? std::max(hq, mine[j].h) : hq;
      if (dist2(box, q.pos, mine[j].pos) < hh * hh) ++want;
    }
    EXPECT_EQ(touched[j], want) << "particle " << mine[j].id;
  }
}

}  // namespace

TEST(ImportExport, GatherUniformPeriodicTube) {
  run_case({true, false, false, true, 0});
}
TEST(ImportExport, GatherClusteredPeriodicTube) {
  run_case({true, true, false, true, 0});
}
TEST(ImportExport, SymmetricUniformPeriodicTube) {
  run_case({true, false, true, true, 0});
}
TEST(ImportExport, SymmetricClusteredPeriodicTube) {
  run_case({true, true, true, true, 0});
}
TEST(ImportExport, GatherClusteredOpenBox) {
  run_case({false, true, false, true, 0});
}
TEST(ImportExport, SymmetricClusteredOpenBox) {
  run_case({false, true, true, true, 0});
}
TEST(ImportExport, OverlappingDomains) {
  run_case({true, true, true, false, 0});
}
TEST(ImportExport, TinyBudgetManyRounds) {
  run_case({true, true, true, true, 1});
}
TEST(ImportExport, SmallBudgetOpenBox) {
  run_case({false, false, false, false, 4096});
}
