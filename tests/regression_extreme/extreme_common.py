"""Shared helpers of the stability-at-the-extremes drivers (tests/regression_extreme,
docs/extremes.md).

The MPI runner, parameter writer and :class:`Checker` come from
tests/regression/gadfly_testlib.py, the run/progress/energy helpers from
tests/regression_hydro/hydro_common.py (both imported, not copied). This module adds what
every extreme test asserts on every run (docs/extremes.md, "common checks"):

* the executable: ``--mfm-1d/--mfm-2d/--mfm-3d`` (presets mfm-1d, mfm-2d, mfm), checked
  with ``--config`` to be an MFM build of the right dimension; a missing one exits 77
  (ctest SKIP_RETURN_CODE) naming the preset to build;
* every snapshot: no NaN/inf in any field, rho > 0, P > 0 and u > 0 for every particle
  (the first offending particle is printed: ID, position, values);
* the safeguard counters of the "MFM totals" line, parsed, printed and returned; those a
  test names as must-be-zero are asserted (always: singular matrices and the
  zero-velocity retries, the last resort before the run aborts);
* conservation: particle masses and IDs bitwise equal to the ICs, the mass column of
  energy.txt constant to MASS_RTOL, momentum |p - p0| / (M v_typ) <= MOM_TOL (both from
  hydro_common); energy |E - E0| / E0 = sum m (u + v^2/2) of every snapshot against the
  ICs (energy.txt rows hold predicted states and are only reported; see
  :func:`conservation`), to ROUNDOFF_ENERGY, and the code's own "largest relative energy
  error of the flux exchange" likewise. The dual-energy switch and the u floor change a
  particle's energy, but its neighbours give that energy back in the same sync point; only a
  return cut short by a neighbour's own floor ("energy return capped") leaves a change, and
  then the test's measured bound (``--max-energy``) applies.
"""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
from typing import Dict, List, Optional, Sequence

import numpy as np


def _import_paths() -> None:
    """Make hydro_common (tests/regression_hydro), gadfly_py (scripts) and gadfly_ics (ics)
    importable: ctest puts tests/regression, scripts and ics on PYTHONPATH; the hydro
    folder is next to this one."""
    here = os.path.dirname(os.path.abspath(__file__))
    root = os.path.dirname(os.path.dirname(here))
    for p in (os.path.join(root, "tests", "regression_hydro"),
              os.path.join(root, "tests", "regression"), os.path.join(root, "scripts"),
              os.path.join(root, "ics")):
        if p not in sys.path:
            sys.path.insert(0, p)


_import_paths()
# Open MPI busy-polls while a rank waits; with 2 ranks on 2 shared cores (the test machine)
# that made the 2-rank runs 2.5x slower than with yielding (measured: 25 s vs 10 s for the
# Mach-1000 tube). Results do not depend on it.
os.environ.setdefault("OMPI_MCA_mpi_yield_when_idle", "1")

from gadfly_testlib import Checker, common_parser, setup_paths  # noqa: E402,F401
from hydro_common import (MASS_RTOL, MOM_TOL, PROGRESS, SKIP, make_ics, read_energy,  # noqa: E402,F401
                          run_case, run_params, snapshot_difference)

#: |E - E0| / E0 at full synchronisations when no dual-energy / u-floor event happened: the
#: exchange is exact to round-off (measured 1e-14 .. 1e-13 on these runs), so 1e-12 catches
#: any lost or doubled pair amount (>= 1e-8 here) with margin.
ROUNDOFF_ENERGY = 1e-12
#: Counters asserted zero in every test: a singular matrix after regularisation, and the
#: zero-velocity retry (the last fall-back before the run aborts; numerics.md 4.9.5).
ALWAYS_ZERO = ("singular", "zero_velocity_retries")
#: Counters whose events change the total energy (numerics.md 4.11).
ENERGY_SAFEGUARDS = ("dual_energy", "u_floor")  # reported; their energy is returned
ENERGY_UNRETURNED = "energy_return_capped"  # the only way left for the energy to change

PRESET = {1: "mfm-1d", 2: "mfm-2d", 3: "mfm"}


def extreme_parser(description: str):
    p = common_parser(description)
    p.add_argument("--mfm-1d", default="", help="1D MFM executable (preset mfm-1d)")
    p.add_argument("--mfm-2d", default="", help="2D MFM executable (preset mfm-2d)")
    p.add_argument("--mfm-3d", default="", help="3D MFM executable (preset mfm)")
    p.add_argument("--ranks", type=int, nargs="+", default=[1, 2])
    p.add_argument("--summary", default="", help="write the measured figures as JSON here")
    p.add_argument("--plot-dir", default="", help="write PNG plots here (docs/img)")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="extra gadfly parameter for every run")
    p.add_argument("--max-energy", type=float, default=None,
                   help="bound on |dE|/E at full syncs if a dual-energy or u-floor event "
                        "happened (measured value + margin; ROUNDOFF_ENERGY otherwise)")
    p.add_argument("--expect-zero", nargs="*", default=[],
                   help="counters (snake_case keys of the MFM totals) asserted to be zero "
                        "besides " + ", ".join(ALWAYS_ZERO))
    p.add_argument("--timeout", type=float, default=600, help="per run, seconds")
    return p


def executable(args, dim: int) -> str:
    """The MFM executable of ``dim``; exit 77 if it is not built; fail if it is not MFM/dim."""
    path = {1: args.mfm_1d, 2: args.mfm_2d, 3: args.mfm_3d}[dim]
    preset = PRESET[dim]
    if not path or not os.access(path, os.X_OK):
        print(f"SKIP: no {dim}D MFM executable at {path!r}: build it with "
              f"'cmake --preset {preset} && cmake --build --preset {preset}'")
        raise SystemExit(SKIP)
    cfg = subprocess.run([path, "--config"], capture_output=True, text=True, timeout=60).stdout
    conf = dict(l.split("=", 1) for l in cfg.splitlines() if "=" in l)
    if conf.get("GADFLY_HYDRO") != "MFM" or conf.get("GADFLY_DIM") != str(dim):
        print(f"FAIL: {path} is not a {dim}D MFM build (GADFLY_HYDRO="
              f"{conf.get('GADFLY_HYDRO')}, GADFLY_DIM={conf.get('GADFLY_DIM')}); "
              f"expected preset {preset}")
        raise SystemExit(1)
    return os.path.abspath(path)


def extra_params(args) -> Dict[str, str]:
    return dict(kv.split("=", 1) for kv in args.param)


# ---------------------------------------------------------------------------------------
# The gadfly log: progress lines, MFM counters


_TOTALS = re.compile(r"^MFM totals: (.*)$", re.M)
_STEPLINE = re.compile(r"^MFM step (\d+): (.*)$", re.M)
_EXCHANGE = re.compile(r"energy error of the flux exchange (\S+)")


def _snake(label: str) -> str:
    label = label.strip().replace("Riemann:", "").replace("*", "_star").strip()
    return re.sub(r"[^a-z0-9]+", "_", label.lower()).strip("_")


def parse_counters(body: str) -> Dict[str, float]:
    """``label N`` items of an MFM counter line -> {snake_case label: N}, plus
    ``exchange_energy_error``. 'P* floor' becomes p_star_floor, 'HLLC(a) bad' hllc_a_bad."""
    out: Dict[str, float] = {}
    for item in re.split(r"[;,]", body):
        m = re.match(r"^\s*(.*?)\s+(\d+)\s*$", item)
        if m:
            out[_snake(m.group(1))] = int(m.group(2))
    m = _EXCHANGE.search(body)
    if m:
        out["exchange_energy_error"] = float(m.group(1))
    return out


def read_log(run: Dict[str, object]) -> str:
    with open(os.path.join(run["dir"], "gadfly.log")) as f:
        return f.read()


def parse_log(text: str) -> Dict[str, object]:
    """Counters (MFM totals), the 'MFM step' lines, and the time-bin figures of the
    progress lines: max occupied bins n, max hi-lo, the step and time where they peak,
    total wake-ups, steps with wake-ups."""
    m = _TOTALS.search(text)
    totals = parse_counters(m.group(1)) if m else {}
    steplines = [(int(a), b) for a, b in _STEPLINE.findall(text)]
    nmax = span = 0
    at = None
    woken = woken_steps = steps = 0
    for line in text.splitlines():
        p = PROGRESS.match(line.strip())
        if not p:
            continue
        steps += 1
        lo, hi, n, w = int(p.group(5)), int(p.group(6)), int(p.group(7)), int(p.group(8))
        woken += w
        woken_steps += w > 0
        if n > nmax or (n == nmax and hi - lo > span):
            nmax, at = n, (int(p.group(1)), float(p.group(2)), lo, hi)
        span = max(span, hi - lo)
    return {"totals": totals, "serious_steps": len(steplines),
            "first_serious": steplines[0] if steplines else None,
            "max_bins": nmax, "max_bin_span": span, "max_bins_at": at,
            "woken": woken, "woken_steps": woken_steps, "steps": steps}


def report_counters(chk: Checker, tag: str, totals: Dict[str, float],
                    expect_zero: Sequence[str] = ()) -> None:
    """Print every counter; assert the must-be-zero ones."""
    if not chk.check(bool(totals), f"{tag}: 'MFM totals' line found in the log"):
        return
    items = " ".join(f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
                     for k, v in totals.items())
    chk.figure(f"{tag}: MFM totals: {items}")
    for k in tuple(ALWAYS_ZERO) + tuple(expect_zero):
        chk.check(totals.get(k, -1) == 0, f"{tag}: counter {k} = {totals.get(k)} == 0")


# ---------------------------------------------------------------------------------------
# Snapshots: finiteness and positivity


def snapshot_sanity(path: str) -> Dict[str, object]:
    """Finiteness of every gas field and positivity of rho, P, u in one snapshot."""
    import h5py
    from gadfly_py.snapshot import find_snapshot_files
    files = find_snapshot_files(path)
    if len(files) != 1:
        raise SystemExit(f"FAIL: {path}: expected one snapshot file, found {files}")
    res: Dict[str, object] = {"path": path, "nonfinite": [], "bad": None}
    with h5py.File(files[0], "r") as f:
        g = f["PartType0"]
        ids = g["ParticleIDs"][:]
        pos = g["Coordinates"][:]
        for name in g:
            a = g[name][:]
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                bad = np.nonzero(~np.isfinite(a.reshape(len(a), -1)).all(axis=1))[0]
                res["nonfinite"].append((name, int(len(bad)), int(ids[bad[0]])))
        rho, u = g["Density"][:], g["InternalEnergy"][:]
        P = g["Pressure"][:] if "Pressure" in g else None
        res.update({"min_rho": float(np.min(rho)), "min_u": float(np.min(u)),
                    "min_P": float(np.min(P)) if P is not None else math.nan,
                    "max_rho": float(np.max(rho)), "max_u": float(np.max(u)),
                    "time": float(f["Header"].attrs["Time"])})
        ok = (rho > 0) & (u > 0) & (P > 0 if P is not None else True)
        if not np.all(ok):
            i = int(np.nonzero(~ok)[0][0])
            res["bad"] = {"n": int(np.count_nonzero(~ok)), "id": int(ids[i]),
                          "pos": pos[i].tolist(), "rho": float(rho[i]), "u": float(u[i]),
                          "P": float(P[i]) if P is not None else None}
    return res


def check_snapshots(chk: Checker, tag: str, out: str, base: str = "snap") -> Dict[str, float]:
    """Every snapshot of a run: finite fields, rho, P, u > 0. Returns the minima over all."""
    from gadfly_py.snapshot import find_snapshots
    snaps = find_snapshots(out, base)
    chk.check(len(snaps) > 0, f"{tag}: {len(snaps)} snapshot(s) written")
    mins = {"min_rho": math.inf, "min_P": math.inf, "min_u": math.inf, "max_rho": 0.0}
    for s in snaps:
        r = snapshot_sanity(s)
        name = os.path.basename(s)
        chk.check(not r["nonfinite"], f"{tag}: {name} (t = {r['time']:.6g}): no NaN/inf "
                  f"in any field" + (f" -- {r['nonfinite']}" if r["nonfinite"] else ""))
        chk.check(r["bad"] is None, f"{tag}: {name}: rho, P, u > 0 everywhere (min rho "
                  f"{r['min_rho']:.4g}, P {r['min_P']:.4g}, u {r['min_u']:.4g})"
                  + (f" -- first offender {r['bad']}" if r["bad"] else ""))
        for k in ("min_rho", "min_P", "min_u"):
            mins[k] = min(mins[k], r[k])
        mins["max_rho"] = max(mins["max_rho"], r["max_rho"])
    return mins


# ---------------------------------------------------------------------------------------
# Conservation


def full_sync_times(out: str, n_total: int) -> List[float]:
    """Times of the sync points at which every particle was active (info.txt)."""
    times = []
    pat = re.compile(r"Time: (\S+),.*Nsync-all: (\d+)")
    with open(os.path.join(out, "info.txt")) as f:
        for line in f:
            m = pat.search(line)
            if m and int(m.group(2)) == n_total:
                times.append(float(m.group(1)))
    return times


def total_energy(path: str) -> float:
    """sum m (u + v^2/2) of the gas of an IC file or snapshot."""
    from gadfly_py.snapshot import read_snapshot
    g = read_snapshot(path).gas
    m, u = np.asarray(g["Masses"]), np.asarray(g["InternalEnergy"])
    v = np.asarray(g["Velocities"])
    return float(np.sum(m * (u + 0.5 * np.sum(v * v, axis=1))))


def conservation(out: str, ic: str, v_typ: float, snaps: Sequence[str]) -> Dict[str, object]:
    """Mass (bitwise per particle, energy.txt column), momentum (energy.txt, every row) and
    energy figures of a run. The energy is taken from the ICs and every snapshot (output
    times are synchronisation points: every particle is at the end of its step, no
    prepaid half-step is pending); energy.txt between outputs uses the predicted states of
    inactive particles (and, at other full syncs, velocities that already carry the
    prepaid first half-kick), so its rows are reported but not asserted."""
    import h5py
    from gadfly_py.snapshot import read_snapshot
    e = read_energy(out)
    E0, M0 = e[0, 1], e[0, 7]
    icf = ic if ic.endswith(".hdf5") else ic + ".hdf5"
    with h5py.File(icf, "r") as f:
        ids0, m0 = f["PartType0/ParticleIDs"][:], f["PartType0/Masses"][:]
    o0 = np.argsort(ids0)
    same = True
    for snap in snaps:
        g = read_snapshot(snap).gas
        ids1, m1 = np.asarray(g["ParticleIDs"]), np.asarray(g["Masses"])
        o1 = np.argsort(ids1)
        same = same and len(ids0) == len(ids1) and np.array_equal(ids0[o0], ids1[o1]) \
            and np.array_equal(m0[o0], m1[o1])
    E_ic = total_energy(icf)
    dE = [abs(total_energy(s) - E_ic) / abs(E_ic) for s in snaps]
    dp = np.sqrt(np.sum((e[:, 4:7] - e[0, 4:7]) ** 2, axis=1)) / (M0 * v_typ)
    # energy.txt at full synchronisations that are not output times: every particle has
    # just closed its step, so vel_pred / thermal_pred are the synchronised state (velocity
    # and u minus what was prepaid beyond now), whose energy should be the conserved one.
    syncs = np.array(full_sync_times(out, len(ids0)))
    out_times = [read_snapshot(s).time for s in snaps] + [0.0]
    rows = [i for i, t in enumerate(e[:, 0])
            if syncs.size and np.min(np.abs(syncs - t)) <= 5e-10 * max(abs(t), 1e-300)
            and min(abs(t - o) for o in out_times) > 5e-10 * max(abs(t), 1e-300)]
    dsync = float(np.max(np.abs(e[rows, 1] - E0)) / abs(E0)) if rows else 0.0
    return {"masses_identical": bool(same),
            "mass_rel": float(np.max(np.abs(e[:, 7] - M0)) / M0),
            "momentum_rel": float(np.max(dp)),
            "energy_rel": float(max(dE)), "energy_rel_end": float(dE[-1]),
            "energy_txt_end": float(abs(e[-1, 1] - E0) / abs(E0)),
            "energy_txt_all_rows": float(np.max(np.abs(e[:, 1] - E0)) / abs(E0)),
            "energy_txt_full_sync": dsync, "energy_txt_full_sync_rows": len(rows),
            "energy_snapshots": len(snaps), "E0": float(E_ic), "t_end": float(e[-1, 0])}


def check_conservation(chk: Checker, tag: str, c: Dict[str, object],
                       totals: Dict[str, float], max_energy: Optional[float]) -> None:
    chk.check(c["masses_identical"], f"{tag}: particle masses and IDs bitwise equal to the ICs")
    chk.check(c["mass_rel"] <= MASS_RTOL,
              f"{tag}: total mass constant, max |dM|/M = {c['mass_rel']:.2e} <= {MASS_RTOL:g}")
    chk.check(c["momentum_rel"] <= MOM_TOL,
              f"{tag}: momentum max |p-p0|/(M v_typ) = {c['momentum_rel']:.2e} <= {MOM_TOL:g}")
    events = sum(int(totals.get(k, 0)) for k in ENERGY_SAFEGUARDS)
    capped = int(totals.get(ENERGY_UNRETURNED, 0))
    xerr = float(totals.get("exchange_energy_error", math.nan))
    chk.figure(f"{tag}: energy |dE|/E: {c['energy_rel']:.3e} over {c['energy_snapshots']} "
               f"snapshots, {c['energy_rel_end']:.3e} at t_end (energy.txt: "
               f"{c['energy_txt_end']:.3e} at t_end, {c['energy_txt_full_sync']:.3e} at "
               f"{c['energy_txt_full_sync_rows']} full syncs between outputs, "
               f"{c['energy_txt_all_rows']:.3e} over every row; not asserted, see "
               f"docs/extremes.md); flux exchange {xerr:.3e}; "
               f"dual-energy/u-floor events {events}, returns capped {capped}")
    if capped == 0:
        lim, why = ROUNDOFF_ENERGY, (f"round-off: the energy of the {events} dual-energy/"
                                     f"u-floor events was returned by the neighbours")
    elif max_energy is not None:
        lim, why = max_energy, (f"measured bound ({capped} capped energy returns change E: "
                                f"docs/extremes.md)")
    else:
        chk.check(False, f"{tag}: {capped} capped energy returns but no --max-energy bound "
                         f"given")
        return
    chk.check(c["energy_rel"] <= lim, f"{tag}: energy at the snapshots |dE|/E = "
              f"{c['energy_rel']:.3e} <= {lim:g} ({why})")
    chk.check(xerr <= lim, f"{tag}: largest flux-exchange energy error {xerr:.3e} <= {lim:g}")


# ---------------------------------------------------------------------------------------
# One run with all the common checks


def run_and_check(args, chk: Checker, exe: str, np_: int, work: str, name: str,
                  params: Dict[str, object], ic: str, v_typ: float,
                  max_energy: Optional[float] = None,
                  expect_zero: Sequence[str] = ()) -> Dict[str, object]:
    """Run gadfly (np_ ranks) and apply the common checks; return every figure."""
    from gadfly_py.snapshot import find_snapshots
    params = dict(params)
    params.update(extra_params(args))
    run = run_case(args, exe, np_, work, name, params, timeout=args.timeout)
    text = read_log(run)
    lg = parse_log(text)
    tag = name
    report_counters(chk, tag, lg["totals"], tuple(expect_zero) + tuple(args.expect_zero))
    if lg["serious_steps"]:
        s, body = lg["first_serious"]
        chk.figure(f"{tag}: {lg['serious_steps']} steps printed an 'MFM step' safeguard line; "
                   f"the first, step {s}: {body[:160]}...")
    mins = check_snapshots(chk, tag, run["out"])
    snaps = find_snapshots(run["out"], "snap")
    c = conservation(run["out"], ic, v_typ, snaps)
    check_conservation(chk, tag, c, lg["totals"],
                       max_energy if max_energy is not None else args.max_energy)
    res = {"np": np_, "wall": run["wall"], "steps": run["steps"], "updates": run["updates"],
           "woken": lg["woken"], "woken_steps": lg["woken_steps"], "max_bins": lg["max_bins"],
           "max_bin_span": lg["max_bin_span"], "max_bins_at": lg["max_bins_at"],
           "serious_steps": lg["serious_steps"], "counters": lg["totals"], **mins, **c,
           "snap": snaps[-1], "snaps": snaps, "out": run["out"], "dir": run["dir"]}
    chk.figure(f"{tag}: {run['steps']} steps, {run['updates']} particle updates, woken "
               f"{lg['woken']}, bins up to {lg['max_bins']} occupied (span "
               f"{lg['max_bin_span']}), wall {run['wall']:.1f} s")
    return res


def compare_ranks(chk: Checker, tag: str, by_rank: Dict[int, Dict[str, object]],
                  keys: Sequence[str], rtol: float) -> Dict[str, float]:
    """Figures of np1 vs the others to ``rtol`` relative (absolute below 1e-300)."""
    ranks = sorted(by_rank)
    worst: Dict[str, float] = {}
    for r in ranks[1:]:
        for k in keys:
            a, b = float(by_rank[ranks[0]][k]), float(by_rank[r][k])
            d = 0.0 if a == b else abs(a - b) / max(abs(a), 1e-300)
            worst[k] = max(worst.get(k, 0.0), d)
        w = max(worst.values()) if worst else 0.0
        wk = max(worst, key=worst.get) if worst else ""
        chk.check(w <= rtol, f"{tag}: np{ranks[0]} vs np{r}: figures agree, worst relative "
                             f"difference {w:.2e} ({wk}) <= {rtol:g}")
    return worst


def write_summary(path: str, summary: Dict[str, object]) -> None:
    if not path:
        return

    def clean(o):
        if isinstance(o, dict):
            return {str(k): clean(v) for k, v in o.items()
                    if k not in ("snaps", "dir", "out", "snap")}
        if isinstance(o, (list, tuple)):
            return [clean(v) for v in o]
        if isinstance(o, (np.floating, np.integer)):
            return o.item()
        return o
    with open(path, "w") as f:
        json.dump(clean(summary), f, indent=1, default=float)


def plot_path(args, name: str) -> Optional[str]:
    if not args.plot_dir:
        return None
    os.makedirs(args.plot_dir, exist_ok=True)
    return os.path.join(args.plot_dir, name)


def ic_path(source_dir: str, work: str, name: str, kind: str, *opts: str) -> str:
    """make_ics.py KIND OPTS -o work/name; return the IC path (without .hdf5)."""
    os.makedirs(work, exist_ok=True)
    return make_ics(source_dir, kind, os.path.join(work, name), *opts)


def base_params(ic: str, t_end: float, n_snap: int = 1, n_stat: int = 20,
                **extra) -> Dict[str, object]:
    """Run parameters: snapshots at t_end / n_snap intervals (the last at t_end),
    statistics every t_end / n_stat, CourantFac 0.2 (numerics.md 0.1 test value), the
    kernel's neighbour number, MaxSizeTimestep t_end unless given."""
    p = run_params(ic, "", t_end, t_end / n_snap, t_end / n_snap, t_end / n_stat)
    p.update({"CourantFac": 0.2, "DesNumNgb": 0, "MaxSizeTimestep": float(t_end)})
    p.update(extra)
    return p
