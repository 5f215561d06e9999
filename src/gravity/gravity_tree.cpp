// Tree gravity: the walk of the rank-independent tree with import/export (see gravity_tree.hpp;
// numerics.md 6.1-6.2); the tree itself is built and refreshed in tree_build.cpp.
#include "gadfly/gravity/gravity_tree.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <memory>

#include "gadfly/base/error.hpp"
#include "gadfly/gravity/adaptive_softening.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gadfly/mpi/import_export.hpp"
#include "interactions.hpp"
#include "tree_nodes.hpp"

namespace gadfly::gravity {
namespace detail {

void Tree::walk_local(const Group& g, std::int32_t root, InteractionList& L) const {
  const std::int32_t end = nodes_[root].next;
  for (std::int32_t i = root; i < end;) {
    const LocalNode& nd = nodes_[i];
    if (beyond_cut(g, nd.cell)) {
      i = nd.next;
    } else if (!must_open(g, nd.m, nd.cell)) {
      L.add_node(nd.m.mass, nd.m.com, nd.m.quad, nd.m.second);
      i = nd.next;
    } else if (nd.leaf) {
      for (std::uint32_t k = nd.begin; k < nd.end; ++k) add_source(local_[k], L);
      i = nd.next;
    } else {
      ++i;
    }
  }
}

void Tree::walk(const Query& q, InteractionList* L, std::vector<int>* ranks) const {
  if (top_.empty()) return;
  const int me = comm_.rank();
  const bool home = q.home == me;
  std::vector<int> stack;  // its own: walks run on several threads at once
  stack.reserve(64);
  stack.push_back(0);
  while (!stack.empty()) {
    const TopNode& nd = top_[stack.back()];
    stack.pop_back();
    if (beyond_cut(q.g, nd.cell)) continue;
    if (!must_open(q.g, nd.m, nd.cell)) {
      if (home && !ranks) L->add_node(nd.m.mass, nd.m.com, nd.m.quad, nd.m.second);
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

void Tree::evaluate(const Query& q, const InteractionList& L, Result& res) const {
  Sums n, p;
  if (s_.pm_split > 0) {
    n = s_.quadrupole ? treepm_node_terms<true>(L, q.pos, s_.box, short_range_)
                      : treepm_node_terms<false>(L, q.pos, s_.box, short_range_);
    p = periodic_particle_terms(L, q.pos, q.h, q.xi, q.mass, q.id, s_.box,
                                ShortRange{&short_range_});
  } else if (s_.ewald) {
    const EwaldImages im{*s_.ewald};
    n = s_.quadrupole ? periodic_node_terms<true>(L, q.pos, s_.box, im)
                      : periodic_node_terms<false>(L, q.pos, s_.box, im);
    p = periodic_particle_terms(L, q.pos, q.h, q.xi, q.mass, q.id, s_.box, im);
    // The particle's own images and the removed mean density, once (on its home rank).
    if (q.home == comm_.rank()) p.pot += q.mass * s_.ewald->self_potential();
  } else {
    n = s_.quadrupole ? node_terms<true>(L, q.pos) : node_terms<false>(L, q.pos);
    p = q.xi >= 0 ? adaptive_particle_terms(L, q.pos, q.h, q.xi, q.mass, q.id)
                  : particle_terms(L, q.pos, q.h, q.id);
  }
  res.acc = {s_.G * (n.ax + p.ax), s_.G * (n.ay + p.ay), s_.G * (n.az + p.az)};
  res.pot = s_.G * (n.pot + p.pot);
  res.nodes = static_cast<long long>(L.nm.size());
  res.particles = static_cast<long long>(L.pid.size()) -
                  static_cast<long long>(std::count(L.pid.begin(), L.pid.end(), q.id));
}

}  // namespace detail

namespace {

/// Forces of the targets from the tree (collective): the walks and the import/export.
GravityStats walk_targets(const detail::Tree& tree, const mpi::Communicator& comm,
                          particles::ParticleStore& p, const std::vector<double>& h_soft,
                          const std::vector<double>& a_old, const std::vector<std::size_t>& targets,
                          const std::vector<double>* xi) {
  using detail::Group;
  using detail::Query;
  using detail::Result;
  GravityStats st;
  const auto t1 = std::chrono::steady_clock::now();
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
  std::int64_t route_group = 0;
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
      [&](const Query* q, std::size_t n, Result* out) {
        // Runs of one (home, group) share an interaction list; a list depends on the group
        // and the home rank only (Tree::walk), so the runs go to the threads in any order
        // (dynamic: groups differ in cost) and each result is that of a serial loop.
        std::vector<std::size_t> run_start;
        for (std::size_t t = 0; t < n; ++t)
          if (t == 0 || q[t].home != q[t - 1].home || q[t].group != q[t - 1].group)
            run_start.push_back(t);
        run_start.push_back(n);
        const std::size_t n_runs = run_start.size() - 1;
#pragma omp parallel
        {
          detail::InteractionList list;
#pragma omp for schedule(dynamic)
          for (std::size_t r = 0; r < n_runs; ++r) {
            list.clear();
            tree.walk(q[run_start[r]], &list, nullptr);
            for (std::size_t t = run_start[r]; t < run_start[r + 1]; ++t)
              tree.evaluate(q[t], list, out[t]);
          }
        }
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

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

GravityStats compute_tree_gravity(const mpi::Communicator& comm, particles::ParticleStore& p,
                                  const std::vector<double>& h_soft,
                                  const std::vector<double>& a_old,
                                  const std::vector<std::size_t>& targets, const TreeSettings& s,
                                  const std::vector<double>* xi) {
  const auto t0 = std::chrono::steady_clock::now();
  const detail::Tree tree(comm, p, h_soft, xi, s);
  const double build = seconds_since(t0);
  GravityStats st = walk_targets(tree, comm, p, h_soft, a_old, targets, xi);
  st.build_seconds = build;
  return st;
}

GravityTree::GravityTree() = default;
GravityTree::~GravityTree() = default;

void GravityTree::clear() {
  tree_.reset();
}

double GravityTree::build(const mpi::Communicator& comm, const particles::ParticleStore& p,
                          const std::vector<double>& h_soft, const std::vector<double>* xi,
                          const TreeSettings& s) {
  const auto t0 = std::chrono::steady_clock::now();
  tree_.reset();  // the old tree's memory is freed before the new one is built
  tree_ = std::make_unique<detail::Tree>(comm, p, h_soft, xi, s);
  return seconds_since(t0);
}

double GravityTree::rebuild(const mpi::Communicator& comm, const particles::ParticleStore& p,
                            const std::vector<double>& h_soft, const std::vector<double>* xi,
                            const TreeSettings& s, const TreeTopology& topology) {
  const auto t0 = std::chrono::steady_clock::now();
  tree_.reset();
  tree_ = std::make_unique<detail::Tree>(comm, p, h_soft, xi, s, &topology);
  return seconds_since(t0);
}

TreeTopology GravityTree::topology() const {
  if (!tree_) GADFLY_FATAL("gravity tree topology before any build");
  return tree_->topology();
}

double GravityTree::refresh(const particles::ParticleStore& p, const std::vector<double>& h_soft,
                            const std::vector<double>* xi) {
  if (!tree_) GADFLY_FATAL("gravity tree refresh before any build");
  const auto t0 = std::chrono::steady_clock::now();
  tree_->refresh(p, h_soft, xi);
  return seconds_since(t0);
}

GravityStats GravityTree::compute(const mpi::Communicator& comm, particles::ParticleStore& p,
                                  const std::vector<double>& h_soft,
                                  const std::vector<double>& a_old,
                                  const std::vector<std::size_t>& targets, const TreeSettings& s,
                                  const std::vector<double>* xi) {
  if (!tree_) GADFLY_FATAL("gravity tree walk before any build");
  tree_->set_walk_settings(s);
  return walk_targets(*tree_, comm, p, h_soft, a_old, targets, xi);
}

void direct_gravity(const mpi::Communicator& comm, const particles::ParticleStore& p,
                    const std::vector<double>& h_soft, const std::vector<std::size_t>& targets,
                    double G, std::vector<Vec3>& acc, std::vector<double>& pot,
                    const std::vector<double>* xi) {
  std::vector<detail::Source> mine(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    mine[i] = {p.pos[i], p.mass[i], h_soft[i], xi ? (*xi)[i] : -1.0, p.id[i], 0};
  const std::vector<detail::Source> all = comm.allgatherv(mine);
  acc.assign(targets.size(), {0, 0, 0});
  pot.assign(targets.size(), 0);
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const std::size_t i = targets[k];
    const double xi_i = xi ? (*xi)[i] : -1.0;
    for (const detail::Source& s : all) {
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
