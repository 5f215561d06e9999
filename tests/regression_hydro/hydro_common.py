"""Shared helpers of the SPH hydro regression drivers (tests/regression_hydro).

The MPI runner, the parameter writer and the :class:`Checker` come from
tests/regression/gadfly_testlib.py (imported, not copied; ctest puts that folder on
PYTHONPATH). This module adds what the hydro drivers share:

* ``--gadfly-1d`` / ``--gadfly-2d``: the 1D/2D executables of the presets sph-1d and sph-2d
  (build/sph-1d/gadfly, build/sph-2d/gadfly). A driver that needs one that is not built exits
  with status 77, which the CMakeLists maps to ctest's "skipped" (SKIP_RETURN_CODE), with a
  message saying which preset to build.
* running one case on 1 and on 2 ranks (:func:`run_case`), reading energy.txt, the progress
  lines and the conserved totals (:func:`conservation`), and the rank-agreement assertion
  (:func:`assert_rank_agreement`).

Conservation tolerances (used by every driver, see the brief and numerics.md 8.1/8.2):

* mass: every particle keeps its IC mass bitwise (SPH never changes masses), and the mass
  column of energy.txt stays within MASS_RTOL = 1e-13 of its first value: that column is a
  sum over N particles in an order that follows the domain decomposition, so it moves by a
  few ulp * sqrt(N) (measured: 5e-15 in the 1D tube) but never by one particle mass.
* momentum: the pair forces are antisymmetric (numerics.md 3.1), so the total momentum
  changes only by round-off (the KH ICs carry a net momentum: the change p(t) - p(0) is
  what is measured). Normalised by M v_typ (v_typ: u* for Sod, the shock speed for
  Sedov, the shear velocity for KH), |p| / (M v_typ) stays below MOM_TOL = 1e-12: the
  round-off of a sum of N momenta each ~ m v_typ is ~ 1e-16 sqrt(N) * (number of steps)^0.5
  ~ 1e-14 for our sizes (measured: 3e-17 to 2e-15); a one-sided force error (a pair applied
  once) is of order dt * F / (M v) ~ 1e-6 or larger, so 1e-12 separates the two.
* energy: individual time steps make SPH conserve energy only to time-integration accuracy
  (numerics.md 5.4 mode A): the target is |E(t) - E(0)| / E(0) < 1e-3 (brief, numerics.md
  8.2), over the whole energy.txt history.
"""

from __future__ import annotations

import math
import os
import re
import subprocess
import sys
from typing import Dict, List, Optional, Sequence

import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, write_params  # noqa: F401

SKIP = 77
MASS_RTOL = 1e-13    # see the module docstring
MOM_TOL = 1e-12      # see the module docstring
ENERGY_TOL = 1e-3    # brief / numerics.md 8.2 target
RANK_RTOL = 1e-4     # "the same errors to 4 significant digits" (brief): |a-b| <= 1e-4 |a|

PROGRESS = re.compile(r"^Step\s+(\d+)\s+t=(\S+)\s+dt=(\S+)\s+active=(\d+)\s+bins=(\d+)\.\.(\d+)"
                      r"\s+\((\d+)\)\s+woken=(\d+)\s+wall=(\S+)s")


def hydro_parser(description: str):
    p = common_parser(description)
    p.add_argument("--gadfly-1d", default="", help="1D SPH executable (preset sph-1d)")
    p.add_argument("--gadfly-2d", default="", help="2D SPH executable (preset sph-2d)")
    p.add_argument("--exe", default="", help="run this executable instead (e.g. build/sph-c6/"
                   "gadfly for the Wendland C6 comparison); must have the problem's dimension")
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    p.add_argument("--plot-dir", default="", help="write the checkers' PNG plots here")
    p.add_argument("--rank-rtol", type=float, default=None,
                   help="np1 vs np2 agreement of the error figures (default RANK_RTOL = 1e-4)")
    p.add_argument("--rank-atol", type=float, default=0.0,
                   help="np1 vs np2: figures that differ by at most this agree (default 0)")
    p.add_argument("--particle-rtol", type=float, default=None,
                   help="np1 vs np2 particle agreement (default PARTICLE_RTOL = 1e-8; the MFM "
                        "tests of tests/regression_mfm set their measured guard)")
    return p


def executable(args, dim: int) -> str:
    """The executable for ``dim``; exit 77 (skipped) if a 1D/2D one is not built."""
    if dim == 3 and not getattr(args, "exe", ""):
        return os.path.abspath(args.gadfly)
    path = args.gadfly_1d if dim == 1 else args.gadfly_2d
    if getattr(args, "exe", ""):
        return os.path.abspath(args.exe)
    if not path or not os.access(path, os.X_OK):
        print(f"SKIP: no {dim}D executable at {path!r}: build it with "
              f"'cmake --preset sph-{dim}d && cmake --build --preset sph-{dim}d'")
        raise SystemExit(SKIP)
    return os.path.abspath(path)


def make_ics(source_dir: str, kind: str, out: str, *opts: str) -> str:
    """Run ics/make_ics.py KIND OPTS -o OUT (quiet); return OUT (without .hdf5)."""
    cmd = [sys.executable, os.path.join(source_dir, "ics", "make_ics.py"), kind, *opts,
           "-q", "-o", out]
    subprocess.run(cmd, check=True)
    return out


def run_params(ic: str, out: str, t_end: float, t_bet_snap: float, first_snap: float,
               t_bet_stat: float, **extra) -> Dict[str, object]:
    p = {"InitCondFile": ic, "OutputDir": out, "SnapshotFileBase": "snap",
         "TimeBegin": 0.0, "TimeMax": float(t_end), "TimeOfFirstSnapshot": float(first_snap),
         "TimeBetSnapshot": float(t_bet_snap), "TimeBetStatistics": float(t_bet_stat)}
    p.update(extra)
    return p


def run_case(args, exe: str, np_: int, work: str, name: str, params: Dict[str, object],
             timeout: float = 1200) -> Dict[str, object]:
    """Run gadfly on np_ ranks into work/name/; return paths, progress and wall time."""
    d = fresh_dir(os.path.join(work, name))
    params = dict(params)
    params["OutputDir"] = os.path.join(d, "out")
    pf = write_params(os.path.join(d, "run.param"), params)
    runner = Runner(args)
    runner.gadfly = exe
    import time
    t0 = time.monotonic()
    r = runner.run_ok(np_, ["--overwrite", pf], cwd=d, timeout=timeout,
                      log=os.path.join(d, "gadfly.log"))
    wall = time.monotonic() - t0
    prog = parse_progress(r.stdout)
    print(f"  run {name}: {np_} rank(s), {prog['steps']} steps, "
          f"{prog['updates']} particle updates, woken {prog['woken']}, {wall:.1f} s")
    return {"dir": d, "out": os.path.join(d, "out"), "wall": wall, "np": np_, **prog}


def parse_progress(stdout: str) -> Dict[str, int]:
    """Steps, particle updates (sum of active) and wake-ups from the per-step progress lines."""
    steps = updates = woken = 0
    for line in stdout.splitlines():
        m = PROGRESS.match(line.strip())
        if m:
            steps += 1
            updates += int(m.group(4))
            woken += int(m.group(8))
    return {"steps": steps, "updates": updates, "woken": woken}


def read_energy(out: str) -> np.ndarray:
    """energy.txt as an array: time E_total E_kinetic E_thermal p_x p_y p_z mass."""
    return np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))


def final_snapshot(out: str, base: str = "snap") -> str:
    from gadfly_py.snapshot import find_snapshots
    snaps = find_snapshots(out, base)
    if not snaps:
        raise SystemExit(f"FAIL: no snapshot in {out}")
    return snaps[-1]


def conservation(out: str, ic: str, v_typ: float, snap: Optional[str] = None) -> Dict[str, float]:
    """Energy, mass and momentum figures of one run (module docstring)."""
    import h5py
    e = read_energy(out)
    E0, M0 = e[0, 1], e[0, 7]
    res = {"energy_rel": float(np.max(np.abs(e[:, 1] - E0)) / abs(E0)),
           "energy_rel_end": float(abs(e[-1, 1] - E0) / abs(E0)),
           "mass_rel": float(np.max(np.abs(e[:, 7] - M0)) / M0),
           "momentum_rel": float(np.max(np.sqrt(np.sum((e[:, 4:7] - e[0, 4:7]) ** 2, axis=1)))
                              / (M0 * v_typ)),
           "ekin_end": float(e[-1, 2])}
    snap = snap or final_snapshot(out)
    with h5py.File(ic if ic.endswith(".hdf5") else ic + ".hdf5", "r") as f:
        ids0, m0 = f["PartType0/ParticleIDs"][:], f["PartType0/Masses"][:]
    from gadfly_py.snapshot import read_snapshot
    g = read_snapshot(snap).gas
    ids1, m1 = np.asarray(g["ParticleIDs"]), np.asarray(g["Masses"])
    o0, o1 = np.argsort(ids0), np.argsort(ids1)
    same = len(ids0) == len(ids1) and np.array_equal(ids0[o0], ids1[o1])
    res["masses_identical"] = bool(same and np.array_equal(m0[o0], m1[o1]))
    return res


def check_conservation(chk: Checker, tag: str, c: Dict[str, float],
                       energy_tol: float = ENERGY_TOL) -> None:
    chk.check(c["masses_identical"], f"{tag}: particle masses and IDs identical to the ICs")
    chk.check(c["mass_rel"] <= MASS_RTOL,
              f"{tag}: total mass constant, max |dM|/M = {c['mass_rel']:.2e} <= {MASS_RTOL:g}")
    chk.check(c["momentum_rel"] <= MOM_TOL,
              f"{tag}: momentum max |p-p0|/(M v_typ) = {c['momentum_rel']:.2e} <= {MOM_TOL:g}")
    if energy_tol is not None:
        chk.check(c["energy_rel"] <= energy_tol,
                  f"{tag}: energy max |dE|/E = {c['energy_rel']:.3e} <= {energy_tol:g}")


def assert_rank_agreement(chk: Checker, tag: str, by_rank: Dict[int, Dict[str, float]],
                          keys: Sequence[str], rtol: Optional[float] = RANK_RTOL,
                          atol: float = 0.0) -> None:
    """The measured errors of every rank count agree with the 1-rank ones to ``rtol``
    (None: RANK_RTOL); a difference of at most ``atol`` counts as agreement (for figures that
    are themselves small, whose relative difference says nothing)."""
    rtol = RANK_RTOL if rtol is None else rtol
    ranks = sorted(by_rank)
    ref = by_rank[ranks[0]]
    for r in ranks[1:]:
        worst, wkey = 0.0, ""
        for k in keys:
            a, b = float(ref[k]), float(by_rank[r][k])
            d = abs(a - b) / max(abs(a), 1e-300) if abs(a - b) > atol else 0.0
            if not math.isfinite(d):
                d = math.inf
            if d >= worst:
                worst, wkey = d, k
        chk.check(worst <= rtol, f"{tag}: np{ranks[0]} vs np{r}: errors agree, worst relative "
                                 f"difference {worst:.2e} ({wkey}) <= {rtol:g}"
                                 + (f" (differences <= {atol:g} agree)" if atol else ""))


def fit_rate(n: Sequence[float], err: Sequence[float]) -> float:
    """Least-squares slope p of log err = c - p log n (err ~ n^-p)."""
    x, y = np.log(np.asarray(n, float)), np.log(np.asarray(err, float))
    return float(-np.polyfit(x, y, 1)[0])


def load_checker(source_dir: str, name: str):
    """Import scripts/<name>.py (check_sod, check_sedov, check_kh) as a module."""
    import importlib.util
    path = os.path.join(source_dir, "scripts", name + ".py")
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def fmt(d: Dict[str, object], keys: Sequence[str]) -> str:
    return " ".join(f"{k}={d[k]:.4g}" if isinstance(d.get(k), float) else f"{k}={d.get(k)}"
                    for k in keys)


PARTICLE_RTOL = 1e-8  # np1 vs np2 particle state: round-off grown over the run (measured <= 1e-12)


def snapshot_difference(snap_a: str, snap_b: str) -> Dict[str, float]:
    """Largest per-particle difference (matched by ID) of position (/ box side), velocity
    (/ max |v|) and density (relative) between two snapshots of the same problem."""
    from gadfly_py.snapshot import read_snapshot
    sa, sb = read_snapshot(snap_a), read_snapshot(snap_b)
    a, b = sa.gas, sb.gas
    oa, ob = np.argsort(np.asarray(a["ParticleIDs"])), np.argsort(np.asarray(b["ParticleIDs"]))
    L = float(np.max(sa.boxsize)) if np.max(sa.boxsize) > 0 else 1.0
    va, vb = np.asarray(a["Velocities"])[oa], np.asarray(b["Velocities"])[ob]
    vmax = max(float(np.max(np.abs(va))), 1e-300)
    dx = np.abs(np.asarray(a["Coordinates"])[oa] - np.asarray(b["Coordinates"])[ob])
    dx = np.minimum(dx, L - dx)  # periodic wrap
    return {"dx": float(np.max(dx)) / L, "dv": float(np.max(np.abs(va - vb))) / vmax,
            "drho": float(np.max(np.abs(np.asarray(a["Density"])[oa]
                                        / np.asarray(b["Density"])[ob] - 1.0)))}


def assert_particle_agreement(chk: Checker, tag: str, snaps: Dict[int, str],
                              rtol: Optional[float] = PARTICLE_RTOL) -> None:
    """Every particle's x, v, rho agree between the rank counts to ``rtol`` (round-off;
    None: PARTICLE_RTOL)."""
    rtol = PARTICLE_RTOL if rtol is None else rtol
    ranks = sorted(snaps)
    for r in ranks[1:]:
        d = snapshot_difference(snaps[ranks[0]], snaps[r])
        worst = max(d.values())
        chk.check(worst <= rtol, f"{tag}: np{ranks[0]} vs np{r}: particle states agree, max "
                                 f"dx/L {d['dx']:.1e}, dv/vmax {d['dv']:.1e}, drho/rho "
                                 f"{d['drho']:.1e} <= {rtol:g}")
