// Adaptive gas softening: the xi_i of Price & Monaghan (2007) and the pair correction
// (gravity/adaptive_softening.hpp).
#include "gadfly/gravity/adaptive_softening.hpp"

#include <cmath>

#include "gadfly/gravity/softening.hpp"
#include "gadfly/hydro/pair_loop.hpp"
#include "gadfly/kernels/kernels.hpp"
#include "gadfly/mpi/import_export.hpp"

namespace gadfly::gravity {
namespace {

using Kernel = kernels::DefaultKernel<kDim>;

struct XiQuery {
  Vec3 pos;
  double radius;  // H_i: the gather radius
  ParticleId id;
};
struct XiSums {
  double z = 0;  // sum_j m_j d phi(r_ij, h) / dh at h = H_i
  void add(const XiSums& o) { z += o.z; }
};

}  // namespace

void compute_adaptive_xi(const mpi::Communicator& comm, const Box& box, particles::ParticleStore& p,
                         const std::vector<std::size_t>& targets, double h_min) {
  // The gas tree and extents of the hydro loops (the density loop's H of this sync point).
  const hydro::GasTree gas = hydro::GasTree::make(comm, box, p);
  std::vector<XiSums> sums(p.n_gas());
  mpi::import_export<XiQuery, XiSums>(
      comm, gas.extents, box, targets,
      [&](std::size_t i) {
        return XiQuery{p.pos[i], p.hsml[i], p.id[i]};
      },
      [&](const XiQuery& q) {
        XiSums s;
        gas.tree.for_each_gather(q.pos, q.radius, [&](std::size_t j, const Vec3&, double r2) {
          if (p.id[j] == q.id || r2 == 0) return;
          // d phi / dh = -(phi + r^2 f) / h for the spline of softening.hpp (phi = W_2(u) / h,
          // f = phi'(r) / r); zero outside h.
          double f, phi;
          softened_pair(r2, q.radius, f, phi);
          s.z -= p.mass[j] * (phi + r2 * f) / q.radius;
        });
        return s;
      },
      [&](std::size_t i, const XiSums& r) { sums[i].add(r); }, /*symmetric=*/false);
  for (std::size_t i : targets) {
    const double H = p.hsml[i];
    if (H <= h_min) {
      p.grav_xi[i] = 0;  // the support sits at its floor: it does not follow H
      continue;
    }
    // Number density n_i = N_i / (V_D H^D) of the constraint (numerics.md 2.1).
    const double n = p.num_ngb[i] / (kernels::kUnitBallVolume<kDim> * std::pow(H, kDim));
    p.grav_xi[i] = 0.5 * p.mass[i] * sums[i].z * p.omega[i] * H / (kDim * n);
  }
}

double adaptive_pair_correction(double r, double xi_i, double H_i, double xi_j, double H_j,
                                double m_i) {
  double c = 0;
  if (xi_i > 0 && r < H_i) c += xi_i * kernels::kernel_dWdr<Kernel>(r, H_i);
  if (xi_j > 0 && r < H_j) c += xi_j * kernels::kernel_dWdr<Kernel>(r, H_j);
  return c / m_i;
}

}  // namespace gadfly::gravity
