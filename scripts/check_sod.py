#!/usr/bin/env python3
"""Compare a Sod shock-tube snapshot with the exact Riemann solution (numerics.md 8.1).

Geometry, gamma and states come from ``/ICInfo`` (ics/gadfly_ics/sod.py: periodic tube
[0, 2], dense side [0, 1), interfaces 0 and 1), found in the snapshot, in ``--ics``, or via
``/Parameters/InitCondFile``; every value can be overridden on the command line.  With
``--x0`` a classic single-interface tube is assumed instead.  1D and 3D (x is the tube axis).

Examples::

    python3 scripts/check_sod.py output/snap_005 --plot sod.png
    python3 scripts/check_sod.py output/snap_005 --ics sod.hdf5 --max-l1-density 0.03 \\
        --max-plateau-error 0.03 --assert "shock_offset<=0.02"
    python3 scripts/check_sod.py out/snap_010 --gamma 1.4 --left 1 0 1 --right 0.125 0 0.1 \\
        --x0 0.5 --range 0 1

Measured keys (usable with ``--assert``): time, l1_density, l1_velocity, l1_pressure (binned,
in units of rho_L, u*, P_L), l1p_* (per particle), p_star, u_star and p_star_error,
u_star_error (relative, median over the plateau), plateau_u_dev (max |<u>_bin/u* - 1|),
plateau_p_dev (max |<P>_bin/P* - 1|, the contact blip), shock_x, shock_offset, contact_x,
contact_offset (measured - exact positions).
Exit status 1 if a check fails, 2 if the input cannot be analysed.
In-process use: ``check_sod.check(path, ...)`` returns a :class:`CheckResult`.
"""

from __future__ import annotations

import argparse
import math
import sys
from typing import Optional, Sequence

import numpy as np

from gadfly_py import errors
from gadfly_py.checktools import CheckResult, find_icinfo, gas_state, resolve_gamma
from gadfly_py.riemann import RiemannSolver, periodic_tube_solution, sod_solution
from gadfly_py.snapshot import read_snapshot

__all__ = ["SodSetup", "setup_from_snapshot", "measure", "check", "plot", "main"]


class SodSetup:
    """Analytic problem of a snapshot: states, gamma, geometry, and the exact solution."""

    def __init__(self, left, right, gamma, interfaces=(0.0, 1.0), length=2.0,
                 x0: Optional[float] = None):
        self.left, self.right = tuple(map(float, left)), tuple(map(float, right))
        self.gamma = float(gamma)
        self.interfaces = tuple(map(float, interfaces))
        self.length = float(length)
        self.x0 = x0
        self.solver = RiemannSolver(self.left, self.right, self.gamma)
        #: the interface whose waves the default window and plateau measurement use
        self.xc = float(x0) if x0 is not None else self.interfaces[1]

    def exact(self, x, t):
        """(rho, u, P) at x, t."""
        if self.x0 is not None:
            return sod_solution(x, t, self.left, self.right, self.x0, self.gamma)
        return periodic_tube_solution(x, t, self.left, self.right, self.gamma, self.interfaces,
                                      self.length)

    def positions(self, t):
        """Exact x of the waves of the central interface at time t."""
        return {k: self.xc + v * t for k, v in self.solver.wave_speeds().items()}

    def default_range(self, t):
        """0.70 < x < 1.40 for the periodic tube (numerics.md 8.1 3D target), otherwise the
        disturbed region padded by a quarter of its width."""
        if self.x0 is None and self.interfaces == (0.0, 1.0) and self.length == 2.0:
            return errors.SOD_RANGE
        w = self.solver.wave_speeds()
        a, b = self.xc + w["min"] * t, self.xc + w["max"] * t
        pad = 0.25 * (b - a)
        return (a - pad, b + pad)


def setup_from_snapshot(snap, ics=None, gamma=None, left=None, right=None, interfaces=None,
                        length=None, x0=None) -> SodSetup:
    """:class:`SodSetup` from /ICInfo (see module doc) with explicit overrides."""
    info = find_icinfo(snap, ics)
    g = resolve_gamma(snap, info, gamma)
    source = "ICInfo" if info else "defaults/options"
    if left is None:
        left = (float(info.get("RhoLeft", 1.0)), 0.0, float(info.get("PressureLeft", 1.0)))
    if right is None:
        right = (float(info.get("RhoRight", 0.125)), 0.0, float(info.get("PressureRight", 0.1)))
    if interfaces is None:
        interfaces = tuple(np.atleast_1d(info.get("Interfaces", (0.0, 1.0))).astype(float))
    if length is None:
        box = np.atleast_1d(info.get("BoxSides", snap.boxsize)).astype(float)
        length = float(box[0]) if box[0] > 0 else 2.0
    setup = SodSetup(left, right, g, interfaces, length, x0)
    setup.source = source
    return setup


def _crossing(x, y, level, from_right=True):
    """x where the piecewise-linear y(x) crosses ``level`` (searching from the right end)."""
    ok = np.isfinite(y)
    x, y = x[ok], y[ok]
    s = np.sign(y - level)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    if len(idx) == 0:
        return math.nan
    i = idx[-1] if from_right else idx[0]
    return float(x[i] + (level - y[i]) * (x[i + 1] - x[i]) / (y[i + 1] - y[i]))


def measure(path: str, ics: Optional[str] = None, gamma: Optional[float] = None,
            left=None, right=None, interfaces=None, length=None, x0=None,
            x_range=None, bin_width: float = errors.SOD_BIN_WIDTH, mode: str = "centre",
            plateau_margin: float = 0.1):
    """Measure one snapshot; returns (measured dict, data dict for plotting)."""
    snap = read_snapshot(path)
    setup = setup_from_snapshot(snap, ics, gamma, left, right, interfaces, length, x0)
    gs = gas_state(snap, setup.gamma)
    t = snap.time
    x, u, rho, P = gs["pos"][:, 0], gs["vel"][:, 0], gs["rho"], gs["P"]
    rs = setup.solver
    lo, hi = x_range if x_range is not None else setup.default_range(t)

    def exact(xx):
        return setup.exact(xx, t)

    m = {"time": t, "gamma": setup.gamma, "states_from": setup.source,
         "rho_L": setup.left[0], "P_L": setup.left[2], "rho_R": setup.right[0],
         "P_R": setup.right[2], "x_lo": lo, "x_hi": hi}
    m.update(errors.sod_l1(x, rho, u, P, exact, (lo, hi), bin_width, rho_ref=setup.left[0],
                           p_ref=setup.left[2], u_ref=rs.u_star if rs.u_star else 1.0,
                           mode=mode))
    m["p_star_exact"], m["u_star_exact"] = rs.p_star, rs.u_star
    pos = setup.positions(t)
    # Plateau between the inner edge of the left wave and the right shock/tail.
    a = pos.get("left_tail", pos.get("left_shock"))
    b = pos.get("right_shock", pos.get("right_tail"))
    if a is not None and b is not None and b > a:
        pad = plateau_margin * (b - a)
        sel = (x > a + pad) & (x < b - pad)
        if np.count_nonzero(sel) > 0:
            m["p_star"] = float(np.median(P[sel]))
            m["u_star"] = float(np.median(u[sel]))
            m["p_star_error"] = abs(m["p_star"] / rs.p_star - 1.0)
            m["u_star_error"] = abs(m["u_star"] / rs.u_star - 1.0) if rs.u_star else math.nan
            edges = errors.bin_edges(a + pad, b - pad, bin_width)
            _, ub, nb = errors.binned_mean(x, u, edges)
            _, pb, _ = errors.binned_mean(x, P, edges)
            ok = nb > 0
            if rs.u_star:
                m["plateau_u_dev"] = float(np.max(np.abs(ub[ok] / rs.u_star - 1.0)))
            m["plateau_p_dev"] = float(np.max(np.abs(pb[ok] / rs.p_star - 1.0)))
    # Shock and contact positions from the binned profiles (standard rarefaction|shock case).
    if "right_shock" in pos and "contact" in pos:
        sw, cx = pos["right_shock"], pos["contact"]
        span = sw - cx
        edges = errors.bin_edges(cx, sw + 0.5 * span, bin_width / 2)
        c, pb, _ = errors.binned_mean(x, P, edges)
        m["shock_x"] = _crossing(c, pb, 0.5 * (rs.p_star + setup.right[2]))
        m["shock_offset"] = m["shock_x"] - sw
        ta = pos.get("left_tail", cx - span)
        edges = errors.bin_edges(ta, sw, bin_width / 2)
        c, rb, _ = errors.binned_mean(x, rho, edges)
        m["contact_x"] = _crossing(c, rb, 0.5 * (rs.rho_star_l + rs.rho_star_r), from_right=False)
        m["contact_offset"] = m["contact_x"] - cx
    data = {"x": x, "rho": rho, "u": u, "P": P, "setup": setup, "t": t, "range": (lo, hi),
            "bin_width": bin_width, "path": path}
    return m, data


def check(path: str, max_l1_density=None, max_l1_velocity=None, max_l1_pressure=None,
          max_plateau_error=None, max_shock_offset=None, asserts: Sequence[str] = (),
          plot_path: Optional[str] = None, **kwargs) -> CheckResult:
    """Measure ``path`` (keywords of :func:`measure`) and apply the tolerances."""
    m, data = measure(path, **kwargs)
    res = CheckResult(measured=m)
    for key, lim in (("l1_density", max_l1_density), ("l1_velocity", max_l1_velocity),
                     ("l1_pressure", max_l1_pressure), ("p_star_error", max_plateau_error),
                     ("u_star_error", max_plateau_error)):
        if lim is not None:
            res.require(key, "<=", lim)
    if max_shock_offset is not None:
        res.measured["abs_shock_offset"] = abs(m.get("shock_offset", math.nan))
        res.require("abs_shock_offset", "<=", max_shock_offset)
    res.apply_asserts(asserts)
    if plot_path:
        plot(data, plot_path, m)
    return res


def plot(data, out: str, measured=None) -> None:
    """Four-panel comparison (rho, v_x, P, u) of the particles with the exact solution."""
    from gadfly_py.plot import STYLE, plt
    setup, t = data["setup"], data["t"]
    x = data["x"]
    lo, hi = data["range"]
    g = setup.gamma
    fields = [("rho", r"$\rho$"), ("u", r"$v_x$"), ("P", r"$P$"), ("e", r"$u=P/[(\gamma-1)\rho]$")]
    xmin, xmax = float(np.min(x)), float(np.max(x))
    if setup.x0 is not None:
        xmin, xmax = min(xmin, lo), max(xmax, hi)
    xf = np.linspace(xmin, xmax, 4000)
    er, eu, ep = setup.exact(xf, t)
    with np.errstate(invalid="ignore", divide="ignore"):
        exact = {"rho": er, "u": eu, "P": ep, "e": ep / ((g - 1.0) * er)}
        vals = {"rho": data["rho"], "u": data["u"], "P": data["P"],
                "e": data["P"] / ((g - 1.0) * data["rho"])}
    edges = errors.bin_edges(xmin, xmax, data["bin_width"])
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
        for ax, (key, label) in zip(axes.ravel(), fields):
            ax.axvspan(lo, hi, color="0.93", zorder=0, lw=0)
            ax.plot(x, vals[key], ".", ms=1.5, color="0.6", alpha=0.4, rasterized=True,
                    label="particles")
            c, mb, nb = errors.binned_mean(x, vals[key], edges)
            ax.plot(c[nb > 0], mb[nb > 0], "o", ms=3, color="C0", label="binned mean")
            ax.plot(xf, exact[key], "-", color="k", lw=1.2, label="exact")
            ax.set_ylabel(label)
        for ax in axes[1]:
            ax.set_xlabel("x")
        axes[0, 0].legend(loc="best")
        title = f"Sod tube, t = {t:.4g}, $\\gamma$ = {g:.4g}"
        if measured:
            title += (f"   L1: $\\rho$ {measured['l1_density']:.3g}, v "
                      f"{measured['l1_velocity']:.3g}, P {measured['l1_pressure']:.3g}"
                      f"  (shaded window)")
        fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(out)
        plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("snapshot", help="snapshot (file, base name or snapdir)")
    p.add_argument("--ics", help="IC file to read /ICInfo from (default: snapshot/InitCondFile)")
    p.add_argument("--gamma", type=float)
    p.add_argument("--left", type=float, nargs=3, metavar=("RHO", "U", "P"))
    p.add_argument("--right", type=float, nargs=3, metavar=("RHO", "U", "P"))
    p.add_argument("--interfaces", type=float, nargs=2, metavar=("A", "B"),
                   help="periodic tube: left state in [A, B) (default from ICInfo: 0 1)")
    p.add_argument("--length", type=float, help="periodic tube length (default box x side)")
    p.add_argument("--x0", type=float, help="single interface at x0 (non-periodic tube)")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"), dest="x_range",
                   help="L1 window (default 0.70 1.40 for the periodic tube)")
    p.add_argument("--bin-width", type=float, default=errors.SOD_BIN_WIDTH)
    p.add_argument("--exact-mode", choices=("centre", "average"), default="centre",
                   help="exact value at the bin centre (default) or averaged over the bin")
    p.add_argument("--max-l1-density", type=float)
    p.add_argument("--max-l1-velocity", type=float)
    p.add_argument("--max-l1-pressure", type=float)
    p.add_argument("--max-plateau-error", type=float, help="relative, for both P* and u*")
    p.add_argument("--max-shock-offset", type=float, help="|x_shock - exact| (length units)")
    p.add_argument("--assert", dest="asserts", action="append", default=[],
                   metavar="KEY<=VALUE", help="generic check on a measured key (repeatable)")
    p.add_argument("--plot", metavar="OUT.png")
    return p


def main(argv=None) -> int:
    """Command-line entry point; returns the exit status."""
    a = build_parser().parse_args(argv)
    try:
        res = check(a.snapshot, a.max_l1_density, a.max_l1_velocity, a.max_l1_pressure,
                    a.max_plateau_error, a.max_shock_offset, a.asserts, a.plot, ics=a.ics,
                    gamma=a.gamma, left=a.left, right=a.right, interfaces=a.interfaces,
                    length=a.length, x0=a.x0, x_range=a.x_range, bin_width=a.bin_width,
                    mode=a.exact_mode)
    except (ValueError, FileNotFoundError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(res.report(f"Sod check: {a.snapshot}"))
    return 0 if res.passed else 1


if __name__ == "__main__":
    sys.exit(main())
