#!/usr/bin/env python3
"""Benchmark of the gravity tree kept between rebuilds (TreeDomainUpdateFrequency).

A collisionless Plummer sphere (ics/make_ics.py plummer-nbody, G = M = a = 1, softening 0.01)
on individual time steps (ErrTolIntAccuracy 0.0025, MaxSizeTimestep 0.05: four to five bins,
the smallest steps with ~1 % of the particles active), run to ``--t-end`` once per
TreeDomainUpdateFrequency value. From cpu.txt (rank 0's wall time per phase and step) and the
progress lines (active particles per step) it prints, per value:

* builds / refreshes: from the ``GRAVITY totals`` line;
* small steps: the steps with at most ``--small`` x N active particles: their number and the
  mean milliseconds of the ``gravity`` phase (tree build or refresh, walk, kick) and of the
  ``domain`` phase (Peano-Hilbert keys, exchange and local sort, or only the balance figures
  when the tree is kept);
* large steps: the same for the others;
* total: the run's wall seconds, and the largest |E - E0| / |E0| of energy.txt.

A benchmark, never a test: times depend on the machine and its load (compare values measured
side by side in one invocation; ``--repeat`` keeps the fastest round of each).

    python3 scripts/bench_tree_update.py [--npart 10000] [--freq 0 0.1 0.3] [--ranks 1]
        [--t-end 2] [--repeat 1] [--gadfly build/release/gadfly]
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from bench_gravity import make_ics  # the same Plummer ICs (scripts/ is the script's directory)

ROOT = Path(__file__).resolve().parent.parent
TREES = re.compile(r"(\d+) tree builds and (\d+) refreshes")
STEP = re.compile(r"^Step\s+(\d+)\s.*\sactive=(\d+)")


def phase_times(cpu: Path) -> dict:
    """Seconds of the gravity and domain phases of every step (rank 0)."""
    out, step = {}, -1
    for line in cpu.read_text().splitlines():
        f = line.split()
        if line.startswith("Step "):
            step = int(f[1].rstrip(","))
            out[step] = {}
        elif step >= 0 and len(f) >= 2 and f[0] in ("gravity", "domain"):
            out[step][f[0]] = float(f[1])
    return out


def run(exe: Path, ics: Path, d: Path, freq: float, a, mpirun: list) -> dict:
    d.mkdir(parents=True, exist_ok=True)
    (d / "run.param").write_text(
        f"InitCondFile {ics.with_suffix('')}\nOutputDir {d / 'out'}\nTimeBegin 0\n"
        f"TimeMax {a.t_end}\nTimeOfFirstSnapshot {a.t_end}\nTimeBetSnapshot {a.t_end}\n"
        f"TimeBetStatistics {a.t_end / 10}\nSelfGravityOn 1\nGravityConstantInternal 1\n"
        f"SofteningComovingClass1 0.01\nErrTolIntAccuracy 0.0025\nMaxSizeTimestep 0.05\n"
        f"TreeDomainUpdateFrequency {freq}\n")
    t0 = time.monotonic()
    r = subprocess.run(mpirun + [str(a.ranks), str(exe), "--overwrite", str(d / "run.param")],
                       capture_output=True, text=True)
    wall = time.monotonic() - t0
    (d / "log.txt").write_text(r.stdout + r.stderr)
    m = TREES.search(r.stdout)
    if r.returncode != 0 or not m:
        raise RuntimeError(f"gadfly failed in {d} (see log.txt)")
    active = {int(s.group(1)): int(s.group(2))
              for s in map(STEP.match, r.stdout.splitlines()) if s}
    times = phase_times(d / "out/cpu.txt")
    res = {"builds": int(m.group(1)), "refreshes": int(m.group(2)), "wall": wall}
    for kind in ("small", "large"):
        steps = [s for s, n in active.items() if s in times and s > 0
                 and ((n <= a.small * a.npart) == (kind == "small"))]
        res[kind] = (len(steps),
                     1e3 * float(np.mean([times[s].get("gravity", 0) for s in steps] or [0])),
                     1e3 * float(np.mean([times[s].get("domain", 0) for s in steps] or [0])))
    e = np.atleast_2d(np.loadtxt(d / "out/energy.txt", comments="#"))
    res["drift"] = float(np.max(np.abs(e[:, 1] - e[0, 1])) / abs(e[0, 1]))
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gadfly", type=Path, default=ROOT / "build/release/gadfly")
    ap.add_argument("--npart", type=int, default=10000)
    ap.add_argument("--freq", type=float, nargs="+", default=[0.0, 0.1, 0.3])
    ap.add_argument("--ranks", type=int, default=1)
    ap.add_argument("--t-end", type=float, default=2.0)
    ap.add_argument("--small", type=float, default=0.05,
                    help="steps with at most this fraction of N active count as small")
    ap.add_argument("--repeat", type=int, default=1)
    ap.add_argument("--workdir", type=Path, default=None)
    a = ap.parse_args()
    work = a.workdir or Path(tempfile.mkdtemp(prefix="bench_tree_update_"))
    work.mkdir(parents=True, exist_ok=True)
    mpirun = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np"]
    ics = make_ics(a.npart, work / f"plummer_{a.npart}")
    best: dict = {}
    for _ in range(a.repeat):
        for f in a.freq:
            r = run(a.gadfly, ics, work / f"f{f:g}", f, a, mpirun)
            if f not in best or r["wall"] < best[f]["wall"]:
                best[f] = r
    print(f"# Plummer N = {a.npart}, {a.ranks} rank(s), t = 0..{a.t_end:g}, small steps: "
          f"<= {a.small:g} N active; ms per step (rank 0), best of {a.repeat}")
    print("| TreeDomainUpdateFrequency | builds | refreshes | small steps | gravity ms | "
          "domain ms | large steps | gravity ms | domain ms | wall s | max dE/E |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for f in a.freq:
        r = best[f]
        s, g = r["small"], r["large"]
        print(f"| {f:g} | {r['builds']} | {r['refreshes']} | {s[0]} | {s[1]:.3f} | {s[2]:.3f} | "
              f"{g[0]} | {g[1]:.2f} | {g[2]:.3f} | {r['wall']:.1f} | {r['drift']:.2e} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
