#!/usr/bin/env python3
"""Gas density against radius with the analytic Plummer profile: gadfly's default demo plot.

    python3 scripts/plot_density.py output/snap_010 -o density.png \
        [--plummer-mass M --plummer-a a --center x y z]

Every gas particle is shown (log-log scatter of rho_i against r_i), with the binned median
and 16-84 percentile band, and the analytic rho(r) = 3M/(4 pi a^3) (1 + r^2/a^2)^(-5/2);
the lower panel shows the relative deviation.  The median relative deviation per radial bin
is printed.  Without ``--plummer-mass`` / ``--plummer-a``, M is the total gas mass and a is
derived from the half-mass radius (r_1/2 = 1.3048 a).  The centre defaults to the box centre
for periodic boxes and to the centre of mass for isolated ones.  Snapshots without a
``Density`` field (e.g. ICs) are shown as shell-averaged densities from the masses.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import List, Optional

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from gadfly_py.analytic import plummer_density, plummer_half_mass_radius  # noqa: E402
from gadfly_py.plot import (STYLE, binned_percentiles, centre_of_mass, log_bins,  # noqa: E402
                            plt, radii, save_figure, scatter_style)
from gadfly_py.snapshot import read_snapshot  # noqa: E402


def density_profile(snap, ptype: int = 0, mass: Optional[float] = None,
                    a: Optional[float] = None, centre: Optional[List[float]] = None,
                    nbins: int = 20) -> dict:
    """Radii, densities, the Plummer reference and per-bin statistics of one snapshot.

    Returns a dict with keys ``r``, ``rho``, ``per_particle`` (True if ``rho`` is the
    snapshot's ``Density``, False if shell-averaged), ``M``, ``a``, ``a_source``, ``centre``,
    ``edges``, ``counts`` and ``median_dev`` (median of (rho - rho_P)/rho_P per bin).
    """
    part = snap.part(ptype)
    if part.n == 0:
        raise ValueError(f"snapshot has no PartType{ptype} particles")
    pos = part["Coordinates"]
    m = part["Masses"]
    box = snap.boxsize
    if centre is None:
        centre = 0.5 * box if snap.periodic else centre_of_mass(pos, m)
    centre = np.asarray(centre, dtype=np.float64)
    r = radii(pos, centre, box if snap.periodic else None)
    M = float(m.sum()) if mass is None else float(mass)
    if a is None:
        order = np.argsort(r)
        r_half = float(np.interp(0.5 * m.sum(), np.cumsum(m[order]), r[order]))
        a = r_half / plummer_half_mass_radius(1.0)
        a_source = "from half-mass radius"
    else:
        a_source = "given"
    rpos = r[r > 0]
    lo, hi = (np.percentile(rpos, [0.1, 99.9]) if len(rpos) >= 200
              else (rpos.min(), rpos.max()))
    edges = log_bins(rpos, nbins, lo, hi)  # particles outside are plotted, not binned
    if "Density" in part:
        rho, r_plot, per_particle = part["Density"], r, True
    else:  # shell-averaged density from the masses
        idx = np.digitize(r, edges) - 1
        inside = (idx >= 0) & (idx < nbins)
        shell_mass = np.bincount(idx[inside], weights=m[inside], minlength=nbins)
        vol = 4.0 / 3.0 * np.pi * (edges[1:] ** 3 - edges[:-1] ** 3)
        r_plot = np.sqrt(edges[:-1] * edges[1:])
        rho, per_particle = np.where(shell_mass > 0, shell_mass / vol, np.nan), False
    dev = rho / plummer_density(r_plot, M, a) - 1.0
    _, med, counts = binned_percentiles(r_plot, dev, edges, q=(50,))
    if not per_particle:
        counts = np.bincount(idx[inside], minlength=nbins)
    return {"r": r_plot, "rho": rho, "dev": dev, "per_particle": per_particle, "M": M, "a": a,
            "a_source": a_source, "centre": centre, "edges": edges, "counts": counts,
            "median_dev": med[:, 0], "n": part.n}


def report(prof: dict) -> str:
    """Table of the median relative deviation per radial bin (printed by :func:`main`)."""
    kind = "per-particle Density" if prof["per_particle"] else "shell-averaged density"
    lines = [f"# Plummer M = {prof['M']:.6g}, a = {prof['a']:.6g} ({prof['a_source']}); "
             f"centre = ({', '.join(f'{c:.6g}' for c in prof['centre'])}); {kind}",
             f"# {'r_lo':>11} {'r_hi':>11} {'N':>8} {'median (rho-rho_P)/rho_P':>26}"]
    e = prof["edges"]
    for b in range(len(e) - 1):
        md = prof["median_dev"][b]
        lines.append(f"  {e[b]:11.4e} {e[b + 1]:11.4e} {prof['counts'][b]:8d} "
                     f"{md:+26.4e}" if np.isfinite(md) else
                     f"  {e[b]:11.4e} {e[b + 1]:11.4e} {prof['counts'][b]:8d} {'-':>26}")
    good = np.isfinite(prof["dev"])
    lines.append(f"# overall median |rho-rho_P|/rho_P = {np.median(np.abs(prof['dev'][good])):.4e}")
    return "\n".join(lines)


def plot(prof: dict, snap, output: str, title: Optional[str] = None) -> str:
    """Draw the two-panel density figure and save it to ``output``."""
    r, rho, dev = prof["r"], prof["rho"], prof["dev"]
    edges = prof["edges"]
    with plt.rc_context(STYLE):
        fig, (ax, axd) = plt.subplots(2, 1, figsize=(6.4, 6.2), sharex=True,
                                      gridspec_kw={"height_ratios": [3, 1.15], "hspace": 0.05})
        rpos = r[r > 0]
        rr = np.logspace(np.log10(min(edges[0], rpos.min())),
                         np.log10(max(edges[-1], rpos.max())), 300)
        ref = plummer_density(rr, prof["M"], prof["a"])
        if prof["per_particle"]:
            ax.scatter(r, rho, color="tab:blue", lw=0, rasterized=True,
                       label=f"gas particles ({prof['n']:,})", **scatter_style(len(r)))
            c, pct, cnt = binned_percentiles(r, rho, edges)
            ok = cnt > 0
            ax.fill_between(c[ok], pct[ok, 0], pct[ok, 2], color="tab:orange", alpha=0.25,
                            lw=0, label="16-84 percentile")
            ax.plot(c[ok], pct[ok, 1], "o-", color="tab:orange", ms=3.5, lw=1.2,
                    label="binned median")
            axd.scatter(r, dev, color="tab:blue", lw=0, rasterized=True,
                        **scatter_style(len(r)))
        else:
            ok = np.isfinite(rho)
            ax.plot(r[ok], rho[ok], "o", color="tab:blue", ms=4.5,
                    label=f"shell average ({prof['n']:,} particles)")
        ok = np.isfinite(prof["median_dev"])
        axd.plot(np.sqrt(edges[:-1] * edges[1:])[ok], prof["median_dev"][ok], "o-",
                 color="tab:orange", ms=3.5, lw=1.2)
        ax.plot(rr, ref, "k-", lw=1.6,
                label=rf"Plummer: $M={prof['M']:.4g}$, $a={prof['a']:.4g}$")
        ax.set_xscale("log")
        ax.set_yscale("log")
        pos_rho = rho[np.isfinite(rho) & (rho > 0)]
        if len(pos_rho):
            ax.set_ylim(max(pos_rho.min(), ref.min() * 0.3) * 0.5, max(pos_rho.max(), ref.max()) * 2)
        ax.set_ylabel(r"density $\rho$  [code mass / code length$^3$]")
        ax.legend(loc="lower left")
        axd.axhline(0.0, color="k", lw=1.0)
        axd.set_xscale("log")
        big = np.nanmax(np.abs(prof["median_dev"])) if ok.any() else 0.0
        axd.set_ylim(*((-0.5, 0.5) if big < 0.45 else (-1.0, 1.0)))
        axd.set_xlabel(r"radius $r$  [code length]")
        axd.set_ylabel(r"$\rho/\rho_\mathrm{P} - 1$")
        if title is None:
            title = (f"gadfly: gas density, N = {prof['n']:,}, t = {snap.time:.4g}"
                     + ("" if prof["per_particle"] else "  (no Density field)"))
        ax.set_title(title)
        return save_figure(fig, output)


def main(argv: Optional[List[str]] = None) -> int:
    """Command-line entry point; returns the exit status."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("snapshot", help="snapshot file, base name (out/snap_010) or snapdir")
    p.add_argument("-o", "--output", default="density.png", help="output image (density.png)")
    p.add_argument("--plummer-mass", type=float, default=None, help="Plummer mass M")
    p.add_argument("--plummer-a", type=float, default=None, help="Plummer scale radius a")
    p.add_argument("--center", "--centre", type=float, nargs=3, default=None,
                   metavar=("X", "Y", "Z"), help="centre of the profile")
    p.add_argument("--nbins", type=int, default=20, help="radial bins (default 20)")
    p.add_argument("--type", type=int, default=0, help="particle type (default 0, gas)")
    p.add_argument("--title", default=None, help="override the title")
    args = p.parse_args(argv)
    snap = read_snapshot(args.snapshot)
    prof = density_profile(snap, args.type, args.plummer_mass, args.plummer_a, args.center,
                           args.nbins)
    print(report(prof))
    out = plot(prof, snap, args.output, args.title)
    print(f"# wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
