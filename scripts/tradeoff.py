#!/usr/bin/env python3
"""Speed/accuracy trade study of the hydro schemes: SPH and MFM on Sod and Sedov (3D).

For every configuration x problem x CFL (``CourantFac``) it makes the ICs (ics/make_ics.py),
runs gadfly under ``nice`` with ``mpirun -np RANKS``, measures the run and its errors, and
caches the result in one JSON file per run (``<cache>/runs/<key>.json``), so an interrupted
study resumes where it stopped.  Then it prints markdown tables (``--report`` writes them to a
file too), the Pareto front of L1(rho) against wall time per problem with the pick for a given
error budget, the headline (speed of MFM-M4/32 against SPH-C6/295 at equal error, HLL against
the exact solver), and draws ``<img-dir>/tradeoff_pareto.png`` (one panel per problem) and
``tradeoff_cost.png`` (us per particle update per core).

Configurations (executables under ``--build-root``, checked with ``gadfly --config``)::

    sph-c6     SPH, Wendland C6, 295 neighbours     sph-c6/gadfly
    sph-m4     SPH, cubic spline M4, 32 neighbours  release/gadfly
    mfm-exact  MFM M4/32, exact Riemann solver      mfm-exact/gadfly
    mfm-hll    MFM M4/32, HLL                       mfm-hll/gadfly
    mfm-hllc   MFM M4/32, HLLC chain (default)      mfm/gadfly
    mfm-c6     MFM, Wendland C6, 295, HLLC chain    mfm-c6/gadfly

Problems: ``sod-m1.5``, ``sod-m100`` (``make_ics.py sod --dim 3 --n-dense N --mach M``,
t = 0.15, L1 of rho, v, P binned in 0.70 < x < 1.40 as scripts/check_sod.py) and ``sedov``
(``make_ics.py sedov --dim 3 --n N``, t = 0.05, L1 of the radial density profile inside R_s
and the shock-radius error of scripts/check_sedov.py).

Measured per run: wall (mpirun start to exit, I/O included), steps, updates (sum of the
``active=`` of the progress lines, step 0 included), us/upd/core = wall * ranks / updates,
hydro us/upd/core (density + hydro timers of cpu.txt, rank 0), CPU seconds of the children,
the max over time of |E(t) - E(0)| / E(0) from energy.txt, the load average (``uptime``)
before and after, the git hash of ``gadfly --config`` and the sha256 of the executable (both
in the cache key: a rebuilt executable is run again).

    python3 scripts/tradeoff.py                       # the full matrix (resumes from the cache)
    python3 scripts/tradeoff.py --report-only         # tables and plots from the cache
    python3 scripts/tradeoff.py --quick               # tiny matrix, smoke test (own cache)

This is a benchmark: timings depend on the machine and its load (recorded with every run).
"""

from __future__ import annotations

import argparse
import datetime as _dt
import hashlib
import json
import math
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Dict, Iterable, List, Optional, Sequence, Tuple

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))

SCHEMA = 1

#: name -> (label, executable relative to the build root, DesNumNgb, expected --config switches)
CONFIGS: Dict[str, dict] = {
    "sph-c6": {"label": "SPH-C6/295", "exe": "sph-c6/gadfly", "ngb": 295,
               "expect": {"GADFLY_HYDRO": "SPH", "GADFLY_KERNEL": "WENDLAND_C6"}},
    "sph-m4": {"label": "SPH-M4/32", "exe": "release/gadfly", "ngb": 32,
               "expect": {"GADFLY_HYDRO": "SPH", "GADFLY_KERNEL": "CUBIC"}},
    "mfm-exact": {"label": "MFM-M4/32 exact", "exe": "mfm-exact/gadfly", "ngb": 32,
                  "expect": {"GADFLY_HYDRO": "MFM", "GADFLY_KERNEL": "CUBIC",
                             "GADFLY_RIEMANN": "EXACT"}},
    "mfm-hll": {"label": "MFM-M4/32 HLL", "exe": "mfm-hll/gadfly", "ngb": 32,
                "expect": {"GADFLY_HYDRO": "MFM", "GADFLY_KERNEL": "CUBIC",
                           "GADFLY_RIEMANN": "HLL"}},
    "mfm-hllc": {"label": "MFM-M4/32 HLLC", "exe": "mfm/gadfly", "ngb": 32,
                 "expect": {"GADFLY_HYDRO": "MFM", "GADFLY_KERNEL": "CUBIC",
                            "GADFLY_RIEMANN": "HLLC"}},
    "mfm-c6": {"label": "MFM-C6/295 HLLC", "exe": "mfm-c6/gadfly", "ngb": 295,
               "expect": {"GADFLY_HYDRO": "MFM", "GADFLY_KERNEL": "WENDLAND_C6",
                          "GADFLY_RIEMANN": "HLLC"}},
}
COMMON_EXPECT = {"GADFLY_DIM": "3"}
RUN_ORDER = ("sph-m4", "mfm-hllc", "mfm-hll", "mfm-exact", "sph-c6", "mfm-c6")

#: name -> (label, kind, make_ics options without the size, end time)
PROBLEMS: Dict[str, dict] = {
    "sod-m1.5": {"label": "Sod 3D, Mach 1.5", "kind": "sod", "ics": ["--mach", "1.5"],
                 "t_end": 0.15},
    "sod-m100": {"label": "Sod 3D, Mach 100", "kind": "sod", "ics": ["--mach", "100"],
                 "t_end": 0.15},
    "sedov": {"label": "Sedov 3D", "kind": "sedov", "ics": [], "t_end": 0.05},
}

DEFAULT_CFL = (0.05, 0.1, 0.2)
QUICK = {"problems": ["sod-m1.5", "sedov"], "configs": ["sph-m4", "mfm-hllc"], "cfl": [0.2],
         "sod_n": [8], "sedov_n": [12], "ranks": 1}

#: the error plotted and used for the Pareto front, the budgets and the headline
PRIMARY_ERROR = "l1_density"
#: relative error difference below which the budget table takes two runs as equally accurate
BUDGET_TOL = 0.02

PROGRESS = re.compile(
    r"^Step\s+(?P<step>\d+)\s+t=(?P<t>\S+)\s+dt=(?P<dt>\S+)\s+active=(?P<active>\d+)"
    r"(?:.*?woken=(?P<woken>\d+))?(?:.*?wall=(?P<wall>[0-9.eE+-]+)s)?"
    r"(?:.*?total=(?P<total>[0-9.eE+-]+)s)?")


# ----------------------------------------------------------------------------------------
# Pure functions: parsing
# ----------------------------------------------------------------------------------------

def parse_config(text: str) -> Dict[str, str]:
    """``KEY=VALUE`` lines of ``gadfly --config`` (other lines are ignored)."""
    out = {}
    for line in text.splitlines():
        line = line.strip()
        m = re.match(r"^(GADFLY_[A-Z0-9_]+)=(.*)$", line)
        if m:
            out[m.group(1)] = m.group(2).strip()
    return out


def config_mismatch(found: Dict[str, str], expect: Dict[str, str]) -> List[str]:
    """Switches of ``expect`` that ``found`` lacks or sets differently ("KEY: want X, got Y")."""
    bad = []
    for k, v in expect.items():
        if found.get(k) != v:
            bad.append(f"{k}: want {v}, got {found.get(k, '(absent)')}")
    return bad


def parse_progress(text: str) -> List[dict]:
    """The progress lines ``Step N t=.. dt=.. active=A .. woken=W wall=Xs total=Ys``."""
    steps = []
    for line in text.splitlines():
        m = PROGRESS.match(line)
        if not m:
            continue
        d = {"step": int(m.group("step")), "t": float(m.group("t")),
             "dt": float(m.group("dt")), "active": int(m.group("active"))}
        for k in ("woken",):
            if m.group(k) is not None:
                d[k] = int(m.group(k))
        for k in ("wall", "total"):
            if m.group(k) is not None:
                d[k] = float(m.group(k))
        steps.append(d)
    return steps


def progress_summary(steps: Sequence[dict]) -> dict:
    """steps, updates (sum of active, step 0 included), woken, loop seconds (last total=)."""
    return {"steps": len(steps), "updates": int(sum(s["active"] for s in steps)),
            "woken": int(sum(s.get("woken", 0) for s in steps)),
            "loop_s": float(steps[-1]["total"]) if steps and "total" in steps[-1] else None,
            "t_final": float(steps[-1]["t"]) if steps else None}


def parse_energy(text: str) -> dict:
    """energy.txt (``# time E_total E_kinetic E_thermal p_x p_y p_z mass``): max over time of
    |E(t) - E(0)| / |E(0)|, the final one, and the number of entries."""
    rows = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        try:
            rows.append((float(parts[0]), float(parts[1])))
        except (ValueError, IndexError):
            continue
    if not rows:
        return {"energy_entries": 0, "max_dE": None, "final_dE": None}
    e0 = rows[0][1]
    scale = abs(e0) if e0 != 0 else 1.0
    errs = [abs(e - e0) / scale for _, e in rows]
    return {"energy_entries": len(rows), "max_dE": max(errs), "final_dE": errs[-1],
            "E0": e0, "t_last": rows[-1][0]}


def cpu_totals(text: str) -> Dict[str, float]:
    """Seconds per phase of cpu.txt (rank 0), summed over the steps (as bench_hydro.py)."""
    tot: Dict[str, float] = {}
    for line in text.splitlines():
        if line.startswith("  "):
            parts = line.split()
            if len(parts) >= 2:
                try:
                    tot[parts[0]] = tot.get(parts[0], 0.0) + float(parts[1])
                except ValueError:
                    pass
    return tot


def parse_loadavg(text: str) -> Optional[Tuple[float, float, float]]:
    """The three load averages of an ``uptime`` line."""
    m = re.search(r"load averages?:\s*([0-9.]+),?\s+([0-9.]+),?\s+([0-9.]+)", text)
    return (float(m.group(1)), float(m.group(2)), float(m.group(3))) if m else None


def run_key(problem: str, n: int, config: str, cfl: float, ranks: int, git: str,
            sha: str) -> str:
    """Cache key (file name) of one run; includes the build's git hash and exe sha256."""
    return f"{problem}_n{n}_{config}_cfl{cfl:g}_np{ranks}_{git or 'nogit'}_{sha[:12]}"


def sod_particles(n: int) -> int:
    """Particles of make_ics.py sod --dim 3 --n-dense n (tube 2 x 0.25 x 0.25)."""
    return n * n * 4 * n + (n // 2) ** 2 * 2 * n


# ----------------------------------------------------------------------------------------
# Pure functions: analysis
# ----------------------------------------------------------------------------------------

def pareto_front(points: Sequence[Tuple[float, float]], rel_tol: float = 0.0) -> List[int]:
    """Indices of the non-dominated points of (time, error) (both minimised), by time.

    A point is dominated if another one is no slower and no less accurate and strictly
    better in one of the two.  With ``rel_tol`` > 0 a slower point joins the front only if
    its error is below (1 - rel_tol) times the best error of the faster points (errors that
    differ by less are taken as equal).  Non-finite or non-positive values are skipped.
    """
    ok = [i for i, (t, e) in enumerate(points)
          if t is not None and e is not None and math.isfinite(t) and math.isfinite(e)
          and t > 0 and e > 0]
    order = sorted(ok, key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best * (1.0 - rel_tol):
            front.append(i)
            best = points[i][1]
    return front


def time_at_error(points: Sequence[Tuple[float, float]], err: float) -> Optional[float]:
    """Run time at which a configuration's error-vs-time curve reaches ``err``.

    The points (time, error) are joined in order of time; each segment is interpolated
    linearly in log-log.  Returns the earliest time on the curve where the error equals
    ``err``, or None if the curve never reaches it (no extrapolation).
    """
    pts = sorted((t, e) for t, e in points if t > 0 and e > 0)
    le = math.log(err)
    for (t0, e0), (t1, e1) in zip(pts, pts[1:]):
        a, b = math.log(e0), math.log(e1)
        if min(a, b) <= le <= max(a, b):
            if a == b:
                return t0
            f = (le - a) / (b - a)
            return math.exp(math.log(t0) + f * (math.log(t1) - math.log(t0)))
    for t, e in pts:
        if abs(e - err) <= 1e-12 * err:
            return t
    return None


def equal_error_ratio(slow: Sequence[Tuple[float, float]],
                      fast: Sequence[Tuple[float, float]], rel_tol: float = 0.0) -> dict:
    """Speed ratio time(slow) / time(fast) at equal error.

    Each configuration's error-vs-time curve is its own Pareto front (:func:`pareto_front`
    with ``rel_tol``: a slower run that is not more accurate is no part of it).  If the
    error ranges of the two curves overlap, both are interpolated in log-log
    (:func:`time_at_error`) at the geometric middle of the overlap ("interpolated").
    Otherwise the pair of front points (one of each) with the closest errors is compared
    ("nearest points"), and their error ratio is reported with it.  When the error does not
    depend on the CFL number, each front is the configuration's fastest run.
    """
    s = [(t, e) for t, e in slow if t > 0 and e > 0]
    f = [(t, e) for t, e in fast if t > 0 and e > 0]
    if not s or not f:
        return {"method": "none", "ratio": None}
    s = [s[i] for i in pareto_front(s, rel_tol)]
    f = [f[i] for i in pareto_front(f, rel_tol)]
    lo = max(min(e for _, e in s), min(e for _, e in f))
    hi = min(max(e for _, e in s), max(e for _, e in f))
    if lo <= hi:
        e = math.sqrt(lo * hi)
        ts, tf = time_at_error(s, e), time_at_error(f, e)
        if ts is not None and tf is not None:
            return {"method": "interpolated", "error": e, "t_slow": ts, "t_fast": tf,
                    "ratio": ts / tf, "overlap": (lo, hi)}
    best = None
    for ts, es in s:
        for tf, ef in f:
            d = abs(math.log(es / ef))
            if best is None or d < best[0]:
                best = (d, ts, es, tf, ef)
    _, ts, es, tf, ef = best
    return {"method": "nearest points", "t_slow": ts, "err_slow": es, "t_fast": tf,
            "err_fast": ef, "ratio": ts / tf, "error_ratio": es / ef}


def budget_picks(points: Sequence[Tuple[float, float]], labels: Sequence[str],
                 rel_tol: float = 0.0) -> List[dict]:
    """The fastest run for each error budget: walking the Pareto front from the fastest
    (least accurate) point, point k is the pick for budgets ``err_k <= budget < err_{k-1}``
    (``rel_tol``: see :func:`pareto_front`).
    """
    front = pareto_front(points, rel_tol)
    out = []
    prev = math.inf
    for i in front:
        t, e = points[i]
        out.append({"index": i, "label": labels[i], "time": t, "error": e,
                    "budget_min": e, "budget_max": prev})
        prev = e
    return out


def group_curves(rows: Sequence[dict], key: str = PRIMARY_ERROR) -> Dict[str, List[dict]]:
    """Successful runs of one problem by configuration, sorted by CFL."""
    out: Dict[str, List[dict]] = {}
    for r in rows:
        if r.get("status") != "ok" or r.get(key) is None:
            continue
        out.setdefault(r["config"], []).append(r)
    for v in out.values():
        v.sort(key=lambda r: (r["n"], r["cfl"]))
    return out


def curve(rows: Sequence[dict], key: str = PRIMARY_ERROR,
          time_key: str = "wall") -> List[Tuple[float, float]]:
    """(time, error) points; time_key "wall" or "cpu_s" (CPU seconds of all ranks)."""
    return [(r[time_key], r[key]) for r in rows if r.get(time_key)]


def mean(xs: Iterable[float]) -> Optional[float]:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return sum(xs) / len(xs) if xs else None


def headline(rows: Sequence[dict], slow: str = "sph-c6", fast: str = "mfm-hllc") -> dict:
    """Equal-error speed ratio slow : fast and the mean us/upd/core of each, one problem."""
    g = group_curves(rows)
    out = {"slow": slow, "fast": fast}
    if slow in g and fast in g:
        out.update(equal_error_ratio(curve(g[slow]), curve(g[fast]), BUDGET_TOL))
        # The same with CPU seconds, less sensitive to the load of a shared machine.
        out["cpu"] = equal_error_ratio(curve(g[slow], time_key="cpu_s"),
                                       curve(g[fast], time_key="cpu_s"), BUDGET_TOL)
        # Equal CFL comparison, for reference (errors differ there).
        pairs = [(a, b) for a in g[slow] for b in g[fast]
                 if a["cfl"] == b["cfl"] and a["n"] == b["n"]]
        out["equal_cfl"] = [{"cfl": a["cfl"], "n": a["n"], "time_ratio": a["wall"] / b["wall"],
                             "error_ratio": a[PRIMARY_ERROR] / b[PRIMARY_ERROR]}
                            for a, b in pairs]
    for c in (slow, fast):
        if c in g:
            n0 = min(r["n"] for r in g[c])
            out[f"us_{c}"] = mean(r["us"] for r in g[c] if r["n"] == n0)
            out[f"us_cpu_{c}"] = mean(r.get("us_cpu") for r in g[c] if r["n"] == n0)
    return out


def pair_ratios(rows: Sequence[dict], a: str, b: str) -> List[dict]:
    """Per CFL: wall, us/upd and error ratios of configuration a over b (e.g. HLL / exact)."""
    g = group_curves(rows)
    out = []
    for ra in g.get(a, []):
        for rb in g.get(b, []):
            if ra["cfl"] == rb["cfl"] and ra["n"] == rb["n"]:
                out.append({"cfl": ra["cfl"], "n": ra["n"], "wall": ra["wall"] / rb["wall"],
                            "cpu": (ra["cpu_s"] / rb["cpu_s"]) if ra.get("cpu_s")
                            and rb.get("cpu_s") else None,
                            "us": ra["us"] / rb["us"],
                            "error": ra[PRIMARY_ERROR] / rb[PRIMARY_ERROR]})
    return out


# ----------------------------------------------------------------------------------------
# Markdown
# ----------------------------------------------------------------------------------------

def fmt(x, spec: str = ".3g", none: str = "-") -> str:
    if x is None:
        return none
    if isinstance(x, float) and not math.isfinite(x):
        return "nan"
    if spec == ",":
        return f"{int(x):,}"
    return format(x, spec)


SOD_COLS = [("config", "configuration", None), ("n", "n", "d"), ("cfl", "CFL", "g"),
            ("steps", "steps", "d"),
            ("updates", "updates", ","), ("wall", "wall s", ".1f"), ("us", "us/upd/core", ".1f"),
            ("us_hydro", "hydro us/upd/core", ".1f"), ("us_cpu", "CPU us/upd", ".1f"),
            ("l1_density", "L1 rho", ".4f"),
            ("l1_velocity", "L1 v", ".4f"), ("l1_pressure", "L1 P", ".4f"),
            ("shock_offset", "shock dx", ".4f"), ("max_dE", "max dE/E", ".1e"),
            ("final_dE", "end dE/E", ".1e"), ("load", "load", ".1f")]
SEDOV_COLS = [("config", "configuration", None), ("n", "n", "d"), ("cfl", "CFL", "g"),
              ("steps", "steps", "d"),
              ("updates", "updates", ","), ("wall", "wall s", ".1f"),
              ("us", "us/upd/core", ".1f"), ("us_hydro", "hydro us/upd/core", ".1f"),
              ("us_cpu", "CPU us/upd", ".1f"), ("l1_density", "L1 rho", ".4f"),
              ("radius_error", "R_peak err", ".4f"),
              ("edge_error", "R_edge err", ".4f"), ("peak_density", "peak rho", ".3f"),
              ("max_dE", "max dE/E", ".1e"), ("final_dE", "end dE/E", ".1e"),
              ("load", "load", ".1f")]


def markdown_table(rows: Sequence[dict], kind: str) -> str:
    """One markdown table of the runs of a problem (failed runs are listed with status)."""
    cols = SOD_COLS if kind == "sod" else SEDOV_COLS
    lines = ["| " + " | ".join(c[1] for c in cols) + " |",
             "|" + "|".join("---" for _ in cols) + "|"]
    order = {c: i for i, c in enumerate(CONFIGS)}
    for r in sorted(rows, key=lambda r: (order.get(r["config"], 99), r["n"], r["cfl"])):
        cells = []
        for key, _, spec in cols:
            if key == "config":
                cells.append(CONFIGS.get(r["config"], {}).get("label", r["config"])
                             + ("" if r.get("status") == "ok" else f" ({r.get('status')})"))
                continue
            v = r.get(key)
            if key == "load":
                v = mean([r.get("load_before", [None])[0], r.get("load_after", [None])[0]]) \
                    if r.get("load_before") else None
            cells.append(fmt(v, spec) if spec else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def describe_ratio(h: dict) -> str:
    if h.get("ratio") is None:
        return "not available (missing runs)"
    if h["method"] == "interpolated":
        return (f"{h['ratio']:.2f}x (interpolated in log-log at L1(rho) = {h['error']:.4g}: "
                f"{h['t_slow']:.1f} s vs {h['t_fast']:.1f} s)")
    return (f"{h['ratio']:.2f}x (nearest points of the two fronts: "
            f"{h['t_slow']:.1f} s at L1(rho) "
            f"{h['err_slow']:.4g} vs {h['t_fast']:.1f} s at {h['err_fast']:.4g}; the error "
            f"ranges do not overlap, {CONFIGS[h['slow']]['label']} has "
            f"{h['error_ratio']:.2f}x the error of {CONFIGS[h['fast']]['label']})")


def cost_summary(by_problem: Dict[str, List[dict]]) -> str:
    """Markdown table: per configuration and problem the mean over the CFL values (smallest
    n of each problem) of us/upd/core (wall) and CPU us/upd, and the steps at CFL 0.2."""
    probs = [p for p, rows in by_problem.items() if rows]
    head = "| configuration | " + " | ".join(
        f"{PROBLEMS[p]['label']}: us/upd/core, CPU us/upd" for p in probs) + " |"
    lines = [head, "|---|" + "---|" * len(probs)]
    for c in CONFIGS:
        cells = []
        for p in probs:
            n0 = min(r["n"] for r in by_problem[p])
            g = [r for r in group_curves(by_problem[p]).get(c, []) if r["n"] == n0]
            cells.append(f"{fmt(mean(r['us'] for r in g), '.1f')}, "
                         f"{fmt(mean(r.get('us_cpu') for r in g), '.1f')}" if g else "-")
        if any(x != "-" for x in cells):
            lines.append(f"| {CONFIGS[c]['label']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def report(by_problem: Dict[str, List[dict]]) -> str:
    """The whole markdown report: tables, budgets, headline, HLL vs exact."""
    out = ["Cost per particle update (mean over the CFL values, smallest n of each problem):\n",
           cost_summary(by_problem), ""]
    for p, rows in by_problem.items():
        if not rows:
            continue
        ns = sorted({r["n"] for r in rows})
        npart = ", ".join(f"{sod_particles(n) if PROBLEMS[p]['kind'] == 'sod' else n ** 3:,}"
                          for n in ns)
        out.append(f"### {PROBLEMS[p]['label']} (n = {', '.join(map(str, ns))}: {npart} "
                   f"particles, {rows[0]['ranks']} ranks)\n")
        out.append(markdown_table(rows, PROBLEMS[p]["kind"]))
        out.append("")
        ok = [r for r in rows if r.get("status") == "ok" and r.get(PRIMARY_ERROR) is not None]
        pts = [(r["wall"], r[PRIMARY_ERROR]) for r in ok]
        labels = [f"{CONFIGS[r['config']]['label']} " + (f"n {r['n']} " if len(ns) > 1 else "")
                  + f"CFL {r['cfl']:g}" for r in ok]
        picks = budget_picks(pts, labels, BUDGET_TOL)
        if picks:
            out.append("Fastest run for an L1(rho) budget (Pareto front, fastest first; "
                       f"errors within {100 * BUDGET_TOL:g} % taken as equal):\n")
            out.append("| L1(rho) budget | pick | wall s | L1(rho) |")
            out.append("|---|---|---|---|")
            for k in picks:
                hi = "" if not math.isfinite(k["budget_max"]) else f" < {k['budget_max']:.4f}"
                out.append(f"| >= {k['budget_min']:.4f}{hi} | {k['label']} | {k['time']:.1f} "
                           f"| {k['error']:.4f} |")
            out.append("")
        h = headline(rows)
        out.append(f"* SPH-C6/295 : MFM-M4/32 HLLC time at equal L1(rho): {describe_ratio(h)}")
        if h.get("cpu", {}).get("ratio") is not None:
            out.append(f"* the same in CPU seconds: {h['cpu']['ratio']:.2f}x "
                       f"({h['cpu']['method']})")
        if h.get("equal_cfl"):
            out.append("* at equal CFL: " + "; ".join(
                (f"n {q['n']} " if len(ns) > 1 else "")
                + f"CFL {q['cfl']:g}: time {q['time_ratio']:.2f}x, error {q['error_ratio']:.2f}x"
                for q in h["equal_cfl"]))
        out.append("* us/upd/core (mean over CFL, smallest n): SPH-C6/295 "
                   f"{fmt(h.get('us_sph-c6'), '.1f')}"
                   f", MFM-M4/32 HLLC {fmt(h.get('us_mfm-hllc'), '.1f')}; CPU us/upd: "
                   f"{fmt(h.get('us_cpu_sph-c6'), '.1f')}, "
                   f"{fmt(h.get('us_cpu_mfm-hllc'), '.1f')}")
        hx = pair_ratios(rows, "mfm-hll", "mfm-exact")
        if hx:
            out.append("* HLL / exact: " + "; ".join(
                (f"n {q['n']} " if len(ns) > 1 else "")
                + f"CFL {q['cfl']:g}: wall {q['wall']:.3f}, us/upd {q['us']:.3f}, "
                f"CPU {fmt(q.get('cpu'), '.3f')}, L1(rho) {q['error']:.3f}" for q in hx)
                + f" (mean ratios: wall {mean(q['wall'] for q in hx):.3f}, "
                f"CPU {fmt(mean(q.get('cpu') for q in hx), '.3f')})")
        out.append("")
    return "\n".join(out)


# ----------------------------------------------------------------------------------------
# Plots
# ----------------------------------------------------------------------------------------

MARKERS = {"sph-c6": ("o", "C3"), "sph-m4": ("s", "C1"), "mfm-exact": ("^", "C0"),
           "mfm-hll": ("v", "C9"), "mfm-hllc": ("D", "C2"), "mfm-c6": ("P", "C4")}


def _log_axes(ax) -> None:
    """Log-log axes with plain labels at 1, 2, 5 x 10^k (no overlapping minor labels)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
    for axis, which in ((ax.xaxis, "x"), (ax.yaxis, "y")):
        (ax.set_xscale if which == "x" else ax.set_yscale)("log")
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_locator(LogLocator(base=10, subs=tuple(range(1, 10))))
        axis.set_minor_formatter(NullFormatter())


def plot_pareto(by_problem: Dict[str, List[dict]], out: Path) -> None:
    """One panel per problem: L1(rho) against wall time, log-log; one marker and colour per
    configuration, a solid line through the CFL values at the first n (open markers and
    dashed lines at further n, a dotted line joining a configuration's resolutions at its
    largest CFL), labels n/CFL, and the Pareto front of all runs (2 % tolerance) as a
    black staircase."""
    from gadfly_py.plot import STYLE, plt
    probs = [p for p, rows in by_problem.items() if any(r.get("status") == "ok" for r in rows)]
    if not probs:
        return
    multi = any(len({r["n"] for r in by_problem[p]}) > 1 for p in probs)
    with plt.rc_context(STYLE):
        fig, axes = plt.subplots(1, len(probs), figsize=(5.4 * len(probs), 5.0), squeeze=False)
        handles = {}
        for ax, p in zip(axes[0], probs):
            rows = by_problem[p]
            g = group_curves(rows)
            allpts = []
            for c in CONFIGS:
                if c not in g:
                    continue
                mk, col = MARKERS[c]
                ns = sorted({r["n"] for r in g[c]})
                for k, n in enumerate(ns):
                    sel = [r for r in g[c] if r["n"] == n]
                    (h,) = ax.plot([r["wall"] for r in sel], [r[PRIMARY_ERROR] for r in sel],
                                   "-" if k == 0 else "--", marker=mk, color=col, ms=6, lw=1.1,
                                   mfc=col if k == 0 else "none")
                    if k == 0:
                        handles.setdefault(CONFIGS[c]["label"], h)
                if len(ns) > 1:  # the resolution curve at the largest CFL
                    top = max(r["cfl"] for r in g[c])
                    sel = sorted((r for r in g[c] if r["cfl"] == top), key=lambda r: r["n"])
                    ax.plot([r["wall"] for r in sel], [r[PRIMARY_ERROR] for r in sel], ":",
                            color=col, lw=1.0)
                for r in g[c]:
                    tag = (f"{r['n']}/" if multi else "") + f"{r['cfl']:g}"
                    ax.annotate(tag, (r["wall"], r[PRIMARY_ERROR]),
                                textcoords="offset points", xytext=(4, 3), fontsize=7,
                                color=col)
                    allpts.append((r["wall"], r[PRIMARY_ERROR]))
            front = pareto_front(allpts, BUDGET_TOL)
            if front:
                fx = [allpts[i][0] for i in front]
                fy = [allpts[i][1] for i in front]
                # Staircase: the best error reachable within a given time.
                (h,) = ax.step(fx + [fx[-1] * 1.6], fy + [fy[-1]], where="post", color="k",
                               lw=1.0, ls="--", alpha=0.7, label="Pareto front", zorder=0)
                handles.setdefault("Pareto front", h)
            for r in rows:
                if r.get("status") != "ok" and r.get("wall"):
                    ax.axvline(r["wall"], color=MARKERS.get(r["config"], ("x", "0.5"))[1],
                               ls=":", lw=0.8)
            _log_axes(ax)
            ns = ", ".join(str(n) for n in sorted({r["n"] for r in rows}))
            ax.set_title(f"{PROBLEMS[p]['label']}, n = {ns}")
            ax.set_xlabel(f"wall time [s] ({rows[0]['ranks']} ranks)")
            ax.set_ylabel(r"L1($\rho$)" + (" / $\\rho_L$" if PROBLEMS[p]["kind"] == "sod"
                                           else r" / $\rho_0$ (r < R$_s$)"))
        if multi:
            from matplotlib.lines import Line2D
            handles["further n (open marker)"] = Line2D([], [], color="0.3", marker="o",
                                                        mfc="none", ls="--", lw=1.0)
            handles["resolutions at the largest CFL"] = Line2D([], [], color="0.3", ls=":")
        fig.legend(list(handles.values()), list(handles.keys()), loc="lower center",
                   ncol=min(5, len(handles)), fontsize=8.5, frameon=False)
        fig.suptitle("gadfly speed/accuracy trade: L1 density error against wall time "
                     f"(labels: {'n/' if multi else ''}CourantFac)", fontsize=11)
        nrow = (len(handles) + 4) // 5
        fig.tight_layout(rect=(0, 0.045 * nrow + 0.02, 1, 1))
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out)
        plt.close(fig)


def plot_cost(by_problem: Dict[str, List[dict]], out: Path) -> None:
    from gadfly_py.plot import STYLE, plt
    probs = [p for p, rows in by_problem.items() if any(r.get("status") == "ok" for r in rows)]
    if not probs:
        return
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(8, 4))
        cfgs = [c for c in CONFIGS if any(r["config"] == c and r.get("status") == "ok"
                                          for p in probs for r in by_problem[p])]
        w = 0.8 / max(1, len(probs))
        for k, p in enumerate(probs):
            g = group_curves(by_problem[p])
            n0 = min(r["n"] for r in by_problem[p])
            vals = [mean(r["us"] for r in g.get(c, []) if r["n"] == n0) or 0.0 for c in cfgs]
            ax.bar([i + (k - (len(probs) - 1) / 2) * w for i in range(len(cfgs))], vals, w,
                   label=PROBLEMS[p]["label"])
        ax.set_xticks(range(len(cfgs)))
        ax.set_xticklabels([CONFIGS[c]["label"] for c in cfgs], rotation=20, ha="right")
        ax.set_yscale("log")
        from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter
        ax.yaxis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel("us per particle update per core")
        ax.set_title("cost per particle update (wall x ranks / updates, mean over CFL, "
                     "smallest n of each problem)", fontsize=10)
        ax.legend(fontsize=8)
        fig.tight_layout()
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out)
        plt.close(fig)


# ----------------------------------------------------------------------------------------
# Running
# ----------------------------------------------------------------------------------------

def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def uptime() -> str:
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True,
                              timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return " ".join(f"{x:.2f}" for x in os.getloadavg())


def loadavg() -> List[float]:
    return list(os.getloadavg())


def probe_executable(build_root: Path, config: str) -> dict:
    """Path, --config switches, git hash and sha256 of a configuration's executable, and
    the reasons it must not be used ("missing", wrong switches)."""
    spec = CONFIGS[config]
    exe = build_root / spec["exe"]
    info = {"config": config, "exe": str(exe), "problems": []}
    if not exe.exists():
        info["problems"].append(f"{exe} is missing")
        return info
    try:
        r = subprocess.run([str(exe), "--config"], capture_output=True, text=True, timeout=60)
        sw = parse_config(r.stdout + r.stderr)
    except (OSError, subprocess.SubprocessError) as e:
        info["problems"].append(f"{exe} --config failed: {e}")
        return info
    info["switches"] = sw
    info["git"] = sw.get("GADFLY_GIT_HASH", "")
    info["sha256"] = sha256(exe)
    info["mtime"] = _dt.datetime.fromtimestamp(exe.stat().st_mtime).isoformat(timespec="seconds")
    bad = config_mismatch(sw, {**COMMON_EXPECT, **spec["expect"]})
    if bad:
        info["problems"].append(f"{exe} is not a {spec['label']} build: " + "; ".join(bad))
    return info


def make_ics(problem: str, n: int, ics_dir: Path) -> Path:
    """ICs of a problem at size n (made once, shared by the runs); returns the base path."""
    spec = PROBLEMS[problem]
    base = ics_dir / f"{problem.replace('.', 'p')}_n{n}"  # no dot: gadfly appends .hdf5
    if not Path(str(base) + ".hdf5").exists():
        ics_dir.mkdir(parents=True, exist_ok=True)
        if spec["kind"] == "sod":
            opts = ["sod", "--dim", "3", "--n-dense", str(n), *spec["ics"]]
        else:
            opts = ["sedov", "--dim", "3", "--n", str(n), *spec["ics"]]
        tmp = ics_dir / f"tmp_{base.name}"
        subprocess.run([sys.executable, str(ROOT / "ics/make_ics.py"), *opts, "-q", "-o",
                        str(tmp)], check=True)
        os.replace(str(tmp) + ".hdf5", str(base) + ".hdf5")
    return base


def measure_errors(problem: str, snap: Path) -> dict:
    """Errors of the final snapshot (check_sod / check_sedov measure functions)."""
    if PROBLEMS[problem]["kind"] == "sod":
        import check_sod
        m, _ = check_sod.measure(str(snap))
        keys = ("l1_density", "l1_velocity", "l1_pressure", "l1p_density", "l1p_velocity",
                "l1p_pressure", "p_star_error", "u_star_error", "shock_offset",
                "contact_offset", "plateau_p_dev", "plateau_u_dev", "time", "x_lo", "x_hi",
                "P_R")
    else:
        import check_sedov
        m, _ = check_sedov.measure(str(snap))
        keys = ("l1_density", "l1p_density", "radius_error", "edge_error", "radius_error_h",
                "peak_density", "peak_ratio", "R_exact", "R_peak", "R_edge", "shock_scatter",
                "time")
    out = {}
    for k in keys:
        v = m.get(k)
        if isinstance(v, (int, float)):
            out[k] = float(v)
    return out


def do_run(problem: str, n: int, config: str, cfl: float, ranks: int, exe_info: dict,
           work: Path, ics: Path, mpirun: List[str], nice: int, timeout: float,
           keep: bool) -> dict:
    """Run one case and return its record (status ok / failed / timeout)."""
    spec, pspec = CONFIGS[config], PROBLEMS[problem]
    d = work / run_key(problem, n, config, cfl, ranks, exe_info["git"], exe_info["sha256"])
    if d.exists():
        shutil.rmtree(d)
    d.mkdir(parents=True)
    t_end = pspec["t_end"]
    (d / "run.param").write_text(
        f"InitCondFile {ics}\nOutputDir {d / 'out'}\nTimeBegin 0\nTimeMax {t_end}\n"
        f"TimeOfFirstSnapshot {t_end}\nTimeBetSnapshot 1\nTimeBetStatistics {t_end / 50:g}\n"
        f"DesNumNgb {spec['ngb']}\nCourantFac {cfl:g}\n")
    rec = {"schema": SCHEMA, "problem": problem, "n": n, "config": config,
           "label": spec["label"], "cfl": cfl, "ranks": ranks, "exe": exe_info["exe"],
           "git": exe_info["git"], "sha256": exe_info["sha256"],
           "exe_mtime": exe_info.get("mtime"), "switches": exe_info.get("switches"),
           "npart": sod_particles(n) if pspec["kind"] == "sod" else n ** 3,
           "t_end": t_end, "host": platform.node(), "nproc": os.cpu_count(),
           "nice": nice, "started": _dt.datetime.now().isoformat(timespec="seconds"),
           "uptime_before": uptime(), "load_before": loadavg()}
    cmd = (["nice", "-n", str(nice)] if nice else []) + mpirun + [str(ranks), exe_info["exe"],
                                                                    "--overwrite",
                                                                    str(d / "run.param")]
    rec["command"] = " ".join(cmd)
    ru0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.monotonic()
    with open(d / "stdout.txt", "w") as fo, open(d / "stderr.txt", "w") as fe:
        try:
            p = subprocess.run(cmd, stdout=fo, stderr=fe, timeout=timeout)
            rc = p.returncode
        except subprocess.TimeoutExpired:
            rc = None
    wall = time.monotonic() - t0
    ru1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    rec["wall"] = wall
    rec["cpu_s"] = (ru1.ru_utime - ru0.ru_utime) + (ru1.ru_stime - ru0.ru_stime)
    rec["uptime_after"], rec["load_after"] = uptime(), loadavg()
    rec["returncode"] = rc
    stdout = (d / "stdout.txt").read_text(errors="replace")
    stderr = (d / "stderr.txt").read_text(errors="replace")
    rec.update(progress_summary(parse_progress(stdout)))
    rec["warnings"] = [l for l in (stdout + "\n" + stderr).splitlines()
                       if "warn" in l.lower()][:10]
    tot = [l for l in stdout.splitlines() if l.startswith("MFM totals:")]
    if tot:
        rec["mfm_totals"] = tot[-1]
    out = d / "out"
    if (out / "energy.txt").exists():
        rec.update(parse_energy((out / "energy.txt").read_text()))
    if (out / "cpu.txt").exists():
        ct = cpu_totals((out / "cpu.txt").read_text())
        rec["cpu_phases"] = ct
    else:
        ct = {}
    snaps = sorted(out.glob("snapshot_*.hdf5")) if out.exists() else []
    if rc is None:
        rec["status"] = "timeout"
    elif rc != 0 or not snaps:
        rec["status"] = "failed"
    else:
        rec["status"] = "ok"
    try:
        changed = sha256(Path(exe_info["exe"])) != exe_info["sha256"]
    except OSError:
        changed = True
    if changed:  # rebuilt while running: the timing belongs to neither build
        rec["status"] = "exe-changed"
    if rec["status"] != "ok":
        rec["log_tail"] = (stdout.splitlines()[-15:] + stderr.splitlines()[-15:])
    if rec["updates"]:
        rec["us"] = 1e6 * wall * ranks / rec["updates"]
        rec["us_cpu"] = 1e6 * rec["cpu_s"] / rec["updates"]
        rec["us_hydro"] = (1e6 * (ct.get("density", 0.0) + ct.get("hydro", 0.0)) * ranks
                           / rec["updates"]) if ct else None
    if rec["status"] == "ok":
        try:
            rec.update(measure_errors(problem, snaps[-1]))
        except Exception as e:  # noqa: BLE001 - record and go on
            rec["status"] = "analysis-failed"
            rec["analysis_error"] = f"{type(e).__name__}: {e}"
    rec["finished"] = _dt.datetime.now().isoformat(timespec="seconds")
    if not keep:
        for s in snaps:
            s.unlink()
    return rec


def needs_run(rec: Optional[dict], retry_failed: bool) -> bool:
    """Whether a cached record (None: none) must be run (again)."""
    if rec is None or rec.get("status") == "exe-changed":
        return True
    return rec.get("status") != "ok" and retry_failed


def load_cache(cache: Path) -> List[dict]:
    out = []
    for f in sorted((cache / "runs").glob("*.json")):
        try:
            r = json.loads(f.read_text())
        except json.JSONDecodeError:
            continue
        r["_file"] = str(f)
        if r.get("us_cpu") is None and r.get("cpu_s") and r.get("updates"):
            r["us_cpu"] = 1e6 * r["cpu_s"] / r["updates"]
        out.append(r)
    return out


def select(records: Sequence[dict], problem: str, n: int, configs: Sequence[str],
           cfls: Sequence[float], ranks: int, current: Dict[str, dict]) -> List[dict]:
    """Per (config, CFL) the record of the current executable, else the latest one."""
    rows = []
    for c in configs:
        for cfl in cfls:
            cand = [r for r in records if r["problem"] == problem and r["n"] == n
                    and r["config"] == c and abs(r["cfl"] - cfl) < 1e-12 and r["ranks"] == ranks
                    and r.get("status") != "exe-changed"]
            if not cand:
                continue
            cur = current.get(c, {})
            same = [r for r in cand if r.get("sha256") == cur.get("sha256")]
            pick = max(same or cand, key=lambda r: r.get("finished", ""))
            pick = dict(pick)
            pick["stale"] = bool(cur.get("sha256")) and pick.get("sha256") != cur.get("sha256")
            rows.append(pick)
    return rows


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--problems", nargs="+", choices=list(PROBLEMS), default=list(PROBLEMS))
    p.add_argument("--configs", nargs="+", choices=list(CONFIGS), default=list(CONFIGS))
    p.add_argument("--cfl", nargs="+", type=float, default=list(DEFAULT_CFL),
                   help="CourantFac values (default 0.05 0.1 0.2)")
    p.add_argument("--sod-n", type=int, nargs="+", default=[16],
                   help="Sod: particles across the dense side (default 16: 18,432 particles)")
    p.add_argument("--sedov-n", type=int, nargs="+", default=[24],
                   help="Sedov: particles per side (default 24: 13,824 particles)")
    p.add_argument("--ranks", type=int, default=2, help="MPI ranks (default 2)")
    p.add_argument("--build-root", type=Path, default=ROOT / "build",
                   help="folder of the preset builds (default: this checkout's build/)")
    p.add_argument("--cache", type=Path, default=None,
                   help="cache folder (default run/tradeoff, --quick: run/tradeoff-quick)")
    p.add_argument("--img-dir", type=Path, default=None,
                   help="where the plots go (default docs/img; --quick: the cache folder)")
    p.add_argument("--report", type=Path, default=None, help="also write the markdown here")
    p.add_argument("--json", type=Path, default=None,
                   help="also write the selected rows and headline figures as JSON")
    p.add_argument("--report-only", action="store_true",
                   help="run nothing: tables and plots from the cache")
    p.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    p.add_argument("--force", action="store_true",
                   help="run the selected cases again even if cached (e.g. in a quiet moment); "
                        "the old records go to <cache>/superseded/")
    p.add_argument("--no-rerun", nargs="+", choices=list(CONFIGS), default=[],
                   metavar="CONFIG", help="configurations whose cached results from an "
                   "earlier build are kept (not rerun when the executable changed)")
    p.add_argument("--quick", action="store_true",
                   help="tiny matrix (sod-m1.5 n 8, sedov n 12; sph-m4, mfm-hllc; CFL 0.2; "
                        "1 rank) for a smoke test")
    p.add_argument("--nice", type=int, default=10, help="nice level of the runs (default 10)")
    p.add_argument("--timeout", type=float, default=3600, help="seconds per run (default 3600)")
    p.add_argument("--keep-snapshots", action="store_true")
    p.add_argument("--mpirun", default="mpirun --oversubscribe --allow-run-as-root -np",
                   help="launcher, the rank count is appended")
    return p


def main(argv=None) -> int:
    a = build_parser().parse_args(argv)
    if a.quick:
        a.problems, a.configs, a.cfl = QUICK["problems"], QUICK["configs"], QUICK["cfl"]
        a.sod_n, a.sedov_n, a.ranks = QUICK["sod_n"], QUICK["sedov_n"], QUICK["ranks"]
    cache = a.cache or ROOT / ("run/tradeoff-quick" if a.quick else "run/tradeoff")
    img = a.img_dir or (cache if a.quick else ROOT / "docs/img")
    (cache / "runs").mkdir(parents=True, exist_ok=True)
    mpirun = a.mpirun.split()
    size = {p: (a.sod_n if PROBLEMS[p]["kind"] == "sod" else a.sedov_n) for p in a.problems}

    current: Dict[str, dict] = {}
    for c in a.configs:
        info = probe_executable(a.build_root, c)
        current[c] = info
        if info["problems"]:
            print(f"# skipping {c}: " + "; ".join(info["problems"]), file=sys.stderr)
    t_study = time.monotonic()
    n_new = 0
    if not a.report_only:
        records = load_cache(cache)
        done = {Path(r["_file"]).stem: r for r in records}
        todo = []
        for p in a.problems:
            for n in size[p]:
                for c in a.configs:
                    info = current[c]
                    if info["problems"]:
                        continue
                    for cfl in a.cfl:
                        key = run_key(p, n, c, cfl, a.ranks, info["git"], info["sha256"])
                        if not a.force and not needs_run(done.get(key), a.retry_failed):
                            continue
                        if not a.force and c in a.no_rerun and any(
                                r["problem"] == p and r["n"] == n and r["config"] == c
                                and abs(r["cfl"] - cfl) < 1e-12 and r["ranks"] == a.ranks
                                and r.get("status") == "ok" for r in records):
                            continue  # keep the result of an earlier build
                        todo.append((p, n, c, cfl))
        # Cheapest first (M4 before C6, large CFL first) so an interrupted study has the
        # most configurations on every problem; the cache makes the order irrelevant.
        prio = {c: i for i, c in enumerate(RUN_ORDER)}
        todo.sort(key=lambda q: (q[1], prio.get(q[2], 99), -q[3], a.problems.index(q[0])))
        print(f"# {len(todo)} runs to do ({len(done)} cached); load: {uptime()}", flush=True)
        for k, (p, n, c, cfl) in enumerate(todo, 1):
            # The executables may be rebuilt during a long study: probe again, and skip
            # a case the new build already has in the cache.
            info = probe_executable(a.build_root, c)
            if info["problems"]:
                print(f"# [{k}/{len(todo)}] skipping {c}: " + "; ".join(info["problems"]),
                      flush=True)
                continue
            current[c] = info
            key = run_key(p, n, c, cfl, a.ranks, info["git"], info["sha256"])
            f = cache / "runs" / f"{key}.json"
            if f.exists() and not a.force and not needs_run(json.loads(f.read_text()),
                                                             a.retry_failed):
                continue
            ics = make_ics(p, n, cache / "ics")
            rec = do_run(p, n, c, cfl, a.ranks, current[c], cache / "work", ics, mpirun,
                         a.nice, a.timeout, a.keep_snapshots)
            if f.exists():  # --force: keep the superseded record
                (cache / "superseded").mkdir(exist_ok=True)
                old = json.loads(f.read_text())
                os.replace(f, cache / "superseded" /
                           f"{key}.{old.get('finished', 'x').replace(':', '')}.json")
            tmp = cache / "runs" / f".{key}.tmp"
            tmp.write_text(json.dumps(rec, indent=1, sort_keys=True))
            os.replace(tmp, cache / "runs" / f"{key}.json")
            n_new += 1
            print(f"# [{k}/{len(todo)}] {p} n {n} {c} CFL {cfl:g}: {rec['status']}, "
                  f"wall {rec['wall']:.1f} s, steps {rec.get('steps')}, "
                  f"L1(rho) {fmt(rec.get(PRIMARY_ERROR), '.4f')}, "
                  f"load {rec['load_before'][0]:.2f}", flush=True)
    records = load_cache(cache)
    by_problem = {p: [r for n in size[p]
                      for r in select(records, p, n, a.configs, a.cfl, a.ranks, current)]
                  for p in a.problems}
    md = report(by_problem)
    stale = sorted({(r["config"], r["problem"]) for rows in by_problem.values() for r in rows
                    if r.get("stale")})
    head = ["# gadfly speed/accuracy trade study "
            f"({_dt.date.today().isoformat()}, {a.ranks} ranks)", ""]
    for c in a.configs:
        i = current[c]
        head.append(f"* {CONFIGS[c]['label']}: {i['exe']} git {i.get('git', '-')} "
                    f"sha256 {i.get('sha256', '-')[:12]}"
                    + (f" ({'; '.join(i['problems'])})" if i["problems"] else ""))
    if stale:
        head.append("* stale (cached with another executable): "
                    + ", ".join(f"{c}/{p}" for c, p in stale))
    if n_new:
        head.append(f"* {n_new} new runs in {time.monotonic() - t_study:.0f} s")
    text = "\n".join(head) + "\n\n" + md
    print(text)
    if a.report:
        a.report.write_text(text + "\n")
    if a.json:
        a.json.write_text(json.dumps(
            {"rows": {p: [{k: v for k, v in r.items() if k not in ("switches", "cpu_phases")}
                          for r in rows] for p, rows in by_problem.items()},
             "headline": {p: headline(rows) for p, rows in by_problem.items()},
             "hll_vs_exact": {p: pair_ratios(rows, "mfm-hll", "mfm-exact")
                              for p, rows in by_problem.items()}},
            indent=1, default=str))
    try:
        plot_pareto(by_problem, img / "tradeoff_pareto.png")
        plot_cost(by_problem, img / "tradeoff_cost.png")
    except ImportError as e:
        print(f"# no plots: {e}", file=sys.stderr)
    bad = [r for rows in by_problem.values() for r in rows if r.get("status") != "ok"]
    return 1 if bad and a.quick else 0


if __name__ == "__main__":
    sys.exit(main())
