#!/usr/bin/env python3
"""Density images of a Rayleigh-Taylor run (numerics.md 8.7) at t = 1, 2, 3.

Reads the snapshots of a run's output directory (tests/regression/rayleigh_taylor.py writes
them to <workdir>/output), picks the one nearest each requested time, and draws the particles
coloured by their density (snapshot ``Density``; the frozen walls y < 0.1, y > 0.9 included,
drawn paler) in the 0.5 x 1 box, one panel per time, with the bubble tip of the light tracer
marked if --n-boundary and --light-ids are given (or read from the run's summary JSON).

    build/venv/bin/python scripts/plot_rayleigh_taylor.py RUN/output --scheme mfm \
        [--summary RUN/summary.json] [--times 1 2 3] [--out docs/images/rayleigh_taylor_mfm.png]
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load(path):
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        ids = g["ParticleIDs"][:].astype(np.int64)
        x = g["Coordinates"][:]
        rho = g["Density"][:] if "Density" in g else None
        m = g["Masses"][:]
        return float(f["Header"].attrs["Time"]), ids, x, rho, m


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdir", help="output directory of the run (snapshot_*.hdf5)")
    ap.add_argument("--scheme", default="mfm", help="name used in the image file (mfm, sph)")
    ap.add_argument("--times", type=float, nargs="+", default=[1.0, 2.0, 3.0])
    ap.add_argument("--summary", default="", help="the driver's --summary JSON (ID ranges)")
    ap.add_argument("--out", default="", help="image file (default docs/images/"
                                               "rayleigh_taylor_<scheme>.png)")
    ap.add_argument("--title", default="")
    args = ap.parse_args()
    sys.path.insert(0, os.path.join(ROOT, "ics"))
    from gadfly_ics.rayleigh_taylor import bubble_tip

    snaps = sorted(glob.glob(os.path.join(args.outdir, "snapshot_*.hdf5")))
    if not snaps:
        raise SystemExit(f"no snapshot_*.hdf5 in {args.outdir}")
    stimes = []
    for s in snaps:
        with h5py.File(s, "r") as f:
            stimes.append(float(f["Header"].attrs["Time"]))
    stimes = np.array(stimes)
    picks = []
    for t in args.times:
        k = int(np.argmin(np.abs(stimes - t)))
        if abs(stimes[k] - t) > 0.05:
            print(f"no snapshot at t = {t:g} (nearest {stimes[k]:g}); panel skipped")
            continue
        picks.append(k)
    if not picks:
        raise SystemExit("none of the requested times has a snapshot")
    summ = json.load(open(args.summary)) if args.summary else {}
    nb = summ.get("n_boundary")
    light_ids = summ.get("light_ids")

    fig, axes = plt.subplots(1, len(picks), figsize=(2.6 * len(picks) + 0.8, 5.0),
                             squeeze=False, constrained_layout=True)
    sc = None
    for ax, k in zip(axes[0], picks):
        t, ids, x, rho, m = load(snaps[k])
        if rho is None:
            raise SystemExit(f"{snaps[k]} has no Density field")
        npart = len(ids)
        size = max(0.2, 1.5e5 / npart)  # markers about one light-fluid spacing across
        wall = (ids <= nb) if nb else np.zeros(npart, bool)
        sc = ax.scatter(x[~wall, 0], x[~wall, 1], c=rho[~wall], s=size, lw=0, cmap="viridis",
                        vmin=0.9, vmax=2.1, rasterized=True)
        if wall.any():
            ax.scatter(x[wall, 0], x[wall, 1], c=rho[wall], s=size, lw=0, cmap="viridis",
                       vmin=0.9, vmax=2.1, alpha=0.35, rasterized=True)
        if nb and light_ids:
            fl = ~wall
            light = (ids >= light_ids[0]) & (ids <= light_ids[1])
            tip, spike, _ = bubble_tip(x[fl, 0], x[fl, 1], m[fl], light[fl])
            ax.axhline(tip, color="w", lw=0.8, ls="--")
            ax.axhline(spike, color="k", lw=0.8, ls=":")
            ax.set_xlabel(f"x   (tip {tip:.3f})")
        else:
            ax.set_xlabel("x")
        ax.set_xlim(0, 0.5)
        ax.set_ylim(0, 1)
        ax.set_aspect("equal")
        ax.set_title(f"t = {t:g}")
    axes[0][0].set_ylabel("y")
    fig.colorbar(sc, ax=axes[0].tolist(), label="density", shrink=0.8)
    if args.title:
        fig.suptitle(args.title)
    out = args.out or os.path.join(ROOT, "docs", "images", f"rayleigh_taylor_{args.scheme}.png")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=150)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
