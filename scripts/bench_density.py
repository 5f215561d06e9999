#!/usr/bin/env python3
"""Benchmark of the foundation: tree build and density loop, in microseconds per particle.

For each particle number (32^3, 64^3 by default) and rank count (1, 2) it makes a perturbed
lattice of gas at rest (a glass-like set without SmoothingLength), runs gadfly for two steps and
reads rank 0's timers from cpu.txt:

* step 0: tree build and density loop from a density guess (several h iterations);
* steps 1-2: the same with converged smoothing lengths from the step before (one pass).

Printed per row: wall seconds, and microseconds per particle for the tree build and the density
loop ("us/part" is wall time / N; "us/part/core" multiplies by the number of ranks). This is a
benchmark, never a test: numbers depend on the machine.

    python3 scripts/bench_density.py [--sizes 32 64] [--ranks 1 2] [--gadfly build/release/gadfly]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def parse_cpu(path: Path) -> dict:
    """Per step: {phase: seconds-this-step} from cpu.txt."""
    steps, cur = [], None
    for line in path.read_text().splitlines():
        if line.startswith("Step "):
            cur = {}
            steps.append(cur)
        elif cur is not None and line.startswith("  "):
            name, sec = line.split()[:2]
            cur[name] = float(sec)
    return steps


def run_case(n: int, ranks: int, gadfly: str, mpirun: list, workdir: Path, ngb: float) -> dict:
    d = workdir / f"n{n}_np{ranks}"
    d.mkdir(parents=True, exist_ok=True)
    subprocess.run([sys.executable, str(ROOT / "ics/make_ics.py"), "perturbed-lattice", "--dim", "3",
                    "--n", str(n), "--amplitude", "0.2", "-q", "-o", str(d / "ics")], check=True)
    (d / "run.param").write_text(
        f"InitCondFile {d / 'ics'}\nOutputDir {d / 'out'}\nTimeBegin 0\nTimeMax 0.02\n"
        f"MaxSizeTimestep 0.01\nTimeBetSnapshot 1\nTimeOfFirstSnapshot 1\nDesNumNgb {ngb}\n")
    cmd = mpirun + [str(ranks), gadfly, "--overwrite", str(d / "run.param")]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    steps = parse_cpu(d / "out" / "cpu.txt")
    first, warm = steps[0], steps[1:]
    warm_tree = sum(s["treebuild"] for s in warm) / len(warm)
    warm_dens = sum(s["density"] for s in warm) / len(warm)
    npart = n ** 3
    return {"N": npart, "ranks": ranks,
            "tree_first": first["treebuild"], "dens_first": first["density"],
            "tree": warm_tree, "dens": warm_dens, "npart": npart}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[32, 64])
    ap.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--ngb", type=float, default=32)
    ap.add_argument("--gadfly", default=str(ROOT / "build/release/gadfly"))
    ap.add_argument("--workdir", default=None, help="keep the runs here (default: a temp dir)")
    args = ap.parse_args()
    mpirun = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np"]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(args.workdir or tmp)
        print(f"# gadfly density benchmark: perturbed lattice, cubic spline, DesNumNgb {args.ngb:g}")
        print("# first = step 0 from a density guess; converged = later steps, one pass")
        print(f"{'N':>9} {'ranks':>5} | {'tree us/part':>12} {'density us/part':>15} "
              f"{'per core':>9} | {'first: tree s':>13} {'density s':>10}")
        for n in args.sizes:
            for r in args.ranks:
                c = run_case(n, r, args.gadfly, mpirun, work, args.ngb)
                us_tree = 1e6 * c["tree"] / c["N"]
                us_dens = 1e6 * c["dens"] / c["N"]
                print(f"{c['N']:>9} {r:>5} | {us_tree:>12.3f} {us_dens:>15.3f} "
                      f"{us_dens * r:>9.3f} | {c['tree_first']:>13.4f} {c['dens_first']:>10.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
