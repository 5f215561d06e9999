#!/usr/bin/env python3
"""Toro's test 2, the "123" near-vacuum double rarefaction, 1D MFM.

ICs: ``make_ics.py toro123`` (rho = 1, P = 0.4, v = -2 for x < 1 | v = +2 beyond, gamma 1.4,
equal masses, uniform spacing, periodic tube [0, 2]): the double rarefaction opens at
x = 1 (exact star state P* = 0.00189, rho* = 0.0219, v* = 0); the periodic wrap makes the
colliding problem (v = +2 | -2: two shocks, P* = 5.63, rho* = 4.26) at x = 0. Runs to
t = 0.15 (Toro's end time) on every rank count; exact solution: scripts/gadfly_py
riemann.periodic_tube_solution.

Asserts, besides the common checks of extreme_common (positivity of rho, P, u in every
snapshot: the point of the test):

* near-vacuum reached but kept positive: 0 < min rho (|x - 1| < 0.1) <= ``--max-min-density``
  (a tenth of rho_0), within a factor ``--min-density-factor`` of the exact 0.0219;
* the rarefaction fans: per-particle L1 of rho, v, P in the window 1 +- (2.75 t + 0.1) (units
  rho_0, |v_0|, P_0) below ``--max-l1-*`` (measured + margin, a loose comparison);
* the two collision shocks within ``--max-shock-offset`` of the exact positions;
* figures agree between rank counts to ``--rank-rtol``;
* mirror symmetry about x = 1 (the problem is symmetric): max |u(x) - u(2 - x)| / u below
  ``--max-asymmetry-u``, a regression guard on the measured 2.8e-3; the round-off target
  (1e-8) is the known-failure test extreme.toro123.mirror_symmetry.
Reported: the vacuum pre-check counter (GIZMO's |du| > max(c_L, c_R) test, much stricter
than the exact vacuum condition du >= 2 (c_L + c_R) / (gamma - 1): numerics.md 4.9.3 asks to
flag it) and the central u (MFM, like every Godunov scheme, overestimates it in the 123
problem).
"""

from __future__ import annotations

import numpy as np

from extreme_common import (Checker, base_params, compare_ranks, executable, extreme_parser,
                            ic_path, plot_path, run_and_check, setup_paths, write_summary)

LEFT, RIGHT, GAMMA = (1.0, -2.0, 0.4), (1.0, 2.0, 0.4), 1.4


def crossing(x, y, level):
    """First x where y(x) (sorted x) crosses ``level``."""
    s = np.sign(y - level)
    i = np.nonzero(s[1:] != s[:-1])[0]
    if not len(i):
        return float("nan")
    i = i[0]
    return float(x[i] + (level - y[i]) * (x[i + 1] - x[i]) / (y[i + 1] - y[i]))


def measure(snap: str):
    from gadfly_py.riemann import RiemannSolver, periodic_tube_solution
    from gadfly_py.snapshot import read_snapshot
    s = read_snapshot(snap)
    g = s.gas
    x = np.asarray(g["Coordinates"])[:, 0]
    o = np.argsort(x)
    x = x[o]
    rho, v = np.asarray(g["Density"])[o], np.asarray(g["Velocities"])[o, 0]
    P, u = np.asarray(g["Pressure"])[o], np.asarray(g["InternalEnergy"])[o]
    t = s.time
    er, ev, ep = periodic_tube_solution(x, t, LEFT, RIGHT, GAMMA)
    rare = RiemannSolver(LEFT, RIGHT, GAMMA)
    coll = RiemannSolver(RIGHT, LEFT, GAMMA)
    head = rare.wave_speeds()["right_head"] * t
    w = np.abs(x - 1.0) < head + 0.1
    c = np.abs(x - 1.0) < 0.1
    m = {"time": t, "min_rho_centre": float(rho[c].min()), "rho_star_exact": rare.rho_star_l,
         "p_star_exact": rare.p_star, "min_P_centre": float(P[c].min()),
         "u_centre": float(np.median(u[c])),
         "u_centre_exact": rare.p_star / ((GAMMA - 1) * rare.rho_star_l),
         "l1_density": float(np.mean(np.abs(rho - er)[w])) / LEFT[0],
         "l1_velocity": float(np.mean(np.abs(v - ev)[w])) / abs(LEFT[1]),
         "l1_pressure": float(np.mean(np.abs(P - ep)[w])) / LEFT[2],
         "n_window": int(np.count_nonzero(w)), "n_centre": int(np.count_nonzero(c))}
    # Collision shocks at x = 0 (= 2): rho crosses (rho_0 + rho*) / 2 near -+ S t.
    level = 0.5 * (LEFT[0] + coll.rho_star_l)
    s_sh = coll.wave_speeds()["right_shock"] * t
    xr = crossing(x[x < 0.5], rho[x < 0.5], level)         # right-moving shock near +S t
    xl = crossing(x[x > 1.5][::-1], rho[x > 1.5][::-1], level) - 2.0  # near -S t
    # Mirror symmetry about x = 1 (x -> 2 - x maps the sorted particle k to N-1-k): exact in
    # the ICs to round-off, and a 1-ulp perturbation of every position changes the result by
    # 5e-12 only, so anything larger is an asymmetry of the scheme (docs/extremes.md).
    m["asymmetry_rho"] = float(np.max(np.abs(rho - rho[::-1]) / rho))
    m["asymmetry_u"] = float(np.max(np.abs(u - u[::-1]) / u))
    m["asymmetry_x"] = float(np.max(np.abs(x + x[::-1] - 2.0)))
    m.update({"shock_right": xr, "shock_left": xl, "shock_exact": s_sh,
              "shock_offset": float(max(abs(xr - s_sh), abs(xl + s_sh))),
              "rho_collision_exact": coll.rho_star_l})
    return m, (x, rho, v, P, u, t)


def plot(data, path):
    from gadfly_py.plot import STYLE, plt
    from gadfly_py.riemann import periodic_tube_solution
    x, rho, v, P, u, t = data
    xf = np.linspace(0, 2, 4001)
    er, ev, ep = periodic_tube_solution(xf, t, LEFT, RIGHT, GAMMA)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(9, 6.2), sharex=True)
        for ax, q, e, lab, log in zip(axes.ravel(), (rho, v, P, u),
                                      (er, ev, ep, ep / ((GAMMA - 1) * er)),
                                      (r"$\rho$", r"$v_x$", "$P$", "$u$"),
                                      (True, False, True, True)):
            ax.plot(x, q, ".", ms=2.5, color="C0", label="MFM particles")
            ax.plot(xf, e, "-", color="k", lw=1, label="exact")
            ax.set_ylabel(lab)
            if log:
                ax.set_yscale("log")
        for ax in axes[1]:
            ax.set_xlabel("x")
        axes[0, 0].legend(loc="lower left")
        fig.suptitle(f"Toro 123 (double rarefaction at x = 1, collision at x = 0), "
                     f"t = {t:.3g}, N = {len(x)}")
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)


def main() -> None:
    ap = extreme_parser(__doc__.splitlines()[0])
    ap.add_argument("--npart", type=int, default=800)
    ap.add_argument("--t-end", type=float, default=0.15)
    ap.add_argument("--max-min-density", type=float, default=0.1)
    ap.add_argument("--min-density-factor", type=float, default=3.0,
                    help="min rho within [exact / f, exact * f]")
    ap.add_argument("--max-l1-density", type=float, default=0.01)
    ap.add_argument("--max-l1-velocity", type=float, default=0.005)
    ap.add_argument("--max-l1-pressure", type=float, default=0.01)
    ap.add_argument("--max-shock-offset", type=float, default=0.01)
    ap.add_argument("--max-asymmetry-u", type=float, default=1e-2,
                    help="regression guard on the mirror asymmetry of u (measured 2.8e-3)")
    ap.add_argument("--rank-rtol", type=float, default=1e-6)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, 1)
    tag = "toro123"
    chk = Checker(tag)
    ic = ic_path(args.source_dir, args.workdir, "ics", "toro123", "--npart", str(args.npart))
    p = base_params(ic, args.t_end, n_snap=3, GammaAdiabatic=GAMMA)
    by_rank = {}
    for np_ in args.ranks:
        run = run_and_check(args, chk, exe, np_, args.workdir, f"np{np_}", p, ic, v_typ=2.0)
        m, data = measure(run["snap"])
        if np_ == args.ranks[0] and args.plot_dir:
            plot(data, plot_path(args, "extreme_toro123.png"))
        run.update(m)
        by_rank[np_] = run
        tg = f"np{np_}"
        f = args.min_density_factor
        chk.figure(f"{tg}: centre: min rho {m['min_rho_centre']:.4g} (exact "
                   f"{m['rho_star_exact']:.4g}),"
                   f" min P {m['min_P_centre']:.3g} (exact {m['p_star_exact']:.3g}), median u "
                   f"{m['u_centre']:.3g} (exact {m['u_centre_exact']:.3g}), {m['n_centre']} "
                   f"particles in |x - 1| < 0.1; vacuum pre-check fired "
                   f"{run['counters'].get('vacuum_pre_check')} times")
        chk.check(0 < m["min_rho_centre"] <= args.max_min_density,
                  f"{tg}: near vacuum: 0 < min rho {m['min_rho_centre']:.4g} <= "
                  f"{args.max_min_density:g}")
        chk.check(m["rho_star_exact"] / f <= m["min_rho_centre"] <= m["rho_star_exact"] * f,
                  f"{tg}: min rho within a factor {f:g} of the exact {m['rho_star_exact']:.4g}")
        for k in ("density", "velocity", "pressure"):
            lim = getattr(args, f"max_l1_{k}")
            chk.check(m[f"l1_{k}"] <= lim, f"{tg}: rarefaction window ({m['n_window']} particles)"
                      f" L1 {k} {m[f'l1_{k}']:.3g} <= {lim:g}")
        chk.check(m["shock_offset"] <= args.max_shock_offset,
                  f"{tg}: collision shocks at {m['shock_left']:+.4f}, {m['shock_right']:+.4f} "
                  f"(exact -+{m['shock_exact']:.4f}): offset {m['shock_offset']:.2e} <= "
                  f"{args.max_shock_offset:g}")
        chk.figure(f"{tg}: mirror asymmetry about x = 1: rho {m['asymmetry_rho']:.2e}, u "
                   f"{m['asymmetry_u']:.2e}, x {m['asymmetry_x']:.2e} (round-off would give "
                   f"~1e-11; target asserted by the known-failure test)")
        chk.check(m["asymmetry_u"] <= args.max_asymmetry_u,
                  f"{tg}: mirror asymmetry of u {m['asymmetry_u']:.2e} <= "
                  f"{args.max_asymmetry_u:g} (regression guard)")
    compare_ranks(chk, tag, by_rank, ("min_rho_centre", "l1_density", "l1_velocity",
                                      "l1_pressure", "shock_offset", "min_u"), args.rank_rtol)
    write_summary(args.summary, {"case": tag, "runs": by_rank})
    chk.finish()


if __name__ == "__main__":
    main()
