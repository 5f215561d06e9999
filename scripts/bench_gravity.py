#!/usr/bin/env python3
"""Benchmark of the tree gravity: cost per particle force, interactions and force errors.

Plummer sphere (ics/make_ics.py plummer-nbody, G = M = a = 1, type 1, open box), Plummer-
equivalent softening 0.01 (spline), a short run (TimeMax 3e-3, MaxSizeTimestep 1e-3: every step
has all particles active, dt = 7.5e-4, five force computations). For each case it reports:

* us/p/f: microseconds of gravity (tree build + walk), summed over the ranks (core-us), per
  particle force.  gadfly: the ``GRAVITY totals`` line at the end of the run, which counts the
  relative-criterion forces of steps 0..4 and leaves out the geometric pre-pass of step 0 (the
  first force of a relative run is computed twice, geometric then relative, as in GADGET; with
  the geometric criterion the totals count steps 1..4 only);
  GADGET-4: its cumulative ``treegrav`` timer (CPU_TREE of cpu.csv) x ranks / all its forces (the
  pre-pass included: its timers cannot separate it);
* steps>=1: the same from the per-step timers of steps 1..4 only (gadfly: ``gravity`` of
  cpu.txt, rank 0's wall x ranks; GADGET-4: ``treegrav``, the mean over ranks x ranks), the
  like-for-like figure of the two codes;
* nodes+particles: interactions per particle force (gadfly: the totals line; GADGET-4: the
  ``ia/part`` lines of timings.txt, without the geometric pre-pass);
* errors: median and 99th percentile of |a - a_direct| / |a_direct| over a random subset of
  particles (same IDs in every run of an N), a_direct = direct summation with the same spline
  softening (gadfly_py.gravity.direct_accelerations) at the positions of the final snapshot,
  whose Acceleration is the force of its last step (snapshot 0 is written before the first
  force and holds zeros);
* load: the 1-minute load average after the case (os.getloadavg): above the rank count, the
  machine was shared and the times are inflated.  ``--repeat R`` runs R rounds over all cases
  and reports the minimum of each time (and of the load) over the rounds.

GADGET-4 (optional, ``--gadget4 EXE``) must be built with SELFGRAVITY, MULTIPOLE_ORDER=3,
DOUBLEPRECISION=1, OUTPUT_ACCELERATION and without PMGRID (docs/benchmarks.md); it runs on the
same ICs (ICFormat 3). Its relative criterion at MULTIPOLE_ORDER=3 is G M l^3 / r^5 <= alpha
|a_old| (gadfly: G M l^2 / r^4), so the same ErrTolForceAcc gives different errors: compare at
matched error (``--g4-errtol`` takes several values). This is a benchmark, never a test: the
numbers depend on the machine and its load (check ``uptime``).

    python3 scripts/bench_gravity.py [--npart 10000 100000 1000000] [--errtol 0.0025]
        [--geo-npart 100000] [--ranks 2] [--repeat 1]
        [--gadget4 /path/Gadget4 --g4-npart 100000 --g4-errtol 0.0025 --g4-geo]
"""

from __future__ import annotations

import argparse
import csv
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from gadfly_py.gravity import direct_accelerations  # noqa: E402

EPS, T_END, DT_MAX = 0.01, 3e-3, 1e-3
TOTALS = re.compile(r"GRAVITY totals: (\d+) particle forces, (\S+) nodes and (\S+) particles per "
                    r"force, (\S+) us per particle per force")
G4_IA = re.compile(r"ia/part: avg=(\S+)\s+\((\S+)\|(\S+)\)")
G4_NF = re.compile(r"^Nf=\s*(\d+)\s+timebin=\S+\s+total-Nf=(\d+)")


def make_ics(n: int, path: Path) -> Path:
    if not path.with_suffix(".hdf5").exists():
        subprocess.run([sys.executable, str(ROOT / "ics/make_ics.py"), "plummer-nbody",
                        "--npart", str(n), "--seed", "1", "-q", "-o", str(path)], check=True)
    return path.with_suffix(".hdf5")


def opening(crit: str, tol: float) -> str:
    return (f"TypeOfOpeningCriterion 1\nErrTolForceAcc {tol}\nErrTolTheta 0.7\n" if crit == "rel"
            else f"TypeOfOpeningCriterion 0\nErrTolTheta {tol}\nErrTolForceAcc 0.0025\n")


def run_gadfly(exe: Path, ics: Path, d: Path, crit: str, tol: float, ranks: int,
               mpirun: list, threads: int = 1) -> dict:
    d.mkdir(parents=True, exist_ok=True)
    (d / "run.param").write_text(
        f"InitCondFile {ics.with_suffix('')}\nOutputDir {d / 'out'}\nSnapshotFileBase snapshot\n"
        f"TimeBegin 0\nTimeMax {T_END}\nTimeOfFirstSnapshot 0\nTimeBetSnapshot {T_END}\n"
        f"TimeBetStatistics {T_END}\nSelfGravityOn 1\nGravityConstantInternal 1\n"
        f"SofteningComovingClass1 {EPS}\nMaxSizeTimestep {DT_MAX}\nOutputAcceleration 1\n"
        + opening(crit, tol))
    t0 = time.monotonic()
    # A rank of several threads is bound to as many cores (mpirun binds to one by default).
    bind = ["--map-by", f"slot:PE={threads}"] if threads > 1 else []
    r = subprocess.run(mpirun[:-1] + bind + ["-np", str(ranks), str(exe), "--overwrite",
                                            str(d / "run.param")], capture_output=True, text=True,
                       env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    wall = time.monotonic() - t0
    (d / "log.txt").write_text(r.stdout + r.stderr)
    m = TOTALS.search(r.stdout + r.stderr)
    if r.returncode != 0 or not m:
        raise RuntimeError(f"gadfly failed in {d} (see log.txt)")
    steady, nsteps, step = 0.0, 0, -1
    for line in (d / "out/cpu.txt").read_text().splitlines():
        if line.startswith("Step "):
            step = int(line.split()[1].rstrip(","))
        elif line.split()[:1] == ["gravity"] and step >= 1:
            steady += float(line.split()[1])
            nsteps += 1
    n = int(m.group(1))
    npart = len(h5py.File(ics, "r")["PartType1/ParticleIDs"])
    return {"us": float(m.group(4)), "ia": (float(m.group(2)), float(m.group(3))), "forces": n,
            "steady": 1e6 * steady * ranks * threads / (npart * max(nsteps, 1)), "wall": wall,
            "snap": sorted((d / "out").glob("snapshot_*.hdf5"))[-1]}


G4_PARAM = """InitCondFile {ics}
OutputDir {out}
SnapshotFileBase snapshot
OutputListFilename empty.txt
ICFormat 3
SnapFormat 3
TimeLimitCPU 100000
CpuTimeBetRestartFile 100000
MaxMemSize {mem}
TimeBegin 0
TimeMax {t}
ComovingIntegrationOn 0
Omega0 0
OmegaLambda 0
OmegaBaryon 0
HubbleParam 1
Hubble 0
BoxSize 0
OutputListOn 0
TimeBetSnapshot {t}
TimeOfFirstSnapshot 0
TimeBetStatistics {t}
NumFilesPerSnapshot 1
MaxFilesWithConcurrentIO 1
ErrTolIntAccuracy 0.025
CourantFac 0.15
MaxSizeTimestep {dt}
MinSizeTimestep 0
{opening}ErrTolThetaMax 1.0
TopNodeFactor 2.5
ActivePartFracForNewDomainDecomp 0.01
DesNumNgb 64
MaxNumNgbDeviation 1
UnitLength_in_cm 1
UnitMass_in_g 1
UnitVelocity_in_cm_per_s 1
GravityConstantInternal 1
SofteningComovingClass0 {eps}
SofteningMaxPhysClass0 {eps}
SofteningClassOfPartType0 0
SofteningClassOfPartType1 0
SofteningClassOfPartType2 0
SofteningClassOfPartType3 0
SofteningClassOfPartType4 0
SofteningClassOfPartType5 0
ArtBulkViscConst 1
MinEgySpec 0
InitGasTemp 0
"""


def run_gadget4(exe: Path, ics: Path, d: Path, crit: str, tol: float, ranks: int,
                mpirun: list) -> dict:
    d.mkdir(parents=True, exist_ok=True)
    (d / "out").mkdir(exist_ok=True)
    npart = len(h5py.File(ics, "r")["PartType1/ParticleIDs"])
    (d / "param.txt").write_text(G4_PARAM.format(
        ics=ics.with_suffix(""), out=d / "out", t=T_END, dt=DT_MAX, eps=EPS,
        mem=max(1000, npart // 250), opening=opening(crit, tol)))
    t0 = time.monotonic()
    r = subprocess.run(mpirun + [str(ranks), str(exe), "param.txt"], cwd=d, capture_output=True,
                       text=True)
    wall = time.monotonic() - t0
    (d / "log.txt").write_text(r.stdout + r.stderr)
    if r.returncode != 0:
        raise RuntimeError(f"GADGET-4 failed in {d} (see log.txt)")
    nf, ia, total_nf = [], [], 0
    for line in (d / "out/timings.txt").read_text().splitlines():
        if (m := G4_NF.match(line)):
            nf.append(int(m.group(1)))
            total_nf = int(m.group(2))
        elif (m := G4_IA.search(line)):
            ia.append((float(m.group(3)), float(m.group(2))))  # (nodes, particles)
    skip = 1 if crit == "rel" else 0  # the geometric pre-pass of the first step
    w = np.array(nf[skip:], float)
    nodes, parts = (np.array(ia[skip:]) * w[:, None]).sum(axis=0) / w.sum()
    with open(d / "out/cpu.csv") as f:
        rows = [[c.strip() for c in row] for row in csv.reader(f)]
    col = rows[0].index("CPU_TREE1") - 1  # the header names 5 leading fields, the rows have 4
    body = [row for row in rows[1:] if len(row) > col]
    cumul = float(body[-1][col + 1])
    steady = [float(row[col]) for row in body if int(row[0]) >= 1]
    return {"us": 1e6 * cumul * ranks / total_nf, "ia": (nodes, parts), "forces": total_nf,
            "steady": 1e6 * sum(steady) * ranks / (npart * max(len(steady), 1)), "wall": wall,
            "snap": sorted((d / "out").glob("snapshot_*.hdf5"))[-1]}


def force_errors(snap: Path, sample: int, cache: dict) -> tuple:
    with h5py.File(snap, "r") as f:
        g = f["PartType1"]
        ids, pos, acc = g["ParticleIDs"][:], g["Coordinates"][:], g["Acceleration"][:]
        mass = g["Masses"][:] if "Masses" in g else f["Header"].attrs["MassTable"][1]
    if len(ids) not in cache:  # the same particles (IDs) in every run of this N
        rng = np.random.default_rng(12345)
        cache[len(ids)] = np.sort(rng.choice(np.sort(ids), min(sample, len(ids)), replace=False))
    tg = np.nonzero(np.isin(ids, cache[len(ids)]))[0]
    ad = direct_accelerations(pos, mass, EPS, 1.0, tg)
    err = np.linalg.norm(acc[tg] - ad, axis=1) / np.linalg.norm(ad, axis=1)
    return float(np.median(err)), float(np.percentile(err, 99))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--npart", type=int, nargs="+", default=[10000, 100000, 1000000],
                    help="N of the relative-criterion runs (ErrTolForceAcc --errtol)")
    ap.add_argument("--geo-npart", type=int, nargs="*", default=[100000],
                    help="N of the geometric-criterion runs (ErrTolTheta --theta)")
    ap.add_argument("--errtol", type=float, nargs="+", default=[0.0025])
    ap.add_argument("--theta", type=float, default=0.7)
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--threads", type=int, default=1, help="OMP_NUM_THREADS of gadfly's ranks")
    ap.add_argument("--sample", type=int, default=2000, help="particles of the error estimate")
    ap.add_argument("--gadfly", default=str(ROOT / "build/release/gadfly"),
                    help="gadfly executable (default build/release/gadfly)")
    ap.add_argument("--gadget4", default=None, help="GADGET-4 executable (optional)")
    ap.add_argument("--g4-npart", type=int, nargs="*", default=[100000])
    ap.add_argument("--g4-errtol", type=float, nargs="+", default=[0.0025])
    ap.add_argument("--g4-geo", action="store_true", help="also GADGET-4 at ErrTolTheta --theta")
    ap.add_argument("--repeat", type=int, default=1,
                    help="rounds over all cases; times (and load) are the minimum over rounds")
    ap.add_argument("--workdir", default=None)
    a = ap.parse_args()
    mpirun = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np"]
    cases = [("gadfly", "rel", t, n) for n in a.npart for t in a.errtol]
    cases += [("gadfly", "geo", a.theta, n) for n in a.geo_npart]
    if a.gadget4:
        for n in a.g4_npart:
            cases += [("GADGET-4", "rel", t, n) for t in a.g4_errtol]
            cases += [("GADGET-4", "geo", a.theta, n)] if a.g4_geo else []
    cases.sort(key=lambda c: c[3])  # by N, so gadfly and GADGET-4 of an N run back to back
    for exe in [a.gadfly] + ([a.gadget4] if a.gadget4 else []):
        if not Path(exe).exists():
            print(f"error: {exe} does not exist", file=sys.stderr)
            return 2
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(a.workdir or tmp).resolve()
        work.mkdir(parents=True, exist_ok=True)
        print(f"# tree gravity, Plummer sphere, eps {EPS}, {a.ranks} ranks x {a.threads} "
              f"thread(s) of gadfly; us/p/f = core-us (summed over ranks and threads) per "
              f"particle force; errors over {a.sample} particles")
        print(f"{'code':<9} {'criterion':<22} {'N':>8} {'ranks':>5} {'us/p/f':>8} "
              f"{'steps>=1':>8} {'nodes+particles':>16} {'median err':>10} {'99% err':>9} "
              f"{'wall s':>7} {'load':>5}")
        cache: dict = {}
        best: dict = {}
        for rep in range(a.repeat):  # rounds over all cases: load changes hit every case alike
            for code, crit, tol, n in cases:
                ics = make_ics(n, work / f"plummer_{n}")
                d = work / f"{code.lower()}_{crit}_{tol:g}_{n}_np{a.ranks}"
                exe = Path(a.gadfly if code == "gadfly" else a.gadget4).resolve()
                if code == "gadfly":
                    c = run_gadfly(exe, ics, d, crit, tol, a.ranks, mpirun, a.threads)
                else:
                    c = run_gadget4(exe, ics, d, crit, tol, a.ranks, mpirun)
                c["load"] = os.getloadavg()[0]
                key = (code, crit, tol, n)
                if key not in best:
                    c["err"] = force_errors(c["snap"], a.sample, cache)
                else:
                    c["err"] = best[key]["err"]
                    c["load"] = min(c["load"], best[key]["load"])
                    for k in ("us", "steady", "wall"):
                        c[k] = min(c[k], best[key][k])
                best[key] = c
                if rep == a.repeat - 1:
                    label = f"ErrTolForceAcc {tol:g}" if crit == "rel" else f"ErrTolTheta {tol:g}"
                    ia = f"{c['ia'][0]:.0f}+{c['ia'][1]:.0f}"
                    print(f"{code:<9} {label:<22} {n:>8} {a.ranks:>5} {c['us']:>8.2f} "
                          f"{c['steady']:>8.2f} {ia:>16} {c['err'][0]:>10.2e} "
                          f"{c['err'][1]:>9.2e} {c['wall']:>7.1f} {c['load']:>5.2f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
