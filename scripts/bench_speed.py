#!/usr/bin/env python3
"""Speed benchmark: cost per particle update by phase, memory and accuracy, side by side.

Runs one or more gadfly executables on the same 3D Sod tube (ics/make_ics.py sod) for each
layout of ranks and threads (OMP_NUM_THREADS), and prints one table row per run:

* wall: seconds from mpirun to exit;  steps; updates = sum of the active counts of the
  progress lines;
* us/upd/core: wall * cores / updates in microseconds, cores = ranks * threads (all included);
* per phase (domain, treebuild, density, hydro, gravity, the rest): seconds of rank 0's
  cpu.txt * ranks * threads / updates;
* B/part: peak resident memory per particle (the run's MEMORY line, largest rank);
* L1(rho): the final snapshot against the exact solution (scripts/check_sod.py: bins of 1/64
  in 0.7 < x < 1.4, the exact solution at the bin centres, the ctest targets' measure);
  L1avg: the same bins against the exact solution averaged over each bin (check_sod's
  ``mode="average"``), which does not charge a code for a jump inside a bin. Issue 14's
  figures are this measure: its gadfly 0.0110 is 0.0105-0.0108 here for that code (373a72a),
  against 0.0130-0.0132 in the centre measure.

With ``--baseline EXE`` the baseline runs first, on as many ranks as the layout has cores (one
thread each: today's MPI-only layout), and a ratio column gives baseline us / this us, so a speed
claim is a ratio measured in one run on one machine. This is a
benchmark, never a test: the numbers depend on the machine and its load (check ``uptime``).

    python3 scripts/bench_speed.py --gadfly build/mfm/gadfly --baseline OLD/build/mfm/gadfly \\
        [--n-dense 16] [--layouts 1x1 1x2 2x1] [--example params/sod3d_mfm.param]
        [--param KEY=VALUE ...]

Every run takes the settings of the example parameter file (CourantFac, MaxSizeTimestep,
GammaAdiabatic, ...: the keys a user runs with), the ICs, times and output keys of its own, and
the --param overrides.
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
sys.path.insert(0, str(ROOT / "scripts"))
PROGRESS = re.compile(r"^Step\s+\d+\s+t=\S+\s+dt=\S+\s+active=(\d+)")
MEMORY = re.compile(r"^MEMORY: .* to ([0-9.e+]+) bytes per local particle")
PHASES = ("domain", "treebuild", "density", "hydro", "gravity")


def cpu_totals(path: Path) -> dict:
    """Last cumulative seconds of each phase in cpu.txt (rank 0)."""
    tot: dict = {}
    for line in path.read_text().splitlines():
        if line.startswith("  "):
            fields = line.split()
            tot[fields[0]] = float(fields[2])
    return tot


OWN_KEYS = ("InitCondFile", "OutputDir", "TimeBegin", "TimeMax", "TimeOfFirstSnapshot",
            "TimeBetSnapshot")


def example_settings(path: Path, extra: list) -> list:
    """The example parameter file's lines but the run's own keys, then KEY=VALUE overrides."""
    override = {kv.split("=", 1)[0] for kv in extra}
    kept = []
    for line in path.read_text().splitlines():
        words = line.split("%", 1)[0].split()
        if words and words[0] not in OWN_KEYS and words[0] not in override:
            kept.append(" ".join(words))
    return kept + [kv.replace("=", " ", 1) for kv in extra]


def run_one(exe: str, ics: Path, work: Path, ranks: int, threads: int, settings: list,
            mpirun: list, t_end: float) -> dict:
    """One run: wall time, steps, updates, per-phase seconds, memory, L1(rho)."""
    out = work / "out"
    param = work / "run.param"
    lines = [f"InitCondFile {ics}", f"OutputDir {out}", "TimeBegin 0", f"TimeMax {t_end}",
             f"TimeOfFirstSnapshot {t_end}", "TimeBetSnapshot 1"] + settings
    param.write_text("\n".join(lines) + "\n")
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    t0 = time.monotonic()
    # mpirun binds each rank to one core by default: a rank of several threads gets as many.
    bind = ["--map-by", f"slot:PE={threads}"] if threads > 1 else []
    r = subprocess.run(mpirun[:-1] + bind + ["-np", str(ranks), exe, "--overwrite", str(param)],
                       env=env,
                       check=True, capture_output=True, text=True)
    wall = time.monotonic() - t0
    active = [int(m.group(1)) for m in map(PROGRESS.match, r.stdout.splitlines()) if m]
    mem = [float(m.group(1)) for m in map(MEMORY.match, (r.stdout + r.stderr).splitlines()) if m]
    import check_sod  # noqa: E402 (needs scripts/ on the path)
    snaps = sorted(out.glob("snapshot_*.hdf5"))
    l1 = check_sod.measure(str(snaps[-1]), ics=str(ics))[0]["l1_density"]
    l1avg = check_sod.measure(str(snaps[-1]), ics=str(ics), mode="average")[0]["l1_density"]
    return {"wall": wall, "steps": len(active), "updates": sum(active),
            "phases": cpu_totals(out / "cpu.txt"), "bytes": mem[-1] if mem else 0, "l1": l1,
            "l1avg": l1avg}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gadfly", nargs="+", default=[str(ROOT / "build/mfm/gadfly")],
                    help="executables to measure")
    ap.add_argument("--baseline", help="executable to compare with (run first, same ICs)")
    ap.add_argument("--n-dense", type=int, default=16, help="Sod: particles across the dense side")
    ap.add_argument("--t-end", type=float, default=0.15)
    ap.add_argument("--layouts", nargs="+", default=["1x1"],
                    help="RANKSxTHREADS per run, e.g. 1x1 1x2 2x1")
    ap.add_argument("--example", default=str(ROOT / "params/sod3d_mfm.param"),
                    help="the example whose settings (CourantFac, ...) every run uses "
                         "(params/sod3d.param for SPH)")
    ap.add_argument("--param", nargs="*", default=[], help="extra KEY=VALUE parameter lines")
    ap.add_argument("--workdir", default=None)
    a = ap.parse_args()
    exes = ([a.baseline] if a.baseline else []) + a.gadfly
    for exe in exes:
        if not Path(exe).exists():
            print(f"error: {exe} is not built", file=sys.stderr)
            return 2
    settings = example_settings(Path(a.example), a.param)
    mpirun = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np"]
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(a.workdir or tmp)
        work.mkdir(parents=True, exist_ok=True)
        ics = work / "ics"
        subprocess.run([sys.executable, str(ROOT / "ics/make_ics.py"), "sod", "--dim", "3",
                        "--n-dense", str(a.n_dense), "-q", "-o", str(ics)], check=True)
        ics = ics.with_suffix(".hdf5")
        print(f"# Sod 3D, {a.n_dense} across the dense side, t = {a.t_end}, the settings of "
              f"{Path(a.example).name}: " + "; ".join(settings))
        print("# us per particle update per core (wall, then rank 0's phases)")
        head = (f"{'executable':<28} {'ranks':>5} {'thr':>3} {'wall s':>7} {'steps':>5} "
                f"{'updates':>9} {'us/upd':>7} " + " ".join(f"{p[:8]:>8}" for p in PHASES) +
                f" {'rest':>6} {'B/part':>7} {'L1(rho)':>8} {'L1avg':>8} {'speedup':>7}")
        print(head)
        base_us: dict = {}  # cores -> the baseline's us/upd on as many ranks (1 thread each)
        for layout in a.layouts:
            ranks, threads = (int(v) for v in layout.split("x"))
            cores = ranks * threads
            runs = []
            if a.baseline and cores not in base_us:
                runs.append((a.baseline, cores, 1))
            runs += [(exe, ranks, threads) for exe in a.gadfly]
            for exe, r, t in runs:
                d = work / f"run_{Path(exe).parent.name}_{abs(hash(exe)) % 10**6}_np{r}_t{t}"
                d.mkdir(exist_ok=True)
                c = run_one(exe, ics, d, r, t, settings, mpirun, a.t_end)
                us = 1e6 * c["wall"] * cores / c["updates"]
                per = {p: 1e6 * c["phases"].get(p, 0.0) * cores / c["updates"] for p in PHASES}
                rest = us - sum(per.values())
                is_base = exe == a.baseline and t == 1 and r == cores and cores not in base_us
                if is_base:
                    base_us[cores] = us
                ratio = f"{base_us[cores] / us:7.2f}" if cores in base_us and not is_base \
                    else f"{'':>7}"
                name = exe if len(exe) <= 28 else "..." + exe[-25:]
                print(f"{name:<28} {r:>5} {t:>3} {c['wall']:>7.2f} "
                      f"{c['steps']:>5} {c['updates']:>9} {us:>7.2f} " +
                      " ".join(f"{per[p]:>8.2f}" for p in PHASES) +
                      f" {rest:>6.2f} {c['bytes']:>7.0f} {c['l1']:>8.5f} {c['l1avg']:>8.5f} {ratio}",
                      flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
