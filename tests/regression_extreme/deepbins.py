#!/usr/bin/env python3
"""Deep time-bin hierarchy: a 1D hot dense core in a very cold, sparse medium, MFM, with more
than 20 time bins occupied at once (CFL steps spanning a factor 2^21).

ICs: ``make_ics.py deepbins`` (periodic unit box, equal masses: 64 core particles with
u = 1 spaced 1e4 times closer than the ambient ones (density 1e4), a transition zone on each
side in which the spacing grows by 1.25 and u falls geometrically per particle, and the
ambient at rho = 1, u = 1e-8; the CFL steps C dx / c of core and ambient differ by 1e8).
TimeMax = MaxSizeTimestep = 0.1 (2^20.6 core steps): the ambient sits in the top bin
(bin 60, a single step over the whole run), the core in bin 39. The core explodes into the
ambient; every particle the blast reaches must be woken (numerics.md 5.5: the signal-speed
criterion, and the neighbour bin rule) and pays its pair fluxes over the exact pair intervals
(B-exact, numerics.md 5.4).

Asserts, besides the common checks of extreme_common (finite, positive; mass, momentum;
energy bounded by the measured value if a u-floor / dual-energy event fired):

* at some step the progress line shows at least ``--min-bins`` occupied bins (n in
  "bins=lo..hi (n)") and a span hi - lo >= ``--min-span``;
* wake-ups happened (sum of "woken=" >= ``--min-woken``);
* mirror symmetry about x = 1/2: max |rho(x) - rho(1 - x)| / rho over the particle pairs
  <= ``--max-asymmetry``, a regression guard on the measured 3e-4 (the problem is symmetric
  and a 1-ulp perturbation of the positions moves the result by 4e-10 only: the scheme's
  own asymmetry, docs/extremes.md; the round-off target 1e-8 is the known-failure test
  extreme.deepbins1d.mirror_symmetry);
* figures agree between rank counts (``--rank-rtol``).
"""

from __future__ import annotations

import re

import numpy as np

from extreme_common import (Checker, base_params, compare_ranks, executable, extreme_parser,
                            ic_path, plot_path, run_and_check, setup_paths, write_summary)


def measure(snap: str):
    from gadfly_py.snapshot import read_snapshot
    g = read_snapshot(snap).gas
    x = np.asarray(g["Coordinates"])[:, 0]
    o = np.argsort(x)
    x, rho = x[o], np.asarray(g["Density"])[o]
    v, u = np.asarray(g["Velocities"])[o, 0], np.asarray(g["InternalEnergy"])[o]
    asym = float(np.max(np.abs(rho - rho[::-1]) / rho))
    asym_u = float(np.max(np.abs(u - u[::-1]) / u))
    xs = float(np.max(np.abs((x - 0.5) + (x[::-1] - 0.5))))
    # blast front: outermost particle moving faster than 1e-3 of the largest speed
    moving = np.abs(v) > 1e-3 * np.max(np.abs(v))
    front = float(np.max(np.abs(x[moving] - 0.5))) if np.any(moving) else 0.0
    return {"asymmetry_rho": asym, "asymmetry_u": asym_u, "asymmetry_x": xs, "front": front,
            "max_speed": float(np.max(np.abs(v)))}, (x, rho, v, u)


def bin_history(out: str):
    """(time, lowest bin, highest bin, occupied bins) per sync point from timebins.txt."""
    rows, cur = [], None
    with open(f"{out}/timebins.txt") as f:
        for line in f:
            m = re.match(r"Sync-Point (\d+), Time: (\S+),", line)
            if m:
                if cur:
                    rows.append(cur)
                cur = [float(m.group(2)), []]
                continue
            m = re.search(r"bin=\s*(\d+)\s+(\d+)", line)
            if m and cur is not None and int(m.group(2)) > 0:
                cur[1].append(int(m.group(1)))
    if cur:
        rows.append(cur)
    return [(t, min(b), max(b), len(set(b))) for t, b in rows if b]


def plot(run, data, info, path):
    from gadfly_py.plot import STYLE, plt
    hist = bin_history(run["out"])
    t = np.array([h[0] for h in hist])
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 2, figsize=(12, 4.2))
        ax = axes[0]
        ax.fill_between(t, [h[1] for h in hist], [h[2] for h in hist], step="post",
                        color="C0", alpha=0.3, label="lowest..highest occupied bin")
        ax.step(t, [h[3] for h in hist], where="post", color="C1", label="occupied bins n")
        ax.axhline(20, color="0.5", ls=":", lw=1)
        ax.set_xscale("symlog", linthresh=float(t[1]) if len(t) > 1 else 1e-7)
        ax.set_xlim(0, float(t[-1]))
        ax.set_xlabel("t")
        ax.set_ylabel("time bin")
        ax.set_title(f"time bins ({run['steps']} steps, {run['woken']} wake-ups)")
        ax.legend(loc="center left")
        x, rho, v, u = data
        ax = axes[1]
        ax.semilogy(x, rho, ".", ms=2, label=r"$\rho$")
        ax.semilogy(x, u, ".", ms=2, label="u")
        ax.semilogy(x, np.abs(v) + 1e-12, ".", ms=2, label="|v|")
        ax.set_xlabel("x")
        ax.set_title(f"state at t = {info['t_end']:g}")
        ax.legend(loc="best")
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)


def main() -> None:
    ap = extreme_parser(__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=0.1)
    ap.add_argument("--min-bins", type=int, default=20)
    ap.add_argument("--min-span", type=int, default=19)
    ap.add_argument("--min-woken", type=int, default=1)
    ap.add_argument("--max-asymmetry", type=float, default=3e-3)
    ap.add_argument("--rank-rtol", type=float, default=1e-4)
    ap.add_argument("--ic-args", nargs="*", default=[], help="extra make_ics.py deepbins options")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, 1)
    tag = "deepbins1d"
    chk = Checker(tag)
    ic = ic_path(args.source_dir, args.workdir, "ics", "deepbins", *args.ic_args)
    import h5py
    with h5py.File(ic + ".hdf5", "r") as f:
        info = dict(f["ICInfo"].attrs)
        n_total = int(f["Header"].attrs["NumPart_Total"][0])
    chk.figure(f"ICs: {n_total} particles, core {info['NCore']} (spacing "
               f"{info['SpacingCore']:.3g}, u {info['UCore']:g}), ramp 2 x {info['NRamp']}, "
               f"ambient {info['NAmbient']} (spacing {info['SpacingAmbient']:.3g}, u "
               f"{info['UAmbient']:g}); CFL-step ratio ambient/core {info['StepRatio']:.3g}")
    # One snapshot, at t_end: output times split the integer time line (bin 60 = the
    # interval to the next output), so a single output interval gives the deepest hierarchy.
    p = base_params(ic, args.t_end, n_snap=1)
    by_rank = {}
    for np_ in args.ranks:
        run = run_and_check(args, chk, exe, np_, args.workdir, f"np{np_}", p, ic, v_typ=1.0)
        m, data = measure(run["snap"])
        run.update(m)
        by_rank[np_] = run
        tg = f"np{np_}"
        at = run["max_bins_at"]
        deep = [h for h in bin_history(run["out"]) if h[3] >= args.min_bins]
        run["deep_steps"] = len(deep)
        run["deep_until"] = max(h[0] for h in deep) if deep else 0.0
        chk.figure(f"{tg}: most bins at step {at[0]} (t = {at[1]:.3g}): bins {at[2]}..{at[3]}; "
                   f"{run['deep_steps']} sync points with >= {args.min_bins} bins, the last at t = "
                   f"{run['deep_until']:.3g}; "
                   f"{run['woken']} wake-ups in {run['woken_steps']} of {run['steps']} steps; "
                   f"blast front |x - 1/2| = {m['front']:.4f}, max |v| {m['max_speed']:.3g}; "
                   f"mirror asymmetry rho {m['asymmetry_rho']:.2e}, u {m['asymmetry_u']:.2e}, x "
                   f"{m['asymmetry_x']:.2e}")
        chk.check(run["max_bins"] >= args.min_bins,
                  f"{tg}: up to {run['max_bins']} time bins occupied at once >= {args.min_bins}")
        chk.check(run["max_bin_span"] >= args.min_span,
                  f"{tg}: bin span hi - lo up to {run['max_bin_span']} >= {args.min_span} "
                  f"(step ratio 2^{run['max_bin_span']})")
        chk.check(run["woken"] >= args.min_woken,
                  f"{tg}: wake-ups happened: {run['woken']} >= {args.min_woken}")
        chk.check(m["asymmetry_rho"] <= args.max_asymmetry,
                  f"{tg}: mirror symmetry, max |rho(x) - rho(1-x)| / rho = "
                  f"{m['asymmetry_rho']:.2e} <= {args.max_asymmetry:g} (regression guard)")
        if np_ == args.ranks[0] and args.plot_dir:
            plot(run, data, {"t_end": args.t_end}, plot_path(args, f"extreme_{tag}.png"))
    compare_ranks(chk, tag, by_rank, ("front", "max_speed", "min_u", "max_rho"),
                  args.rank_rtol)
    write_summary(args.summary, {"case": tag, "runs": by_rank})
    chk.finish()


if __name__ == "__main__":
    main()
