#!/usr/bin/env python3
"""Regression: hydrostatic gas sphere in a static NFW halo, SPH or MFM (numerics.md 8.9).

Halo and gas (ics/gadfly_ics/nfw.py): G = M_200 = r_200 = 1, c = 5 (r_s = 0.2), f_b = 0.15, gas
rho_g = f_b rho_NFW truncated at r_max = r_200, gamma = 5/3, in hydrostatic equilibrium in the
NFW potential alone (default) or, with --self-gravity, in NFW + its own gravity (tree,
SelfGravityOn 1, M(<r) = (1 + f_b) M_NFW in the ICs); T(r_max) = T_vir / 2 (u_vir = G M_200 /
(2 r_200)); v = 0.  --npart gas particles (default 2e4) from a glass sphere remapped radially
and relaxed.
The run uses ExternalPotentialType 3 (M_200, r_s, c; centre the origin), gas softening
eps = 0.002 = 1 % of r_s (with SelfGravityOn 0 it only enters the gravity time-step criterion
sqrt(2 eta min(eps, H/2) / |a|)), ErrTolIntAccuracy 0.025, CourantFac default, MaxSizeTimestep
t_sc / 20, to --t-end central sound-crossing times (default 5), t_sc = r_s / c_s(r_s) = 0.223
(0.208 with self-gravity): the sound crossing of the scale radius at its own sound speed.
Snapshots at 0 and t_end.  The scheme is that of the --gadfly build (its --config).

Asserted at t_end, against the ICs' analytic profiles:

* in 15 log-spaced radial bins (about the potential centre) on r_in < r < 0.8 r_max: the
  mass-weighted mean particle Density and entropy K = (gamma - 1) u rho^(1 - gamma) within 5 %
  of the mass-weighted mean of the analytic rho_g(r_i), K(r_i) of the same particles.
  r_in = 3 max(eps, H) with H the median SmoothingLength (kernel support) of the particles at
  that radius (the smallest r of a log shell of 0.1 dex whose median H is <= r / 3; eps only
  with --self-gravity), the larger of the t = 0 and t_end values.  The outer edge r > 0.8 r_max
  is excluded: beyond r_max is vacuum, so the surface expands from the start;
* the mass-weighted mean radial velocity of the particles on r_in < r < 0.8 r_max below 5 % of
  their mass-weighted mean sound speed sqrt(gamma (gamma - 1) u).

Reported (figures only): the same profile deviations at t = 0 (they separate the ICs and the
density estimate from the evolution), the shell-mass density (counted mass / shell volume), the
deviations inside the radius r_rf that the edge's rarefaction head can have reached
(int_{r_rf}^{r_max} dr / c_s = t_end), the core entropy change, the per-bin worst |<v_r>| / <c_s>
and the wall-clock time.  --r-max and --r-out move the gas edge and the checked range (defaults
1 and 0.8, the targets above).

Status (20010 particles, 2 ranks, 5 t_sc, gadfly 0455a145f3df): both schemes FAIL the targets
with the default r_max = r_200.  The free surface expands: its rarefaction head reaches
r_rf = 0.18 by t_end, i.e. the whole checked range, and the deviations grow monotonically
outwards (SPH t_end: rho -2.5 % at r = 0.21 to -22.5 % at 0.76, K -2.3 % to -8.6 %,
<v_r>/<c_s> +1.9 % to +19.5 %, mean 8.1 %; MFM: rho +6.3 % at 0.13 to -22.3 % at 0.75, K down to
-14.4 % in the core, mean <v_r>/<c_s> 6.6 %), with ICs that were then a radially remapped
glass.  With the edge moved out, --r-max 2 --r-out 0.4 (checked range r_in < r < 0.8 r_200, not
reached by the edge's rarefaction, r_rf = 1.34) and the relaxed ICs of today (their density
estimate at t = 0 within 1 % of the profile), SPH passes (rho 0.67 %, K 0.53 %, <v_r> 0.25 % of
<c_s>) and MFM misses the entropy (rho 4.93 %, K 7.66 % at r = 0.21): docs/validation.md.
--param KEY=VALUE adds parameter-file lines (e.g. MfmEntropicSwitch=0).

--live: the halo is live (ics/gadfly_ics/nfw_live.py, ``make_ics.py nfw-live``): --npart-dm equal-
mass DM particles (default 2e4) from an NFW halo with M_200 of DM inside r_200 and an exponential
cut-off beyond (Kazantzidis et al. 2004, r_d = 0.1 r_200; 1.286 M_200 of DM in all), velocities
from the isotropic f(E) of the Eddington (1916) inversion in the potential of DM + gas; the gas
sphere as above in hydrostatic equilibrium in M_DM(<r) + M_g(<r).  SelfGravityOn 1, no external
potential, eps = 0.002 for gas and DM (SofteningComovingClass0 and 1); radii about the shrinking-
sphere centre of the DM (Power et al. 2003).  Checked on the gas as above; reported: the DM
Lagrangian radii of 1-80 % of its mass and its shell masses (r > 3 eps), t_end against t = 0.
--live --dm-only: the DM halo alone (its f(E) in its own potential), --t-end in dynamical times
t_dyn = sqrt(r_s^3 / G M(<r_s)) = 0.199; asserted: the Lagrangian radii of 5-80 % of the mass
within max(3 %, 3 sigma) of t = 0, sigma = sqrt(2 q (1 - q) / N) / (q d ln M / d ln r) the noise of
the enclosed fraction q redrawn by phase mixing.  --adaptive-softening writes
AdaptiveGasSoftening 1 (with --self-gravity or --live).

Status (gadfly 896d010 + working tree, 2 ranks on a loaded 2-core machine): --live --dm-only,
2e4 DM, 5 t_dyn: r_5..r_80 change -2.34..+0.07 % (1 sigma 0.7-2.8 %), shell masses at r > 3 eps
within 1.8 sigma of t = 0, energy drift 5e-4, 262 s.  --live, SPH, 20010 gas + 2e4 DM, --r-max 2
--r-out 0.4, 5 t_sc (t_sc = 0.207): passes, rho within 1.28 %, K within 2.23 %, <v_r> 1.10 % of
<c_s> (worst bin 2.2 %); DM r_1, r_2, r_5 -4.7, -4.2, -3.7 % (1 sigma 5.6, 4.1, 2.8 %), r_10..r_80
within 1.4 %; 809 s.  MFM, the same, 2 t_sc only (time): passes, rho 2.96 %, K 2.64 %, <v_r>
1.23 % (worst bin 3.0 %); 412 s.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import time

import h5py
import numpy as np
from scipy.integrate import quad

from gadfly_testlib import (Checker, Runner, add_param_option, common_parser, extra_params,
                            fresh_dir, setup_paths, write_params)

GAMMA = 5.0 / 3.0
EPS = 0.002
NBINS = 15
TOL = 0.05
DM_FRACTIONS = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 0.8]
DM_BINS = 10
DM_TOL = 0.03  # --dm-only: Lagrangian radii of 5-80 % of the mass within 3 %


def build_scheme(gadfly: str) -> str:
    out = subprocess.run([gadfly, "--config"], capture_output=True, text=True, timeout=60).stdout
    for line in out.splitlines():
        if line.startswith("GADFLY_HYDRO="):
            return line.split("=", 1)[1].strip().lower()
    return "unknown"


def read(path: str, centre=None):
    """Gas of a snapshot with r, v_r (about ``centre``, default the origin), K and c_s."""
    with h5py.File(path, "r") as f:
        g = f["PartType0"]
        snap = {k: g[k][:] for k in ("Coordinates", "Velocities", "Masses", "Density",
                                      "InternalEnergy", "SmoothingLength")}
        snap["Time"] = float(f["Header"].attrs["Time"])
    x = snap["Coordinates"] - (0.0 if centre is None else centre)
    r = np.linalg.norm(x, axis=1)
    snap["r"] = r
    snap["vr"] = (x * snap["Velocities"]).sum(1) / np.maximum(r, 1e-300)
    snap["K"] = (GAMMA - 1) * snap["InternalEnergy"] * snap["Density"] ** (1 - GAMMA)
    snap["cs"] = np.sqrt(GAMMA * (GAMMA - 1) * snap["InternalEnergy"])
    return snap


def read_dm(path: str):
    """Dark matter (PartType1) of a snapshot: positions, velocities, masses and time."""
    with h5py.File(path, "r") as f:
        g = f["PartType1"]
        return {"x": g["Coordinates"][:], "v": g["Velocities"][:], "m": g["Masses"][:],
                "Time": float(f["Header"].attrs["Time"])}


def shrinking_centre(x: np.ndarray, m: np.ndarray) -> np.ndarray:
    """Shrinking-sphere centre (Power et al. 2003): radius x 0.8 until < 1 % of the mass is left."""
    c = (m[:, None] * x).sum(0) / m.sum()
    r_c = float(np.percentile(np.linalg.norm(x - c, axis=1), 90))
    while True:
        sel = np.linalg.norm(x - c, axis=1) < r_c
        if m[sel].sum() < 0.01 * m.sum() or sel.sum() < 100:
            return c
        c = (m[sel, None] * x[sel]).sum(0) / m[sel].sum()
        r_c *= 0.8


def dm_profile(c: Checker, d0, d1, halo, r_in: float, centres, assert_tol=None) -> float:
    """Report (assert with ``assert_tol``) the DM Lagrangian radii and shell densities, t_end vs 0."""
    from gadfly_py.gravity import lagrangian_radii
    lr = [lagrangian_radii(d["x"], d["m"], DM_FRACTIONS, center=cc) for d, cc in zip((d0, d1), centres)]
    dev = lr[1] / lr[0] - 1
    # phase mixing redraws the mass inside r: binomial noise sqrt(2 q (1 - q) / N) of the
    # enclosed fraction q, over q d ln M / d ln r (analytic) for the radius
    q = np.array(DM_FRACTIONS)
    slope = 4 * math.pi * lr[0] ** 3 * halo.dm.rho(lr[0]) / halo.dm.mass(lr[0])
    sigma = np.sqrt(2 * q * (1 - q) / len(d0["m"])) / (q * slope)
    c.figure("DM Lagrangian radii (fraction: r(0) -> r(t_end), change %, noise 1 sigma %): " +
             ", ".join(f"({f:g}: {a:.4f} -> {b:.4f}, {100 * e:+.2f}, {100 * sg:.2f})"
                       for f, a, b, e, sg in zip(DM_FRACTIONS, lr[0], lr[1], dev, sigma)))
    outer = q >= 0.05
    worst_lr = float(np.max(np.abs(dev[outer])))
    if assert_tol is not None:
        lim = np.maximum(assert_tol, 3 * sigma)
        k = int(np.argmax(np.abs(dev) / lim * outer))
        c.check(np.all(np.abs(dev[outer]) <= lim[outer]),
                f"DM Lagrangian radii of 5-80 % of the mass within max({100 * assert_tol:g} %, "
                f"3 sigma): worst r_{100 * q[k]:g} {100 * dev[k]:+.2f} % (limit {100 * lim[k]:.2f} %)")
    edges = np.logspace(math.log10(r_in), math.log10(halo.dm.r200), DM_BINS + 1)
    mid = np.sqrt(edges[1:] * edges[:-1])
    m_a = np.diff(halo.dm.mass(edges))
    counts = []
    for d, cc in zip((d0, d1), centres):
        r = np.linalg.norm(d["x"] - cc, axis=1)
        counts.append(np.histogram(r, edges, weights=d["m"])[0])
    n0 = np.maximum(counts[0] / d0["m"][0], 1)
    c.figure(f"DM shell mass per bin, r > 3 eps = {r_in:.4f} (r, t = 0 vs analytic %, t_end vs "
             "t = 0 %, Poisson 1 sigma %): " +
             ", ".join(f"({mid[k]:.3f} {100 * (counts[0][k] / m_a[k] - 1):+.1f} "
                       f"{100 * (counts[1][k] / counts[0][k] - 1):+.1f} {100 / math.sqrt(n0[k]):.1f})"
                       for k in range(DM_BINS)))
    dens = np.abs(counts[1] / counts[0] - 1)
    c.figure(f"DM shell mass, max |t_end / t = 0 - 1| = {100 * float(np.max(dens)):.2f} % "
             f"(bin r = {mid[int(np.argmax(dens))]:.3f}); max over bins of |dev| / sigma_Poisson "
             f"= {float(np.max(dens * np.sqrt(n0 / 2))):.2f}")
    return worst_lr


def resolved_radius(s, eps: float) -> float:
    """Smallest r of a 0.1 dex shell whose median H satisfies r >= 3 max(eps, H)."""
    r, h = s["r"], s["SmoothingLength"]
    edges = 10 ** np.arange(-4.0, 0.01, 0.1)
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (r >= lo) & (r < hi)
        if sel.sum() >= 20 and lo >= 3 * max(eps, float(np.median(h[sel]))):
            return float(lo)
    return float("nan")


def binned(s, model, edges):
    """Per bin: mass-weighted <rho>, <K>, their analytic counterparts, <v_r>, <c_s>, shell mass."""
    r, m = s["r"], s["Masses"]
    idx = np.digitize(r, edges) - 1
    out = {k: np.full(len(edges) - 1, np.nan) for k in
           ("rho", "rho_a", "K", "K_a", "vr", "cs", "mshell", "mshell_a", "n")}
    for k in range(len(edges) - 1):
        sel = idx == k
        if not sel.any():
            continue
        w = m[sel] / m[sel].sum()
        out["rho"][k] = np.sum(w * s["Density"][sel])
        out["rho_a"][k] = np.sum(w * model.rho_gas(r[sel]))
        out["K"][k] = np.sum(w * s["K"][sel])
        out["K_a"][k] = np.sum(w * model.entropy(r[sel]))
        out["vr"][k] = np.sum(w * s["vr"][sel])
        out["cs"][k] = np.sum(w * s["cs"][sel])
        out["mshell"][k] = m[sel].sum()
        out["mshell_a"][k] = model.mass_gas(edges[k + 1]) - model.mass_gas(edges[k])
        out["n"][k] = sel.sum()
    return out


def worst(a, b, sel=None):
    d = np.abs(a / b - 1)
    if sel is not None:
        d = d[sel]
    return (float(np.nanmax(d)), int(np.nanargmax(d))) if d.size else (float("nan"), -1)


def run_dm_only(args, c_name: str) -> None:
    """--live --dm-only: the DM halo alone in its own potential; Lagrangian radii asserted."""
    from gadfly_ics import write_ics
    from gadfly_ics.nfw_live import live_nfw_model, nfw_live_ics
    halo = live_nfw_model(gas=False)
    t_dyn = math.sqrt(halo.dm.r_s ** 3 / (halo.G * float(halo.dm.mass(halo.dm.r_s))))
    t_end = args.t_end * t_dyn
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "nfw_dm")
    ics = nfw_live_ics(0, args.npart_dm, seed=11)
    write_ics(ics, ic)
    out, listing = os.path.join(work, "output"), os.path.join(work, "outputs.txt")
    with open(listing, "w") as f:
        f.write(f"0\n{t_end:.17g}\n")
    param = write_params(os.path.join(work, "nfw_dm.param"), {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": t_end,
        "OutputListOn": 1, "OutputListFilename": listing, "TimeBetStatistics": t_end / 10,
        "SelfGravityOn": 1, "GravityConstantInternal": 1.0, "SofteningComovingClass1": EPS,
        "ErrTolIntAccuracy": 0.025, "MaxSizeTimestep": t_dyn / 20})
    t0 = time.time()
    Runner(args).run_ok(args.ranks, [param], work, log=os.path.join(work, "gadfly.log"),
                        timeout=1800)
    wall = time.time() - t0
    c = Checker(f"{c_name}: live NFW halo alone, {args.npart_dm} DM particles, {args.ranks} "
                f"rank(s), to {args.t_end:g} t_dyn(r_s)")
    c.figure(f"wall clock of the run {wall:.1f} s; t_dyn(r_s) = sqrt(r_s^3 / G M(<r_s)) = "
             f"{t_dyn:.4f}, orbital period at r_s {2 * math.pi * t_dyn:.4f}, t_end = {t_end:.4f}; "
             f"f(E) rebuilds rho to {ics.info['EddingtonDensityError']:.1e}")
    d0, d1 = (read_dm(os.path.join(out, f"snapshot_00{k}.hdf5")) for k in (0, 1))
    c.check(abs(d1["Time"] - t_end) <= 1e-6 * t_end,
            f"last snapshot at t = {d1['Time']:.5f} (t_end {t_end:.5f})")
    cen = [shrinking_centre(d["x"], d["m"]) for d in (d0, d1)]
    c.figure(f"DM centre (shrinking sphere) t = 0 {np.round(cen[0], 5).tolist()}, t_end "
             f"{np.round(cen[1], 5).tolist()}")
    e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
    c.figure(f"energy.txt: 2K/|W| at t = 0 {2 * e[0, 2] / abs(e[0, 8]):.4f}, max |E - E0| / |E0| "
             f"= {float(np.max(np.abs(e[:, 1] - e[0, 1])) / abs(e[0, 1])):.2e}")
    worst_lr = dm_profile(c, d0, d1, halo, 3 * EPS, cen, assert_tol=DM_TOL)
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump({"dm_lagr_dev": worst_lr}, f)
    c.finish()


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--case", choices=["sph", "mfm"], default=None,
                    help="expected scheme (default: the --gadfly build's; a mismatch fails)")
    ap.add_argument("--npart", type=int, default=20000)
    ap.add_argument("--np", type=int, default=2, dest="ranks")
    ap.add_argument("--t-end", type=float, default=5.0,
                    help="end time in central sound-crossing times r_s / c_s(r_s) (default 5; "
                         "with --dm-only in dynamical times at r_s)")
    ap.add_argument("--r-max", type=float, default=1.0,
                    help="gas truncation radius r_max in r_200 (default 1)")
    ap.add_argument("--r-out", type=float, default=0.8,
                    help="outer edge of the checked range in r_max (default 0.8)")
    ap.add_argument("--summary", default="", help="JSON file of the t_end profile deviations")
    ap.add_argument("--profiles-known-failure", action="store_true",
                    help="the 5 %% profile targets are known failures (MFM): report, do not assert")
    ap.add_argument("--self-gravity", action="store_true",
                    help="gas self-gravity on (tree), with the consistent ICs")
    ap.add_argument("--live", action="store_true",
                    help="live DM halo (Eddington f(E)) instead of the external potential: "
                         "SelfGravityOn 1 for gas and DM, no ExternalPotentialType")
    ap.add_argument("--npart-dm", type=int, default=20000, help="--live: DM particles (20000)")
    ap.add_argument("--dm-only", action="store_true",
                    help="--live: the DM halo alone (no gas); asserts its Lagrangian radii")
    ap.add_argument("--adaptive-softening", action="store_true",
                    help="write AdaptiveGasSoftening 1 (needs self-gravity: --self-gravity or --live)")
    add_param_option(ap)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics
    from gadfly_ics.nfw import nfw_gas_sphere, nfw_gas_sphere_ics

    scheme = build_scheme(os.path.abspath(args.gadfly))
    case = args.case or scheme
    live = args.live
    if args.dm_only:
        if not live:
            ap.error("--dm-only needs --live")
        run_dm_only(args, "NFW")
    sg = args.self_gravity or live
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "nfw")
    if live:
        from gadfly_ics.nfw_live import live_nfw_model, nfw_live_ics
        halo = live_nfw_model(r_max_over_r200=args.r_max)
        model = halo.gas
        ics = nfw_live_ics(args.npart, args.npart_dm, r_max_over_r200=args.r_max, seed=11)
    else:
        ics = nfw_gas_sphere_ics(args.npart, r_max_over_r200=args.r_max,
                                 self_gravity=sg, seed=11)
        model = nfw_gas_sphere(r_max_over_r200=args.r_max, self_gravity=sg)
    write_ics(ics, ic)
    t_sc = model.sound_crossing_time()
    t_end = args.t_end * t_sc
    out = os.path.join(work, "output")
    listing = os.path.join(work, "outputs.txt")
    with open(listing, "w") as f:
        f.write(f"0\n{t_end:.17g}\n")
    values = {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": t_end,
        "OutputListOn": 1, "OutputListFilename": listing, "TimeBetStatistics": t_end / 10,
        "SelfGravityOn": 1 if sg else 0, "GravityConstantInternal": 1.0,
        "SofteningComovingClass0": EPS, "ErrTolIntAccuracy": 0.025,
        "MaxSizeTimestep": t_sc / 20}
    if live:
        values["SofteningComovingClass1"] = EPS
    else:
        values.update({
            "ExternalPotentialType": 3, "ExternalPotentialMass": model.m200,
            "ExternalPotentialScaleRadius": model.r_s, "ExternalPotentialConcentration": model.c,
            "ExternalPotentialCentre": [0.0, 0.0, 0.0]})
    if args.adaptive_softening:
        values["AdaptiveGasSoftening"] = 1
    values.update(extra_params(ap, args))
    param = write_params(os.path.join(work, "nfw.param"), values)
    t0 = time.time()
    Runner(args).run_ok(args.ranks, [param], work, log=os.path.join(work, "gadfly.log"),
                        timeout=1800)
    wall = time.time() - t0
    what = " + live DM halo" if live else (" + self-gravity" if sg else "")
    c = Checker(f"NFW hydrostatic sphere, {case}{what}"
                f"{' + adaptive softening' if args.adaptive_softening else ''}, "
                f"{len(ics.particles[0]['Masses'])} particles"
                f"{f' + {args.npart_dm} DM' if live else ''}, {args.ranks} rank(s), "
                f"to {args.t_end:g} t_sc")
    c.check(case == scheme, f"build scheme {scheme} (gadfly --config) is the expected {case}")
    c.figure(f"wall clock of the run {wall:.1f} s; t_sc = r_s / c_s(r_s) = {t_sc:.4f}, "
             f"t_end = {t_end:.4f}")
    snaps = [os.path.join(out, f"snapshot_00{k}.hdf5") for k in (0, 1)]
    cen = [np.zeros(3), np.zeros(3)]
    if live:
        dms = [read_dm(p) for p in snaps]
        cen = [shrinking_centre(d["x"], d["m"]) for d in dms]
        c.figure(f"centre (DM shrinking sphere) t = 0 {np.round(cen[0], 5).tolist()}, t_end "
                 f"{np.round(cen[1], 5).tolist()}; gas radii about it")
    s0, s1 = (read(p, cc) for p, cc in zip(snaps, cen))
    c.check(abs(s1["Time"] - t_end) <= 1e-6 * t_end,
            f"last snapshot at t = {s1['Time']:.5f} (t_end {t_end:.5f})")
    eps = EPS if sg else 0.0
    r_in0, r_in1 = resolved_radius(s0, eps), resolved_radius(s1, eps)
    r_in = max(r_in0, r_in1)
    r_out = args.r_out * model.r_max
    if not (r_in < r_out):
        c.check(False, f"a resolved range r_in = {r_in:.4f} < r_out = {r_out:.3f} exists (more particles)")
        c.finish()
    c.figure(f"r_in = 3 max(eps, H) = {r_in:.4f} (t = 0: {r_in0:.4f}, t_end: {r_in1:.4f}); "
             f"r_out = {args.r_out:g} r_max = {r_out:.3f} (r_max = {model.r_max:g} r_200)")
    edges = np.logspace(math.log10(r_in), math.log10(r_out), NBINS + 1)
    mid = np.sqrt(edges[1:] * edges[:-1])
    # how far in the rarefaction from the free surface can have come by t_end
    f_t = lambda a: quad(lambda x: 1.0 / float(model.sound_speed(x)), a, model.r_max)[0] - t_end
    lo, hi = 1e-4, model.r_max
    if f_t(lo) < 0:
        r_rf = 0.0
    else:
        for _ in range(60):
            mid_r = 0.5 * (lo + hi)
            lo, hi = (mid_r, hi) if f_t(mid_r) > 0 else (lo, mid_r)
        r_rf = 0.5 * (lo + hi)
    inner = mid < r_rf
    c.figure(f"edge rarefaction head (sound travel from r_max) at r_rf = {r_rf:.3f} by t_end: "
             f"{int(inner.sum())} of {NBINS} bins lie at r < r_rf (not yet reached)")

    for label, s in (("t = 0", s0), ("t_end", s1)):
        b = binned(s, model, edges)
        d_rho, k_rho = worst(b["rho"], b["rho_a"])
        d_K, k_K = worst(b["K"], b["K_a"])
        d_m, k_m = worst(b["mshell"], b["mshell_a"])
        what_rho = (f"{label}: max |<rho>/rho_ICs - 1| = {100 * d_rho:.2f} % (bin r = "
                    f"{mid[k_rho]:.3f}), limit 5 %")
        what_K = (f"{label}: max |<K>/K_ICs - 1| = {100 * d_K:.2f} % (bin r = {mid[k_K]:.3f}), "
                  "limit 5 %")
        if label == "t_end":
            summary = {"rho_dev": float(d_rho), "K_dev": float(d_K)}
            if args.profiles_known_failure:
                c.figure(what_rho + " [known-failure target]")
                c.figure(what_K + " [known-failure target]")
            else:
                c.check(d_rho <= TOL, what_rho)
                c.check(d_K <= TOL, what_K)
        else:
            c.figure(what_rho + " [ICs + density estimate]")
            c.figure(what_K + " [ICs + density estimate]")
        c.figure(f"{label}: shell-mass density, max |M_shell/M_shell,ICs - 1| = {100 * d_m:.2f} % "
                 f"(bin r = {mid[k_m]:.3f}; {int(np.nanmin(b['n']))}-{int(np.nanmax(b['n']))} "
                 "particles per bin)")
        c.figure(f"{label}: per bin (r, rho/rho_ICs - 1 %, K/K_ICs - 1 %, <v_r>/<c_s> %): " +
                 ", ".join(f"({mid[k]:.3f} {100 * (b['rho'][k] / b['rho_a'][k] - 1):+.1f} "
                           f"{100 * (b['K'][k] / b['K_a'][k] - 1):+.1f} "
                           f"{100 * b['vr'][k] / b['cs'][k]:+.1f})" for k in range(NBINS)))
        if label == "t_end" and inner.any():
            c.figure(f"t_end, the bins at r < r_rf = {r_rf:.3f}: max |rho dev| "
                     f"{100 * worst(b['rho'], b['rho_a'], inner)[0]:.2f} %, max |K dev| "
                     f"{100 * worst(b['K'], b['K_a'], inner)[0]:.2f} %")
        if label == "t_end":
            b0 = binned(s0, model, edges)
            core = slice(0, 3)
            ratio = float(np.sum(b["K"][core] * b["mshell"][core]) / np.sum(b["mshell"][core]) /
                          (np.sum(b0["K"][core] * b0["mshell"][core]) / np.sum(b0["mshell"][core])))
            c.figure(f"core entropy (3 innermost bins, r < {edges[3]:.3f}) <K>(t_end) / <K>(0) = "
                     f"{ratio:.4f}")
            c.figure(f"worst bin |<v_r>| / <c_s> = {100 * float(np.nanmax(np.abs(b['vr'] / b['cs']))):.2f} %")

    sel = (s1["r"] > r_in) & (s1["r"] < r_out)
    m = s1["Masses"][sel]
    vr = float(np.sum(m * s1["vr"][sel]) / m.sum())
    cs = float(np.sum(m * s1["cs"][sel]) / m.sum())
    c.check(abs(vr) <= TOL * cs, f"t_end, {r_in:.3f} < r < {r_out:.2f}: |<v_r>| = {abs(vr):.2e} "
                                 f"= {100 * abs(vr) / cs:.2f} % of <c_s> = {cs:.3f}, limit 5 %")
    m_all = s1["Masses"]
    c.figure(f"t_end, whole sphere: <v_r> = {np.sum(m_all * s1['vr']) / m_all.sum():+.3e}, "
             f"<c_s> = {np.sum(m_all * s1['cs']) / m_all.sum():.3f}")
    if live:
        summary["dm_lagr_dev"] = dm_profile(c, dms[0], dms[1], halo, 3 * EPS, cen)
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f)
    c.finish()




if __name__ == "__main__":
    main()
