#!/usr/bin/env python3
"""Regression: threads within a rank do not change the results (issue 14).

The set-ups of restart.py (--setup: sedov_mfm, an MFM Sedov blast with wake-ups and individual
time steps; evrard_sph, SPH with self-gravity; lcdm_treepm, the comoving TreePM box) run on
--np ranks with OMP_NUM_THREADS 1, then 2 and 3: every snapshot (every dataset and the Header)
and info.txt, energy.txt, timebins.txt and domain.txt equal the one-thread run's bit for bit.
The threaded loops give the same sums in the same order whatever the thread count
(docs/architecture.md, "Threads"), so this is exact, not a tolerance. The start-up line must
name the thread count (OMP_NUM_THREADS acts).
"""

from __future__ import annotations

import os
import re

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths
from restart import compare_runs, make_setup, params_file, run_watched


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--setup", default="sedov_mfm",
                    choices=("sedov_mfm", "evrard_sph", "lcdm_treepm"))
    ap.add_argument("--np", type=int, default=1)
    ap.add_argument("--threads", type=int, nargs="+", default=[2, 3])
    ap.add_argument("--sedov-n", type=int, default=16, help="Sedov particles per side")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    work = fresh_dir(args.workdir)
    base = dict(make_setup(args, work), CpuTimeBetRestartFile=0)
    runner = Runner(args)
    c = Checker(f"threads: {args.setup}, {args.np} rank(s), 1 against {args.threads} threads")
    outs = {}
    for n in [1] + args.threads:
        os.environ["OMP_NUM_THREADS"] = str(n)
        d = os.path.join(work, f"threads{n}")
        rc, text = run_watched(runner, args.np, [params_file(d, base)], work,
                               os.path.join(work, f"gadfly_threads{n}.log"))
        if rc != 0:
            print(text[-3000:])
            raise SystemExit(f"FAIL: the run with {n} threads failed")
        banner = re.search(r"MPI ranks? x (\d+) threads?", text)
        c.check(banner is not None and int(banner.group(1)) == n,
                f"{n} threads: the start-up line names them ({banner.group(0) if banner else 'none'})")
        outs[n] = os.path.join(d, "out")
    for n in args.threads:
        compare_runs(c, outs[1], outs[n], f"{n} threads against 1")
    c.finish()


if __name__ == "__main__":
    main()
