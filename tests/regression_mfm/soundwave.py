#!/usr/bin/env python3
"""Sound-wave convergence (numerics.md 5.4 and 8.12), 1D or 3D, MFM with individual time steps.

ICs: ``ics/make_ics.py soundwave`` (ics/gadfly_ics/soundwave.py): one wavelength in the periodic
box [0, 1) (3D: 1 x W x W, W = n_trans / N), gamma 5/3, P0 = 3/5, a right-moving wave of
amplitude A, on a uniform lattice of N particles per wavelength. Two media:

* ``--c-ratio 1``: uniform (rho0 = c0 = 1); every particle has the same time step (one bin);
  reference: the exact simple wave (gadfly_ics.soundwave.exact_state), the translated wave
  rho0 (1 + A sin(2 pi (x - t))) up to O(A^2 t);
* ``--c-ratio R > 1``: a temperature stratification in pressure equilibrium, c0 varying
  smoothly by the factor R across the box (rho0 by R^2), an exact equilibrium of the scheme,
  so the MFM step dx / c spans the factor R: log2(R) + 1 occupied time bins, and the wave
  crosses bin boundaries; reference: the linearised Euler equations solved exactly in time
  (gadfly_ics.soundwave.LinearReference, 128 Fourier modes: 1e-9 relative).

Every size of ``--sizes`` runs to ``--t-end`` (one period of the uniform medium, 1.0) on every
rank count of ``--ranks``, and the driver measures, over all particles at t_end:

* L1(v) = mean |v_i - v_ref(x_i)| / (c_mid A) (c_mid = 1; the main figure: the background has
  v = 0 exactly), L1(P) = mean |P_i - P_ref| / (gamma P0 A), and in the uniform medium
  L1(rho) = mean |rho_i - rho_ref| / A, the last two after removing the mean error (a uniform
  offset of ~1e-7 relative from the H iteration, see measure());
* the convergence slope p of log L1(v) against log N (least squares over the sizes), asserted
  with ``--max-slope`` (the test uses -1.8: second order is p = -2; the fit over N = 32-256
  includes the pre-asymptotic N = 32, where H = 2 dx is a fifth of the wavelength, and the
  GIZMO limiter's clipping at the extrema is a higher-order effect, so a second-order scheme
  gives -1.9 to -2.5 (measured -2.42 in the uniform medium); a first-order error anywhere -
  a time integration that is first order across bins, or a first-order limiter - gives
  -1 to -1.5, which -1.8 rejects with margin);
* the occupied time bins (progress lines ``bins=lo..hi (n)``): at least ``--min-bins`` at
  some step of every run (the point of the stratified case);
* ``--max-l1`` on L1(v) at the finest size (a regression guard);
* conservation (hydro_common): masses bitwise, momentum |p - p0| / (M c_mid) < 1e-12 (the
  wave's own momentum is O(A^2) M c, so the normalisation is the sound speed, not c A),
  energy over energy.txt < ``--max-energy`` (default 1e-3; the round-off check at the output
  times is mfm_case.py's);
* rank agreement: the L1 figures to 1e-4 relative, the particles to ``--particle-rtol``.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np

from hydro_common import (Checker, assert_particle_agreement, assert_rank_agreement,
                          check_conservation, conservation, executable, final_snapshot,
                          hydro_parser, make_ics, run_case, run_params)
from gadfly_testlib import setup_paths

KEYS = ("l1_velocity", "l1_pressure", "l1_density")


def measure(snap: str, ic_info: dict, modes: int) -> dict:
    from gadfly_ics.soundwave import LinearReference, Medium, exact_state
    from gadfly_py.snapshot import read_snapshot
    s = read_snapshot(snap)
    g = s.gas
    x = np.asarray(g["Coordinates"])[:, 0]
    v = np.asarray(g["Velocities"])[:, 0]
    rho = np.asarray(g["Density"])
    P = np.asarray(g["Pressure"]) if "Pressure" in g else \
        (ic_info["Gamma"] - 1) * rho * np.asarray(g["InternalEnergy"])
    A = float(ic_info["Amplitude"])
    med = Medium(float(ic_info["SoundSpeedRatio"]), float(ic_info["Gamma"]))
    direction = int(ic_info.get("Direction", 1))
    t = s.time
    out = {"time": t, "n": len(x)}
    def l1_no_offset(q, q_ref, unit, key):
        # A uniform offset is no error of the wave: on the uniform lattice every particle has
        # the same omega (density m omega, numerics.md 4.2), which differs from 1/dx by the
        # tolerance of the code's H iteration (~1e-7 relative, i.e. 0.1 A for A = 1e-6); a
        # constant pressure offset exerts no force. It is reported, and removed from L1.
        e = q - q_ref
        out[key + "_offset"] = float(np.mean(e) / unit)
        return float(np.mean(np.abs(e - np.mean(e))) / unit)

    if str(ic_info["Profile"]) == "simple":
        rho_r, v_r, P_r = exact_state(x, t, A, med, direction)
        out["l1_density"] = l1_no_offset(rho, rho_r, med.rho_mid * A, "density")
    else:
        ref = LinearReference(A, med, modes, direction)
        v_r, P_r = ref.state(x, t)
        out["l1_density"] = float("nan")  # the linear reference gives v and P only
    out["l1_velocity"] = float(np.mean(np.abs(v - v_r)) / (med.c_mid * A))
    out["l1_pressure"] = l1_no_offset(P, P_r, med.gamma * med.P0 * A, "pressure")
    out["max_velocity_error"] = float(np.max(np.abs(v - v_r)) / (med.c_mid * A))
    out["_profile"] = (x, v, v_r)
    return out


def main() -> None:
    ap = hydro_parser(__doc__.splitlines()[1])
    ap.add_argument("--dim", type=int, choices=(1, 3), default=1)
    ap.add_argument("--sizes", type=int, nargs="+", required=True)
    ap.add_argument("--amplitude", type=float, default=1e-4)
    ap.add_argument("--c-ratio", type=float, default=1.0)
    ap.add_argument("--stretch", type=float, default=0.0)
    ap.add_argument("--n-trans", type=int, default=8)
    ap.add_argument("--t-end", type=float, default=1.0)
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    ap.add_argument("--modes", type=int, default=128, help="Fourier modes of the reference")
    ap.add_argument("--max-slope", type=float, default=None,
                    help="assert the fitted slope of log L1(v) vs log N <= this (e.g. -1.8)")
    ap.add_argument("--min-bins", type=int, default=None)
    ap.add_argument("--max-bins", type=int, default=None,
                    help="at most this many bins at every step (1: the one-bin control)")
    ap.add_argument("--max-step-per-n", type=float, default=None, metavar="X",
                    help="MaxSizeTimestep = X / N for each size N (X = 0.05 puts every particle "
                         "of the c-ratio-4 medium on one bin: its shortest CFL step is 0.1 / N)")
    ap.add_argument("--all-ranks-sizes", type=int, nargs="+", default=None,
                    help="run every rank count of --ranks only at these sizes, the others on "
                         "the first rank count only (default: all sizes)")
    ap.add_argument("--max-l1", type=float, default=None, help="L1(v) at the finest size")
    ap.add_argument("--max-energy", type=float, default=1e-3)
    ap.add_argument("--tag", default="")
    ap.add_argument("--summary", default="")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from mfm_common import bins_occupied, read_stdout
    exe = executable(args, args.dim)
    work = os.path.abspath(args.workdir)
    os.makedirs(work, exist_ok=True)
    extra = dict(kv.split("=", 1) for kv in args.param)
    tag0 = args.tag or (f"soundwave{args.dim}d" + (f"_c{args.c_ratio:g}" if args.c_ratio != 1
                                                    else "_uniform"))
    chk = Checker(tag0)
    summary = {"case": tag0, "dim": args.dim, "amplitude": args.amplitude,
               "c_ratio": args.c_ratio, "stretch": args.stretch, "params": extra, "sizes": {}}
    profiles = {}
    import h5py
    for n in args.sizes:
        ic = os.path.join(work, f"ics_{n}")
        make_ics(args.source_dir, "soundwave", ic, "--dim", str(args.dim), "--n", str(n),
                 "--amplitude", repr(args.amplitude), "--c-ratio", repr(args.c_ratio),
                 "--stretch", repr(args.stretch), "--n-trans", str(args.n_trans))
        with h5py.File(ic + ".hdf5", "r") as f:
            info = {k: (v.decode() if isinstance(v, bytes) else
                        (v.item() if hasattr(v, "item") and np.ndim(v) == 0 else v))
                    for k, v in f["ICInfo"].attrs.items()}
        by_rank, snaps = {}, {}
        ranks = args.ranks if (args.all_ranks_sizes is None or n in args.all_ranks_sizes) \
            else args.ranks[:1]
        ex = dict(extra)
        if args.max_step_per_n is not None:
            ex["MaxSizeTimestep"] = args.max_step_per_n / n
        for np_ in ranks:
            name = f"n{n}_np{np_}"
            p = run_params(ic, "", args.t_end, 10.0 * args.t_end, args.t_end, args.t_end / 10,
                           **ex)
            run = run_case(args, exe, np_, work, name, p)
            snap = final_snapshot(run["out"])
            m = measure(snap, info, args.modes)
            prof = m.pop("_profile")
            bins = bins_occupied(read_stdout(os.path.join(run["dir"], "gadfly.log")))
            m["max_bins"] = max(bins) if bins else 0
            c = conservation(run["out"], ic, v_typ=1.0)
            m.update(c)
            m.update({k: run[k] for k in ("steps", "updates", "woken", "wall")})
            print(f"  measured {name}: L1(v)/(cA)={m['l1_velocity']:.4e} "
                  f"L1(P)/(gP0 A)={m['l1_pressure']:.4e} L1(rho)/A={m['l1_density']:.4e} "
                  f"max|dv|/(cA)={m['max_velocity_error']:.3e} bins={m['max_bins']} "
                  f"energy_rel={m['energy_rel']:.2e} momentum_rel={m['momentum_rel']:.2e}")
            check_conservation(chk, name, c, args.max_energy)
            if args.min_bins is not None:
                chk.check(m["max_bins"] >= args.min_bins,
                          f"{name}: {m['max_bins']} time bins occupied >= {args.min_bins}")
            if args.max_bins is not None:
                chk.check(m["max_bins"] <= args.max_bins,
                          f"{name}: {m['max_bins']} time bins occupied <= {args.max_bins}")
            by_rank[np_], snaps[np_] = m, snap
            if np_ == args.ranks[0]:
                profiles[n] = prof
        keys = [k for k in KEYS if not math.isnan(by_rank[args.ranks[0]][k])]
        if len(ranks) > 1:
            assert_rank_agreement(chk, f"n{n}", by_rank, keys, args.rank_rtol)
            assert_particle_agreement(chk, f"n{n}", snaps, args.particle_rtol)
        summary["sizes"][n] = {k: v for k, v in by_rank[args.ranks[0]].items()}
    ns = list(args.sizes)
    for key in KEYS:
        vals = [summary["sizes"][n][key] for n in ns]
        if len(ns) >= 2 and all(v > 0 and not math.isnan(v) for v in vals):
            slope = float(np.polyfit(np.log(ns), np.log(vals), 1)[0])
            local = [float(s) for s in np.diff(np.log(vals)) / np.diff(np.log(ns))]
            summary[f"slope_{key}"] = slope
            summary[f"local_slopes_{key}"] = local
            chk.figure(f"{key}: {' '.join(f'{v:.3e}' for v in vals)} over N = {ns}: fitted slope"
                       f" {slope:.3f} (local {' '.join(f'{s:.2f}' for s in local)})")
    summary["max_bins"] = min(summary["sizes"][n]["max_bins"] for n in ns)
    if args.max_slope is not None:
        s = summary.get("slope_l1_velocity", float("nan"))
        chk.check(s <= args.max_slope, f"convergence: fitted slope of L1(v) {s:.3f} <= "
                                       f"{args.max_slope} (second order: -2)")
    if args.max_l1 is not None:
        v = summary["sizes"][ns[-1]]["l1_velocity"]
        chk.check(v <= args.max_l1, f"n{ns[-1]}: L1(v)/(cA) = {v:.4g} <= {args.max_l1:g}")
    if args.plot_dir:
        plot(args.plot_dir, tag0, summary, profiles)
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1, default=float)
    chk.finish()


def plot(plot_dir: str, tag: str, summary: dict, profiles: dict) -> None:
    from gadfly_py.plot import STYLE, plt
    os.makedirs(plot_dir, exist_ok=True)
    ns = sorted(summary["sizes"], key=int)
    with plt.rc_context(STYLE):
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
        for key, mk in (("l1_velocity", "o-"), ("l1_pressure", "s-"), ("l1_density", "^-")):
            vals = [summary["sizes"][n][key] for n in ns]
            if all(v == v for v in vals):
                a1.loglog(ns, vals, mk, label=key.replace("l1_", "L1 "))
        v0 = summary["sizes"][ns[0]]["l1_velocity"]
        a1.loglog(ns, [v0 * (ns[0] / n) ** 2 for n in ns], "k--", lw=0.8, label=r"$N^{-2}$")
        a1.set_xlabel("N per wavelength")
        a1.set_ylabel("L1 error / amplitude")
        a1.set_title(f"{tag}: slope {summary.get('slope_l1_velocity', float('nan')):.2f}")
        a1.legend(loc="best", fontsize=8)
        n = ns[-1]
        x, v, vr = profiles[n]
        o = np.argsort(x)
        A = summary["amplitude"]
        a2.plot(x[o], v[o] / A, ".", ms=3, label=f"MFM, N = {n}")
        a2.plot(x[o], vr[o] / A, "-", lw=0.8, label="reference")
        a2.set_xlabel("x")
        a2.set_ylabel("v / (c A)")
        a2.legend(loc="best", fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(plot_dir, f"{tag}.png"), dpi=80)
        plt.close(fig)


if __name__ == "__main__":
    main()
