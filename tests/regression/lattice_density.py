#!/usr/bin/env python3
"""Regression 1: density of a uniform cubic lattice (3D, cubic spline M4, DesNumNgb 32).

A 16^3 cubic lattice fills the periodic unit box with rho = 1 (spacing a = 1/16, particle mass
1/4096). The run stops at TimeMax = TimeBegin after the first density loop. Asserted:

* every particle's Density equals 1 to better than 1e-3 relative. The M4 kernel sum over a
  cubic lattice at N = 32 is not exactly 1: rho_lattice(H*) = 1 - 8.9e-4 (computed below from
  the lattice itself and printed), and within the neighbour tolerance (H_i = H* (1 +- 5e-4))
  it reaches 1 - 9.1e-4: the ~9e-4 discretisation error of the kernel estimate. 1e-3 is that
  error plus a small margin, nothing looser.
* the snapshot's Density equals the exact lattice sum m * sum_j W(r_j, H_i) at the particle's
  own H_i to 1e-12 relative (round-off of a ~120-term sum; any missing or doubled neighbour,
  e.g. a periodic image lost across a rank boundary, changes it by >= 1e-3);
* every particle's SmoothingLength H_i satisfies |N_lattice(H_i) - 32| <= MaxNumNgbDeviation
  = 0.05, where N_lattice(H) = (4 pi / 3) H^3 sum_j W(r_j, H) is the effective neighbour number
  of the h solver (numerics.md 2.2) evaluated on the lattice; equivalently |H_i - H*| / H* is
  below 0.05 / (H* dN/dH), printed;
* the snapshot's NumberOfNeighbours agrees with N_lattice(H_i) to 1e-10 (round-off).
"""

from __future__ import annotations

import math
import os

import numpy as np

from gadfly_testlib import (Checker, Runner, base_params, common_parser, fresh_dir,
                            max_rel_diff, setup_paths, write_params)

N_SIDE = 16
N_NGB = 32.0
DELTA_NGB = 0.05  # MaxNumNgbDeviation passed to gadfly


def m4_w(q: np.ndarray) -> np.ndarray:
    """Cubic spline M4 shape w(q) (kernels.hpp, numerics.md 1.1), support q < 1."""
    q = np.asarray(q, dtype=np.float64)
    w = np.where(q < 0.5, 1.0 + q * q * (-6.0 + 6.0 * q), 2.0 * (1.0 - q) ** 3)
    return np.where(q < 1.0, w, 0.0)


class LatticeSums:
    """Kernel sums around one site of an infinite cubic lattice of spacing a."""

    def __init__(self, a: float, reach: int = 4):
        r = np.arange(-reach, reach + 1)
        g = np.stack(np.meshgrid(r, r, r, indexing="ij"), axis=-1).reshape(-1, 3)
        self.dist = np.sqrt((g.astype(np.float64) ** 2).sum(axis=1)) * a
        self.max_h = reach * a

    def kernel_sum(self, H: float) -> float:
        """sum_j W(r_j, H) = 8 / (pi H^3) sum_j w(r_j / H) (3D normalisation C_3 = 8/pi)."""
        assert H < self.max_h
        return 8.0 / (math.pi * H ** 3) * float(m4_w(self.dist / H).sum())

    def n_eff(self, H: float) -> float:
        return 4.0 * math.pi / 3.0 * H ** 3 * self.kernel_sum(H)

    def solve(self, target: float, lo: float, hi: float) -> float:
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if self.n_eff(mid) < target:
                lo = mid
            else:
                hi = mid
        return 0.5 * (lo + hi)


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--np", type=int, default=1, help="MPI ranks")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import lattice_ics, write_ics
    from gadfly_py.snapshot import read_snapshot

    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "lattice")
    write_ics(lattice_ics(dim=3, n=N_SIDE, box=1.0, rho=1.0), ic)
    out = os.path.join(work, "output")
    param = write_params(os.path.join(work, "lattice.param"), base_params(ic, out))
    Runner(args).run_ok(args.np, [param], work, log=os.path.join(work, "gadfly.log"))

    c = Checker(f"lattice density, {N_SIDE}^3, {args.np} rank(s)")
    snap = read_snapshot(os.path.join(out, "snapshot_000.hdf5"))
    c.check(snap.config.get("GADFLY_KERNEL") == "CUBIC" and int(snap.config.get("GADFLY_DIM")) == 3,
            f"build is 3D cubic spline (Config: {snap.config.get('GADFLY_DIM')}D "
            f"{snap.config.get('GADFLY_KERNEL')})")
    gas = snap.gas
    rho = gas["Density"]
    H = gas["SmoothingLength"]
    nngb = gas["NumberOfNeighbours"]
    c.check(len(rho) == N_SIDE ** 3, f"{len(rho)} gas particles in the snapshot (expected {N_SIDE ** 3})")

    a = 1.0 / N_SIDE
    mass = 1.0 / N_SIDE ** 3
    lat = LatticeSums(a)
    h_star = lat.solve(N_NGB, 1.2 * a, 3.0 * a)
    rho_star = mass * lat.kernel_sum(h_star)
    dn_dh = (lat.n_eff(h_star * (1 + 1e-6)) - lat.n_eff(h_star * (1 - 1e-6))) / (2e-6 * h_star)
    h_tol = DELTA_NGB / dn_dh / h_star
    c.figure(f"lattice: H* = {h_star:.10g} (= {h_star / a:.6f} a) for N = 32; "
             f"rho_lattice(H*) - 1 = {rho_star - 1:.4e} (M4 discretisation error); "
             f"Delta N = 0.05 <=> |dH/H| <= {h_tol:.3e}")

    rho_err = np.abs(rho - 1.0)
    c.figure(f"max |rho - 1| = {rho_err.max():.4e}, mean rho - 1 = {np.mean(rho - 1):.4e}")
    c.check(rho_err.max() < 1e-3, f"max |rho - 1| = {rho_err.max():.4e} < 1e-3")

    n_lat = np.array([lat.n_eff(h) for h in H])
    rho_lat = np.array([mass * lat.kernel_sum(h) for h in H])
    dn = np.abs(n_lat - N_NGB)
    dh = np.abs(H / h_star - 1.0)
    c.figure(f"max |N_lattice(H_i) - 32| = {dn.max():.4e}; max |H_i/H* - 1| = {dh.max():.4e}; "
             f"H in [{H.min():.10g}, {H.max():.10g}]")
    c.check(dn.max() <= DELTA_NGB, f"max |N_lattice(H_i) - 32| = {dn.max():.4e} <= {DELTA_NGB}")
    c.check(dh.max() <= h_tol, f"max |H_i/H* - 1| = {dh.max():.4e} <= {h_tol:.3e}")
    d_rho = max_rel_diff(rho, rho_lat)
    c.check(d_rho < 1e-12, f"Density = lattice sum at own H_i: max rel diff {d_rho:.2e} < 1e-12")
    d_n = float(np.max(np.abs(nngb - n_lat)))
    c.check(d_n < 1e-10, f"NumberOfNeighbours = N_lattice(H_i): max diff {d_n:.2e} < 1e-10")
    c.finish()


if __name__ == "__main__":
    main()
