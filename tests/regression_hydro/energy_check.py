#!/usr/bin/env python3
"""Energy conservation of finished runs: max |E(t) - E(0)| / E(0) over energy.txt.

Reads the energy.txt of run directories written by another test (ctest fixture), so the
check costs no run of its own. Used for the 3D Sedov energy target (< 1e-3 with individual
time steps and the wake-up on; brief, numerics.md 8.2), which the current SPH misses at
32^3: that test carries the label known-failure (see CMakeLists.txt and docs/validation.md).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("outdirs", nargs="+", help="gadfly OutputDir(s) with energy.txt")
    ap.add_argument("--max-energy", type=float, required=True)
    a = ap.parse_args()
    failed = 0
    for d in a.outdirs:
        path = os.path.join(d, "energy.txt")
        if not os.path.exists(path):
            print(f"  [FAIL] {path}: missing (did the run test pass?)")
            failed += 1
            continue
        e = np.atleast_2d(np.loadtxt(path, comments="#"))
        rel = np.abs(e[:, 1] - e[0, 1]) / abs(e[0, 1])
        k = int(np.argmax(rel))
        ok = rel[k] <= a.max_energy
        failed += not ok
        print(f"  [{'ok' if ok else 'FAIL'}] {d}: max |dE|/E = {rel[k]:.3e} at t = {e[k, 0]:.4g}"
              f" (end {rel[-1]:.3e}) <= {a.max_energy:g}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
