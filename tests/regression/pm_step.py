#!/usr/bin/env python3
"""Regression: TreePM's own long-range step (numerics.md 6.3, GADGET-2's PM step).

A 16^3 dark-matter LCDM box (`make_ics.py cosmo --n 16 --box 50`, 2LPT at z = 49, Planck 2015)
run with TreePM (PMGRID 32) to z = 4 on 2 ranks, twice: MaxRMSDisplacementFac 0.25 (the default)
and 0.005. The mesh force is computed only where a PM step ends (every particle is synchronised
there) and paid by its own half-kicks; the short-range steps nest inside it.

Asserted:

* the log counts fewer mesh computations than steps at the default (the PM step is longer than
  the shortest particle steps: measured 129 and 133), more with MaxRMSDisplacementFac 0.005
  than with 0.25 (the key acts: 221 mesh computations, one per step), and at least one PM step
  per MaxSizeTimestep of ln a (at 0.25 GADGET-2's displacement rule does not bind in such a box:
  MaxSizeTimestep sets the PM step, as in GADGET);
* the two runs agree: the rms difference of the final positions below 1e-3 of the mean spacing
  and of the velocities below 3e-3 of their rms (measured 2.0e-5 and 3.1e-4; the smaller factor
  is the more accurate, so the difference measures the PM step's error at the default);
* the progress lines and the snapshot stay consistent (a = 0.2 at the end, no NaN).

A third run of the default sets SofteningMaxPhysClass1 5 (kpc/h physical, against 100 comoving):
from a = 0.05 the comoving softening is 5 / a, so the log says so and the gravitational step
criterion, on a smaller softening, takes more steps (measured 149 against 133).
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, write_params

A_BEGIN, A_END = 0.02, 0.2
MAX_DLNA = 0.025


def state(path: str):
    with h5py.File(path, "r") as f:
        g = f["PartType1"]
        o = np.argsort(g["ParticleIDs"][:])
        return g["Coordinates"][:][o], g["Velocities"][:][o], float(f["Header"].attrs["Time"])


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--np", type=int, default=2)
    args = ap.parse_args()
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "box")
    subprocess.run([sys.executable, os.path.join(args.source_dir, "ics", "make_ics.py"), "cosmo",
                    "--n", "16", "--box", "50", "-o", ic, "-q"], check=True)
    runner = Runner(args)
    c = Checker("TreePM's own PM step")
    runs = {}
    for fac, max_phys in ((0.25, 0.0), (0.005, 0.0), (0.25, 5.0)):
        d = os.path.join(work, f"fac{fac}_maxphys{max_phys}")
        os.makedirs(d)
        param = write_params(os.path.join(d, "box.param"), {
            "InitCondFile": ic, "OutputDir": os.path.join(d, "output"),
            "ComovingIntegrationOn": 1, "TimeBegin": A_BEGIN, "TimeMax": A_END,
            "TimeOfFirstSnapshot": A_END, "TimeBetSnapshot": 2.0, "TimeBetStatistics": 2.0,
            "Omega0": 0.3089, "OmegaLambda": 0.6911, "OmegaBaryon": 0.0486,
            "HubbleParam": 0.6774, "SelfGravityOn": 1, "PMGRID": 32,
            "SofteningComovingClass1": 100.0, "MaxSizeTimestep": MAX_DLNA,
            "MaxRMSDisplacementFac": fac, "SofteningMaxPhysClass1": max_phys})
        r = runner.run_ok(args.np, [param], d, log=os.path.join(d, "gadfly.log"), timeout=1200)
        steps = sum(1 for ln in r.stdout.splitlines() if ln.startswith("Step "))
        m = re.search(r"GRAVITY PM: (\d+) mesh force computations", r.stdout)
        pm = int(m.group(1)) if m else -1
        x, v, a = state(os.path.join(d, "output", "snapshot_000.hdf5"))
        runs[fac, max_phys] = (steps, pm, x, v)
        c.figure(f"MaxRMSDisplacementFac {fac}, SofteningMaxPhysClass1 {max_phys}: {steps} "
                 f"steps, {pm} mesh computations")
        if max_phys > 0:
            c.check("COSMOLOGY: type 1 softens at 100 comoving, at most 5 physical" in r.stdout
                    and "from a = 0.05" in r.stdout, "the log gives the physical maximum")
            c.check(steps > runs[0.25, 0.0][0],
                    f"SofteningMaxPhysClass1 5: {steps} steps > {runs[0.25, 0.0][0]} without it")
            continue
        c.check(abs(a - A_END) < 1e-12 and bool(np.all(np.isfinite(x)) and np.all(np.isfinite(v))),
                f"fac {fac}: snapshot at a = {a}, finite")
        c.check(pm >= math.log(A_END / A_BEGIN) / MAX_DLNA,
                f"fac {fac}: {pm} mesh computations >= ln(a1/a0) / MaxSizeTimestep = "
                f"{math.log(A_END / A_BEGIN) / MAX_DLNA:.0f}")
    (s1, p1, x1, v1), (s2, p2, x2, v2) = runs[0.25, 0.0], runs[0.005, 0.0]
    c.check(0 < p1 < s1, f"default: {p1} mesh computations < {s1} steps")
    c.check(p2 > p1, f"MaxRMSDisplacementFac 0.005: {p2} mesh computations > {p1} at 0.25")
    box = 50000.0
    d = x1 - x2
    d -= box * np.rint(d / box)
    ex = float(np.sqrt(np.mean(np.sum(d ** 2, axis=1)))) / (box / 16)
    ev = float(np.sqrt(np.mean(np.sum((v1 - v2) ** 2, axis=1)) / np.mean(np.sum(v2 ** 2, axis=1))))
    c.check(ex <= 1e-3, f"positions: rms difference {ex:.2e} of the mean spacing <= 1e-3")
    c.check(ev <= 3e-3, f"velocities: rms difference {ev:.2e} of their rms <= 3e-3")
    c.finish()


if __name__ == "__main__":
    main()
