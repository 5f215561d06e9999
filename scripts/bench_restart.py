#!/usr/bin/env python3
"""Benchmark of the outputs: restart-file and snapshot write time and size per particle.

Each case is a short run that writes restart files at every step (CpuTimeBetRestartFile
1e-9) and a snapshot at its start and end. For each case the table gives:

* restart: mean wall seconds of one generation (the RESTART lines: all ranks' files written,
  `latest` renamed, the old generation removed), in microseconds per particle (wall, not
  core-seconds: the ranks write their own files at once), and the bytes per particle of a
  generation on disk (every rank's file);
* snapshot: the same for the snapshots (the SNAPSHOT lines; files in the GADGET-4 HDF5 layout,
  written by the ranks in turn);
* resume: wall seconds of resuming from the last generation (RestartFlag 1: the RESTART line's
  time, reading the files and setting the run up again, the rebuild of a kept gravity tree
  included), per particle.

Cases: an SPH gas lattice (3D, the release build), the same with MFM (build/mfm), and a dark
matter lattice with self-gravity (the release build; the geometric criterion, since a lattice
has no accelerations for the relative one). This is a benchmark, never a test: the
figures depend on the machine, its disk and its load.

    python3 scripts/bench_restart.py [--n 32 48] [--ranks 2] [--workdir bench_restart]
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd, cwd):
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    t0 = time.monotonic()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, env=env)
    first_step = None
    lines = []
    for line in p.stdout:
        lines.append(line)
        if first_step is None and line.startswith("Step"):
            first_step = time.monotonic() - t0
    if p.wait() != 0:
        sys.exit("".join(lines[-30:]) + f"\nFAIL: {' '.join(cmd)}")
    return "".join(lines), first_step


def du(path: str) -> int:
    return sum(os.path.getsize(os.path.join(r, f)) for r, _, fs in os.walk(path) for f in fs)


def case(label, exe, n, ptype, extra, args):
    slug = re.sub(r"[^A-Za-z0-9]+", "_", label)
    d = os.path.join(os.path.abspath(args.workdir), f"{slug}_{n}")
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    ic = os.path.join(d, "ics")
    subprocess.run([sys.executable, os.path.join(ROOT, "ics", "make_ics.py"), "lattice",
                    "--n", str(n), "--ptype", str(ptype), "-o", ic, "-q"], check=True)
    def write_params(t_max: float) -> None:
        with open(os.path.join(d, "run.param"), "w") as f:
            f.write(f"InitCondFile {ic}\nOutputDir out\nTimeBegin 0\nTimeMax {t_max}\n"
                    f"TimeBetSnapshot 0.004\nMaxSizeTimestep 0.001\nCpuTimeBetRestartFile 1e-9\n"
                    + "".join(f"{k} {v}\n" for k, v in extra.items()))

    write_params(0.004)
    mpi = ["mpirun", "--oversubscribe", "-np", str(args.ranks), exe]
    text, _ = run(mpi + ["run.param"], d)
    restart = [float(x) for x in re.findall(r"^RESTART: wrote .*, (\S+) s$", text, re.M)]
    snaps = [float(x) for x in re.findall(r"^SNAPSHOT: wrote .* \((\S+) s\)$", text, re.M)]
    out = os.path.join(d, "out")
    latest = open(os.path.join(out, "restartfiles", "latest")).read().split()[0]
    gen = du(os.path.join(out, "restartfiles", f"gen_{int(latest):06d}"))
    snap = os.path.getsize(os.path.join(out, "snapshot_000.hdf5"))
    # Resume from the last generation: the time to the first progress line.
    write_params(0.006)  # TimeMax may grow on restart
    text, _ = run(mpi + ["run.param", "1"], d)
    m = re.search(r"^RESTART: resumed from .* particles, (\S+) s\)$", text, re.M)
    first = float(m.group(1)) if m else float("nan")
    npart = n ** 3
    mean = lambda v: sum(v) / len(v) if v else float("nan")
    return (label, npart, len(restart), 1e6 * mean(restart) / npart, gen / npart,
            1e6 * mean(snaps) / npart, snap / npart, 1e6 * first / npart)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    ap.add_argument("--n", type=int, nargs="+", default=[32, 48])
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--workdir", default="bench_restart")
    args = ap.parse_args()
    release = os.path.join(ROOT, "build", "release", "gadfly")
    mfm = os.path.join(ROOT, "build", "mfm", "gadfly")
    rows = []
    for n in args.n:
        rows.append(case("SPH gas", release, n, 0, {}, args))
        rows.append(case("MFM gas", mfm, n, 0, {}, args))
        rows.append(case("DM, self-gravity", release, n, 1,
                         {"SelfGravityOn": 1, "SofteningComovingClass1": 0.3 / n,
                          "TypeOfOpeningCriterion": 0}, args))
    print(f"{args.ranks} ranks; restart files every step (us per particle: wall)")
    print("| case | particles | restarts | restart us/p | restart B/p | snapshot us/p | "
          "snapshot B/p | resume us/p |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.3g} | {r[4]:.0f} | {r[5]:.3g} | {r[6]:.0f} | "
              f"{r[7]:.3g} |")


if __name__ == "__main__":
    main()
