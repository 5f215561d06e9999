#!/usr/bin/env python3
"""Regression 3: ballistic drift of collisionless particles in a periodic non-cubic box.

1000 type-1 particles, uniformly placed in a periodic 2 x 1 x 0.5 box (BoxSize given in the
parameter file as three values and in the IC /Parameters/BoxSize), with random velocities of
up to 1.5 box sides per unit time on each axis. No gravity, no gas: the particles must move on
straight lines, x(t) = (x0 + v t) mod L. MaxSizeTimestep 0.01, TimeMax 1,
TimeBetSnapshot 0.25, TimeOfFirstSnapshot 0. The run is done on 1 and on 3 ranks.

Asserted:

* exit 0; snapshots 000..004 exist and nothing else, with Header/Time exactly 0, 0.25, 0.5,
  0.75, 1 (outputs end timeline segments, so the time is the output time itself, not a sum of
  steps);
* in every snapshot (each run), every particle (matched by ID) is at (x0 + v t) mod L within
  TOL = n_steps * 4 eps * L_max: each drift x += v dt rounds once in the add (<= eps |x| / 2
  <= eps L / 2) and once in v dt, and the wrap x - L floor(x / L) once more, so at most a few
  eps L per step, accumulated linearly over the steps (the measured error is printed);
  the comparison uses the nearest periodic image, and all coordinates lie in [0, L);
* the np1 and np3 runs give bit-for-bit identical Coordinates for every particle (the drift is
  per particle, so the rank count must not change a single bit);
* particles crossed the periodic boundaries (some unwrapped x0 + v t lie outside [0, L) on
  every axis);
* OutputDir holds info.txt and domain.txt; info.txt has one line per step (the step count is
  taken from the END line of stdout), with consecutive Sync-Point numbers, Systemstep never
  larger than MaxSizeTimestep and the last line at Time 1.
"""

from __future__ import annotations

import os
import re

import h5py
import numpy as np

from gadfly_testlib import (Checker, Runner, common_parser, data_lines, fresh_dir, setup_paths,
                            sorted_by_id, write_params)

BOX = np.array([2.0, 1.0, 0.5])
N_PART = 1000
TIMES = [0.0, 0.25, 0.5, 0.75, 1.0]
MAX_STEP = 0.01
EPS = np.finfo(np.float64).eps


def make_ics(path: str):
    from gadfly_ics import ICs, write_ics
    from gadfly_ics.ictypes import collisionless_fields
    rng = np.random.default_rng(2024)
    pos = rng.random((N_PART, 3)) * BOX
    pos = np.minimum(pos, np.nextafter(BOX, 0))  # stay inside [0, L)
    vel = (2.0 * rng.random((N_PART, 3)) - 1.0) * 1.5 * BOX
    write_ics(ICs(dim=3, box=BOX, particles={1: collisionless_fields(pos, 1.0 / N_PART, vel)}),
              path)
    return pos, vel


def read_type1(path: str):
    with h5py.File(path, "r") as f:
        t = float(f["Header"].attrs["Time"])
        g = f["PartType1"]
        ids, x = sorted_by_id(g["ParticleIDs"][:], g["Coordinates"][:])
    return t, ids, x


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    args = ap.parse_args()
    setup_paths(args.source_dir)
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "drift")
    x0, v = make_ics(ic)
    ids0 = np.arange(1, N_PART + 1, dtype=np.uint64)  # the writer numbers IDs 1..N in order
    runner = Runner(args)
    c = Checker("ballistic drift, 2 x 1 x 0.5 periodic box")

    coords = {}
    for n in (1, 3):
        out = os.path.join(work, f"np{n}", "output")
        os.makedirs(os.path.dirname(out))
        param = write_params(os.path.join(work, f"np{n}", "drift.param"), {
            "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": 1.0,
            "TimeBetSnapshot": 0.25, "TimeOfFirstSnapshot": 0.0, "MaxSizeTimestep": MAX_STEP,
            "BoxSize": list(BOX)})
        r = runner.run_ok(n, [param], work, log=os.path.join(work, f"np{n}", "gadfly.log"))
        m = re.search(r"END: reached TimeMax = \S+ after (\d+) steps", r.stdout)
        c.check(m is not None, f"np{n}: stdout has the END line")
        n_steps = int(m.group(1)) if m else -1

        snaps = sorted(f for f in os.listdir(out) if f.startswith("snapshot_"))
        expected = [f"snapshot_{k:03d}.hdf5" for k in range(len(TIMES))]
        c.check(snaps == expected, f"np{n}: snapshots {snaps} == {expected}")
        tol = max(n_steps, 1) * 4 * EPS * BOX.max()
        worst = 0.0
        coords[n] = []
        for k, t_want in enumerate(TIMES):
            path = os.path.join(out, expected[k])
            if not os.path.isfile(path):
                continue
            t, ids, x = read_type1(path)
            coords[n].append((ids, x))
            c.check(t == t_want, f"np{n} snapshot {k:03d}: Header/Time = {t!r} == {t_want!r}")
            c.check(np.array_equal(ids, ids0), f"np{n} snapshot {k:03d}: IDs 1..{N_PART}")
            c.check(bool(np.all((x >= 0) & (x < BOX))), f"np{n} snapshot {k:03d}: all x in [0, L)")
            want = np.mod(x0 + v * t_want, BOX)
            d = x - want
            d -= BOX * np.round(d / BOX)  # nearest periodic image
            err = float(np.abs(d).max())
            worst = max(worst, err)
            c.check(err <= tol, f"np{n} snapshot {k:03d}: max |x - (x0 + v t) mod L| = "
                                f"{err:.3e} <= {tol:.3e}")
        c.figure(f"np{n}: {n_steps} steps, max drift error {worst:.3e} "
                 f"({worst / (EPS * BOX.max()):.2f} eps L), tolerance {tol:.3e}")

        # Log files.
        for name in ("info.txt", "domain.txt"):
            c.check(os.path.isfile(os.path.join(out, name)), f"np{n}: {name} exists")
        if os.path.isfile(os.path.join(out, "info.txt")):
            lines = data_lines(os.path.join(out, "info.txt"))
            c.check(len(lines) == n_steps, f"np{n}: info.txt has {len(lines)} lines, "
                                           f"one per step ({n_steps})")
            parsed = [re.match(r"Sync-Point (\d+), Time: (\S+), Redshift: \S+, Systemstep: (\S+),",
                               l) for l in lines]
            ok = all(parsed)
            c.check(ok, f"np{n}: every info.txt line parses as 'Sync-Point N, Time: t, ...'")
            if ok:
                sync = [int(p.group(1)) for p in parsed]
                times = [float(p.group(2)) for p in parsed]
                steps = [float(p.group(3)) for p in parsed]
                c.check(sync == list(range(len(sync))), f"np{n}: Sync-Point 0..{len(sync) - 1}")
                c.check(max(steps) <= MAX_STEP, f"np{n}: largest Systemstep {max(steps):.6g} "
                                                f"<= MaxSizeTimestep {MAX_STEP}")
                c.check(times[-1] == 1.0 and all(np.diff(times) > 0),
                        f"np{n}: info.txt times increase to {times[-1]}")

    unwrapped = x0 + v * TIMES[-1]
    crossed = np.any((unwrapped < 0) | (unwrapped >= BOX), axis=1)
    per_axis = [int(np.count_nonzero((unwrapped[:, d] < 0) | (unwrapped[:, d] >= BOX[d])))
                for d in range(3)]
    c.figure(f"{int(crossed.sum())} of {N_PART} particles crossed a boundary by t = 1 "
             f"(per axis {per_axis})")
    c.check(min(per_axis) > 0, f"particles crossed the boundaries on every axis: {per_axis}")

    if len(coords.get(1, [])) == len(TIMES) and len(coords.get(3, [])) == len(TIMES):
        n_diff = sum(int(np.count_nonzero(a[1] != b[1])) for a, b in zip(coords[1], coords[3]))
        c.figure(f"np1 vs np3: {n_diff} coordinate values differ over {len(TIMES)} snapshots")
        c.check(n_diff == 0, "np1 and np3 Coordinates bit-for-bit identical in every snapshot")
    c.finish()


if __name__ == "__main__":
    main()
