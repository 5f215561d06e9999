#!/usr/bin/env python3
"""Compare a Sedov-Taylor blast snapshot with the self-similar solution (numerics.md 8.2).

E, rho0, gamma, dimension, centre and box come from ``/ICInfo`` (ics/gadfly_ics/sedov.py),
found in the snapshot, in ``--ics`` or via ``/Parameters/InitCondFile``; each can be given
on the command line.  2D and 3D (1D: planar, |x - centre|).

Examples::

    python3 scripts/check_sedov.py output/snap_010 --plot sedov.png
    python3 scripts/check_sedov.py output/snap_010 --max-radius-error 0.05 \\
        --min-peak-density 2.5 --max-angular-scatter 0.05 --assert "l1_density<=0.3"

Measured keys: time, R_exact (analytic R_s), R_peak (radius of the maximum of the radially
binned density), radius_error (|R_peak/R_s - 1|), R_edge and edge_error (outer half-maximum
radius of the binned density, less biased for a sharp shock), radius_error_h (|R_peak - R_s| / mean
smoothing length near the shock, if ``SmoothingLength`` is stored), peak_density (maximum
binned density), peak_ratio (/ post-shock rho_2), l1_density, l1p_density (inside R_s, units
of rho0), shock_scatter (rms/mean of the per-sector peak radii), density_scatter (std/mean
of rho in radial bins near the peak, includes the radial gradient inside a bin),
sector_scatter (rms over angular sectors of the sector-mean rho near the peak / mean).
Exit status 1 if a check fails, 2 if the input cannot be analysed.
In-process use: ``check_sedov.check(path, ...)``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence

import numpy as np

from gadfly_py import errors
from gadfly_py.checktools import CheckResult, find_icinfo, gas_state, resolve_gamma
from gadfly_py.sedov import sedov_solution
from gadfly_py.snapshot import read_snapshot

__all__ = ["measure", "check", "plot", "main"]


def _params(snap, ics, energy, rho0, gamma, dim, centre):
    info = find_icinfo(snap, ics)
    g = resolve_gamma(snap, info, gamma)
    source = "ICInfo" if info else "defaults/options"
    dim = int(dim if dim is not None else info.get("Dimension", snap.dimension))
    E = float(energy if energy is not None else info.get("Energy", 1.0))
    r0 = float(rho0 if rho0 is not None else info.get("Rho0", 1.0))
    box = np.atleast_1d(np.asarray(info.get("BoxSides", snap.boxsize), dtype=float))
    box = np.broadcast_to(box, (3,)) if box.size in (1, 3) else box
    if centre is None:
        centre = info.get("Centre", 0.5 * box[:dim])
    c = np.zeros(3)
    c[:dim] = np.atleast_1d(np.asarray(centre, dtype=float))[:dim]
    p0 = float(info.get("P0", 0.0))
    return g, dim, E, r0, c, box, p0, source


def measure(path: str, ics: Optional[str] = None, energy: Optional[float] = None,
            rho0: Optional[float] = None, gamma: Optional[float] = None,
            dim: Optional[int] = None, centre=None, nbins: int = 100, r_max_factor: float = 1.5,
            n_phi: int = 8, n_theta: int = 4, periodic: bool = True, mode: str = "centre"):
    """Measure one snapshot; returns (measured dict, data dict for plotting)."""
    snap = read_snapshot(path)
    g, dim, E, r0, c, box, p0, source = _params(snap, ics, energy, rho0, gamma, dim, centre)
    gs = gas_state(snap, g)
    t = snap.time
    if t <= 0:
        raise ValueError(f"{path}: time {t} <= 0, no Sedov solution")
    sol = sedov_solution(g, dim)
    R = float(sol.shock_radius(t, E, r0))
    d = errors.periodic_offsets(gs["pos"], c, box if periodic and snap.periodic else None, dim)
    r = np.sqrt(np.sum(d * d, axis=1))
    rho = gs["rho"]
    vr = np.sum(gs["vel"][:, :dim] * d, axis=1) / np.where(r > 0, r, 1.0)
    r_max = r_max_factor * R
    m = {"time": t, "params_from": source, "gamma": g, "dim": dim, "energy": E, "rho0": r0,
         "R_exact": R}
    m["R_peak"] = errors.peak_radius(r, rho, r_max, nbins)
    m["radius_error"] = abs(m["R_peak"] / R - 1.0)
    _, mb, nb = errors.radial_profile(r, rho, r_max, nbins)
    m["peak_density"] = float(np.nanmax(np.where(nb > 0, mb, np.nan)))
    rho2 = sol.post_shock_state(t, E, r0)[0]
    m["peak_ratio"] = m["peak_density"] / rho2
    if gs["h"] is not None:
        near = np.abs(r - R) < 0.1 * R
        if np.any(near):
            h = float(np.mean(gs["h"][near]))
            m["h_shock"] = h
            m["radius_error_h"] = abs(m["R_peak"] - R) / h
    m.update(errors.sedov_density_l1(r, rho, lambda rr: sol.profile(rr, t, E, r0)[0], R,
                                     nbins=max(4, int(round(nbins / r_max_factor))), rho0=r0,
                                     mode=mode))
    if dim >= 2:
        sc = errors.shock_radius_scatter(d, rho, r_max, nbins, n_phi, n_theta)
        m["shock_scatter"] = sc["scatter"]
        m["n_sectors"] = int(len(sc["radii"]))
    m["R_edge"] = errors.shock_edge_radius(r, rho, r_max, nbins, r0)
    m["edge_error"] = abs(m["R_edge"] / R - 1.0)
    dr = r_max / nbins
    m["density_scatter"] = errors.density_scatter_near_peak(r, rho, m["R_peak"], 1.5 * dr, 3)
    if dim >= 2:
        m["sector_scatter"] = errors.sector_density_scatter(
            d, rho, m["R_peak"] - 1.5 * dr, m["R_peak"] + 1.5 * dr, 3, n_phi, n_theta)
    data = {"r": r, "rho": rho, "vr": vr, "P": gs["P"], "sol": sol, "t": t, "E": E,
            "rho0": r0, "p0": p0, "r_max": r_max, "nbins": nbins, "R": R}
    return m, data


def check(path: str, max_radius_error=None, max_radius_error_h=None, min_peak_density=None,
          max_l1_density=None, max_angular_scatter=None, max_density_scatter=None,
          max_sector_scatter=None, asserts: Sequence[str] = (), plot_path: Optional[str] = None,
          **kwargs) -> CheckResult:
    """Measure ``path`` (keywords of :func:`measure`) and apply the tolerances."""
    m, data = measure(path, **kwargs)
    res = CheckResult(measured=m)
    for key, op, lim in (("radius_error", "<=", max_radius_error),
                         ("radius_error_h", "<=", max_radius_error_h),
                         ("peak_density", ">=", min_peak_density),
                         ("l1_density", "<=", max_l1_density),
                         ("shock_scatter", "<=", max_angular_scatter),
                         ("density_scatter", "<=", max_density_scatter),
                         ("sector_scatter", "<=", max_sector_scatter)):
        if lim is not None:
            res.require(key, op, lim)
    res.apply_asserts(asserts)
    if plot_path:
        plot(data, plot_path, m)
    return res


def plot(data, out: str, measured=None) -> None:
    """Density, radial velocity and pressure against r with the analytic profiles."""
    from gadfly_py.plot import STYLE, plt
    sol, t, E, r0 = data["sol"], data["t"], data["E"], data["rho0"]
    rf = np.linspace(0.0, data["r_max"], 2000)
    er, ev, ep = sol.profile(rf, t, E, r0, data["p0"])
    edges = np.linspace(0.0, data["r_max"], data["nbins"] + 1)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
        for ax, key, ex, label in zip(axes, ("rho", "vr", "P"), (er, ev, ep),
                                      (r"$\rho$", r"$v_r$", r"$P$")):
            sel = data["r"] < data["r_max"]
            ax.plot(data["r"][sel], data[key][sel], ".", ms=1.2, color="0.6", alpha=0.3,
                    rasterized=True, label="particles")
            c, mb, nb = errors.binned_mean(data["r"], data[key], edges)
            ax.plot(c[nb > 0], mb[nb > 0], "o", ms=3, color="C0", label="binned mean")
            ax.plot(rf, ex, "-", color="k", lw=1.2, label="Sedov-Taylor")
            ax.axvline(data["R"], color="k", ls=":", lw=0.8)
            ax.set_xlabel("r")
            ax.set_ylabel(label)
        axes[0].legend(loc="upper left")
        title = f"Sedov blast, t = {t:.4g}, E = {E:.4g}, $\\gamma$ = {sol.gamma:.4g}, D = {sol.dim}"
        if measured:
            title += (f"   $R_s$ = {measured['R_exact']:.4f}, peak at {measured['R_peak']:.4f},"
                      f" $\\rho_{{max}}$ = {measured['peak_density']:.3g}")
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(out)
        plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("snapshot")
    p.add_argument("--ics", help="IC file to read /ICInfo from")
    p.add_argument("--energy", type=float)
    p.add_argument("--rho0", type=float)
    p.add_argument("--gamma", type=float)
    p.add_argument("--dim", type=int, choices=(1, 2, 3))
    p.add_argument("--centre", type=float, nargs="+")
    p.add_argument("--nbins", type=int, default=100, help="radial bins over [0, 1.5 R_s]")
    p.add_argument("--sectors", type=int, nargs=2, default=(8, 4), metavar=("NPHI", "NTHETA"))
    p.add_argument("--no-periodic", action="store_true", help="no minimum-image offsets")
    p.add_argument("--exact-mode", choices=("centre", "average"), default="centre")
    p.add_argument("--max-radius-error", type=float, help="relative |R_peak/R_s - 1|")
    p.add_argument("--max-radius-error-h", type=float, help="|R_peak - R_s| in units of H")
    p.add_argument("--min-peak-density", type=float)
    p.add_argument("--max-l1-density", type=float)
    p.add_argument("--max-angular-scatter", type=float)
    p.add_argument("--max-density-scatter", type=float,
                   help="std/mean of rho in the radial bins at the peak (numerics.md 8.2)")
    p.add_argument("--max-sector-scatter", type=float,
                   help="rms over angular sectors of the sector-mean rho at the peak")
    p.add_argument("--assert", dest="asserts", action="append", default=[],
                   metavar="KEY<=VALUE")
    p.add_argument("--plot", metavar="OUT.png")
    return p


def main(argv=None) -> int:
    """Command-line entry point; returns the exit status."""
    a = build_parser().parse_args(argv)
    try:
        res = check(a.snapshot, a.max_radius_error, a.max_radius_error_h, a.min_peak_density,
                    a.max_l1_density, a.max_angular_scatter, a.max_density_scatter,
                    a.max_sector_scatter, a.asserts,
                    a.plot, ics=a.ics, energy=a.energy, rho0=a.rho0, gamma=a.gamma, dim=a.dim,
                    centre=a.centre, nbins=a.nbins, n_phi=a.sectors[0], n_theta=a.sectors[1],
                    periodic=not a.no_periodic, mode=a.exact_mode)
    except (ValueError, FileNotFoundError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(res.report(f"Sedov check: {a.snapshot}"))
    return 0 if res.passed else 1


if __name__ == "__main__":
    sys.exit(main())
