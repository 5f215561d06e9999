#!/usr/bin/env python3
"""Regression 2: the density loop gives the same answer on 1, 2 and 3 MPI ranks.

Three steps, registered as separate ctest tests chained with fixtures:

  ics      write the ICs: a Poisson-sampled Plummer clump (``plummer --method random``, 5000
           gas particles, isolated) or a perturbed 16^3 lattice (periodic unit box)
  run      run gadfly on --np ranks into <workdir>/np<N> (TimeMax = TimeBegin)
  compare  compare the np1, np2, np3 snapshots particle by particle (matched by ID)

Asserted by ``compare``: the three snapshots hold the same set of IDs, and Density and
SmoothingLength of every particle agree to 1e-10 relative. Why 1e-10: on different rank counts
the neighbour contributions arrive in a different order (local tree vs. imported from other
ranks), so each kernel sum of ~50 terms differs by a few ulp, ~1e-15 relative; the h solver then
takes the same iteration path and converges to the same H up to the same round-off. A
different path (a convergence test decided differently, a neighbour missed across a domain
boundary) changes H by a Newton step of order DeltaN / (3 N) ~ 5e-4, and rho by as much, so
1e-10 separates round-off from a real difference by five orders of magnitude.
"""

from __future__ import annotations

import os

import numpy as np

from gadfly_testlib import (Checker, Runner, base_params, common_parser, fresh_dir,
                            max_rel_diff, setup_paths, sorted_by_id, write_params)

RANKS = (1, 2, 3)
TOL = 1e-10  # see the module docstring


def make_ics(kind: str, path: str) -> None:
    from gadfly_ics import perturbed_lattice_ics, plummer_ics, write_ics
    if kind == "plummer":
        ics = plummer_ics(npart=5000, method="random", seed=42)
    elif kind == "lattice":
        ics = perturbed_lattice_ics(amplitude=0.2, dim=3, n=16, box=1.0, seed=7)
    else:
        raise SystemExit(f"unknown IC kind {kind!r}")
    write_ics(ics, path)


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("step", choices=("ics", "run", "compare"))
    ap.add_argument("--ics", required=True, choices=("plummer", "lattice"))
    ap.add_argument("--np", type=int, default=1)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    work = os.path.abspath(args.workdir)
    ic = os.path.join(work, "ics")

    if args.step == "ics":
        fresh_dir(work)
        make_ics(args.ics, ic)
        print(f"wrote {ic}.hdf5")
        return

    if args.step == "run":
        run_dir = fresh_dir(os.path.join(work, f"np{args.np}"))
        out = os.path.join(run_dir, "output")
        param = write_params(os.path.join(run_dir, "run.param"), base_params(ic, out))
        Runner(args).run_ok(args.np, [param], run_dir, log=os.path.join(run_dir, "gadfly.log"))
        print(f"{args.ics}: run on {args.np} rank(s) wrote {out}/snapshot_000.hdf5")
        return

    from gadfly_py.snapshot import read_snapshot
    c = Checker(f"rank independence, {args.ics}")
    data = {}
    for n in RANKS:
        path = os.path.join(work, f"np{n}", "output", "snapshot_000.hdf5")
        if not c.check(os.path.isfile(path), f"np{n} snapshot exists: {path}"):
            c.finish()
        g = read_snapshot(path).gas
        data[n] = sorted_by_id(g["ParticleIDs"], g["Density"], g["SmoothingLength"])
    ids1, rho1, h1 = data[1]
    c.figure(f"{len(ids1)} gas particles; rho in [{rho1.min():.4g}, {rho1.max():.4g}], "
             f"H in [{h1.min():.4g}, {h1.max():.4g}]")
    c.check(len(np.unique(ids1)) == len(ids1), "np1 IDs are unique")
    for n in RANKS[1:]:
        ids, rho, h = data[n]
        same = len(ids) == len(ids1) and np.array_equal(ids, ids1)
        c.check(same, f"np{n} holds the same {len(ids1)} IDs as np1 (has {len(ids)})")
        if not same:
            continue
        d_rho = max_rel_diff(rho, rho1)
        d_h = max_rel_diff(h, h1)
        n_diff = int(np.count_nonzero(rho != rho1))
        c.figure(f"np{n} vs np1: max rel diff Density {d_rho:.3e}, SmoothingLength {d_h:.3e} "
                 f"({n_diff} particles not bit-identical in Density)")
        c.check(d_rho <= TOL, f"np{n} vs np1 Density: {d_rho:.3e} <= {TOL:g}")
        c.check(d_h <= TOL, f"np{n} vs np1 SmoothingLength: {d_h:.3e} <= {TOL:g}")
    c.finish()


if __name__ == "__main__":
    main()
