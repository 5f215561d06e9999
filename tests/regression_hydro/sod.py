#!/usr/bin/env python3
"""Sod shock tube (numerics.md 8.1) against the exact Riemann solution, 1D or 3D SPH.

ICs: ``ics/make_ics.py sod`` (periodic tube [0, 2], dense side [0, 1), equal masses, density
ratio 8, gamma 5/3); standard states (rho, P) = (1, 1) | (0.125, 0.1), or P_R chosen for a
shock Mach number (``--mach``). Each size in ``--sizes`` (1D: total particles, a multiple
of 9; 3D: particles across the tube on the dense side) runs to ``--t-end`` (0.15) on every
rank count of ``--ranks`` (1 2), and scripts/check_sod.py measures, in the 0.70 < x < 1.40
window that the waves of the interface at x = 1 cross:

* binned L1 of rho, v_x, P (bins of 1/64; units rho_L, u*, P_L) -> ``--max-l1-*``
  (applied at the finest size);
* per-particle L1 (l1p_*, no binning error): with three or more sizes, the convergence
  rate p of l1p_density ~ N^-p (N = particles per unit length) -> ``--rate-range``;
* conservation (hydro_common): masses bitwise, momentum to round-off, energy < 1e-3;
* rank agreement: every error of the np2 run equals the np1 one to 1e-4 relative.
"""

from __future__ import annotations

import json
import os

from hydro_common import (Checker, assert_particle_agreement, assert_rank_agreement,
                          check_conservation, conservation,
                          executable, final_snapshot, fit_rate, hydro_parser, load_checker,
                          make_ics, run_case, run_params)
from gadfly_testlib import setup_paths

ERR_KEYS = ("l1_density", "l1_velocity", "l1_pressure", "l1p_density", "l1p_velocity",
            "l1p_pressure", "p_star_error", "u_star_error", "left_star_p_error",
            "left_star_u_error", "right_star_p_error", "right_star_u_error")


def star_states(snap: str, setup_mod) -> dict:
    """Mean P and v_x in the middle 60 % of the left star region (rarefaction tail to contact)
    and of the right one (contact to shock) of the interface at x = 1, relative to P*, u*.
    Unlike the checker's p_star (a median over both), these separate the two sides."""
    from gadfly_py.checktools import gas_state
    from gadfly_py.snapshot import read_snapshot
    sn = read_snapshot(snap)
    st = setup_mod.setup_from_snapshot(sn)
    gs = gas_state(sn, st.gamma)
    x, v, P = gs["pos"][:, 0], gs["vel"][:, 0], gs["P"]
    pos, rs = st.positions(sn.time), st.solver
    out = {}
    for side, a, b in (("left", pos["left_tail"], pos["contact"]),
                       ("right", pos["contact"], pos["right_shock"])):
        w = b - a
        sel = (x > a + 0.2 * w) & (x < b - 0.2 * w)
        out[f"{side}_star_p_error"] = float(abs(P[sel].mean() / rs.p_star - 1.0))
        out[f"{side}_star_u_error"] = float(abs(v[sel].mean() / rs.u_star - 1.0))
    return out


def main() -> None:
    ap = hydro_parser(__doc__.splitlines()[1])
    ap.add_argument("--dim", type=int, choices=(1, 3), default=3)
    ap.add_argument("--sizes", type=int, nargs="+", required=True)
    ap.add_argument("--mach", type=float, default=None, help="shock Mach number (default: Sod)")
    ap.add_argument("--t-end", type=float, default=0.15)
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="extra gadfly parameter (e.g. DesNumNgb=32)")
    ap.add_argument("--max-l1-density", type=float)
    ap.add_argument("--max-l1-velocity", type=float)
    ap.add_argument("--max-l1-pressure", type=float)
    ap.add_argument("--max-plateau-error", type=float)
    ap.add_argument("--rate-range", type=float, nargs=2, metavar=("LO", "HI"),
                    help="allowed convergence rate of l1p_density (needs >= 3 sizes)")
    ap.add_argument("--max-energy", type=float, default=1e-3)
    ap.add_argument("--summary", default="", help="write the figures as JSON here")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, args.dim)
    cs = load_checker(args.source_dir, "check_sod")
    work = os.path.abspath(args.workdir)
    os.makedirs(work, exist_ok=True)
    extra = dict(kv.split("=", 1) for kv in args.param)
    tag0 = f"sod{args.dim}d" + (f"_mach{args.mach:g}" if args.mach else "_std")
    chk = Checker(tag0)
    summary = {"case": tag0, "sizes": {}}
    finest = {}
    for n in args.sizes:
        ic = os.path.join(work, f"ics_{n}")
        opts = ["--dim", str(args.dim), "--npart" if args.dim == 1 else "--n-dense", str(n)]
        if args.mach:
            opts += ["--mach", str(args.mach)]
        make_ics(args.source_dir, "sod", ic, *opts)
        # particles per unit length on the dense side
        n_lin = (8 * n // 9) if args.dim == 1 else 4 * n
        by_rank, snaps = {}, {}
        for np_ in args.ranks:
            name = f"n{n}_np{np_}"
            p = run_params(ic, "", args.t_end, 1.0, args.t_end, args.t_end / 15, **extra)
            run = run_case(args, exe, np_, work, name, p)
            snap = final_snapshot(run["out"])
            plot = None
            if args.plot_dir and np_ == args.ranks[0]:
                os.makedirs(args.plot_dir, exist_ok=True)
                plot = os.path.join(args.plot_dir, f"{tag0}_n{n}.png")
            res = cs.check(snap, plot_path=plot)
            m = dict(res.measured)
            m.update(star_states(snap, cs))
            c = conservation(run["out"], ic, v_typ=m["u_star_exact"])
            m.update(c)
            m.update({k: run[k] for k in ("steps", "updates", "woken", "wall")})
            print(f"  measured {name}: " + " ".join(
                f"{k}={m[k]:.4g}" for k in ERR_KEYS + ("energy_rel", "momentum_rel")))
            check_conservation(chk, name, c, args.max_energy)
            by_rank[np_] = m
            snaps[np_] = snap
        if args.rank_atol:  # statistical agreement (3D MFM): L1 relative, star errors absolute
            assert_rank_agreement(chk, f"n{n}", by_rank, [k for k in ERR_KEYS if "star" not in k],
                                  args.rank_rtol)
            assert_rank_agreement(chk, f"n{n} star states", by_rank,
                                  [k for k in ERR_KEYS if "star" in k], 0.0, args.rank_atol)
        else:
            assert_rank_agreement(chk, f"n{n}", by_rank, ERR_KEYS, args.rank_rtol)
        assert_particle_agreement(chk, f"n{n}", snaps, args.particle_rtol)
        m1 = by_rank[args.ranks[0]]
        summary["sizes"][n] = {"n_per_length": n_lin, **{k: m1[k] for k in
                               ERR_KEYS + ("energy_rel", "momentum_rel", "steps", "updates",
                                           "wall", "shock_offset", "contact_offset",
                                           "p_star", "p_star_exact")},
                               # the checker's contact blip and post-shock oscillation
                               # (numerics.md 8.1 targets 5 % and 2 %), when measured
                               **{k: m1[k] for k in ("plateau_p_dev", "plateau_u_dev")
                                  if k in m1}}
        finest = m1
    ns = list(args.sizes)
    tag = f"n{ns[-1]}"
    for key, lim in (("l1_density", args.max_l1_density), ("l1_velocity", args.max_l1_velocity),
                     ("l1_pressure", args.max_l1_pressure),
                     ("p_star_error", args.max_plateau_error)):
        if lim is not None:
            chk.check(finest[key] <= lim, f"{tag}: {key} = {finest[key]:.4g} <= {lim:g}")
    if len(ns) >= 2:
        nl = [summary["sizes"][n]["n_per_length"] for n in ns]
        for key in ("l1p_density", "l1p_pressure", "l1p_velocity", "l1_density"):
            rate = fit_rate(nl, [summary["sizes"][n][key] for n in ns])
            summary[f"rate_{key}"] = rate
            chk.figure(f"convergence rate of {key} ~ N^-p over N = {nl}: p = {rate:.3f}")
        if args.rate_range:
            lo, hi = args.rate_range
            r = summary["rate_l1p_density"]
            chk.check(lo <= r <= hi, f"convergence rate of l1p_density p = {r:.3f} in [{lo}, {hi}]")
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1, default=float)
    chk.finish()


if __name__ == "__main__":
    main()
