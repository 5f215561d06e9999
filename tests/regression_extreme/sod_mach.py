#!/usr/bin/env python3
"""Sod tube at shock Mach 1000 (numerics.md 8.1, Mach-parametrised variant), 1D MFM.

ICs: ``make_ics.py sod --dim 1 --npart N --mach M`` (periodic tube [0, 2], dense side
[0, 1), equal masses, density ratio 8, gamma 5/3; P_R from the shock relations: 1.56e-7
for Mach 1000, a pressure ratio of 6.4e6). Runs to t = 0.15 on every rank count.

Asserts, besides the common checks of extreme_common (finite, positive rho/P/u, counters,
mass, momentum, energy to round-off unless a safeguard fired):

* the Mach number of the exact solution is the one asked for (the ICs are right);
* the shock position (scripts/check_sod.py: where the binned pressure crosses
  (P* + P_R)/2) within ``--max-shock-offset`` of the exact one (default 2 post-shock
  spacings, numerics.md 8.1), the plateau P*, u* within ``--max-plateau-error``;
* the figures agree between rank counts to ``--rank-rtol``.
"""

from __future__ import annotations

import os

from extreme_common import (Checker, base_params, compare_ranks, executable, extreme_parser,
                            ic_path, plot_path, run_and_check, setup_paths, write_summary)


def main() -> None:
    ap = extreme_parser(__doc__.splitlines()[0])
    ap.add_argument("--npart", type=int, default=900, help="particles (a multiple of 9)")
    ap.add_argument("--mach", type=float, default=1000.0)
    ap.add_argument("--t-end", type=float, default=0.15)
    ap.add_argument("--max-shock-offset", type=float, default=None,
                    help="|shock_x - exact| (default: 2 post-shock spacings)")
    ap.add_argument("--max-plateau-error", type=float, default=0.02)
    ap.add_argument("--rank-rtol", type=float, default=1e-6)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_py.riemann import shock_mach
    exe = executable(args, 1)
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        "check_sod", os.path.join(args.source_dir, "scripts", "check_sod.py"))
    cs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(cs)
    work = os.path.abspath(args.workdir)
    tag = f"sod1d_mach{args.mach:g}"
    chk = Checker(tag)
    ic = ic_path(args.source_dir, work, "ics", "sod", "--dim", "1", "--npart",
                 str(args.npart), "--mach", repr(args.mach))
    p = base_params(ic, args.t_end, n_snap=3)
    by_rank = {}
    for np_ in args.ranks:
        name = f"np{np_}"
        run = run_and_check(args, chk, exe, np_, work, name, p, ic, v_typ=1.0)
        res = cs.check(run["snap"], plot_path=plot_path(args, f"extreme_{tag}.png")
                       if np_ == args.ranks[0] else None)
        m = dict(res.measured)
        run.update({k: m[k] for k in ("shock_x", "shock_offset", "contact_offset", "p_star",
                                      "p_star_exact", "p_star_error", "u_star",
                                      "u_star_exact", "u_star_error", "l1_density",
                                      "l1_velocity", "l1_pressure", "P_R")})
        by_rank[np_] = run
    r = by_rank[args.ranks[0]]
    left, right = (1.0, 0.0, 1.0), (0.125, 0.0, r["P_R"])
    mach = shock_mach(left, right, 5.0 / 3.0)
    chk.check(abs(mach / args.mach - 1) < 1e-6,
              f"exact solution: right shock Mach {mach:.6g} (asked {args.mach:g}); P_R = "
              f"{r['P_R']:.4e}, P_L/P_R = {1 / r['P_R']:.3g}")
    # post-shock spacing: right spacing 8 dx_L compressed by (gamma+1)/(gamma-1) = 4
    dx_post = 8.0 / (8 * args.npart // 9) / 4.0
    lim = args.max_shock_offset if args.max_shock_offset is not None else 2 * dx_post
    for np_, r in by_rank.items():
        chk.figure(f"np{np_}: shock at {r['shock_x']:.5f} (offset {r['shock_offset']:+.2e}), "
                   f"contact offset {r['contact_offset']:+.2e}, P* {r['p_star']:.5g} (exact "
                   f"{r['p_star_exact']:.5g}), u* {r['u_star']:.5g} (exact "
                   f"{r['u_star_exact']:.5g}), L1 rho {r['l1_density']:.3g} v "
                   f"{r['l1_velocity']:.3g} P {r['l1_pressure']:.3g}")
        chk.check(abs(r["shock_offset"]) <= lim, f"np{np_}: |shock offset| "
                  f"{abs(r['shock_offset']):.2e} <= {lim:.3g} (2 post-shock spacings)")
        chk.check(max(r["p_star_error"], r["u_star_error"]) <= args.max_plateau_error,
                  f"np{np_}: plateau P*, u* errors {r['p_star_error']:.2e}, "
                  f"{r['u_star_error']:.2e} <= {args.max_plateau_error:g}")
    compare_ranks(chk, tag, by_rank, ("shock_x", "p_star", "u_star", "l1_density",
                                      "min_u", "min_rho"), args.rank_rtol)
    write_summary(args.summary, {"case": tag, "mach": mach, "runs": by_rank})
    chk.finish()


if __name__ == "__main__":
    main()
