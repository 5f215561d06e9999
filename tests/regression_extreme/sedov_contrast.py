#!/usr/bin/env python3
"""Sedov-Taylor blast with an energy contrast of 1e8 against its surroundings, MFM 2D/3D.

ICs: ``make_ics.py sedov --dim D --n N --p0 P0`` with P0 chosen so that the injected
particles' u is ``--contrast`` (1e8) times the ambient one (gadfly_ics.extreme.
sedov_p0_for_contrast: 2D, n = 64, E = 1 on 16 particles: u_inj = 256, u_0 = 2.56e-6,
P0 = 1.71e-6). MaxSizeTimestep = t_end: the cold ambient is free to take the longest steps,
so the time bins spread and the wake-up has to catch every particle the shock reaches.

Asserts, besides the common checks of extreme_common (no negative u: positivity of rho, P, u
in every snapshot; energy to round-off unless a counted safeguard fired):

* shock radius (scripts/check_sedov.py: radius of the maximum of the binned density) within
  ``--max-radius-error-h`` smoothing lengths of the Sedov-Taylor R_s (numerics.md 8.2 target:
  max(1 H, 0.02 R_s)) and ``--max-radius-error`` relative;
* the peak density at least ``--min-peak-density`` (rho_2 = 4: smoothed over ~2 H);
* figures agree between rank counts to ``--rank-rtol``.
"""

from __future__ import annotations

import os

from extreme_common import (Checker, base_params, compare_ranks, executable, extreme_parser,
                            ic_path, plot_path, run_and_check, setup_paths, write_summary)

KEYS = ("R_exact", "R_peak", "radius_error", "radius_error_h", "edge_error", "peak_density",
        "l1_density", "shock_scatter")


def main() -> None:
    ap = extreme_parser(__doc__.splitlines()[0])
    ap.add_argument("--dim", type=int, choices=(2, 3), default=2)
    ap.add_argument("--n", type=int, default=64)
    ap.add_argument("--contrast", type=float, default=1e8)
    ap.add_argument("--t-end", type=float, default=0.06)
    ap.add_argument("--max-radius-error", type=float, default=0.06)
    ap.add_argument("--max-radius-error-h", type=float, default=1.0)
    ap.add_argument("--min-peak-density", type=float, default=2.5)
    ap.add_argument("--rank-rtol", type=float, default=1e-6)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics.extreme import sedov_p0_for_contrast
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "check_sedov", os.path.join(args.source_dir, "scripts", "check_sedov.py"))
    cs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cs)
    exe = executable(args, args.dim)
    tag = f"sedov{args.dim}d_contrast{args.contrast:g}"
    chk = Checker(tag)
    p0 = sedov_p0_for_contrast(args.contrast, args.dim, args.n)
    ic = ic_path(args.source_dir, args.workdir, "ics", "sedov", "--dim", str(args.dim),
                 "--n", str(args.n), "--p0", repr(p0))
    import h5py
    with h5py.File(ic + ".hdf5", "r") as f:
        info = dict(f["ICInfo"].attrs)
    contrast = (info["InjectedU"] + info["U0"]) / info["U0"]
    chk.check(abs(contrast / args.contrast - 1) < 1e-9,
              f"ICs: u_inj / u_0 = {contrast:.6g} (asked {args.contrast:g}); P0 = {p0:.4g}")
    p = base_params(ic, args.t_end, n_snap=2)
    by_rank = {}
    for np_ in args.ranks:
        run = run_and_check(args, chk, exe, np_, args.workdir, f"np{np_}", p, ic, v_typ=1.0)
        res = cs.check(run["snap"], plot_path=plot_path(args, f"extreme_{tag}.png")
                       if np_ == args.ranks[0] else None)
        m = res.measured
        run.update({k: m[k] for k in KEYS if k in m})
        by_rank[np_] = run
        tg = f"np{np_}"
        chk.figure(f"{tg}: " + " ".join(f"{k}={m[k]:.4g}" for k in KEYS if k in m))
        chk.check(m["radius_error"] <= args.max_radius_error,
                  f"{tg}: |R_peak / R_s - 1| = {m['radius_error']:.4f} <= "
                  f"{args.max_radius_error:g}")
        chk.check(m.get("radius_error_h", 1e9) <= args.max_radius_error_h,
                  f"{tg}: |R_peak - R_s| / H = {m.get('radius_error_h', float('nan')):.3f} <= "
                  f"{args.max_radius_error_h:g}")
        chk.check(m["peak_density"] >= args.min_peak_density,
                  f"{tg}: peak density {m['peak_density']:.3f} >= {args.min_peak_density:g}")
    compare_ranks(chk, tag, by_rank, ("R_peak", "peak_density", "l1_density", "min_u"),
                  args.rank_rtol)
    write_summary(args.summary, {"case": tag, "p0": p0, "contrast": contrast, "runs": by_rank})
    chk.finish()


if __name__ == "__main__":
    main()
