// Interaction lists of the gravity walk and their evaluation (private to src/gravity/).
//
// The walk of a group of targets (the active particles of one leaf, gravity_tree.cpp) collects
// the nodes it accepts and the particles of the leaves it opens into one structure-of-arrays
// list; every target of the group is then evaluated against that list in loops without
// branches, which the compiler vectorises (#pragma omp simd with -fopenmp-simd). Multipoles as
// numerics.md 6.2, softening as numerics.md 6.1 (softening.hpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gadfly/base/types.hpp"
#include "gadfly/gravity/adaptive_softening.hpp"
#include "gadfly/gravity/ewald.hpp"
#include "gadfly/gravity/softening.hpp"
#include "gadfly/tree/geometry.hpp"

namespace gadfly::gravity::detail {

/// Nodes (monopole + traceless quadrupole about the centre of mass) and particles of a walk.
struct InteractionList {
  std::vector<double> nm, nx, ny, nz, q0, q1, q2, q3, q4, q5;  // nodes: Q xx yy zz xy xz yz
  std::vector<double> ns;                       // nodes: sum m |y|^2 (periodic cubes only)
  std::vector<double> px, py, pz, pm, ph, pxi;  // particles
  std::vector<ParticleId> pid;

  void clear() {
    for (auto* v :
         {&nm, &nx, &ny, &nz, &q0, &q1, &q2, &q3, &q4, &q5, &ns, &px, &py, &pz, &pm, &ph, &pxi})
      v->clear();
    pid.clear();
  }
  void add_node(double mass, const Vec3& com, const Sym3& q, double second) {
    nm.push_back(mass);
    ns.push_back(second);
    nx.push_back(com[0]);
    ny.push_back(com[1]);
    nz.push_back(com[2]);
    q0.push_back(q[0]);
    q1.push_back(q[1]);
    q2.push_back(q[2]);
    q3.push_back(q[3]);
    q4.push_back(q[4]);
    q5.push_back(q[5]);
  }
  void add_particle(const Vec3& pos, double mass, double h, double xi, ParticleId id) {
    px.push_back(pos[0]);
    py.push_back(pos[1]);
    pz.push_back(pos[2]);
    pm.push_back(mass);
    ph.push_back(h);
    pxi.push_back(xi);
    pid.push_back(id);
  }
};

/// Acceleration (without G) and potential (without G) summed over a list.
struct Sums {
  double ax = 0, ay = 0, az = 0, pot = 0;
};

/// Multipole terms of all listed nodes at x: a = -M x / r^3 + Q x / r^5 - 5/2 (x.Q.x) x / r^7,
/// phi = -M / r - 1/2 x.Q.x / r^5 (x = target - com).
template <bool kQuadrupole>
Sums node_terms(const InteractionList& L, const Vec3& x0) {
  double sx = 0, sy = 0, sz = 0, sp = 0;
  const std::size_t n = L.nm.size();
  const double *m = L.nm.data(), *cx = L.nx.data(), *cy = L.ny.data(), *cz = L.nz.data();
  const double *Q0 = L.q0.data(), *Q1 = L.q1.data(), *Q2 = L.q2.data(), *Q3 = L.q3.data(),
               *Q4 = L.q4.data(), *Q5 = L.q5.data();
#pragma omp simd reduction(+ : sx, sy, sz, sp)
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = x0[0] - cx[k], dy = x0[1] - cy[k], dz = x0[2] - cz[k];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double rinv = 1.0 / std::sqrt(r2);
    const double rinv2 = rinv * rinv;
    const double rinv3 = rinv * rinv2;
    double f = m[k] * rinv3;
    double p = -m[k] * rinv;
    double gx = 0, gy = 0, gz = 0;
    if constexpr (kQuadrupole) {
      const double qx = Q0[k] * dx + Q3[k] * dy + Q4[k] * dz;
      const double qy = Q3[k] * dx + Q1[k] * dy + Q5[k] * dz;
      const double qz = Q4[k] * dx + Q5[k] * dy + Q2[k] * dz;
      const double xqx = dx * qx + dy * qy + dz * qz;
      const double rinv5 = rinv3 * rinv2;
      p -= 0.5 * xqx * rinv5;
      f += 2.5 * xqx * rinv5 * rinv2;
      gx = qx * rinv5;
      gy = qy * rinv5;
      gz = qz * rinv5;
    }
    sx += gx - f * dx;
    sy += gy - f * dy;
    sz += gz - f * dz;
    sp += p;
  }
  return {sx, sy, sz, sp};
}

/// Softened terms of all listed particles at x with target support h (pair support: the larger
/// one), the particle with ID self left out.
inline Sums particle_terms(const InteractionList& L, const Vec3& x0, double h_target,
                           ParticleId self) {
  double sx = 0, sy = 0, sz = 0, sp = 0;
  const std::size_t n = L.pm.size();
  const double *px = L.px.data(), *py = L.py.data(), *pz = L.pz.data(), *pm = L.pm.data(),
               *ph = L.ph.data();
  const ParticleId* id = L.pid.data();
#pragma omp simd reduction(+ : sx, sy, sz, sp)
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = x0[0] - px[k], dy = x0[1] - py[k], dz = x0[2] - pz[k];
    const double r2 = dx * dx + dy * dy + dz * dz;
    const bool zero = r2 <= 0;
    const double h = h_target > ph[k] ? h_target : ph[k];
    double f, p;
    softened_pair(zero ? 1.0 : r2, h, f, p);
    if (zero) {  // coincident particles: no force, phi(0) = -1 / eps
      f = 0;
      p = softened_potential_at_zero(h);
    }
    const double m = id[k] == self ? 0.0 : pm[k];
    sx -= m * f * dx;
    sy -= m * f * dy;
    sz -= m * f * dz;
    sp += m * p;
  }
  return {sx, sy, sz, sp};
}

/// Softened terms of one particle pair (a = -G m x f, phi = G m p; the pair correction of
/// adaptive softening in c, a += G c x / r): the larger support, or for two adaptive gas
/// particles the mean of both kernels and PM07's correction (adaptive_softening.hpp).
inline void pair_terms(double h_i, double xi_i, double m_i, double h_j, double xi_j, double r2,
                       double& f, double& p, double& c) {
  c = 0;
  if (xi_i >= 0 && xi_j >= 0) {
    double f2, p2;
    if (r2 > 0) {
      softened_pair(r2, h_i, f, p);
      softened_pair(r2, h_j, f2, p2);
      const double r = std::sqrt(r2);
      c = adaptive_pair_correction(r, xi_i, h_i, xi_j, h_j, m_i) / r;
    } else {
      f = f2 = 0;
      p = softened_potential_at_zero(h_i);
      p2 = softened_potential_at_zero(h_j);
    }
    f = 0.5 * (f + f2);
    p = 0.5 * (p + p2);
    return;
  }
  const double h = std::max(h_i, h_j);
  if (r2 > 0) {
    softened_pair(r2, h, f, p);
  } else {
    f = 0;
    p = softened_potential_at_zero(h);
  }
}

/// The particle terms for an adaptive gas target (scalar: pair_terms per particle).
inline Sums adaptive_particle_terms(const InteractionList& L, const Vec3& x0, double h, double xi,
                                    double mass, ParticleId self) {
  Sums s;
  for (std::size_t k = 0; k < L.pm.size(); ++k) {
    if (L.pid[k] == self) continue;
    const double dx = x0[0] - L.px[k], dy = x0[1] - L.py[k], dz = x0[2] - L.pz[k];
    double f, p, c;
    pair_terms(h, xi, mass, L.ph[k], L.pxi[k], dx * dx + dy * dy + dz * dz, f, p, c);
    const double g = c - L.pm[k] * f;
    s.ax += g * dx;
    s.ay += g * dy;
    s.az += g * dz;
    s.pot += L.pm[k] * p;
  }
  return s;
}

/// The images of a periodic cube by Ewald's correction (ewald.hpp): for a source at
/// nearest-image offset d with Newtonian (softened) acceleration g and potential factor p,
/// add g + m f_corr and m (p + phi_corr). At a tie (|d_a| = L / 2) the periodic force along a
/// is zero exactly (odd and periodic in d_a): set so, because the table's interpolation error
/// would not cancel there (a lattice, numerics.md 6.3). For a node, Taylor's second-order term
/// of the correction is 1/6 H : Q + 1/6 tr(H) sum m y^2 (H its Hessian); the trace is exact,
/// -4 pi / L^3 everywhere in the cell (the removed mean density), and shifts only the
/// potential, by -2 pi / 3 sum m y^2 / L^3, which changes as a node's particles spread (left
/// out, W of a plane wave missed 7 % of the kinetic energy gained). H's traceless part is small
/// near the origin (~r^2 / L^5) and left out, as is the force's second-order term.
struct EwaldImages {
  const EwaldTable& ew;
  void add(const double d[3], double /*r*/, double m, double second, double g[3], double p,
           Sums& s) const {
    const EwaldCorrection c = ew.at(d[0], d[1], d[2]);
    const double half = 0.5 * ew.side(), inv = 1.0 / ew.side();
    const double cf[3] = {c.fx, c.fy, c.fz};
    double* out[3] = {&s.ax, &s.ay, &s.az};
    for (int a = 0; a < 3; ++a)
      if (std::abs(d[a]) != half) *out[a] += g[a] + m * cf[a];
    s.pot += p + m * c.pot - 2.0 * M_PI / 3.0 * inv * inv * inv * second;
  }
};

/// TreePM's short-range kernel (numerics.md 6.3): the pair potential -G m g(r) with
/// g = erfc(u) / r, u = r / 2 r_s, so that the PM mesh (pm.hpp) adds the rest. With
/// A = erfc(u) + 2 u / sqrt(pi) exp(-u^2) (the force factor) and B = exp(-u^2) / (2 sqrt(pi)
/// r_s^3) (del^2 g, the Gaussian): g' = -A / r^2, g'' = 2 A / r^3 + B.
struct ShortRangeKernel {
  double g, A, B;
  /// The factors from libm's erfc and exp (the table's reference).
  static ShortRangeKernel exact(double r, double r_s) {
    const double u = 0.5 * r / r_s, e = std::exp(-u * u);
    const double c = std::erfc(u);
    return {c / r, c + 2.0 * u / std::sqrt(M_PI) * e,
            e / (2.0 * std::sqrt(M_PI) * r_s * r_s * r_s)};
  }
};

/// erfc(u), A(u) and exp(-u^2) tabulated in u = r / 2 r_s and interpolated linearly, as GADGET
/// tabulates its short-range factors: libm's erfc and exp took half of a TreePM walk. With
/// kIntervals intervals on [0, kUMax] the interpolation error is below du^2 / 8 max |f''| =
/// 5e-7 of the Newtonian pair force and potential (A is 1 at r = 0, 1.9e-5 at the default cut
/// RCUT 7); beyond kUMax (erfc(6) = 2e-17, r = 12 r_s) every factor is 0.
class ShortRangeTable {
 public:
  static constexpr int kIntervals = 4096;
  static constexpr double kUMax = 6.0;

  ShortRangeTable() = default;
  explicit ShortRangeTable(double r_s)
      : r_s_(r_s),
        u_per_r_(0.5 / r_s * (kIntervals / kUMax)),
        b_norm_(1.0 / (2.0 * std::sqrt(M_PI) * r_s * r_s * r_s)) {
    t_.resize(kIntervals + 2);
    for (int k = 0; k <= kIntervals + 1; ++k) {
      const double u = kUMax * k / kIntervals, e = std::exp(-u * u), c = std::erfc(u);
      t_[static_cast<std::size_t>(k)] = {c, c + 2.0 * u / std::sqrt(M_PI) * e, e};
    }
  }
  double r_s() const { return r_s_; }

  /// The kernel's factors at distance r > 0.
  ShortRangeKernel at(double r) const {
    const double x = r * u_per_r_;
    if (!(x < kIntervals)) return {0.0, 0.0, 0.0};
    const auto k = static_cast<std::size_t>(x);
    const double f = x - static_cast<double>(k);
    const Entry& a = t_[k];
    const Entry& b = t_[k + 1];
    const double c = a.erfc + f * (b.erfc - a.erfc);
    return {c / r, a.A + f * (b.A - a.A), b_norm_ * (a.e + f * (b.e - a.e))};
  }

 private:
  struct Entry {
    double erfc, A, e;
  };
  std::vector<Entry> t_;
  double r_s_ = 0, u_per_r_ = 0, b_norm_ = 0;
};

/// Particles' images in TreePM: the softened Newtonian force times A, the potential times
/// erfc(u) (the kernel's factors at the pair distance, as GADGET does inside the softening).
struct ShortRange {
  const ShortRangeTable* table;
  void add(const double* /*d*/, double r, double /*m*/, double /*second*/, double g[3], double p,
           Sums& s) const {
    const ShortRangeKernel k = table->at(r);
    s.ax += k.A * g[0];
    s.ay += k.A * g[1];
    s.az += k.A * g[2];
    s.pot += k.g * r * p;  // erfc(u) p
  }
};

/// Nodes in TreePM: the multipole expansion of the short-range kernel itself, to second order
/// about the centre of mass (s = y - com, Q = sum m (3 s s - s^2 1), I = sum m s^2):
/// phi = -G [M g + 1/6 (d.Q.d) h + 1/6 I l] with h = (g'' - g' / r) / r^2 = 3 A / r^5 + B / r^2
/// and l = del^2 g = B; a = -grad phi. The Newtonian kernel has B = 0, A = 1 and gives back
/// node_terms; the erfc kernel is not harmonic, so its second moment I acts (GADGET-2 scaled
/// the Newtonian multipoles by A instead, which left 1e-2 errors at r ~ r_s).
template <bool kQuadrupole>
Sums treepm_node_terms(const InteractionList& L, const Vec3& x0, double box,
                       const ShortRangeTable& table) {
  Sums s;
  const double r_s = table.r_s(), half = 0.5 * box, inv_rs2 = 1.0 / (r_s * r_s);
  for (std::size_t k = 0; k < L.nm.size(); ++k) {
    const double d[3] = {tree::wrap_component(x0[0] - L.nx[k], box, half),
                         tree::wrap_component(x0[1] - L.ny[k], box, half),
                         tree::wrap_component(x0[2] - L.nz[k], box, half)};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double r = std::sqrt(r2), rinv = 1.0 / r, rinv2 = rinv * rinv;
    const ShortRangeKernel kn = table.at(r);
    const double m = L.nm[k];
    // Monopole: a = G M g' d / r = -G M A d / r^3.
    double radial = -m * kn.A * rinv2 * rinv;  // times d: the d / r terms over r
    double pot = -m * kn.g;
    double gq[3] = {0, 0, 0};
    // Second moment: 1/6 I (l' d / r, l), l' = -B r / (2 r_s^2).
    const double I = L.ns[k];
    radial += I / 6.0 * (-0.5 * kn.B * inv_rs2);
    pot -= I / 6.0 * kn.B;
    if constexpr (kQuadrupole) {
      const double qx = L.q0[k] * d[0] + L.q3[k] * d[1] + L.q4[k] * d[2];
      const double qy = L.q3[k] * d[0] + L.q1[k] * d[1] + L.q5[k] * d[2];
      const double qz = L.q4[k] * d[0] + L.q5[k] * d[1] + L.q2[k] * d[2];
      const double xqx = d[0] * qx + d[1] * qy + d[2] * qz;
      const double rinv3 = rinv2 * rinv;
      const double h = 3.0 * kn.A * rinv3 * rinv2 + kn.B * rinv2;
      // h' = -15 A / r^6 - 5 B / r^3 - B / (2 r_s^2 r); a += G/6 (2 Q d h + (d.Q.d) h' d / r)
      const double hp_over_r =
          (-15.0 * kn.A * rinv3 * rinv3 - 5.0 * kn.B * rinv3 - 0.5 * kn.B * inv_rs2 * rinv) * rinv;
      gq[0] = qx * h / 3.0;
      gq[1] = qy * h / 3.0;
      gq[2] = qz * h / 3.0;
      radial += xqx * hp_over_r / 6.0;
      pot -= xqx * h / 6.0;
    }
    s.ax += gq[0] + radial * d[0];
    s.ay += gq[1] + radial * d[1];
    s.az += gq[2] + radial * d[2];
    s.pot += pot;
  }
  return s;
}

/// node_terms in a periodic cube: each node at the nearest image of its centre of mass, its
/// images added by the policy (EwaldImages or ShortRange). Scalar: the images' terms do not
/// vectorise (table gathers, erfc).
template <bool kQuadrupole, class Images>
Sums periodic_node_terms(const InteractionList& L, const Vec3& x0, double box,
                         const Images& images) {
  Sums s;
  const double half = 0.5 * box;  // offsets wrap with tree::wrap_component: odd at a tie
  for (std::size_t k = 0; k < L.nm.size(); ++k) {
    const double d[3] = {tree::wrap_component(x0[0] - L.nx[k], box, half),
                         tree::wrap_component(x0[1] - L.ny[k], box, half),
                         tree::wrap_component(x0[2] - L.nz[k], box, half)};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    const double r = std::sqrt(r2), rinv = 1.0 / r, rinv2 = rinv * rinv, rinv3 = rinv * rinv2;
    const double m = L.nm[k];
    double f = m * rinv3, gq[3] = {0, 0, 0};
    double p = -m * rinv;
    if constexpr (kQuadrupole) {
      const double qx = L.q0[k] * d[0] + L.q3[k] * d[1] + L.q4[k] * d[2];
      const double qy = L.q3[k] * d[0] + L.q1[k] * d[1] + L.q5[k] * d[2];
      const double qz = L.q4[k] * d[0] + L.q5[k] * d[1] + L.q2[k] * d[2];
      const double xqx = d[0] * qx + d[1] * qy + d[2] * qz, rinv5 = rinv3 * rinv2;
      p -= 0.5 * xqx * rinv5;
      f += 2.5 * xqx * rinv5 * rinv2;
      gq[0] = qx * rinv5;
      gq[1] = qy * rinv5;
      gq[2] = qz * rinv5;
    }
    double g[3] = {gq[0] - f * d[0], gq[1] - f * d[1], gq[2] - f * d[2]};
    images.add(d, r, m, L.ns[k], g, p, s);
  }
  return s;
}

/// particle_terms (or, with xi >= 0, adaptive_particle_terms) in a periodic cube: every
/// particle at its nearest image, its images added by the policy.
template <class Images>
Sums periodic_particle_terms(const InteractionList& L, const Vec3& x0, double h_target, double xi,
                             double mass, ParticleId self, double box, const Images& images) {
  Sums s;
  const double half = 0.5 * box;  // offsets wrap with tree::wrap_component: odd at a tie
  for (std::size_t k = 0; k < L.pm.size(); ++k) {
    if (L.pid[k] == self) continue;
    const double d[3] = {tree::wrap_component(x0[0] - L.px[k], box, half),
                         tree::wrap_component(x0[1] - L.py[k], box, half),
                         tree::wrap_component(x0[2] - L.pz[k], box, half)};
    const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    double f, p, c = 0;
    if (xi >= 0) {
      pair_terms(h_target, xi, mass, L.ph[k], L.pxi[k], r2, f, p, c);
    } else {
      const double h = std::max(h_target, L.ph[k]);
      if (r2 > 0) {
        softened_pair(r2, h, f, p);
      } else {
        f = 0;
        p = softened_potential_at_zero(h);
      }
    }
    const double m = L.pm[k], gs = c - m * f;
    double g[3] = {gs * d[0], gs * d[1], gs * d[2]};
    images.add(d, std::sqrt(r2), m, 0.0, g, m * p, s);
  }
  return s;
}

}  // namespace gadfly::gravity::detail
