#!/usr/bin/env python3
"""Regression: Rayleigh-Taylor instability, H15 set-up after Abel (2011) (numerics.md 8.7).

2D box 0.5 x 1 (periodic in x; gadfly's boxes are periodic on every axis, so also in y, where the
frozen boundary layers y < 0.1 and y > 0.9 are the walls and keep the live fluid from seeing
across y = 0 = 1), gamma = 1.4, ExternalAcceleration 0 -0.5 0, rho1 = 1 below rho2 = 2 with the
tanh-like interface of width 0.025, hydrostatic P, single-mode v_y seed
(ics/gadfly_ics/rayleigh_taylor.py).  The walls are IDs 1..N_b of the ICs and are held with
FrozenParticleIDMin 1 / FrozenParticleIDMax N_b; the light-fluid tracer is the ID range of the
fluid that was at y < 1/2 at t = 0.  --nx x --ny (default 64 x 128) is the resolution in the
light fluid; snapshots at t = 0, 1, 2 (and 3 if --t-end >= 3), DesNumNgb the build's default.
The build given by --gadfly (a 2D build, e.g. build/mfm-2d/gadfly or build/sph-2d/gadfly)
decides the scheme.

Asserted:

* exit 0; energy conserved to 1 % of |E0|: either E = K + U + W (energy.txt column 2, W
  including sum m (-g . x)) on the rows at the snapshot times (full sync points), or E plus the
  kinetic energy A that the frozen walls absorbed (gadfly's "FROZEN: ... absorbed kinetic
  energy A in total" line; only the total at the end is printed) at t-end.  The engine's two
  schemes differ here (December 2026): MFM removes A from E (E + A constant to 3e-5 of E0 at
  64 x 128, while E alone drifts by 2.1 % by t = 2: the walls next to the periodic seam
  y = 0 = 1 and below the heavy fluid take kicks that are then removed; rayleigh_taylor.py,
  "Seam"), SPH keeps E to 5e-6 although it reports A = 9 % of E0 by t = 3.  Both figures are
  printed and go to --summary (energy_rel_raw, energy_rel = with A);
* the frozen walls did not move (IDs 1..N_b bitwise at their IC positions, zero velocity);

Reported, and with --summary written to JSON: the bubble-tip height at t = 2 (per column of
width 1/32 the highest y where the mass-weighted mean of the light tracer in cells of height
0.01 still reaches 50 %, maximised over the columns; bubble_tip in rayleigh_taylor.py), the
spike tip, the energy error and the released potential energy.

``--compare A.json B.json`` (a separate mode: no run, no other arguments needed, the core ctest
ones are ignored) asserts that the two summaries' bubble tips at t = 2 agree within 5 %
(numerics.md 8.7: 64 x 128 against 128 x 256).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time

import h5py
import numpy as np

from gadfly_testlib import (Checker, Runner, add_param_option, common_parser, extra_params,
                            fresh_dir, setup_paths, write_params)

TIP_TOL = 0.05
ENERGY_TOL = 0.01


def compare(paths) -> None:
    summaries = []
    for p in paths:
        with open(p) as f:
            summaries.append(json.load(f))
    a, b = summaries
    c = Checker("Rayleigh-Taylor convergence of the bubble tip at t = 2")
    ta, tb = a["tip_t2"], b["tip_t2"]
    rel = abs(ta - tb) / max(abs(tb), 1e-300)
    for s in (a, b):
        c.figure(f"{s.get('nx')}x{s.get('ny')} ({s.get('scheme', '?')}): tip {s['tip_t2']:.4f}, "
                 f"spike {s.get('spike_t2', float('nan')):.4f}")
    c.check(rel <= TIP_TOL,
            f"bubble tips at t = 2 differ by {100 * rel:.2f} % <= {100 * TIP_TOL:g} %")
    rise = abs((ta - 0.5) - (tb - 0.5)) / max(abs(tb - 0.5), 1e-300)
    c.figure(f"rise above the initial interface y = 1/2: {ta - 0.5:.4f} vs {tb - 0.5:.4f} "
             f"({100 * rise:.1f} % apart; not asserted)")
    c.finish()


def read_snapshot(path: str):
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        ids = g["ParticleIDs"][:].astype(np.int64)
        out = {"t": float(f["Header"].attrs["Time"]), "ids": ids,
               "x": g["Coordinates"][:], "v": g["Velocities"][:], "m": g["Masses"][:]}
        if "Density" in g:
            out["rho"] = g["Density"][:]
    order = np.argsort(out["ids"], kind="stable")
    for k in ("ids", "x", "v", "m", "rho"):
        if k in out:
            out[k] = out[k][order]
    return out


def main() -> None:
    if "--compare" in sys.argv:
        ap = argparse.ArgumentParser(description="compare two Rayleigh-Taylor summaries")
        ap.add_argument("--compare", nargs=2, required=True, metavar=("A.json", "B.json"))
        # the core ctest arguments (--gadfly, --workdir, ...) are accepted and ignored
        compare(ap.parse_known_args()[0].compare)
        return
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--nx", type=int, default=64)
    ap.add_argument("--ny", type=int, default=128)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--np", type=int, default=1, dest="ranks")
    ap.add_argument("--summary", default="", help="JSON file with the t = 2 bubble tip etc.")
    ap.add_argument("--seam", type=float, default=0.0,
                    help="blend zone of the walls across y = 0 = 1 (rayleigh_taylor.py; 0 = none)")
    ap.add_argument("--timeout", type=float, default=7200.0, help="limit of the run in s")
    add_param_option(ap)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics
    from gadfly_ics.rayleigh_taylor import bubble_tip, rayleigh_taylor_ics
    work = fresh_dir(args.workdir)
    ics = rayleigh_taylor_ics(nx=args.nx, ny=args.ny, seam=args.seam)
    info = ics.info
    nb = int(info["NBoundary"])
    ic = os.path.join(work, "rt")
    write_ics(ics, ic)
    out = os.path.join(work, "output")
    times = [t for t in (0.0, 1.0, 2.0, 3.0) if t <= args.t_end + 1e-12]
    if args.t_end not in times:
        times.append(args.t_end)
    listing = os.path.join(work, "outputs.txt")
    with open(listing, "w") as f:
        f.write("".join(f"{t:.17g}\n" for t in times))
    param = write_params(os.path.join(work, "rayleigh_taylor.param"), {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": args.t_end,
        "OutputListOn": 1, "OutputListFilename": listing, "TimeBetStatistics": 0.05,
        "GammaAdiabatic": 1.4, "ExternalAcceleration": [0.0, -0.5, 0.0],
        "FrozenParticleIDMin": 1, "FrozenParticleIDMax": nb, **extra_params(ap, args)})
    t0 = time.time()
    r = Runner(args).run_ok(args.ranks, [param], work, log=os.path.join(work, "gadfly.log"),
                            timeout=args.timeout)
    wall = time.time() - t0
    hm = re.search(r"HYDRO:\s*(\w+)", r.stdout)
    scheme = hm.group(1) if hm else "?"
    c = Checker(f"Rayleigh-Taylor {args.nx}x{args.ny}, {len(ics.particles[0]['Masses'])} "
                f"particles, to t = {args.t_end:g}, {args.ranks} rank(s)")
    c.figure(f"run time {wall:.1f} s wall ({scheme} build {args.gadfly})")

    e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
    synced = [int(np.argmin(np.abs(e[:, 0] - t))) for t in times]
    e0 = e[0, 1]
    de = float(np.max(np.abs(e[synced, 1] - e0)) / abs(e0))
    dw = float(e[0, 8] - e[synced[-1], 8])
    m = re.search(r"FROZEN: the frozen particles absorbed kinetic energy\s+(\S+)",
                  r.stdout + r.stderr)
    absorbed = float(m.group(1)) if m else None
    what0 = f"(E0 = {e0:.6f}: K {e[0, 2]:.5f}, U {e[0, 3]:.5f}, W {e[0, 8]:.5f})"
    if absorbed is not None:
        de_acc = float(abs(e[synced[-1], 1] + absorbed - e0) / abs(e0))
        c.figure(f"A_frozen = {absorbed:.4e} ({absorbed / abs(e0):.2e} of |E0|); "
                 f"|E + A_frozen - E0| / |E0| = {de_acc:.2e} at t = {e[synced[-1], 0]:g}")
        # MFM removes A from E (E + A constant to ~1e-5 of E0), SPH keeps E although it
        # reports A: whichever bookkeeping holds must conserve to the tolerance.
        best = min(de, de_acc)
        c.check(best <= ENERGY_TOL,
                f"energy: max |E - E0| / |E0| = {de:.2e} at the snapshot times, |E + A_frozen - "
                f"E0| / |E0| = {de_acc:.2e} at t-end; the smaller {best:.2e} <= {ENERGY_TOL:g} "
                f"{what0}")
    else:
        de_acc = best = de
        c.check(de <= ENERGY_TOL, f"max |E - E0| / |E0| = {de:.2e} <= {ENERGY_TOL:g} at the "
                                  f"snapshot times {what0} (no FROZEN line in the output)")
    c.figure(f"at t = {e[synced[-1], 0]:g}: E - E0 = {e[synced[-1], 1] - e0:+.3e}, potential "
             f"energy released W0 - W = {dw:+.3e}, K = {e[synced[-1], 2]:.3e}, U - U0 = "
             f"{e[synced[-1], 3] - e[0, 3]:+.3e}")

    snap0 = read_snapshot(os.path.join(out, "snapshot_000.hdf5"))
    summary = {"nx": args.nx, "ny": args.ny, "npart": int(len(snap0["m"])), "ranks": args.ranks,
               "scheme": scheme, "run_time_s": wall, "energy_rel": best, "energy_rel_raw": de,
               "energy_rel_with_frozen": de_acc,
               "frozen_absorbed": absorbed, "seam": args.seam, "released_W": dw,
               "n_boundary": nb, "light_ids": [info["LightIDMin"], info["LightIDMax"]],
               "heavy_ids": [info["HeavyIDMin"], info["HeavyIDMax"]]}
    for k, t_want in enumerate(times):
        s = read_snapshot(os.path.join(out, f"snapshot_{k:03d}.hdf5"))
        wall_p = s["ids"] <= nb
        if k > 0:
            moved = float(np.max(np.abs(s["x"][wall_p] - snap0["x"][wall_p])))
            vmax = float(np.max(np.abs(s["v"][wall_p])))
            c.check(moved == 0.0 and vmax == 0.0,
                    f"t = {s['t']:g}: frozen walls (IDs 1..{nb}) max displacement {moved:.2e}, "
                    f"max |v| {vmax:.2e} (both 0)")
        fl = ~wall_p
        light = (s["ids"] >= info["LightIDMin"]) & (s["ids"] <= info["LightIDMax"])
        tip, spike, _ = bubble_tip(s["x"][fl, 0], s["x"][fl, 1], s["m"][fl], light[fl])
        c.figure(f"t = {s['t']:g}: bubble tip y = {tip:.4f}, spike tip y = {spike:.4f}")
        summary[f"tip_t{t_want:g}"] = tip
        summary[f"spike_t{t_want:g}"] = spike
    if "tip_t2" not in summary:
        c.figure("no t = 2 snapshot: --t-end < 2, no tip for --compare")
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1)
    c.finish()


if __name__ == "__main__":
    main()
