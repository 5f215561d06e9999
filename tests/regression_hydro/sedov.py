#!/usr/bin/env python3
"""Sedov-Taylor blast (numerics.md 8.2) against the self-similar solution, 2D or 3D SPH.

ICs: ``ics/make_ics.py sedov`` (periodic unit box, cubic lattice n^D, rho0 = 1, P0 = 1e-6,
gamma 5/3, E = 1 as thermal energy in the ``--ninj`` central particles). Runs to
``--t-end`` on every rank count of ``--ranks`` with individual time steps and the wake-up on
(defaults of gadfly), and measures with scripts/check_sedov.py:

* radius_error = |R_peak / R_s - 1| (radius of the maximum of the binned density),
  edge_error (outer half-maximum radius), l1_density (binned, inside R_s, units rho0),
  shock_scatter (rms/mean of the per-sector peak radii: the angular scatter);
* conservation (hydro_common): masses bitwise, momentum to round-off (v_typ = dR_s/dt at
  t_end), energy |E(t) - E(0)|/E(0) over the energy.txt history against ``--max-energy``;
* rank agreement of all the errors to 1e-4 relative;
* ``--compare-nowake``: the same ICs once more (first rank count) with WakeUpFactor 0 (the
  limiter and wake-ups off), and the contrast: without the wake-up, particles of the
  undisturbed gas are overrun by the shock while still on their long time steps
  (penetration: the fraction of particles between 1.1 R_s and 1.5 R_s that move faster than
  1 % of the shock speed; the undisturbed gas should be at rest), the angular scatter of the
  shock radius grows and energy is not conserved; the kinetic-energy history E_kin(t)/E of
  the two runs is compared as well.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from hydro_common import (Checker, assert_particle_agreement, assert_rank_agreement,
                          check_conservation, conservation,
                          executable, final_snapshot, hydro_parser, load_checker, make_ics,
                          read_energy, run_case, run_params)
from gadfly_testlib import setup_paths

ERR_KEYS = ("radius_error", "edge_error", "l1_density", "shock_scatter", "peak_density")
# Compared between rank counts to 4 significant digits. shock_scatter is left out of that
# comparison: it is a discontinuous function of the positions (lattice particles lying exactly
# on a sector boundary change sector with a 1e-14 displacement; measured np1/np2 difference
# 1.4e-3 relative while every particle agreed to 2e-14), so the rank agreement of the run is
# asserted on the particles themselves (hydro_common.assert_particle_agreement) instead.
RANK_KEYS = ("radius_error", "edge_error", "l1_density", "peak_density", "penetration")


def penetration(snap: str, R: float, v_shock: float, dim: int) -> float:
    """Fraction of the particles with 1.1 R < r < 1.5 R that move faster than 0.01 v_shock."""
    from gadfly_py.snapshot import read_snapshot
    from gadfly_py import errors
    s = read_snapshot(snap)
    g = s.gas
    pos, vel = np.asarray(g["Coordinates"]), np.asarray(g["Velocities"])
    d = errors.periodic_offsets(pos, 0.5 * np.ones(dim), s.boxsize, dim)
    r = np.sqrt(np.sum(d * d, axis=1))
    v = np.sqrt(np.sum(vel[:, :dim] ** 2, axis=1))
    sel = (r > 1.1 * R) & (r < 1.5 * R)
    return float(np.count_nonzero(v[sel] > 0.01 * v_shock)) / max(1, np.count_nonzero(sel))


def measure_run(args, cs, run, ic, dim, plot):
    snap = final_snapshot(run["out"])
    res = cs.check(snap, plot_path=plot)
    m = dict(res.measured)
    m["snap"] = snap
    v_shock = 2.0 / (dim + 2) * m["R_exact"] / m["time"]
    m.update(conservation(run["out"], ic, v_typ=v_shock))
    m["penetration"] = penetration(snap, m["R_exact"], v_shock, dim)
    m.update({k: run[k] for k in ("steps", "updates", "woken", "wall")})
    e = read_energy(run["out"])
    m["ekin_hist"] = (e[:, 0].tolist(), (e[:, 2] / e[0, 1]).tolist())
    return m


def main() -> None:
    ap = hydro_parser(__doc__.splitlines()[1])
    ap.add_argument("--dim", type=int, choices=(2, 3), default=3)
    ap.add_argument("--n", type=int, required=True, help="particles per side")
    ap.add_argument("--ninj", type=int, default=None)
    ap.add_argument("--t-end", type=float, default=0.05)
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--max-radius-error", type=float)
    ap.add_argument("--max-edge-error", type=float)
    ap.add_argument("--max-l1-density", type=float)
    ap.add_argument("--max-angular-scatter", type=float)
    ap.add_argument("--min-peak-density", type=float, default=None,
                    help="binned peak density at least this (numerics.md 8.2: 2.5 at 64^3)")
    ap.add_argument("--max-energy", type=float, default=None,
                    help="|dE|/E over the run (not checked if unset: see energy_check.py)")
    ap.add_argument("--compare-nowake", action="store_true")
    ap.add_argument("--min-scatter-ratio", type=float, default=3.0,
                    help="shock_scatter(no wake-up) / shock_scatter(wake-up) at least this")
    ap.add_argument("--min-energy-ratio", type=float, default=10.0,
                    help="energy error(no wake-up) / energy error(wake-up) at least this")
    ap.add_argument("--max-penetration", type=float, default=None,
                    help="penetration fraction allowed with the wake-up on")
    ap.add_argument("--min-penetration-nowake", type=float, default=None)
    ap.add_argument("--summary", default="")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    exe = executable(args, args.dim)
    cs = load_checker(args.source_dir, "check_sedov")
    work = os.path.abspath(args.workdir)
    os.makedirs(work, exist_ok=True)
    extra = dict(kv.split("=", 1) for kv in args.param)
    tag0 = f"sedov{args.dim}d_n{args.n}"
    chk = Checker(tag0)
    ic = os.path.join(work, "ics")
    opts = ["--dim", str(args.dim), "--n", str(args.n)]
    if args.ninj:
        opts += ["--ninj", str(args.ninj)]
    make_ics(args.source_dir, "sedov", ic, *opts)
    p = run_params(ic, "", args.t_end, 1.0, args.t_end, args.t_end / 20, **extra)

    def plot_path(suffix):
        if not args.plot_dir:
            return None
        os.makedirs(args.plot_dir, exist_ok=True)
        return os.path.join(args.plot_dir, f"{tag0}{suffix}.png")

    by_rank = {}
    for np_ in args.ranks:
        run = run_case(args, exe, np_, work, f"np{np_}", p)
        m = measure_run(args, cs, run, ic, args.dim, plot_path("") if np_ == args.ranks[0] else None)
        print(f"  measured np{np_}: " + " ".join(f"{k}={m[k]:.4g}" for k in ERR_KEYS + (
            "R_exact", "R_peak", "energy_rel", "momentum_rel", "penetration")))
        check_conservation(chk, f"np{np_}", m, args.max_energy)
        if args.max_energy is None:
            chk.figure(f"np{np_}: energy max |dE|/E = {m['energy_rel']:.3e} "
                       "(asserted by the summary_check known-failure test)")
        by_rank[np_] = m
    assert_rank_agreement(chk, tag0, by_rank, RANK_KEYS, args.rank_rtol)
    assert_particle_agreement(chk, tag0, {r: by_rank[r]["snap"] for r in by_rank},
                              args.particle_rtol)
    m = by_rank[args.ranks[0]]
    for key, lim in (("radius_error", args.max_radius_error), ("edge_error", args.max_edge_error),
                     ("l1_density", args.max_l1_density),
                     ("shock_scatter", args.max_angular_scatter),
                     ("penetration", args.max_penetration)):
        if lim is not None:
            chk.check(m[key] <= lim, f"{key} = {m[key]:.4g} <= {lim:g}")
    if args.min_peak_density is not None:
        chk.check(m["peak_density"] >= args.min_peak_density,
                  f"peak_density = {m['peak_density']:.4g} >= {args.min_peak_density:g}")
    summary = {"case": tag0, "t_end": args.t_end, "params": extra,
               "wake": {k: v for k, v in m.items() if k not in ("ekin_hist", "snap")},
               "ekin_wake": m["ekin_hist"]}
    if args.compare_nowake:
        p0 = dict(p, WakeUpFactor=0)
        run = run_case(args, exe, args.ranks[0], work, "nowake", p0)
        m0 = measure_run(args, cs, run, ic, args.dim, plot_path("_nowake"))
        print("  measured nowake: " + " ".join(f"{k}={m0[k]:.4g}" for k in ERR_KEYS + (
            "R_peak", "energy_rel", "momentum_rel", "penetration")))
        # Mass and momentum are conserved without the limiter too (pairwise forces).
        check_conservation(chk, "nowake", m0, energy_tol=None)
        rs = m0["shock_scatter"] / max(m["shock_scatter"], 1e-300)
        re_ = m0["energy_rel"] / max(m["energy_rel"], 1e-300)
        chk.check(rs >= args.min_scatter_ratio,
                  f"angular scatter of R: {m0['shock_scatter']:.3g} without / "
                  f"{m['shock_scatter']:.3g} with wake-up = {rs:.3g} >= {args.min_scatter_ratio}")
        chk.check(re_ >= args.min_energy_ratio,
                  f"energy error: {m0['energy_rel']:.3g} without / {m['energy_rel']:.3g} with "
                  f"wake-up = {re_:.3g} >= {args.min_energy_ratio}")
        if args.min_penetration_nowake is not None:
            chk.check(m0["penetration"] >= args.min_penetration_nowake,
                      f"penetration without wake-up {m0['penetration']:.4g} >= "
                      f"{args.min_penetration_nowake}")
        tw, kw = m["ekin_hist"]
        tn, kn = m0["ekin_hist"]
        kn_i = np.interp(tw, tn, kn)
        dk = float(np.max(np.abs(np.asarray(kn_i) - np.asarray(kw))))
        chk.figure(f"E_kin/E: with wake-up {kw[-1]:.4f} at t_end, without {kn[-1]:.4f}; "
                   f"max |difference| over the history {dk:.4f}")
        summary["nowake"] = {k: v for k, v in m0.items() if k not in ("ekin_hist", "snap")}
        summary["ekin_nowake"] = m0["ekin_hist"]
        if args.plot_dir:
            from gadfly_py.plot import STYLE, plt
            with plt.rc_context(STYLE):
                fig, ax = plt.subplots(figsize=(6.4, 4.2))
                ax.plot(tw, kw, "o-", ms=3, label="wake-up on (WakeUpFactor 4.1)")
                ax.plot(tn, kn, "s-", ms=3, label="wake-up off (WakeUpFactor 0)")
                ax.set_xlabel("t")
                ax.set_ylabel(r"$E_{kin}(t) / E_{tot}(0)$")
                ax.set_title(f"Sedov {args.dim}D, n = {args.n}: kinetic-energy history")
                ax.legend(loc="best")
                fig.tight_layout()
                fig.savefig(plot_path("_ekin"))
                plt.close(fig)
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1, default=float)
    chk.finish()


if __name__ == "__main__":
    main()
