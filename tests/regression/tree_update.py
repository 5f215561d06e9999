#!/usr/bin/env python3
"""Regression: the gravity tree kept between rebuilds (TreeDomainUpdateFrequency) gives the run
of a tree rebuilt at every sync point.

The Plummer sphere of plummer_gravity.py (10^4 particles, eps = 0.01, ErrTolForceAcc 0.0025,
individual steps in 4 bins) run to t = 1 (one dynamical time) three times:

  f0      TreeDomainUpdateFrequency 0: a new tree (and a domain exchange) at every sync point;
  f01np1  TreeDomainUpdateFrequency 0.1 (the default) on 1 rank;
  f01np2  the same on 2 ranks.

Asserted:

* the key acts: f0 builds a tree at every force computation and refreshes none; f01 refreshes
  the tree at the small steps (refreshes > 0) and builds fewer trees than f0;
* the rebuild schedule does not depend on the rank count (it is decided from global counts):
  f01np1 and f01np2 build and refresh the same number of times;
* the physics is the same: each run conserves K + W to 1e-4 over the run (f0 measured 3.3e-5;
  the Plummer regression's limit is 1e-3 over ten times as long), and the f01 energies stay
  within 1e-6 of f0's at every statistics time (measured 7e-10: a refreshed tree's forces are
  as accurate as a new one's, unit.test_gravity, and differ from them only within the force
  error of the few particles of the small steps);
* the Lagrangian radii of 10, 50 and 90 % of the mass at t = 1 agree with f0's within 0.5 %
  (the runs separate only through those force differences, amplified by the chaos of the
  N-body problem over one dynamical time; measured < 1e-5 %).
"""

from __future__ import annotations

import os
import re

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

N_PART = 10000
T_END = 1.0
EPS = 0.01
FRACTIONS = [0.1, 0.5, 0.9]
TREES = re.compile(r"(\d+) tree builds and (\d+) refreshes")
RUNS = (("f0", 0.0, 2), ("f01np1", 0.1, 1), ("f01np2", 0.1, 2))


def radii(path: str) -> np.ndarray:
    from gadfly_py.gravity import lagrangian_radii
    with h5py.File(path, "r") as f:
        g = f["PartType1"]
        return lagrangian_radii(g["Coordinates"][:], g["Masses"][:], FRACTIONS)


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics
    from gadfly_ics.gravity import plummer_nbody_ics
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "plummer")
    write_ics(plummer_nbody_ics(npart=N_PART, seed=7), ic)
    runner = Runner(args)
    c = Checker("gravity tree kept between rebuilds")
    trees, energy, lagr = {}, {}, {}
    for name, freq, n in RUNS:
        out = os.path.join(work, name, "output")
        os.makedirs(os.path.dirname(out))
        param = write_params(os.path.join(work, name, "plummer.param"), {
            "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": T_END,
            "TimeBetSnapshot": T_END, "TimeOfFirstSnapshot": T_END, "TimeBetStatistics": 0.1,
            "SelfGravityOn": 1, "GravityConstantInternal": 1.0,
            "SofteningComovingClass1": EPS, "ErrTolIntAccuracy": 0.0025,
            "MaxSizeTimestep": 0.05, "TreeDomainUpdateFrequency": freq})
        r = runner.run_ok(n, [param], work, log=os.path.join(work, name, "gadfly.log"),
                          timeout=900)
        m = TREES.search(r.stdout)
        if not c.check(m is not None, f"{name}: GRAVITY totals line with builds and refreshes"):
            continue
        trees[name] = (int(m.group(1)), int(m.group(2)))
        e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
        energy[name] = e[:, 1]
        drift = float(np.max(np.abs(e[:, 1] - e[0, 1])) / abs(e[0, 1]))
        c.check(drift <= 1e-4, f"{name}: max |E - E0| / |E0| = {drift:.2e} <= 1e-4")
        snap = os.path.join(out, "snapshot_000.hdf5")
        if c.check(os.path.isfile(snap), f"{name}: snapshot at t = {T_END:g}"):
            lagr[name] = radii(snap)
        c.figure(f"{name}: {trees[name][0]} builds, {trees[name][1]} refreshes, "
                 f"energy drift {drift:.2e}")
    if "f0" in trees:
        b0, r0 = trees["f0"]
        c.check(r0 == 0, f"f0: no refresh with TreeDomainUpdateFrequency 0 ({r0})")
        for name in ("f01np1", "f01np2"):
            if name not in trees:
                continue
            b, r = trees[name]
            c.check(r > 0 and b < b0, f"{name}: {r} refreshes > 0 and {b} builds < f0's {b0}")
            if name in energy and len(energy[name]) == len(energy["f0"]):
                d = float(np.max(np.abs(energy[name] - energy["f0"])) / abs(energy["f0"][0]))
                c.check(d <= 1e-6, f"{name}: energies within {d:.2e} <= 1e-6 of f0's")
            else:
                c.check(False, f"{name}: as many statistics times as f0")
            if name in lagr and "f0" in lagr:
                dev = np.abs(lagr[name] / lagr["f0"] - 1)
                c.check(float(dev.max()) <= 5e-3,
                        f"{name}: Lagrangian radii within {100 * dev.max():.3f} % <= 0.5 % of f0's")
    if "f01np1" in trees and "f01np2" in trees:
        c.check(trees["f01np1"] == trees["f01np2"],
                f"same rebuild schedule on 1 and 2 ranks: {trees['f01np1']} and {trees['f01np2']}")
    c.finish()


if __name__ == "__main__":
    main()
