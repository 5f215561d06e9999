#!/usr/bin/env python3
"""Benchmark: wall time per step against the fraction of particles active (issue 12, item 5).

Reads the per-step phase times of cpu.txt and the active counts of info.txt (``Nsync-all``) of
one or more finished runs, groups the steps by their active fraction f, and prints per group the
median milliseconds per step, of each phase, and per active particle; then the least-squares
fit t = t0 + t1 N_active over all steps, in relative residuals (t0: the per-step cost that does not scale with the
active set, as a fraction of a full step and as the equivalent active fraction t0 / (t1 N)).
Medians, because a step that writes statistics (TimeBetStatistics: the potential of every
particle) or a snapshot costs a full force computation more; ``--include-output`` keeps them.

With ``--run PARAM --gadfly EXE`` it first runs gadfly (``--np`` ranks) in a fresh directory
and analyses that run. A benchmark, never a test: times depend on the machine and its load.

    python3 scripts/bench_active_fraction.py DIR [DIR ...] [--labels A B] [--plot cost.png]
    python3 scripts/bench_active_fraction.py --run params/cosmo_gas.param \\
        --gadfly build/release/gadfly --np 2 --plot cost.png
"""

from __future__ import annotations

import argparse
import os
import re
import shlex
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

EDGES = [0.0, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0 + 1e-9]
SYNC = re.compile(r"^Sync-Point (\d+),.*Nsync-all: (\d+)")


def read_run(out: Path) -> dict:
    """Per step: total and per-phase wall seconds (rank 0), active particles; N."""
    phases, times, cur = {}, {}, None
    for line in (out / "cpu.txt").read_text().splitlines():
        if line.startswith("Step "):
            cur = int(line.split()[1].rstrip(","))
            times[cur] = float(line.split("Time:")[1].split(",")[0])
            phases[cur] = {}
        elif cur is not None and line.strip() and not line.startswith("#"):
            f = line.split()
            phases[cur][f[0]] = float(f[1])
    active = {}
    for line in (out / "info.txt").read_text().splitlines():
        m = SYNC.match(line)
        if m:
            active[int(m.group(1))] = int(m.group(2))
    steps = sorted(s for s in phases if s in active and s > 0)
    n = max(active.values())
    # Steps that wrote statistics (energy.txt: every particle's potential) or a snapshot.
    stats = np.loadtxt(out / "energy.txt", ndmin=2)[:, 0] if (out / "energy.txt").exists() else []
    t = np.array([times[s] for s in steps])
    written = np.array([np.any(np.abs(stats - x) <= 1e-9 * abs(x)) for x in t], bool)
    names = sorted(next(iter(phases.values())).keys())
    return {"steps": np.array(steps), "active": np.array([active[s] for s in steps]),
            "phase": {p: np.array([phases[s].get(p, 0.0) for s in steps]) for p in names},
            "n": n, "written": written}


def analyse(run: dict, include_output: bool) -> tuple:
    """Table rows and the fit of one run."""
    total = sum(run["phase"].values())
    keep = np.ones(len(total), bool)
    if not include_output:
        keep = ~run["written"] & (run["phase"].get("io", 0 * total) < 1e-3)
    f = run["active"] / run["n"]
    rows = []
    for lo, hi in zip(EDGES[:-1], EDGES[1:]):
        sel = keep & (f >= lo) & (f < hi)
        if not np.any(sel):
            continue
        rows.append((lo, min(hi, 1.0), int(sel.sum()), float(np.median(f[sel])),
                     1e3 * float(np.median(total[sel])),
                     {p: 1e3 * float(np.median(v[sel])) for p, v in run["phase"].items()},
                     1e6 * float(np.median(total[sel] / run["active"][sel]))))
    # Relative residuals (weights 1 / t): the small steps, a thousand times cheaper than the
    # full ones, weigh as much as they do.
    w = 1.0 / total[keep]
    A = np.vstack([np.ones(keep.sum()), run["active"][keep]]).T * w[:, None]
    (t0, t1), *_ = np.linalg.lstsq(A, total[keep] * w, rcond=None)
    full = float(np.median(total[keep & (run["active"] == run["n"])])) if np.any(
        keep & (run["active"] == run["n"])) else t0 + t1 * run["n"]
    return rows, (t0, t1, full), f[keep], total[keep]


def run_gadfly(param: str, exe: str, np_: int, mpiexec: str) -> Path:
    work = Path(tempfile.mkdtemp(prefix="bench_active_"))
    text = Path(param).read_text()
    text = re.sub(r"^OutputDir\s+\S+", f"OutputDir {work / 'output'}", text, flags=re.M)
    for key in ("InitCondFile", "OutputListFilename"):  # relative paths: from the source tree
        m = re.search(rf"^{key}\s+(\S+)", text, flags=re.M)
        if m and not os.path.isabs(m.group(1)):
            text = text.replace(m.group(0), f"{key} {Path(m.group(1)).resolve()}")
    (work / "run.param").write_text(text)
    cmd = shlex.split(mpiexec) + [str(np_), str(Path(exe).resolve()), "run.param"]
    with open(work / "gadfly.log", "w") as log:
        subprocess.run(cmd, cwd=work, stdout=log, stderr=subprocess.STDOUT, check=True)
    return work / "output"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("outputs", nargs="*", help="OutputDir of finished runs")
    ap.add_argument("--labels", nargs="*", help="one label per run")
    ap.add_argument("--run", help="a parameter file to run first")
    ap.add_argument("--gadfly", default="build/release/gadfly")
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--mpiexec", default="mpirun --oversubscribe --bind-to none -np")
    ap.add_argument("--include-output", action="store_true",
                    help="keep the steps that write statistics or snapshots")
    ap.add_argument("--plot", help="write time per step against the active fraction")
    args = ap.parse_args()
    outs = [Path(o) for o in args.outputs]
    if args.run:
        outs.append(run_gadfly(args.run, args.gadfly, args.np, args.mpiexec))
    if not outs:
        ap.error("give run directories or --run")
    labels = args.labels or [str(o) for o in outs]
    fits = []
    for out, label in zip(outs, labels):
        run = read_run(out)
        rows, (t0, t1, full), f, t = analyse(run, args.include_output)
        fits.append((label, f, t, t0, t1, full, run["n"]))
        names = [p for p in rows[0][5] if p != "io"]
        print(f"\n{label}: N = {run['n']}, {len(run['steps'])} steps")
        print("| active fraction | steps | median f | ms/step | us/active | "
              + " | ".join(names) + " |")
        print("|---" * (5 + len(names)) + "|")
        for lo, hi, n, fm, ms, ph, per in rows:
            print(f"| {lo:.0e}-{hi:.0e} | {n} | {fm:.2e} | {ms:.3f} | {per:.1f} | "
                  + " | ".join(f"{ph[p]:.3f}" for p in names) + " |")
        print(f"fit t = t0 + t1 N_active: t0 = {1e3 * t0:.3f} ms, t1 = {1e6 * t1:.2f} us per "
              f"active particle; a full step {1e3 * full:.1f} ms; t0 = {t0 / full:.2e} of it "
              f"(the cost of f = {t0 / (t1 * run['n']):.2e} active)")
    if args.plot:
        from gadfly_py.plot import plt, save_figure

        fig, ax = plt.subplots(figsize=(6, 4.5))
        for label, f, t, t0, t1, full, n in fits:
            pts = ax.loglog(f, t / full, ".", ms=3, alpha=0.4, label=label)
            ff = np.logspace(np.log10(max(f.min(), 1e-5)), 0, 100)
            ax.loglog(ff, (t0 + t1 * ff * n) / full, "-", color=pts[0].get_color(), lw=1)
        ff = np.logspace(-5, 0, 10)
        ax.loglog(ff, ff, "k--", lw=0.8, label="proportional")
        ax.set_xlabel("active fraction f")
        ax.set_ylabel("wall time per step / full step")
        ax.legend(fontsize=8)
        fig.tight_layout()
        print(f"plot: {save_figure(fig, args.plot)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
