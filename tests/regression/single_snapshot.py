#!/usr/bin/env python3
"""Regression 4: TimeMax = TimeBegin with gas writes exactly one snapshot and exits 0.

A 8^3 gas lattice (periodic unit box) is run on --np ranks with TimeMax = TimeBegin in three
flavours of the output schedule:

  at-begin    TimeBegin 0,   TimeOfFirstSnapshot 0 (an output due at TimeBegin)
  default     TimeBegin 0.3, TimeOfFirstSnapshot not given (defaults to TimeBegin)
  after-max   TimeBegin 0.3, TimeOfFirstSnapshot 1 (no output due: the GADGET-2 style final
              snapshot at TimeMax is the only one)

Asserted for each: exit status 0; OutputDir holds exactly one snapshot, snapshot_000.hdf5, and
no temporary (.tmp) file; stdout reports one SNAPSHOT line; Header/Time == TimeBegin exactly;
PartType0 holds Density and SmoothingLength for all 512 particles, finite and > 0, with Density
within 1e-2 of 1 (a loose sanity bound: the lattice test checks the value itself).
"""

from __future__ import annotations

import os

import h5py
import numpy as np

from gadfly_testlib import (Checker, Runner, base_params, common_parser, fresh_dir, setup_paths,
                            write_params)

CASES = {
    "at-begin": dict(TimeBegin=0.0, TimeMax=0.0, TimeOfFirstSnapshot=0.0),
    "default": dict(TimeBegin=0.3, TimeMax=0.3, TimeOfFirstSnapshot=None),
    "after-max": dict(TimeBegin=0.3, TimeMax=0.3, TimeOfFirstSnapshot=1.0),
}


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--np", type=int, default=2)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import lattice_ics, write_ics

    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "lattice")
    write_ics(lattice_ics(dim=3, n=8), ic)
    runner = Runner(args)
    c = Checker(f"TimeMax = TimeBegin, {args.np} rank(s)")
    for name, times in CASES.items():
        run_dir = fresh_dir(os.path.join(work, name))
        out = os.path.join(run_dir, "output")
        p = base_params(ic, out, TimeBegin=times["TimeBegin"], TimeMax=times["TimeMax"])
        if times["TimeOfFirstSnapshot"] is None:
            del p["TimeOfFirstSnapshot"]
        else:
            p["TimeOfFirstSnapshot"] = times["TimeOfFirstSnapshot"]
        param = write_params(os.path.join(run_dir, "run.param"), p)
        r = runner.run(args.np, [param], run_dir, log=os.path.join(run_dir, "gadfly.log"))
        c.check(r.returncode == 0, f"{name}: exit status {r.returncode} == 0")
        files = sorted(os.listdir(out)) if os.path.isdir(out) else []
        snaps = [f for f in files if f.startswith("snapshot")]
        tmps = [f for f in files if "tmp" in f]
        c.check(snaps == ["snapshot_000.hdf5"], f"{name}: snapshots in OutputDir {snaps}")
        c.check(not tmps, f"{name}: no temporary files left {tmps}")
        n_lines = sum(1 for l in r.stdout.splitlines() if l.startswith("SNAPSHOT:"))
        c.check(n_lines == 1, f"{name}: {n_lines} SNAPSHOT line(s) on stdout")
        path = os.path.join(out, "snapshot_000.hdf5")
        if not os.path.isfile(path):
            continue
        with h5py.File(path, "r") as f:
            t = float(f["Header"].attrs["Time"])
            c.check(t == times["TimeBegin"], f"{name}: Header/Time = {t!r} == TimeBegin")
            g = f["PartType0"]
            have = all(k in g for k in ("Density", "SmoothingLength"))
            c.check(have, f"{name}: PartType0 has Density and SmoothingLength")
            if not have:
                continue
            rho, H = g["Density"][:], g["SmoothingLength"][:]
            good = len(rho) == len(H) == 512 and np.all(np.isfinite(rho) & (rho > 0)) and \
                np.all(np.isfinite(H) & (H > 0))
            c.check(good, f"{name}: 512 finite positive Density and SmoothingLength values")
            err = float(np.abs(rho - 1).max())
            c.figure(f"{name}: Time {t}, max |rho - 1| = {err:.3e}, H in [{H.min():.5g}, {H.max():.5g}]")
            c.check(err < 1e-2, f"{name}: max |rho - 1| = {err:.3e} < 1e-2")
    c.finish()


if __name__ == "__main__":
    main()
