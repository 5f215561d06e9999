#!/usr/bin/env python3
"""Benchmark of the hydro schemes: wall time and cost per particle update, Sod and Sedov (3D).

For each problem and kernel it makes the ICs (ics/make_ics.py), runs gadfly and reports:

* wall: seconds of the whole run (mpirun to exit, I/O included: one snapshot at the end);
* steps: number of steps (progress lines ``Step N ...`` on stdout);
* updates: particle updates = sum over the steps of the active particles (``active=``);
* us/upd/core: wall * ranks / updates in microseconds (the cost of one particle's density +
  force + kick, all phases included, per core);
* hydro us/upd/core: the same with only the density + hydro timers of cpu.txt (rank 0).

Kernels: M4 (cubic spline) with DesNumNgb 32 (build/release/gadfly) and Wendland C6 with its
default 295 neighbours (build/sph-c6/gadfly: ``cmake --preset sph-c6 && cmake --build
--preset sph-c6``). Problems: Sod 3D (stacked lattices, 16 across the dense side by default:
18432 particles, t = 0.15) and Sedov 3D (32^3 lattice, t = 0.05). This is a benchmark, never a
test: the numbers depend on the machine and its load (check ``uptime``).

    python3 scripts/bench_hydro.py [--sod-n 16] [--sedov-n 32] [--ranks 1] [--kernels m4 c6]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PROGRESS = re.compile(r"^Step\s+\d+\s+t=\S+\s+dt=\S+\s+active=(\d+)")
# label, executable, DesNumNgb, CourantFac (SPH: on H / v_sig; MFM: on dx / (v_sig / 2))
KERNELS = {"m4": ("SPH M4/32", "build/release/gadfly", 32, 0.15),
           "c6": ("SPH C6/295", "build/sph-c6/gadfly", 0, 0.15),
           "mfm": ("MFM HLLC M4/32", "build/mfm/gadfly", 32, 0.2),
           "mfm-c6": ("MFM HLLC C6/295", "build/mfm-c6/gadfly", 0, 0.2)}


def cpu_totals(path: Path) -> dict:
    tot: dict = {}
    for line in path.read_text().splitlines():
        if line.startswith("  "):
            name, sec = line.split()[:2]
            tot[name] = tot.get(name, 0.0) + float(sec)
    return tot


def run(problem: str, n: int, kernel: str, ranks: int, work: Path, mpirun: list) -> dict:
    label, exe, ngb, cfl = KERNELS[kernel]
    d = work / f"{problem}_{n}_{kernel}_np{ranks}"
    d.mkdir(parents=True, exist_ok=True)
    if problem == "sod":
        opts, t_end = ["sod", "--dim", "3", "--n-dense", str(n)], 0.15
    else:
        opts, t_end = ["sedov", "--dim", "3", "--n", str(n)], 0.05
    subprocess.run([sys.executable, str(ROOT / "ics/make_ics.py"), *opts, "-q", "-o",
                    str(d / "ics")], check=True)
    (d / "run.param").write_text(
        f"InitCondFile {d / 'ics'}\nOutputDir {d / 'out'}\nTimeBegin 0\nTimeMax {t_end}\n"
        f"TimeOfFirstSnapshot {t_end}\nTimeBetSnapshot 1\nDesNumNgb {ngb}\n"
        f"CourantFac {cfl}\n")
    t0 = time.monotonic()
    r = subprocess.run(mpirun + [str(ranks), str(ROOT / exe), "--overwrite", str(d / "run.param")],
                       check=True, capture_output=True, text=True)
    wall = time.monotonic() - t0
    active = [int(m.group(1)) for m in map(PROGRESS.match, r.stdout.splitlines()) if m]
    tot = cpu_totals(d / "out" / "cpu.txt")
    updates = sum(active)
    return {"problem": problem, "n": n, "kernel": label, "ranks": ranks, "wall": wall,
            "steps": len(active), "updates": updates,
            "us": 1e6 * wall * ranks / updates,
            "us_hydro": 1e6 * (tot.get("density", 0) + tot.get("hydro", 0)) * ranks / updates}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sod-n", type=int, default=16, help="Sod: particles across (dense side)")
    ap.add_argument("--sedov-n", type=int, default=32, help="Sedov: particles per side")
    ap.add_argument("--ranks", type=int, nargs="+", default=[1])
    ap.add_argument("--kernels", nargs="+", default=["m4", "c6"], choices=sorted(KERNELS))
    ap.add_argument("--workdir", default=None)
    a = ap.parse_args()
    mpirun = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np"]
    for k in a.kernels:
        if not (ROOT / KERNELS[k][1]).exists():
            print(f"error: {KERNELS[k][1]} is not built", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(a.workdir or tmp)
        print("# gadfly SPH benchmark (3D); us/upd/core = wall * ranks / particle updates")
        print(f"{'problem':<12} {'kernel':<7} {'ranks':>5} {'N':>7} {'wall s':>8} {'steps':>6} "
              f"{'updates':>10} {'us/upd/core':>12} {'hydro us/upd/core':>18}")
        for prob, n in (("sod", a.sod_n), ("sedov", a.sedov_n)):
            for k in a.kernels:
                for r in a.ranks:
                    c = run(prob, n, k, r, work, mpirun)
                    npart = (n * n * 4 * n + (n // 2) ** 2 * 2 * n) if prob == "sod" else n ** 3
                    print(f"{prob + ' ' + str(n):<12} {c['kernel']:<7} {r:>5} {npart:>7} "
                          f"{c['wall']:>8.2f} {c['steps']:>6} {c['updates']:>10} "
                          f"{c['us']:>12.2f} {c['us_hydro']:>18.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
