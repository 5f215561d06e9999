#!/usr/bin/env python3
"""Benchmark: a dark-matter LCDM box to z = 0, gadfly side by side with GADGET-4's TreePM.

One set of ICs (``ics/make_ics.py cosmo``: N^3 particles, 2LPT, Planck 2015, EH98, kpc/h units)
is run to z = 0 by gadfly and, with ``--gadget4 EXE``, by GADGET-4 on the same ranks, one run
after the other.  Both get the same physical settings (TreePM with PMGRID, softening a fraction
of the mean spacing, comoving with the same physical maximum) and the accuracy parameters that
GADGET-4's example ``examples/DM-L50-N128`` uses (ErrTolIntAccuracy 0.01, MaxSizeTimestep
0.005, relative opening criterion with ErrTolForceAcc 0.002); ``--case LABEL KEY=VALUE ...``
adds gadfly runs with other settings (e.g. its own defaults).  GADGET-4's ASMTH is a build
option (its example: 2.0); ``--asmth`` gives gadfly the same.  Per run it prints:

* wall s: the run's wall-clock time (mpirun start to exit), and steps (sync points);
* tree: core-us of the short-range tree per particle force (gadfly: ``GRAVITY totals``;
  GADGET-4: ``treegrav`` of cpu.txt x ranks / its forces ``total-Nf``);
* PM: core-ms per mesh force computation (gadfly: ``GRAVITY PM``; GADGET-4: ``pm_grav`` x ranks
  / its mesh computations, counted in its log), and how many;
* P(k) at z = 0 (CIC on 2N cells, deconvolved, shot noise subtracted) against the reference
  run's (GADGET-4 if given, else the first run): the largest |P / P_ref - 1| over the bins below
  the particle Nyquist wavenumber k_N = pi N / L and below k_N / 2.

GADGET-4 must be built with PERIODIC, SELFGRAVITY, PMGRID=<--pmgrid>, ASMTH=<--asmth>,
NTYPES=6 and NSOFTCLASSES=1 (docs/benchmarks.md gives two Config.sh).  A benchmark, never a
test: times depend on the machine and its load (``load``: the 1-minute load average after the
run).  ``--reuse`` takes a finished run's figures from its result.json in ``--workdir``;
``--plot FILE`` draws every run's P(k) / P_ref(k).

    python3 scripts/bench_cosmo.py [--n 32] [--box 50] [--z-start 63] [--ranks 2]
        [--workdir DIR [--reuse]] [--gadget4 [LABEL=]/path/Gadget4 ...]
        [--case "gadfly defaults" ASMTH=1.25 ErrTolIntAccuracy=0.025 ...]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "scripts"))
from power_spectrum import measure  # noqa: E402

# Planck 2015, as ics/make_ics.py cosmo writes it (its defaults).
COSMO = {"Omega0": 0.3089, "OmegaLambda": 0.6911, "OmegaBaryon": 0.0486, "HubbleParam": 0.6774}
# GADGET-4's examples/DM-L50-N128/param.txt accuracy settings, given to both codes.
ACCURACY = {"ErrTolIntAccuracy": 0.01, "MaxSizeTimestep": 0.005, "TypeOfOpeningCriterion": 1,
            "ErrTolForceAcc": 0.002, "ErrTolTheta": 0.75}
TOTALS = re.compile(r"GRAVITY totals: (\d+) particle forces, \S+ nodes and \S+ particles per "
                    r"force, (\S+) us per particle per force")
PM_LINE = re.compile(r"GRAVITY PM: (\d+) mesh force computations of \d+\^3, (\S+) core-s each")
G4_NF = re.compile(r"^Nf=\s*(\d+)\s+timebin=\S+\s+total-Nf=(\d+)")

G4_PARAM = """InitCondFile {ics}
OutputDir out
SnapshotFileBase snapshot
OutputListFilename outputs.txt
ICFormat 3
SnapFormat 3
TimeLimitCPU 1000000
CpuTimeBetRestartFile 1000000
MaxMemSize 2000
TimeBegin {a0}
TimeMax 1.0
ComovingIntegrationOn 1
Omega0 {Omega0}
OmegaLambda {OmegaLambda}
OmegaBaryon {OmegaBaryon}
HubbleParam {HubbleParam}
Hubble 0.1
BoxSize {box}
OutputListOn 1
TimeBetSnapshot 0
TimeOfFirstSnapshot 0
TimeBetStatistics {stats}
NumFilesPerSnapshot 1
MaxFilesWithConcurrentIO 1
ErrTolIntAccuracy {ErrTolIntAccuracy}
CourantFac 0.3
MaxSizeTimestep {MaxSizeTimestep}
MinSizeTimestep 0
TypeOfOpeningCriterion {TypeOfOpeningCriterion}
ErrTolTheta {ErrTolTheta}
ErrTolThetaMax 1.0
ErrTolForceAcc {ErrTolForceAcc}
TopNodeFactor 3.0
ActivePartFracForNewDomainDecomp 0.01
ActivePartFracForPMinsteadOfEwald 0.05
DesNumNgb 64
MaxNumNgbDeviation 1
UnitLength_in_cm 3.085678e21
UnitMass_in_g 1.989e43
UnitVelocity_in_cm_per_s 1e5
GravityConstantInternal 0
SofteningComovingClass0 {eps}
SofteningMaxPhysClass0 {eps}
""" + "".join(f"SofteningClassOfPartType{t} 0\n" for t in range(6)) + """ArtBulkViscConst 1.0
MinEgySpec 0
InitGasTemp 0
"""


def make_ics(n: int, box: float, z: float, seed: int, path: Path) -> Path:
    if not path.with_suffix(".hdf5").exists():
        subprocess.run([sys.executable, str(ROOT / "ics/make_ics.py"), "cosmo", "--n", str(n),
                        "--box", str(box), "--z-start", str(z), "--seed", str(seed), "-q",
                        "-o", str(path)], check=True)
    return path.with_suffix(".hdf5")


def run(cmd: list, cwd: Path) -> float:
    """Run ``cmd`` in ``cwd`` (output to log.txt); its wall seconds."""
    t0 = time.monotonic()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    (cwd / "log.txt").write_text(r.stdout + r.stderr)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed in {cwd} (see log.txt)")
    return wall


def finished(d: Path, wall: float) -> dict:
    """Wall time, sync points (info.txt, the same in both codes) and final snapshot of run d."""
    steps = sum(1 for s in (d / "out/info.txt").read_text().splitlines()
                if s.startswith("Sync-Point"))
    return {"wall": wall, "steps": steps, "snap": sorted((d / "out").glob("snapshot_*.hdf5"))[-1]}


def run_gadfly(exe: Path, ics: Path, d: Path, a: argparse.Namespace, keys: dict,
               mpirun: list) -> dict:
    d.mkdir(parents=True, exist_ok=True)
    (d / "outputs.txt").write_text("1.0\n")
    par = {"InitCondFile": ics.with_suffix(""), "OutputDir": d / "out",
           "ComovingIntegrationOn": 1, "TimeBegin": 1 / (1 + a.z_start), "TimeMax": 1.0,
           "OutputListOn": 1, "OutputListFilename": d / "outputs.txt",
           "TimeBetStatistics": a.stats, **COSMO, "SelfGravityOn": 1, "PMGRID": a.pmgrid,
           "SofteningComovingClass1": a.eps, "SofteningMaxPhysClass1": a.eps, "ASMTH": a.asmth,
           **ACCURACY, **keys}
    (d / "run.param").write_text("".join(f"{k} {v}\n" for k, v in par.items()))
    wall = run(mpirun + [str(exe), "--overwrite", str(d / "run.param")], d)
    log = (d / "log.txt").read_text()
    tot, pm = TOTALS.search(log), PM_LINE.search(log)
    return {**finished(d, wall), "tree": float(tot.group(2)),
            "pm_n": int(pm.group(1)) if pm else 0,
            "pm_ms": 1e3 * float(pm.group(2)) if pm else 0.0}


def g4_cumulative(cpu_txt: Path, name: str) -> float:
    """The cumulative seconds of timer ``name`` in the last block of GADGET-4's cpu.txt."""
    value = 0.0
    for line in cpu_txt.read_text().splitlines():
        f = line.split()
        if len(f) == 5 and f[0] == name:
            value = float(f[3])
    return value


def run_gadget4(exe: Path, ics: Path, d: Path, a: argparse.Namespace, mpirun: list) -> dict:
    (d / "out").mkdir(parents=True, exist_ok=True)
    (d / "outputs.txt").write_text("1.0\n")
    (d / "param.txt").write_text(G4_PARAM.format(
        ics=ics.with_suffix(""), a0=1 / (1 + a.z_start), box=a.box * 1000, stats=a.stats,
        eps=a.eps, **COSMO, **ACCURACY))
    wall = run(mpirun + [str(exe), "param.txt"], d)
    # A tag that only some builds know (ActivePartFracForPMinsteadOfEwald: only with
    # TREEPM_NOTIMESPLIT) is refused by the others (with exit status 0): drop it, run again.
    tags = re.findall(r"Tag '(\w+)' not allowed", (d / "log.txt").read_text())
    if tags:
        text = (d / "param.txt").read_text().splitlines()
        (d / "param.txt").write_text("".join(f"{x}\n" for x in text if x.split()[0] not in tags))
        wall = run(mpirun + [str(exe), "param.txt"], d)
    nf = 0
    for line in (d / "out/timings.txt").read_text().splitlines():
        if (m := G4_NF.match(line)):
            nf = int(m.group(2))
    tree = g4_cumulative(d / "out/cpu.txt", "treegrav")
    pm = g4_cumulative(d / "out/cpu.txt", "pm_grav")
    n_pm = (d / "log.txt").read_text().count("Starting periodic PM calculation")
    return {**finished(d, wall), "tree": 1e6 * tree * a.ranks / max(nf, 1),
            "pm_n": n_pm, "pm_ms": 1e3 * pm * a.ranks / max(n_pm, 1)}


def pk_deviation(snap: Path, ref: dict, n: int) -> tuple:
    """Largest |P/P_ref - 1| below k_N and below k_N / 2 (particle Nyquist k_N = pi n / L)."""
    res = measure(str(snap), ngrid=2 * n, linear=False)
    ratio = res["pk"] / ref["pk"] - 1
    kn = np.pi * n / res["box"]
    return (float(np.max(np.abs(ratio[res["k"] <= kn]))),
            float(np.max(np.abs(ratio[res["k"] <= 0.5 * kn]))), res)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=32, help="particles per side (default 32)")
    ap.add_argument("--box", type=float, default=50.0, help="box side in Mpc/h (default 50)")
    ap.add_argument("--z-start", type=float, default=63.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--pmgrid", type=int, default=None, help="mesh cells per side (default 2n)")
    ap.add_argument("--asmth", type=float, default=2.0,
                    help="ASMTH (GADGET-4: a build option; default 2.0, its example's)")
    ap.add_argument("--eps", type=float, default=None,
                    help="Plummer-equivalent softening in kpc/h (default 1/30 of the spacing)")
    ap.add_argument("--stats", type=float, default=1.1, help="TimeBetStatistics (factor in a)")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--gadfly", default=str(ROOT / "build/release/gadfly"))
    ap.add_argument("--gadget4", action="append", default=[], metavar="[LABEL=]EXE",
                    help="a GADGET-4 executable (repeatable; the first is the P(k) reference)")
    ap.add_argument("--case", nargs="+", action="append", default=[], metavar="LABEL KEY=VALUE",
                    help="an extra gadfly run with these parameters (repeatable)")
    ap.add_argument("--workdir", default=None)
    ap.add_argument("--plot", default=None, help="write P / P_ref against k for every run here")
    ap.add_argument("--reuse", action="store_true",
                    help="take a run's figures from its result.json in --workdir if it has one")
    a = ap.parse_args()
    a.pmgrid = a.pmgrid or 2 * a.n
    a.eps = a.eps or round(1000 * a.box / a.n / 30, 3)
    mpirun = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np", str(a.ranks)]
    cases = [("gadfly", "same settings", {})]
    for c in a.case:
        cases.append(("gadfly", c[0], dict(kv.split("=", 1) for kv in c[1:])))
    for g in a.gadget4:
        label, exe = g.split("=", 1) if "=" in g else ("same settings", g)
        cases.append(("GADGET-4", label, exe))
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(a.workdir or tmp).resolve()
        work.mkdir(parents=True, exist_ok=True)
        ics = make_ics(a.n, a.box, a.z_start, a.seed, work / f"ics_{a.n}")
        print(f"# {a.n}^3 dark matter, {a.box:g} Mpc/h, z = {a.z_start:g} to 0, PMGRID "
              f"{a.pmgrid}, ASMTH {a.asmth:g}, softening {a.eps:g} kpc/h, {a.ranks} ranks; "
              + ", ".join(f"{k} {v}" for k, v in ACCURACY.items()))
        results = []
        for code, label, keys in cases:
            d = work / f"{code.lower()}_{label.replace(' ', '_')}_{a.n}"
            saved = d / "result.json"
            if a.reuse and saved.exists():
                c = json.loads(saved.read_text())
                c["snap"] = Path(c["snap"])
                results.append((code, label, c))
                continue
            if code == "gadfly":
                c = run_gadfly(Path(a.gadfly).resolve(), ics, d, a, keys, mpirun)
            else:
                c = run_gadget4(Path(keys).resolve(), ics, d, a, mpirun)
            c["load"] = os.getloadavg()[0]
            saved.write_text(json.dumps({**c, "snap": str(c["snap"])}))
            results.append((code, label, c))
        first = next((r for r in results if r[0] == "GADGET-4"), results[0])
        ref = measure(str(first[2]["snap"]), ngrid=2 * a.n, linear=False)
        ref_name = f"{first[0]} ({first[1]})"
        print(f"# P(k) deviations against {ref_name}, CIC {2 * a.n}^3")
        print(f"{'code':<9} {'settings':<36} {'wall s':>8} {'steps':>6} {'tree us/p/f':>11} "
              f"{'PM ms':>7} {'PMs':>5} {'dP<k_N':>8} {'dP<k_N/2':>8} {'load':>5}")
        curves = []
        for code, label, c in results:
            dev, dev2, res = pk_deviation(c["snap"], ref, a.n)
            curves.append((f"{code} ({label}), {c['wall']:.0f} s", res["k"], res["pk"] / ref["pk"]))
            print(f"{code:<9} {label:<36} {c['wall']:>8.1f} {c['steps']:>6} {c['tree']:>11.2f} "
                  f"{c['pm_ms']:>7.1f} {c['pm_n']:>5} {dev:>8.2e} {dev2:>8.2e} "
                  f"{c['load']:>5.2f}", flush=True)
        if a.plot:
            plot_ratios(curves, ref_name, np.pi * a.n / ref["box"], a.plot)
    return 0


def plot_ratios(curves: list, ref_name: str, k_nyquist: float, path: str) -> None:
    """P / P_ref against k for every run, with the particle Nyquist wavenumber marked."""
    from gadfly_py.plot import plt, save_figure

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for label, k, ratio in curves:
        ax.semilogx(k, ratio, marker=".", label=label)
    from matplotlib.ticker import FixedLocator, NullFormatter, ScalarFormatter

    ax.xaxis.set_major_locator(FixedLocator([0.1, 0.2, 0.5, 1, 2, 5, 10]))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.axvline(k_nyquist, color="grey", ls=":", label="particle Nyquist k_N")
    ax.axhspan(0.99, 1.01, color="grey", alpha=0.15, label="1 %")
    ax.set_xlabel("k [h/Mpc]")
    ax.set_ylabel(f"P(k) / P(k) of {ref_name}")
    ax.set_title("z = 0 power spectrum against the reference run")
    ax.legend(fontsize=7)
    save_figure(fig, path)


if __name__ == "__main__":
    sys.exit(main())
