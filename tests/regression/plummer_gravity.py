#!/usr/bin/env python3
"""Regression: a collisionless Plummer sphere in equilibrium under self-gravity.

10^4 type-1 particles (ics/gadfly_ics/gravity.py: Aarseth, Henon & Wielen 1974 sampling,
M = a = G = 1, truncated at 20 a), softening eps = 0.01 a, tree with quadrupoles and the
relative opening criterion (ErrTolForceAcc 0.0025), individual time steps from
sqrt(2 ErrTolIntAccuracy eps / |a|), ErrTolIntAccuracy 0.0025, run to t = 10 = 10 dynamical
times sqrt(a^3 / G M), on 1 and on 2 ranks.

Asserted (issue 11 targets):

* exit 0 on both rank counts, with the GRAVITY line in the log;
* the Lagrangian radii of 10, 50 and 90 % of the mass at t = 10 within 2 % of those of the ICs
  (an equilibrium does not evolve; with 10^4 particles the sampling noise of r_10 is ~1 %);
* the total energy K + W of energy.txt (W = 1/2 sum m phi from the tree) conserved to 1e-3
  over the run (individual steps conserve it only to integration accuracy, numerics.md 6.4);
* the initial virial ratio 2K/|W| within 3 % of 1 (the ICs are in equilibrium; 3 % allows for
  the sampling noise of K and the softening's change of W);
* OutputPotential 1 and OutputAcceleration 1 write the datasets Potential and Acceleration; at
  t = 0 they match a direct summation (scripts/gadfly_py/gravity.py, independent of the tree)
  at every 10th particle: 99th percentile of the relative acceleration error <= 3.2e-3 (the
  issue's target for ErrTolForceAcc 0.0025), potential within 1e-3 (monopole + quadrupole
  errors of the potential are smaller than those of the force).
"""

from __future__ import annotations

import os

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

N_PART = 10000
T_END = 10.0
FRACTIONS = [0.1, 0.5, 0.9]
EPS = 0.01  # SofteningComovingClass1


def radii(path: str) -> np.ndarray:
    from gadfly_py.gravity import lagrangian_radii
    with h5py.File(path, "r") as f:
        g = f["PartType1"]
        return lagrangian_radii(g["Coordinates"][:], g["Masses"][:], FRACTIONS)


def check_forces(c: Checker, path: str, tag: str) -> None:
    from gadfly_py.gravity import direct_accelerations, direct_potential
    with h5py.File(path, "r") as f:
        g = f["PartType1"]
        if not c.check("Potential" in g and "Acceleration" in g,
                       f"{tag}: snapshot 000 has Potential and Acceleration"):
            return
        order = np.argsort(g["ParticleIDs"][:])
        x, m = g["Coordinates"][:][order], g["Masses"][:][order]
        acc, pot = g["Acceleration"][:][order], g["Potential"][:][order]
    tg = np.arange(0, len(x), 10)
    a_ref = direct_accelerations(x, m, EPS, targets=tg)
    p_ref = direct_potential(x, m, EPS, targets=tg)
    err = np.linalg.norm(acc[tg] - a_ref, axis=1) / np.linalg.norm(a_ref, axis=1)
    p99, med = float(np.percentile(err, 99)), float(np.median(err))
    c.check(p99 <= 3.2e-3, f"{tag}: Acceleration vs direct sum: 99 % {p99:.2e} <= 3.2e-3 "
                           f"(median {med:.2e})")
    perr = float(np.max(np.abs(pot[tg] - p_ref) / np.abs(p_ref)))
    c.check(perr <= 1e-3, f"{tag}: Potential vs direct sum: max rel {perr:.2e} <= 1e-3")


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics
    from gadfly_ics.gravity import plummer_nbody_ics
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "plummer")
    write_ics(plummer_nbody_ics(npart=N_PART, seed=7), ic)
    runner = Runner(args)
    c = Checker("Plummer sphere in equilibrium, self-gravity")
    for n in (1, 2):
        out = os.path.join(work, f"np{n}", "output")
        os.makedirs(os.path.dirname(out))
        param = write_params(os.path.join(work, f"np{n}", "plummer.param"), {
            "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": T_END,
            "TimeBetSnapshot": T_END, "TimeOfFirstSnapshot": 0.0, "TimeBetStatistics": 0.5,
            "SelfGravityOn": 1, "GravityConstantInternal": 1.0,
            "SofteningComovingClass1": EPS, "ErrTolIntAccuracy": 0.0025,
            "MaxSizeTimestep": 0.05, "OutputPotential": 1, "OutputAcceleration": 1})
        r = runner.run_ok(n, [param], work, log=os.path.join(work, f"np{n}", "gadfly.log"),
                          timeout=1800)
        c.check("GRAVITY: tree with quadrupoles" in r.stdout, f"np{n}: GRAVITY line")
        s0, s1 = (os.path.join(out, f"snapshot_{k:03d}.hdf5") for k in (0, 1))
        if not (os.path.isfile(s0) and os.path.isfile(s1)):
            c.check(False, f"np{n}: snapshots 000 and 001 exist")
            continue
        check_forces(c, s0, f"np{n}")
        r0, r1 = radii(s0), radii(s1)
        for f, a, b in zip(FRACTIONS, r0, r1):
            c.check(abs(b / a - 1) <= 0.02,
                    f"np{n}: r_{int(f * 100)} {a:.4f} -> {b:.4f} at t = {T_END:g} "
                    f"({100 * (b / a - 1):+.2f} %, limit 2 %)")
        e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
        E0 = e[0, 1]
        drift = float(np.max(np.abs(e[:, 1] - E0)) / abs(E0))
        c.check(drift <= 1e-3, f"np{n}: max |E - E0| / |E0| = {drift:.2e} <= 1e-3")
        virial = 2 * e[0, 2] / abs(e[0, 8])
        c.check(abs(virial - 1) <= 0.03, f"np{n}: initial 2K/|W| = {virial:.4f} (1 within 3 %)")
        c.figure(f"np{n}: E0 = {E0:.6f}, energy drift {drift:.2e}, radii "
                 + ", ".join(f"{a:.4f}->{b:.4f}" for a, b in zip(r0, r1)))
    c.finish()


if __name__ == "__main__":
    main()
