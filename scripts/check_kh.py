#!/usr/bin/env python3
"""Kelvin-Helmholtz growth check: McNally et al. (2012) mode amplitude M(t) (numerics.md 8.3).

Reads a series of snapshots (an output directory with ``<base>_NNN`` files, or several
snapshot paths), computes M(t) for each, fits the linear growth rate sigma of ln M over
``--fit-window`` and compares it with ``--reference-rate`` (or ``--reference-time`` =
1/sigma, about 0.7 per numerics.md 8.3) and/or a reference (t, M) table (``--reference``;
the McNally Pencil-code data are not in the project: use a converged high-resolution
gadfly run written with ``gadfly_py.kh.write_reference``, or ``--write-reference``).

Examples::

    python3 scripts/check_kh.py output/ --plot kh.png
    python3 scripts/check_kh.py output/ --reference-time 0.7 --max-rate-error 0.3
    python3 scripts/check_kh.py output/ --reference ref_512.txt --max-reference-error 0.05 \\
        --tmax 1.5

Measured keys: nsnap, t_first, t_last, M_first, M_last, M_max, sigma, growth_time,
fit_rms (rms residual of ln M), rate_error (|sigma/sigma_ref - 1|), ref_max_rel, ref_rms_rel
(|M/M_ref - 1| up to --tmax).
Exit status 1 if a check fails, 2 if the input cannot be analysed.
In-process use: ``check_kh.check(paths_or_dir, ...)``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Optional, Sequence, Union

import numpy as np

from gadfly_py import kh
from gadfly_py.checktools import CheckResult, snapshot_list

__all__ = ["measure", "check", "plot", "main"]


def _paths(inputs: Union[str, Sequence[str]], base: str):
    if isinstance(inputs, str):
        inputs = [inputs]
    out = []
    for p in inputs:
        out.extend(snapshot_list(p, base))
    return out


def measure(inputs, base: str = "snap", fit_window=(0.0, 1.0), reference_rate=None,
            reference_table=None, tmax: float = 1.5):
    """M(t) of the snapshots and the derived values; returns (measured, data)."""
    paths = _paths(inputs, base)
    t, M = kh.mode_amplitude_series(paths)
    m = {"nsnap": len(t), "t_first": float(t[0]), "t_last": float(t[-1]),
         "M_first": float(M[0]), "M_last": float(M[-1]), "M_max": float(np.max(M))}
    fit = None
    try:
        fit = kh.growth_rate(t, M, *fit_window)
        m.update({"sigma": fit["sigma"], "growth_time": fit["growth_time"],
                  "fit_rms": fit["rms_residual"], "fit_points": fit["npoints"]})
    except ValueError as e:
        m["fit_note"] = str(e)
    if reference_rate is not None:
        m["sigma_ref"] = float(reference_rate)
        if fit is not None:
            m["rate_error"] = abs(fit["sigma"] / reference_rate - 1.0)
    ref = None
    if reference_table is not None:
        ref = kh.load_reference(reference_table) if isinstance(reference_table, str) \
            else tuple(np.asarray(a, dtype=float) for a in reference_table)
        cmp = kh.compare_to_reference(t, M, ref[0], ref[1], t_max=tmax)
        m["ref_max_rel"], m["ref_rms_rel"] = cmp["max_rel"], cmp["rms_rel"]
        m["ref_t_worst"], m["ref_points"] = cmp["t_worst"], cmp["npoints"]
    data = {"t": t, "M": M, "fit": fit, "fit_window": fit_window, "ref": ref,
            "reference_rate": reference_rate, "paths": paths}
    return m, data


def check(inputs, base: str = "snap", fit_window=(0.0, 1.0), reference_rate=None,
          reference_time=None, max_rate_error=None, reference_table=None,
          max_reference_error=None, tmax: float = 1.5, asserts: Sequence[str] = (),
          plot_path: Optional[str] = None, write_reference: Optional[str] = None) -> CheckResult:
    """Measure the series and apply the tolerances (see the module docstring)."""
    if reference_rate is None and reference_time is not None:
        reference_rate = 1.0 / reference_time
    m, data = measure(inputs, base, fit_window, reference_rate, reference_table, tmax)
    res = CheckResult(measured=m)
    res.series = {"t": data["t"], "M": data["M"]}
    if max_rate_error is not None:
        if reference_rate is None:
            res.failures.append("--max-rate-error needs --reference-rate or --reference-time")
        else:
            res.require("rate_error", "<=", max_rate_error)
    if max_reference_error is not None:
        if reference_table is None:
            res.failures.append("--max-reference-error needs --reference")
        else:
            res.require("ref_max_rel", "<=", max_reference_error)
    res.apply_asserts(asserts)
    if write_reference:
        kh.write_reference(write_reference, data["t"], data["M"],
                           comment=f"from {len(data['paths'])} snapshots: {data['paths'][0]} ...")
    if plot_path:
        plot(data, plot_path, m)
    return res


def plot(data, out: str, measured=None) -> None:
    """M(t) on a log axis with the growth fit and the reference(s)."""
    from gadfly_py.plot import STYLE, plt
    t, M = data["t"], data["M"]
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(6.4, 4.4))
        ax.semilogy(t, M, "o-", ms=3.5, color="C0", label="gadfly")
        fit = data["fit"]
        if fit is not None:
            a, b = data["fit_window"]
            tf = np.linspace(max(a, t[0]), min(b, t[-1]), 50)
            label = (f"fit: $\\sigma$ = {fit['sigma']:.3g} "
                     f"($\\tau$ = {fit['growth_time']:.3g})")
            ax.semilogy(tf, fit["M0"] * np.exp(fit["sigma"] * tf), "--", color="C3", label=label)
            if data["reference_rate"]:
                ax.semilogy(tf, fit["M0"] * np.exp(data["reference_rate"] * tf), ":", color="k",
                            label=f"reference $\\sigma$ = {data['reference_rate']:.3g}")
        if data["ref"] is not None:
            ax.semilogy(data["ref"][0], data["ref"][1], "-", color="k", lw=1.2,
                        label="reference M(t)")
        ax.set_xlabel("t")
        ax.set_ylabel("mode amplitude M (McNally et al. 2012)")
        ax.set_title("Kelvin-Helmholtz mode growth")
        ax.legend(loc="lower right")
        fig.tight_layout()
        fig.savefig(out)
        plt.close(fig)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("inputs", nargs="+", help="output directory and/or snapshot paths")
    p.add_argument("--base", default="snap", help="snapshot file base (default snap)")
    p.add_argument("--fit-window", type=float, nargs=2, default=(0.0, 1.0), metavar=("T0", "T1"))
    g = p.add_mutually_exclusive_group()
    g.add_argument("--reference-rate", type=float, help="reference growth rate sigma")
    g.add_argument("--reference-time", type=float, help="reference growth time 1/sigma")
    p.add_argument("--max-rate-error", type=float, help="max |sigma/sigma_ref - 1|")
    p.add_argument("--reference", dest="reference_table", help="reference (t, M) table")
    p.add_argument("--max-reference-error", type=float, help="max |M/M_ref - 1| for t <= tmax")
    p.add_argument("--tmax", type=float, default=1.5)
    p.add_argument("--write-reference", metavar="FILE", help="write this run's (t, M) table")
    p.add_argument("--assert", dest="asserts", action="append", default=[],
                   metavar="KEY<=VALUE")
    p.add_argument("--plot", metavar="OUT.png")
    return p


def main(argv=None) -> int:
    """Command-line entry point; returns the exit status."""
    a = build_parser().parse_args(argv)
    try:
        res = check(a.inputs, a.base, tuple(a.fit_window), a.reference_rate, a.reference_time,
                    a.max_rate_error, a.reference_table, a.max_reference_error, a.tmax, a.asserts,
                    a.plot, a.write_reference)
    except (ValueError, FileNotFoundError, KeyError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(res.report(f"KH check: {' '.join(a.inputs)}"))
    return 0 if res.passed else 1


if __name__ == "__main__":
    sys.exit(main())
