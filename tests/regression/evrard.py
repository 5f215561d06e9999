#!/usr/bin/env python3
"""Regression: the Evrard (1988) collapse with self-gravity, SPH or MFM (numerics.md 8.8).

G = M = R = 1, gamma = 5/3, rho = M / (2 pi R^2 r), u = 0.05, v = 0; a glass sphere remapped to
M(<r) ~ r^2 (ics/gadfly_ics/gravity.py evrard_ics), --npart gas particles (default 3e4),
softening eps = 0.02, ErrTolIntAccuracy 0.025, MaxSizeTimestep 0.02, to --t-end (default 0.8).
The build given by --gadfly decides the scheme.

Asserted:

* exit 0; E = K + U + W of energy.txt conserved to 1 % up to t-end (issue 11; GADGET-4 reaches
  0.2 % with 7,208 particles), on the rows at full sync points (the snapshot times). With 3e4
  particles by t = 0.8: SPH 1.3e-4, MFM 2.7e-4 (9.2e-3 before its gravity kick was measured
  from the synchronised velocity, mfm_hooks.hpp); --summary writes it for a tighter check;
* the t = 0.8 profiles against the 1D PPM reference of Steinmetz & Mueller (1993), as GIZMO and
  SWIFT distribute it (tests/regression/data/evrard_exact_t0.8.txt), in 20 log-spaced radial
  bins on 0.05 < r < 0.7 (outside ~2 softening lengths, inside the outer edge), leaving out
  the bins within 2 H of the reference shock (the jump itself is the next check):
  - density: mean |log10(rho / rho_ref)| <= 0.1 (25 % per bin on average; the reference
    resolves the shock that the particles spread over ~2 H, and GIZMO's own test accepts 0.3);
  - radial velocity: mean |v_r - v_ref| <= 0.1 (7 % of the infall speed 1.4 behind the shock);
  - the accretion shock, where the binned entropy P / rho^gamma first falls below 0.125 (the
    middle of the jump 0.17 -> 0.08), within 2 H of the reference's 0.133 (numerics.md 8.8),
    H the median kernel support of the particles at 0.10 < r < 0.16;
  - the energies of the reference at t = 0.8: the kinetic energy (about the bulk velocity) and
    the thermal energy of the gas on the reference's radial range 0.01 <= r <= 0.7557,
    integrated from the reference profile (K 0.402, U 0.422, mass 0.913 of 1), each within 15 %.
    Why 15 %: the particles spread the jump over ~2 H, and the gas within 2 H of the reference
    shock holds 13 % of the range's K (46 % of its U), which a smeared jump moves between its
    sides. Measured with 3e4 particles: MFM K -4.8 %, U +2.8 %; SPH K -13.6 %, U -4.2 % (its
    infall loses kinetic energy to viscous heating ahead of the shock, as in the free fall);
    SPH with --viscosity-reconstruction (ViscosityReconstruction 1) K -4.4 %, U +2.8 %;
* MFM: the run prints its safeguard totals (the "MFM totals" line; the figures are reported).
"""

from __future__ import annotations

import json
import os
import re

import h5py
import numpy as np

from gadfly_testlib import (Checker, Runner, add_param_option, common_parser, extra_params,
                            fresh_dir, setup_paths, write_params)

GAMMA = 5.0 / 3.0
REF = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "evrard_exact_t0.8.txt")


def profiles(path: str):
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        x, v, m = g["Coordinates"][:], g["Velocities"][:], g["Masses"][:]
        rho, u, h = g["Density"][:], g["InternalEnergy"][:], g["SmoothingLength"][:]
    com = (m[:, None] * x).sum(0) / m.sum()
    d = x - com
    r = np.linalg.norm(d, axis=1)
    vr = (d * v).sum(1) / np.maximum(r, 1e-300)
    A = (GAMMA - 1) * u * rho / rho ** GAMMA
    edges = np.logspace(np.log10(0.05), np.log10(0.7), 21)
    mid = np.sqrt(edges[1:] * edges[:-1])
    idx = np.digitize(r, edges) - 1
    prof = {}
    for name, q in (("rho", rho), ("vr", vr), ("A", A)):
        prof[name] = np.array([np.sum(m[idx == k] * q[idx == k]) / np.sum(m[idx == k])
                               for k in range(len(mid))])
    shell = (r > 0.10) & (r < 0.16)
    return mid, prof, float(np.median(h[shell])) if shell.any() else float("nan")


def range_energies(path: str, r_lo: float, r_hi: float):
    """Kinetic energy about the bulk velocity, thermal energy and mass of the gas on
    r_lo <= r <= r_hi about the centre of mass."""
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        x, v, m, u = g["Coordinates"][:], g["Velocities"][:], g["Masses"][:], g["InternalEnergy"][:]
    com = (m[:, None] * x).sum(0) / m.sum()
    vcm = (m[:, None] * v).sum(0) / m.sum()
    r = np.linalg.norm(x - com, axis=1)
    s = (r >= r_lo) & (r <= r_hi)
    return (float(0.5 * np.sum(m[s] * np.sum((v[s] - vcm) ** 2, axis=1))),
            float(np.sum(m[s] * u[s])), float(np.sum(m[s])))


def reference_energies(ref: np.ndarray):
    """K, U and mass of the reference profile (columns r, rho, P/rho^gamma, v_r) on its range."""
    r, rho, A, v = ref[:, 0], ref[:, 1], ref[:, 2], ref[:, 3]
    u = A * rho ** (GAMMA - 1) / (GAMMA - 1)
    dm = 4 * np.pi * r ** 2 * rho
    return (float(np.trapezoid(dm * 0.5 * v ** 2, r)), float(np.trapezoid(dm * u, r)),
            float(np.trapezoid(dm, r)))


def shock_radius(r: np.ndarray, A: np.ndarray, level: float = 0.125) -> float:
    """Innermost radius beyond the entropy peak where A falls below ``level`` (interpolated)."""
    k0 = int(np.argmax(A))
    for k in range(k0, len(r) - 1):
        if A[k] >= level > A[k + 1]:
            f = (A[k] - level) / (A[k] - A[k + 1])
            return float(np.exp(np.log(r[k]) + f * (np.log(r[k + 1]) - np.log(r[k]))))
    return float("nan")


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--npart", type=int, default=30000)
    ap.add_argument("--t-end", type=float, default=0.8)
    ap.add_argument("--np", type=int, default=2, dest="ranks")
    ap.add_argument("--summary", default="")
    ap.add_argument("--run-timeout", type=float, default=3600,
                    help="seconds the gadfly run may take (t = 3 needs ~2-3 h on 2 cores)")
    ap.add_argument("--viscosity-reconstruction", action="store_true",
                    help="SPH: ViscosityReconstruction 1 (viscosity on the reconstructed jump)")
    ap.add_argument("--adaptive-softening", action="store_true",
                    help="AdaptiveGasSoftening 1: gas softening = kernel support (at least "
                         "2.8 eps), with the Price & Monaghan (2007) terms")
    add_param_option(ap)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics
    from gadfly_ics.gravity import evrard_ics
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "evrard")
    write_ics(evrard_ics(npart=args.npart, seed=5), ic)
    out = os.path.join(work, "output")
    times = sorted({0.0, 0.8, args.t_end} | {float(t) for t in range(1, int(args.t_end) + 1)})
    listing = os.path.join(work, "outputs.txt")
    with open(listing, "w") as f:
        f.write("".join(f"{t:.17g}\n" for t in times))
    param = write_params(os.path.join(work, "evrard.param"), {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": args.t_end,
        "OutputListOn": 1, "OutputListFilename": listing, "TimeBetStatistics": 0.05,
        "SelfGravityOn": 1, "GravityConstantInternal": 1.0, "SofteningComovingClass0": 0.02,
        "ErrTolIntAccuracy": 0.025, "MaxSizeTimestep": 0.02,
        **({"AdaptiveGasSoftening": 1} if args.adaptive_softening else {}),
        **({"ViscosityReconstruction": 1} if args.viscosity_reconstruction else {}),
        **extra_params(ap, args)})
    r = Runner(args).run_ok(args.ranks, [param], work, log=os.path.join(work, "gadfly.log"),
                            timeout=args.run_timeout)
    c = Checker(f"Evrard collapse, {args.npart} particles, to t = {args.t_end:g}"
                + (", adaptive gas softening" if args.adaptive_softening else "")
                + (", ViscosityReconstruction" if args.viscosity_reconstruction else ""))
    e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
    synced = [int(np.argmin(np.abs(e[:, 0] - t))) for t in times]
    de = float(np.max(np.abs(e[synced, 1] - e[0, 1])) / abs(e[0, 1]))
    limit = 0.01
    c.check(de <= limit, f"|E - E0| / |E0| = {de:.2e} <= {limit:g} at the snapshot times "
                         f"(E0 = {e[0, 1]:.5f}, exact -0.61667 for the continuum)")
    k_max = int(np.argmax(e[:, 2]))
    c.figure(f"energies: K peaks at {e[k_max, 2]:.3f} at t = {e[k_max, 0]:.2f}; at t = "
             f"{e[-1, 0]:g}: K {e[-1, 2]:.3f}, U {e[-1, 3]:.3f}, W {e[-1, 8]:.3f}")
    k08 = times.index(0.8)
    mid, prof, h = profiles(os.path.join(out, f"snapshot_{k08:03d}.hdf5"))
    ref = np.loadtxt(REF, comments="#")
    rho_ref = np.exp(np.interp(np.log(mid), np.log(ref[:, 0]), np.log(ref[:, 1])))
    vr_ref = np.interp(np.log(mid), np.log(ref[:, 0]), ref[:, 3])
    smooth = np.abs(mid - 0.133) > 2 * h
    d_rho = float(np.mean(np.abs(np.log10(prof["rho"] / rho_ref))[smooth]))
    d_vr = float(np.mean(np.abs(prof["vr"] - vr_ref)[smooth]))
    c.figure(f"t = 0.8: {int(smooth.sum())} of {len(mid)} bins away from the shock (2 H = {2 * h:.3f})")
    c.check(d_rho <= 0.1, f"t = 0.8 density: mean |log10 rho / rho_ref| = {d_rho:.3f} <= 0.1")
    c.check(d_vr <= 0.1, f"t = 0.8 radial velocity: mean |v_r - v_ref| = {d_vr:.3f} <= 0.1")
    rs = shock_radius(mid, prof["A"])
    c.check(abs(rs - 0.133) <= 2 * h, f"t = 0.8 shock (entropy 0.125) at r = {rs:.4f}, reference "
                                      f"0.133, within 2 H = {2 * h:.4f}")
    K_ref, U_ref, m_ref = reference_energies(ref)
    K, U, m_in = range_energies(os.path.join(out, f"snapshot_{k08:03d}.hdf5"), ref[0, 0], ref[-1, 0])
    dK, dU = K / K_ref - 1, U / U_ref - 1
    span = f"{ref[0, 0]:g} <= r <= {ref[-1, 0]:g}"
    c.check(abs(dK) <= 0.15, f"t = 0.8 kinetic energy on {span}: {K:.4f}, reference {K_ref:.4f} "
                             f"({100 * dK:+.1f} %, limit 15 %)")
    c.check(abs(dU) <= 0.15, f"t = 0.8 thermal energy on {span}: {U:.4f}, reference {U_ref:.4f} "
                             f"({100 * dU:+.1f} %, limit 15 %)")
    c.figure(f"t = 0.8 gas mass on {span}: {m_in:.4f} (reference {m_ref:.4f})")
    m = re.search(r"MFM totals: .*", r.stdout)
    if "MFM" in r.stdout.split("HYDRO:")[1][:20] if "HYDRO:" in r.stdout else False:
        c.check(m is not None, "MFM: safeguard totals printed")
        if m:
            c.figure(m.group(0)[:400])
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump({"energy_rel": de, "rho_log_err": d_rho, "vr_err": d_vr, "shock_r": rs,
                       "K_ref_dev": dK, "U_ref_dev": dU}, f)
    c.finish()


if __name__ == "__main__":
    main()
