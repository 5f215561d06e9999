#!/usr/bin/env python3
"""Regression (slow): the gas Zel'dovich pancake after its caustic, at z = 0.

numerics.md 8.10: the pancake of zeldovich.py (Einstein-de Sitter, 64 Mpc/h, caustic at
z_c = 1, from z = 100, T_i = 100 K at the mean density) as N^3 gas (default 32^3, PMGRID 64,
softening 64 kpc/h, EnergyEntropySwitch 1, MaxSizeTimestep 0.02 in ln a), with this build's
scheme, run to z = 0 on the given ranks. The reference is an independent 1D solution
(zeldovich_ref1d.py: a Lagrangian Godunov scheme with exact 1D gravity on 2048 mass cells,
exact to 1e-6 of the Zel'dovich solution before the caustic; its outer shock converges to
2.21 Mpc/h from the pancake's centre at z = 0).

Asserted at z = 0:

* the outer shock: the outermost shocked layer (the 99th percentile of |x| over particles whose
  entropy u / rho^(2/3) exceeds 100 times the adiabat's) within 2 dx of the reference's shock,
  dx the mean spacing of the unshocked gas just outside it along x (numerics.md: "outer shock
  positions within 2 dx");
* the shocked mass: the fraction of particles so heated within two lattice layers (2 / N) of
  the reference's shocked mass fraction;
* the cold gas stays adiabatic: every particle whose Lagrangian coordinate lies more than two
  layers outside the reference's shocked mass has u within 10 % of u_i (rho / rho_i)^(2/3)
  ((1 + z) / (1 + z_i))^2 (its own density), while the shocked gas is ten orders of magnitude
  hotter (~1e8 K against ~1e-2 K; numerics.md 8.10);
* no NaN, and 1 and 2 ranks agree on the shock to one layer.
"""

from __future__ import annotations

import math
import os

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

BOX = 64.0  # Mpc/h
Z_START, Z_C = 100.0, 1.0


def load(path: str):
    """x along the mode (Mpc/h, in [-L/2, L/2) about the pancake), rho / rho_bar, u, by ID."""
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        order = np.argsort(g["ParticleIDs"][:])
        x = g["Coordinates"][:, 0][order] / 1000.0
        rho = g["Density"][:][order]
        u = g["InternalEnergy"][:][order]
        mass = g["Masses"][:]
        a = float(f["Header"].attrs["Time"])
    rho_bar = float(np.sum(mass)) / (1000.0 * BOX) ** 3  # comoving mean (kpc/h units)
    x = np.where(x >= BOX / 2, x - BOX, x)
    return a, x, rho / rho_bar, u


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--np", type=int, nargs="+", default=[2], dest="ranks")
    ap.add_argument("--n", type=int, default=32, help="particles per side")
    ap.add_argument("--pmgrid", type=int, default=64)
    ap.add_argument("--ref-cells", type=int, default=2048, help="cells of the 1D reference")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics.cosmo import _lattice, write_cosmo_ics, zeldovich_ics
    from zeldovich_ref1d import pancake_1d

    work = fresh_dir(args.workdir)
    n_side = args.n
    ic = os.path.join(work, "pancake")
    write_cosmo_ics(zeldovich_ics(n=n_side, box=BOX, z_start=Z_START, z_c=Z_C), ic)
    q = _lattice(n_side, BOX, 0.5)[:, 0]
    q = np.where(q >= BOX / 2, q - BOX, q)  # Lagrangian x about the pancake
    with h5py.File(ic + ".hdf5", "r") as f:
        g = f["PartType0"]
        o = np.argsort(g["ParticleIDs"][:])
        u_i = g["InternalEnergy"][:][o]
        x_i = g["Coordinates"][:, 0][o] / 1000.0
    # The ICs' density is the Zel'dovich one: rho_i / rho_bar = 1 / (1 - amp cos(k q)).
    amp_i = (1 + Z_C) / (1 + Z_START)
    rho_i = 1.0 / (1.0 - amp_i * np.cos(2 * math.pi / BOX * q))
    del x_i

    ref = pancake_1d(n_cells=args.ref_cells, z_end=0.0, box=BOX, z_c=Z_C, z_i=Z_START)
    xr = np.where(ref["x"] >= BOX / 2, ref["x"] - BOX, ref["x"])
    qr = np.where(ref["q"] >= BOX / 2, ref["q"] - BOX, ref["q"])
    shock_ref = float(ref["shock_x"])
    outside = np.abs(xr) > shock_ref
    q_shock = float(np.min(np.abs(qr[outside])))  # Lagrangian |q| of the first unshocked cell
    shocked_fraction_ref = q_shock / (BOX / 2)
    rho_pre = float(np.interp(shock_ref + 0.5, np.sort(np.abs(xr[outside])),
                              ref["rho_over_mean"][outside][np.argsort(np.abs(xr[outside]))]))
    dx_pre = BOX / n_side / rho_pre
    runner = Runner(args)
    c = Checker(f"Zel'dovich pancake, gas, to z = 0 ({n_side}^3, PMGRID {args.pmgrid})")
    c.figure(f"reference: outer shock at |x| = {shock_ref:.3f} Mpc/h, shocked mass "
             f"{shocked_fraction_ref:.4f}, pre-shock density {rho_pre:.3f}, 2 dx = "
             f"{2 * dx_pre:.3f} Mpc/h")
    shocks = {}
    for n in args.ranks:
        d = os.path.join(work, f"np{n}")
        os.makedirs(d)
        param = write_params(os.path.join(d, "pancake.param"), {
            "InitCondFile": ic, "OutputDir": os.path.join(d, "output"),
            "ComovingIntegrationOn": 1, "TimeBegin": 1 / (1 + Z_START), "TimeMax": 1.0,
            "TimeOfFirstSnapshot": 1.0, "TimeBetSnapshot": 2.0, "TimeBetStatistics": 2.0,
            "Omega0": 1.0, "OmegaLambda": 0.0, "HubbleParam": 1.0, "SelfGravityOn": 1,
            "PMGRID": args.pmgrid, "SofteningComovingClass0": 64.0, "MaxSizeTimestep": 0.02,
            "EnergyEntropySwitch": 1})
        r = runner.run_ok(n, [param], d, log=os.path.join(d, "gadfly.log"), timeout=14000)
        steps = sum(1 for ln in r.stdout.splitlines() if ln.startswith("Step "))
        c.figure(f"np{n}: {steps} steps to z = 0")
        a, x, rho, u = load(os.path.join(d, "output", "snapshot_000.hdf5"))
        c.check(abs(a - 1) < 1e-12, f"np{n}: the last snapshot at a = {a}")
        c.check(bool(np.all(np.isfinite(u)) and np.all(np.isfinite(x))), f"np{n}: no NaN")
        z = 1 / a - 1
        adiabat = u_i * (rho / rho_i) ** (2.0 / 3.0) * ((1 + z) / (1 + Z_START)) ** 2
        ratio = u / adiabat
        shocked = ratio > 100
        frac = float(np.mean(shocked))
        shock = float(np.percentile(np.abs(x[shocked]), 99)) if shocked.any() else 0.0
        shocks[n] = shock
        c.check(abs(shock - shock_ref) <= 2 * dx_pre,
                f"np{n}: outer shock at |x| = {shock:.3f} Mpc/h, reference {shock_ref:.3f} "
                f"(within 2 dx = {2 * dx_pre:.3f})")
        c.check(abs(frac - shocked_fraction_ref) <= 2.0 / n_side,
                f"np{n}: shocked mass fraction {frac:.4f}, reference {shocked_fraction_ref:.4f} "
                f"(within {2.0 / n_side:.4f})")
        cold = np.abs(q) > q_shock + 2 * BOX / n_side
        dev = float(np.max(np.abs(ratio[cold] - 1))) if cold.any() else float("nan")
        t_factor = 1.0 / float(np.median(u[cold])) * float(np.median(u[shocked])) \
            if shocked.any() and cold.any() else float("nan")
        c.check(cold.any() and dev <= 0.1,
                f"np{n}: {int(cold.sum())} cold particles on their adiabat within {dev:.3f} "
                f"(<= 0.1); shocked gas {t_factor:.2e} times hotter (median u)")
    if len(shocks) == 2:
        s1, s2 = shocks.values()
        c.check(abs(s1 - s2) <= BOX / n_side / rho_pre,
                f"np1 vs np2: shocks at {s1:.3f} and {s2:.3f} Mpc/h (within one layer)")
    c.finish()


if __name__ == "__main__":
    main()
