#!/usr/bin/env python3
"""Compare Sod-tube snapshots of several runs (e.g. MFM and SPH) with the exact solution.

For every snapshot it prints the L1 errors of check_sod.py and two sharpness figures measured
on the binned profiles (bins of --bin-width/2 along x):

* contact width: the distance over which the density falls from 90% to 10% of the way from
  rho*_L to rho*_R around the contact (the exact solution has width 0);
* rarefaction-head width: the distance over which the density falls from 99% to 90% of the way
  from rho_L to rho*_L at the head of the rarefaction (exact: the head is a kink, so this is
  the width of the exact profile itself between those levels plus the smearing).

and plots density, velocity and pressure of all runs over the exact solution, with a zoom on
the rarefaction head and the contact (the default example, scripts/demo.sh, uses it).

    python3 scripts/compare_sod.py MFM=run/a/snapshot_003.hdf5 SPH=run/b/snapshot_003.hdf5 \
        --ics run/ics.hdf5 --plot out.png
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import check_sod  # noqa: E402
from gadfly_py import errors  # noqa: E402


def _width(c, y, hi_level, lo_level, x_from, x_to):
    """Distance between the last crossings of hi_level and lo_level in (x_from, x_to)."""
    sel = (c > x_from) & (c < x_to) & np.isfinite(y)
    c, y = c[sel], y[sel]
    if len(c) < 2:
        return math.nan

    def crossing(level):
        s = np.sign(y - level)
        idx = np.nonzero(s[1:] != s[:-1])[0]
        if len(idx) == 0:
            return math.nan
        i = idx[0]
        return float(c[i] + (level - y[i]) * (c[i + 1] - c[i]) / (y[i + 1] - y[i]))

    return abs(crossing(lo_level) - crossing(hi_level))


def sharpness(data) -> dict:
    """Contact and rarefaction-head widths of one run (see the module docstring)."""
    setup, t = data["setup"], data["t"]
    rs = setup.solver
    pos = setup.positions(t)
    x, rho = data["x"], data["rho"]
    bw = data["bin_width"] / 2
    out = {}
    if "contact" in pos:
        cx = pos["contact"]
        span = pos.get("right_shock", cx + 0.2) - cx
        edges = errors.bin_edges(cx - span, cx + span, bw)
        c, rb, nb = errors.binned_mean(x, rho, edges)
        a, b = rs.rho_star_l, rs.rho_star_r
        out["contact_width"] = _width(c, rb, a - 0.1 * (a - b), b + 0.1 * (a - b),
                                      cx - span, cx + span)
    head = pos.get("left_head")
    if head is not None:
        tail = pos.get("left_tail", head + 0.3)
        edges = errors.bin_edges(head - 0.5 * (tail - head), tail, bw)
        c, rb, nb = errors.binned_mean(x, rho, edges)
        a, b = setup.left[0], rs.rho_star_l
        # exact profile between the same levels, for reference
        xf = np.linspace(head - 0.5 * (tail - head), tail, 4001)
        er = setup.exact(xf, t)[0]
        lv_hi, lv_lo = a - 0.01 * (a - b), a - 0.10 * (a - b)
        out["head_width"] = _width(c, rb, lv_hi, lv_lo, xf[0], xf[-1])
        out["head_width_exact"] = _width(xf, er, lv_hi, lv_lo, xf[0], xf[-1])
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", metavar="LABEL=SNAPSHOT")
    ap.add_argument("--ics", help="IC file with /ICInfo (default: from the snapshot)")
    ap.add_argument("--bin-width", type=float, default=errors.SOD_BIN_WIDTH)
    ap.add_argument("--plot", metavar="OUT.png")
    args = ap.parse_args(argv)
    results = []
    for item in args.runs:
        label, _, path = item.partition("=")
        if not path:
            label, path = Path(item).parent.name, item
        m, data = check_sod.measure(path, ics=args.ics, bin_width=args.bin_width)
        m.update(sharpness(data))
        results.append((label, m, data))
    keys = ["l1_density", "l1_velocity", "l1_pressure", "contact_width", "head_width"]
    print("| run | " + " | ".join(keys) + " |")
    print("|---|" + "---|" * len(keys))
    for label, m, _ in results:
        print(f"| {label} | " + " | ".join(f"{m.get(k, math.nan):.4g}" for k in keys) + " |")
    if "head_width_exact" in results[0][1]:
        print(f"(exact profile between the head-width levels: "
              f"{results[0][1]['head_width_exact']:.4g})")
    if args.plot:
        plot(results, args.plot)
        print(f"plot: {args.plot}")
    return 0


def plot(results, out: str) -> None:
    from gadfly_py.plot import STYLE, plt
    _, _, d0 = results[0]
    setup, t = d0["setup"], d0["t"]
    pos = setup.positions(t)
    x_all = d0["x"]
    xf = np.linspace(float(np.min(x_all)), float(np.max(x_all)), 4000)
    er, eu, ep = setup.exact(xf, t)
    exact = {"rho": er, "u": eu, "P": ep}
    panels = [("rho", r"$\rho$", None), ("u", r"$v_x$", None), ("P", r"$P$", None),
              ("rho", r"$\rho$ (rarefaction head)", "head"), ("rho", r"$\rho$ (contact)",
                                                                  "contact")]
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 5, figsize=(19, 4.2))
        for ax, (key, label, zoom) in zip(axes, panels):
            ax.plot(xf, exact[key], "-", color="k", lw=1.2, label="exact")
            for k, (name, m, d) in enumerate(results):
                edges = errors.bin_edges(float(np.min(d["x"])), float(np.max(d["x"])),
                                         d["bin_width"] / (2 if zoom else 1))
                c, mb, nb = errors.binned_mean(d["x"], d[key], edges)
                ax.plot(c[nb > 0], mb[nb > 0], "o-", ms=2.5, lw=0.8, color=f"C{k}",
                        label=f"{name}: L1($\\rho$) {m['l1_density']:.3g}")
            if zoom == "head" and "left_head" in pos:
                h = pos["left_head"]
                ax.set_xlim(h - 0.15, h + 0.15)
                ax.set_ylim(0.85 * setup.solver.rho_star_l + 0.15 * setup.left[0],
                            1.04 * setup.left[0])
            if zoom == "contact" and "contact" in pos:
                cx = pos["contact"]
                ax.set_xlim(cx - 0.12, cx + 0.12)
            ax.set_xlabel("x")
            ax.set_ylabel(label)
        axes[0].legend(loc="best", fontsize=8)
        fig.suptitle(f"Sod tube, t = {t:.4g}: binned means against the exact solution")
        fig.tight_layout()
        fig.savefig(out, dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    sys.exit(main())
