// The PM part of TreePM (see pm.hpp; numerics.md 6.3).
#include "gadfly/gravity/pm.hpp"

#include <cmath>
#include <cstdint>

#include "gadfly/base/threads.hpp"

namespace gadfly::gravity {
namespace {

/// Mesh cell and CIC weights of a coordinate u in mesh units (points at integers).
struct Cic {
  int i0, i1;
  double w0, w1;
};
Cic cic(double u, int n) {
  const double f = std::floor(u);
  const double t = u - f;
  int i = int(f) % n;
  if (i < 0) i += n;
  return {i, i + 1 == n ? 0 : i + 1, 1 - t, t};
}

double sinc(double x) {
  return x == 0 ? 1.0 : std::sin(x) / x;
}

}  // namespace

PmMesh::PmMesh(const mpi::Communicator& comm, const Vec3& lo, double side, int grid, double asmth)
    : lo_(lo), side_(side), r_s_(asmth * side / grid), fft_(comm, grid) {}

void PmMesh::compute(const mpi::Communicator& comm, const particles::ParticleStore& p, double G,
                     std::vector<Vec3>& acc, std::vector<double>& pot) {
  const int n = fft_.n();
  const double cell = side_ / n, inv_cell = 1.0 / cell;
  auto at = [n](int x, int y, int z) { return (std::size_t(x) * n + y) * n + z; };
  // 1. CIC deposit of the local masses on a full mesh, summed into the slabs.
  std::vector<double> mesh(std::size_t(n) * n * n, 0.0);
  auto axis = [&](const Vec3& x, int a) { return cic((x[a] - lo_[a]) * inv_cell, n); };
  // On threads: each owns a block of x-planes and takes, from every particle in store order,
  // the part of its cloud on those planes. Each mesh point then receives its contributions in
  // store order, as in a serial loop: the mesh does not depend on the thread count.
  const std::size_t n_part = p.size();
#pragma omp parallel
  {
    const int n_threads = threads::team_size(), me = threads::id();
    const int x_begin = int(std::int64_t(n) * me / n_threads);
    const int x_end = int(std::int64_t(n) * (me + 1) / n_threads);
    auto mine = [&](int x) { return x >= x_begin && x < x_end; };
    for (std::size_t i = 0; i < n_part; ++i) {
      Cic c[3];
      c[0] = axis(p.pos[i], 0);  // x first: it decides whether this thread takes a part
      if (!mine(c[0].i0) && !mine(c[0].i1)) continue;
      for (int a = 1; a < 3; ++a) c[a] = axis(p.pos[i], a);
      const double m = p.mass[i];
      for (int a = 0; a < 2; ++a) {
        if (!mine(a ? c[0].i1 : c[0].i0)) continue;
        for (int b = 0; b < 2; ++b)
          for (int d = 0; d < 2; ++d)
            mesh[at(a ? c[0].i1 : c[0].i0, b ? c[1].i1 : c[1].i0, d ? c[2].i1 : c[2].i0)] +=
                m * (a ? c[0].w1 : c[0].w0) * (b ? c[1].w1 : c[1].w0) * (d ? c[2].w1 : c[2].w0);
      }
    }
  }
  fft_.sum_into_slab(mesh);
  // 2. phi_k = -4 pi G / k^2 exp(-k^2 r_s^2) rho_k / prod sinc^4(k_d cell / 2), k = 0 mode
  // removed (the mean density: the peculiar potential), rho = mass / cell^3; the 1 / n^3 of
  // the unnormalised transforms folded in.
  fft_.forward();
  const double kf = 2 * M_PI / side_;
  const double scale = -4 * M_PI * G / (cell * cell * cell) / (double(n) * n * n);
  const int nx = fft_.nx();
#pragma omp parallel for schedule(static)  // every mode on its own: any thread count
  for (int lx = 0; lx < nx; ++lx) {
    const int gx = fft_.x0() + lx;
    const double kx = kf * (gx <= n / 2 ? gx : gx - n);
    for (int y = 0; y < n; ++y) {
      const double ky = kf * (y <= n / 2 ? y : y - n);
      for (int z = 0; z <= n / 2; ++z) {
        const double kz = kf * z;
        const double k2 = kx * kx + ky * ky + kz * kz;
        if (k2 == 0) {
          fft_.mode(lx, y, z) = 0;
          continue;
        }
        const double w = sinc(0.5 * kx * cell) * sinc(0.5 * ky * cell) * sinc(0.5 * kz * cell);
        const double w2 = w * w;
        fft_.mode(lx, y, z) *= scale * std::exp(-k2 * r_s_ * r_s_) / (k2 * w2 * w2);
      }
    }
  }
  fft_.backward();
  fft_.gather_full(mesh);  // now the potential on every mesh point
  // 3. Forces on the mesh by the 4-point difference, CIC-interpolated to the particles.
  auto wrap = [n](int i) { return i < 0 ? i + n : (i >= n ? i - n : i); };
  auto grad = [&](int x, int y, int z, int axis) {
    int i[3] = {x, y, z};
    auto phi = [&](int offset) {
      int j[3] = {i[0], i[1], i[2]};
      j[axis] = wrap(j[axis] + offset);
      return mesh[at(j[0], j[1], j[2])];
    };
    return (2.0 / 3.0 * (phi(1) - phi(-1)) - 1.0 / 12.0 * (phi(2) - phi(-2))) * inv_cell;
  };
  acc.assign(p.size(), {0, 0, 0});
  pot.assign(p.size(), 0.0);
  const double self = G / (std::sqrt(M_PI) * r_s_);
  // The Ewald sum's mean-density term, pi / alpha^2 per unit mass and volume with alpha =
  // 1 / 2 r_s (Hernquist, Bouchet & Suto 1991, ApJS 75, 231, eq. 2.13): the short-range sum has
  // no neutralising background, so its share 4 pi G rho_bar r_s^2 is added here. A constant: no
  // force, but the potential is then Ewald's (and tree + Ewald's) at any PMGRID.
  double local_mass = 0;
  for (std::size_t i = 0; i < p.size(); ++i) local_mass += p.mass[i];
  const double background =
      4 * M_PI * G * r_s_ * r_s_ * comm.ordered_sum(local_mass) / (side_ * side_ * side_);
#pragma omp parallel for schedule(static)  // writes particle i only
  for (std::size_t i = 0; i < n_part; ++i) {
    Cic c[3];
    for (int a = 0; a < 3; ++a) c[a] = axis(p.pos[i], a);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int d = 0; d < 2; ++d) {
          const int x = a ? c[0].i1 : c[0].i0, y = b ? c[1].i1 : c[1].i0, z = d ? c[2].i1 : c[2].i0;
          const double w =
              (a ? c[0].w1 : c[0].w0) * (b ? c[1].w1 : c[1].w0) * (d ? c[2].w1 : c[2].w0);
          for (int k = 0; k < 3; ++k) acc[i][k] -= w * grad(x, y, z, k);
          pot[i] += w * mesh[at(x, y, z)];
        }
    pot[i] += self * p.mass[i] + background;
  }
}

}  // namespace gadfly::gravity
