#!/usr/bin/env python3
"""Plots of the self-gravity regression runs: free fall, Plummer equilibrium, Evrard collapse.

Reads finished run directories (GADGET-format HDF5 snapshots ``snapshot_NNN.hdf5`` and
``energy.txt``) and writes one PNG per plot; a plot whose inputs are missing or incomplete (a
test still running) is skipped with a message.  Reproduce with, from the repository root::

    ctest --test-dir build/release -R 'regression.gravity.(free_fall|plummer|evrard)'
    build/venv/bin/python scripts/plot_gravity.py [--outdir docs/images] [--only free_fall ...]

1. ``gravity_free_fall.png`` (numerics.md 8.11; ctest regression.gravity.free_fall.dm.np1 and,
   optional, regression.gravity.free_fall.sph / .mfm): Lagrangian radii r_10, r_50, r_90 (mass
   fractions about the centre of mass) of the cold uniform sphere (G = M = R = 1, rho0 =
   3/(4 pi), t_ff = 1.1107) at t = 0, 0.3, 0.6, 0.9 t_ff (markers) with the homologous cycloid
   r0 cos^2(zeta) of scripts/gadfly_py/gravity.py (lines); the relative deviation r/r_exact - 1
   in percent; for the gas runs the mass-weighted mean u of the inner half of the mass over
   the adiabatic value u0 (r0_50 / r_50)^2, u0 = 1e-6 (log scale; 1 = adiabatic).
2. ``gravity_plummer.png`` (ctest regression.gravity.plummer, np1 and np2): relative energy
   error (E - E0)/|E0| of energy.txt against time on 1 and 2 ranks, and the Lagrangian radii
   of 10/50/90 % at t = 0 and t = 10 (snapshot_000, snapshot_001) as markers.
3. ``gravity_evrard.png`` (numerics.md 8.8; ctest regression.gravity.evrard.sph / .mfm, or any
   run given with ``--evrard [LABEL=]DIR``): kinetic K, thermal U, potential W and total E of
   energy.txt against time, and the radial profiles of density, entropy P/rho^gamma and radial
   velocity (mass-weighted, 30 log bins on 0.01..1) of the snapshot closest to t = 0.8 against
   the 1D PPM reference tests/regression/data/evrard_exact_t0.8.txt.
"""

from __future__ import annotations

import argparse
import glob
import math
import os
import sys

import h5py
import matplotlib.ticker
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, HERE)

from gadfly_py.gravity import free_fall_radius, lagrangian_radii  # noqa: E402
from gadfly_py.plot import STYLE, plt, save_figure  # noqa: E402

REG = os.path.join(ROOT, "build", "release", "tests", "regression")
FRACTIONS = [0.1, 0.5, 0.9]
FCOLORS = ["tab:blue", "tab:orange", "tab:green"]
MARKERS = {"dm": "o", "sph": "s", "mfm": "^", "np1": "o", "np2": "s"}
RHO0_FF = 3.0 / (4.0 * math.pi)
T_FF = math.sqrt(3.0 * math.pi / (32.0 * RHO0_FF))
U0_FF = 1e-6
GAMMA = 5.0 / 3.0
EVRARD_REF = os.path.join(ROOT, "tests", "regression", "data", "evrard_exact_t0.8.txt")


class Skip(Exception):
    """Input missing or incomplete: the plot (or one run of it) is skipped."""


def read_snap(path: str, ptype: int, fields=("Coordinates", "Masses")) -> dict:
    """Header Time and the given datasets of PartType``ptype`` of one snapshot file."""
    if not os.path.isfile(path):
        raise Skip(f"{path} missing")
    try:
        with h5py.File(path, "r") as f:
            g = f[f"PartType{ptype}"]
            out = {k: g[k][:] for k in fields}
            out["time"] = float(f["Header"].attrs["Time"])
    except (OSError, KeyError) as exc:  # being written, or no such type
        raise Skip(f"{path} unreadable ({exc})") from exc
    return out


def read_energy(outdir: str) -> np.ndarray:
    """Rows of energy.txt (time E_total E_kinetic E_thermal p_x p_y p_z mass E_potential ...)."""
    path = os.path.join(outdir, "energy.txt")
    if not os.path.isfile(path):
        raise Skip(f"{path} missing")
    e = np.atleast_2d(np.loadtxt(path, comments="#"))
    if e.shape[0] < 2 or e.shape[1] < 9:
        raise Skip(f"{path} has too few rows or columns")
    return e


def plot_free_fall(runs: dict, out: str) -> str:
    """Lagrangian radii, their deviation from the cycloid and (gas) the u ratio of the free fall."""
    data = {}
    for name, (outdir, ptype) in runs.items():
        try:
            snaps = [read_snap(os.path.join(outdir, f"snapshot_{k:03d}.hdf5"), ptype,
                               ("Coordinates", "Masses") + (("InternalEnergy",) if ptype == 0
                                                            else ())) for k in range(4)]
        except Skip as exc:
            print(f"free fall: skipping {name}: {exc}")
            continue
        t = np.array([s["time"] for s in snaps])
        r = np.array([lagrangian_radii(s["Coordinates"], s["Masses"], FRACTIONS) for s in snaps])
        want = free_fall_radius(r[0][None, :], t[:, None], RHO0_FF)
        ratio = None
        if ptype == 0:
            ratio = []
            for s, rk in zip(snaps, r):
                x, m, u = s["Coordinates"], s["Masses"], s["InternalEnergy"]
                com = (m[:, None] * x).sum(0) / m.sum()
                inner = np.linalg.norm(x - com, axis=1) < rk[1]
                ratio.append(np.sum(m[inner] * u[inner]) / np.sum(m[inner])
                             / (U0_FF * (r[0][1] / rk[1]) ** 2))
            ratio = np.array(ratio)
        data[name] = (t, r, 100.0 * (r / want - 1.0), ratio)
        worst = np.unravel_index(np.argmax(np.abs(data[name][2])), r.shape)
        msg = (f"free fall {name}: largest |dev| {data[name][2][worst]:+.2f} % "
               f"(r_{int(100 * FRACTIONS[worst[1]])} at t = {t[worst[0]] / T_FF:.2f} t_ff)")
        if ratio is not None:
            msg += f"; <u>/u_ad = {', '.join(f'{q:.3g}' for q in ratio)}"
        print(msg)
    if not data:
        raise Skip("no complete free-fall run")
    gas = any(d[3] is not None for d in data.values())
    fig, axes = plt.subplots(1, 3 if gas else 2, figsize=(13.5 if gas else 9.5, 4.0))
    tt = np.linspace(0.0, 0.95 * T_FF, 200)
    r0 = next(iter(data.values()))[1][0]
    for f, c, r0f in zip(FRACTIONS, FCOLORS, r0):
        axes[0].plot(tt / T_FF, free_fall_radius(r0f, tt, RHO0_FF), color=c, lw=1.2,
                     label=f"$r_{{{int(100 * f)}}}$ exact")
    for name, (t, r, dev, ratio) in data.items():
        mk = MARKERS.get(name, "o")
        for j, c in enumerate(FCOLORS):
            axes[0].plot(t / T_FF, r[:, j], mk, color=c, mfc="none", ms=6)
            axes[1].plot(t / T_FF, dev[:, j], mk + "-", color=c, mfc="none", ms=6, lw=0.8)
        axes[0].plot([], [], mk, color="k", mfc="none", label=name)
        if ratio is not None:
            axes[2].plot(t / T_FF, ratio, mk + "-", color="k", mfc="none", label=name)
    axes[0].set(xlabel="$t / t_{ff}$", ylabel="Lagrangian radius", title="cold sphere free fall")
    axes[0].legend(ncol=2)
    axes[1].axhline(0.0, color="k", lw=0.8)
    axes[1].set(xlabel="$t / t_{ff}$", ylabel="$r / r_{exact} - 1$ [%]",
                title="deviation from the cycloid")
    if gas:
        axes[2].axhline(1.0, color="k", lw=0.8, ls=":")
        axes[2].set_yscale("log")
        axes[2].set(xlabel="$t / t_{ff}$", ylabel=r"$\langle u\rangle_{<r_{50}}$ / "
                    r"$u_0 (r_{0,50}/r_{50})^2$", title="gas: inner-half u / adiabatic")
        axes[2].legend()
    fig.tight_layout()
    return save_figure(fig, out)


def plot_plummer(runs: dict, out: str) -> str:
    """Energy error against time and Lagrangian radii at t = 0 and 10 of the Plummer runs."""
    data = {}
    for name, outdir in runs.items():
        try:
            e = read_energy(outdir)
            s = [read_snap(os.path.join(outdir, f"snapshot_{k:03d}.hdf5"), 1) for k in (0, 1)]
        except Skip as exc:
            print(f"plummer: skipping {name}: {exc}")
            continue
        t = np.array([x["time"] for x in s])
        r = np.array([lagrangian_radii(x["Coordinates"], x["Masses"], FRACTIONS) for x in s])
        de = (e[:, 1] - e[0, 1]) / abs(e[0, 1])
        data[name] = (e[:, 0], de, t, r)
        print(f"plummer {name}: max |E - E0|/|E0| = {np.max(np.abs(de)):.2e}; r(t={t[1]:g}) / "
              f"r(0) - 1 = {', '.join(f'{100 * q:+.2f} %' for q in r[1] / r[0] - 1)}")
    if not data:
        raise Skip("no complete Plummer run")
    fig, axes = plt.subplots(1, 2, figsize=(10.0, 4.0))
    for i, (name, (te, de, t, r)) in enumerate(data.items()):
        mk = MARKERS.get(name, "o")
        axes[0].plot(te, de, mk + "-", ms=3, lw=1.0, label=name)
        for j, (f, c) in enumerate(zip(FRACTIONS, FCOLORS)):
            axes[1].plot(t + 0.15 * i, r[:, j], mk, color=c, mfc="none" if i else c, ms=7,
                         label=f"$r_{{{int(100 * f)}}}$" if i == 0 else None)
        axes[1].plot([], [], mk, color="k", mfc="none" if i else "k", label=name)
    axes[0].axhline(0.0, color="k", lw=0.8)
    axes[0].set(xlabel="t", ylabel="$(E - E_0)/|E_0|$", title="Plummer sphere: energy")
    axes[0].ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    axes[0].legend()
    for j, c in enumerate(FCOLORS):  # change r(10)/r(0) - 1 of every run, next to its markers
        text = " / ".join(f"{100 * (d[3][-1, j] / d[3][0, j] - 1):+.2f} %" for d in data.values())
        t_last, r_last = next(iter(data.values()))[2][-1], next(iter(data.values()))[3][-1, j]
        axes[1].annotate(text, (t_last, r_last), xytext=(-12, 0),
                         textcoords="offset points", ha="right", va="center", fontsize=8.5,
                         color=c)
    axes[1].set_yscale("log")
    axes[1].yaxis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axes[1].yaxis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    axes[1].set(xlabel="t", ylabel="Lagrangian radius", title="10/50/90 % mass radii (change by t = 10: " + " / ".join(data) + ")",
                xlim=(-1, 11))
    axes[1].legend(ncol=2)
    fig.tight_layout()
    return save_figure(fig, out)


def evrard_profiles(path: str, nbins: int = 30):
    """Mass-weighted density, entropy and radial velocity in log bins on 0.01..1."""
    s = read_snap(path, 0, ("Coordinates", "Velocities", "Masses", "InternalEnergy", "Density"))
    x, v, m, u, rho = (s[k] for k in ("Coordinates", "Velocities", "Masses", "InternalEnergy",
                                      "Density"))
    d = x - (m[:, None] * x).sum(0) / m.sum()
    r = np.linalg.norm(d, axis=1)
    vr = (d * v).sum(1) / np.maximum(r, 1e-300)
    ent = (GAMMA - 1.0) * u * rho / rho ** GAMMA
    edges = np.logspace(-2, 0, nbins + 1)
    idx = np.digitize(r, edges) - 1
    ok = (idx >= 0) & (idx < nbins)
    w = np.bincount(idx[ok], weights=m[ok], minlength=nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        prof = {k: np.bincount(idx[ok], weights=(m * q)[ok], minlength=nbins) / w
                for k, q in (("rho", rho), ("A", ent), ("vr", vr))}
    return np.sqrt(edges[1:] * edges[:-1]), prof, s["time"]


def plot_evrard(runs: dict, out: str) -> str:
    """Energies against time and t = 0.8 profiles against the PPM reference."""
    data = {}
    for name, outdir in runs.items():
        try:
            e = read_energy(outdir)
            times = {}
            for p in glob.glob(os.path.join(outdir, "snapshot_*.hdf5")):
                try:
                    with h5py.File(p, "r") as f:
                        times[p] = float(f["Header"].attrs["Time"])
                except (OSError, KeyError):
                    continue
            if not times:
                raise Skip(f"no readable snapshot in {outdir}")
            path = min(times, key=lambda p: abs(times[p] - 0.8))
            if abs(times[path] - 0.8) > 0.05:
                raise Skip(f"no snapshot near t = 0.8 (closest t = {times[path]:g}; running?)")
            rmid, prof, t = evrard_profiles(path)
        except Skip as exc:
            print(f"evrard: skipping {name}: {exc}")
            continue
        data[name] = (e, rmid, prof, t)
        upto = e[:, 0] <= t + 1e-9
        print(f"evrard {name}: {os.path.basename(path)} at t = {t:g}; max |E - E0|/|E0| up to "
              f"t = {e[upto, 0].max():g}: {np.max(np.abs(e[upto, 1] - e[0, 1])) / abs(e[0, 1]):.2e}")
    if not data:
        raise Skip("no complete Evrard run")
    ref = np.loadtxt(EVRARD_REF, comments="#")
    fig, axes = plt.subplots(2, 2, figsize=(10.5, 8.0))
    ax_e, ax_rho, ax_a, ax_v = axes.ravel()
    styles = ["-", "--", "-.", ":"]
    for i, (name, (e, rmid, prof, t)) in enumerate(data.items()):
        ls = styles[i % len(styles)]
        for col, lab, c in ((2, "K", "tab:red"), (3, "U", "tab:orange"), (8, "W", "tab:blue"),
                            (1, "E", "k")):
            ax_e.plot(e[:, 0], e[:, col], ls, color=c, label=f"{lab} {name}")
        mk = "os^v"[i % 4]
        ax_rho.loglog(rmid, prof["rho"], mk, mfc="none", ms=5, label=f"{name}, t = {t:g}")
        ax_a.loglog(rmid, prof["A"], mk, mfc="none", ms=5, label=name)
        ax_v.semilogx(rmid, prof["vr"], mk, mfc="none", ms=5, label=name)
    for ax, col in ((ax_rho, 1), (ax_a, 2), (ax_v, 3)):
        ax.plot(ref[:, 0], ref[:, col], "k-", lw=1.2, label="PPM reference")
        ax.set_xlim(0.01, 1.0)
        ax.set_xlabel("r")
        ax.legend()
    ax_e.set(xlabel="t", ylabel="energy", title="Evrard collapse: energies")
    ax_e.legend(ncol=2, fontsize=8)
    ax_rho.set(ylabel=r"$\rho$", title="density, t = 0.8")
    ax_a.set(ylabel=r"$P / \rho^\gamma$", title="entropy, t = 0.8")
    ax_v.set(ylabel="$v_r$", title="radial velocity, t = 0.8")
    fig.tight_layout()
    return save_figure(fig, out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--regression-dir", default=REG,
                    help="ctest regression build folder (default build/release/tests/regression)")
    ap.add_argument("--outdir", default=os.path.join(ROOT, "docs", "images"))
    ap.add_argument("--only", nargs="+", choices=["free_fall", "plummer", "evrard"],
                    help="make only these plots")
    ap.add_argument("--evrard", action="append", metavar="[LABEL=]DIR",
                    help="Evrard run output folder (repeatable; replaces the ctest defaults)")
    a = ap.parse_args(argv)
    reg = a.regression_dir
    ff = {"dm": (os.path.join(reg, "regression.gravity.free_fall.dm.np1", "output"), 1)}
    for s in ("sph", "mfm"):
        ff[s] = (os.path.join(reg, f"regression.gravity.free_fall.{s}", "output"), 0)
    pl = {n: os.path.join(reg, "regression.gravity.plummer", n, "output") for n in ("np1", "np2")}
    if a.evrard:
        ev = {}
        for item in a.evrard:
            label, _, d = item.rpartition("=")
            ev[label or os.path.basename(os.path.normpath(d))] = d
    else:
        ev = {s: os.path.join(reg, f"regression.gravity.evrard.{s}", "output")
              for s in ("sph", "mfm")}
    plots = [("free_fall", plot_free_fall, ff), ("plummer", plot_plummer, pl),
             ("evrard", plot_evrard, ev)]
    plt.rcParams.update(STYLE)
    for key, func, runs in plots:
        if a.only and key not in a.only:
            continue
        try:
            print("wrote", func(runs, os.path.join(a.outdir, f"gravity_{key}.png")))
        except Skip as exc:
            print(f"{key}: skipped ({exc})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
