#!/usr/bin/env python3
"""Regression: the run-control and thermal parameters act (issue 10: none accepted and ignored).

Cases (--case):

  initgastemp  3D lattice, half the particles with u = 0 in the ICs: InitGasTemp gives them
               u = k T / ((gamma - 1) mu m_p) in internal units, mu of a fully ionised primordial
               gas above 1e4 K and of a neutral one below (GADGET-4); the others keep their u.
  floor_sph    the same floor with 1D SPH (entropy formulation): every u >= u_min.
  floor        1D MFM Sod tube with MinEgySpec above the right state's and the left star
               state's u: every u in every snapshot is >= u_min, FLOOR events are counted, and
               the total energy changes by exactly the energy the floor reports (the MFM exchange
               conserves to round-off, so the floor is the only source). MinGasTemp for the same
               u_min (neutral mu) gives the same floor and the same run.
  maxmem       MaxMemSize 1 (MB): the run stops after its first step with one message naming
               the key, the rank, the phase and the sizes, exit status non-zero; with a large
               limit the run ends with the MEMORY line (peak bytes per particle per rank).
  activefrac   1D MFM Sod tube on 2 ranks with DomainImbalanceTolerance 1 (rebalance at any
               imbalance): ActivePartFracForNewDomainDecomp 1 allows new decompositions only at
               sync points where every particle is active, so there are fewer than with 0.
"""

from __future__ import annotations

import os
import re
import time

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

# CODATA 2018 and GADGET-4's primordial hydrogen fraction: an independent evaluation of the
# conversion that include/gadfly/base/units.hpp implements.
K_B, M_P, X_H = 1.380649e-16, 1.67262192e-24, 0.76
GAMMA = 5.0 / 3.0
V_UNIT = 1e5  # UnitVelocity_in_cm_per_s default: u in (km/s)^2


def u_of_temperature(t: float, ionised: bool) -> float:
    mu = 4.0 / (8.0 - 5.0 * (1.0 - X_H)) if ionised else 4.0 / (1.0 + 3.0 * X_H)
    return K_B * t / ((GAMMA - 1.0) * mu * M_P) / V_UNIT**2


def run(runner: Runner, np_: int, d: str, params: dict, expect_ok: bool = True):
    d = fresh_dir(d)
    params = dict(params, OutputDir=os.path.join(d, "out"))
    pf = write_params(os.path.join(d, "run.param"), params)
    t0 = time.monotonic()
    r = runner.run(np_, ["--overwrite", pf], cwd=d, timeout=600, log=os.path.join(d, "gadfly.log"))
    wall = time.monotonic() - t0
    if expect_ok and r.returncode != 0:
        print("\n".join(r.stdout.splitlines()[-20:]) + "\n" + r.stderr)
    return r, os.path.join(d, "out"), wall


def sod_params(ic: str, t_max: float, **extra) -> dict:
    p = {"InitCondFile": ic, "SnapshotFileBase": "snap", "TimeBegin": 0.0, "TimeMax": t_max,
         "TimeOfFirstSnapshot": 0.0, "TimeBetSnapshot": t_max / 2, "TimeBetStatistics": t_max}
    p.update(extra)
    return p


def snapshots(out: str):
    return sorted(os.path.join(out, f) for f in os.listdir(out)
                  if f.startswith("snap_") and f.endswith(".hdf5"))


def energy_rows(out: str) -> np.ndarray:
    return np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))


def case_initgastemp(args, c: Checker) -> None:
    from gadfly_ics import lattice_ics, write_ics
    work = fresh_dir(args.workdir)
    ics = lattice_ics(dim=3, n=8, u=7.0)
    gas = ics.particles[0]
    gas["InternalEnergy"] = np.where(np.arange(len(gas["Masses"])) % 2 == 0, 0.0, 7.0)
    ic = os.path.join(work, "ics")
    write_ics(ics, ic)
    with h5py.File(ic + ".hdf5", "r") as f:  # the IDs of the u = 0 particles, as written
        cold_ids = f["PartType0/ParticleIDs"][:][f["PartType0/InternalEnergy"][:] == 0]
    runner = Runner(args)
    for t in (1e5, 5e3):  # above and below the 1e4 K switch of the molecular weight
        p = {"InitCondFile": ic, "TimeBegin": 0.0, "TimeMax": 0.0, "TimeBetSnapshot": 1.0,
             "InitGasTemp": t}
        r, out, _ = run(runner, 2, os.path.join(work, f"T{t:g}"), p)
        c.check(r.returncode == 0, f"InitGasTemp {t:g}: exit status {r.returncode} == 0")
        if r.returncode != 0:
            continue
        with h5py.File(os.path.join(out, "snapshot_000.hdf5"), "r") as f:
            ids, u = f["PartType0/ParticleIDs"][:], f["PartType0/InternalEnergy"][:]
        want = u_of_temperature(t, ionised=t > 1e4)
        cold = np.isin(ids, cold_ids)
        err = float(np.max(np.abs(u[cold] / want - 1)))
        c.figure(f"InitGasTemp {t:g} K: u = {want:.8g} expected, max rel error {err:.2e}")
        # Same constants and formula in double precision: only round-off may differ.
        c.check(cold.sum() == 256 and err < 1e-12,
                f"InitGasTemp {t:g}: u of the 256 u = 0 particles, rel error {err:.2e} < 1e-12")
        c.check(bool(np.all(u[~cold] == 7.0)), f"InitGasTemp {t:g}: the others keep u = 7")
        n_set = re.search(r"given to (\d+) gas particle", r.stdout)
        c.check(n_set is not None and int(n_set.group(1)) == 256,
                f"InitGasTemp {t:g}: log counts 256 particles set ({n_set and n_set.group(1)})")


def sod_ics_1d(args):
    """A fresh work directory with the 1D Sod ICs of the 1D cases (450 particles)."""
    from gadfly_ics import sod_ics, write_ics
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "ics")
    write_ics(sod_ics(dim=1, npart=450), ic)
    return work, ic


def floor_run(c: Checker, runner, work, name, ic, u_min, rtol, **floor):
    """Run the Sod tube with a floor and check what every floor must do: exit 0, events counted,
    every snapshot's u >= u_min (to rtol). Returns (out, energy added, logged u_min) or None."""
    d = os.path.join(work, name.replace(" ", "_"))  # parameter values are one word
    r, out, _ = run(runner, 2, d, sod_params(ic, 0.05, **floor))
    c.check(r.returncode == 0, f"{name}: exit status {r.returncode} == 0")
    if r.returncode != 0:
        return None
    total = re.search(r"^FLOOR: run total (\d+) particle\(s\) raised to u_min, energy added (\S+)",
                      r.stdout, re.M)
    logged = re.search(r"energy floor u_min = (\S+)", r.stdout)
    c.check(total is not None and int(total.group(1)) > 0 and logged is not None,
            f"{name}: floor events counted ({total and total.group(1)})")
    if total is None or logged is None:
        return None
    for snap in snapshots(out):
        with h5py.File(snap, "r") as f:
            u = f["PartType0/InternalEnergy"][:]
        c.check(float(u.min()) >= u_min * (1 - rtol),
                f"{name}: {os.path.basename(snap)} min u = {u.min():.12g} >= {u_min}")
    return out, float(total.group(2)), float(logged.group(1))


def case_floor(args, c: Checker) -> None:
    work, ic = sod_ics_1d(args)
    runner = Runner(args)
    # u_R = 1.2, u_L = 1.5, left star state u = 1.07: a floor of 1.35 acts at once and later.
    # MFM's floor sets u = u_min exactly; 1e-15 allows the last bit.
    u_min = 1.35
    got = floor_run(c, runner, work, "MinEgySpec", ic, u_min, 1e-15, MinEgySpec=u_min)
    if got is None:
        return
    out, added, _ = got
    e = energy_rows(out)
    balance = abs(e[-1, 1] - e[0, 1] - added) / abs(e[0, 1])
    c.figure(f"MinEgySpec: E(0) {e[0, 1]:.12g}, E(end) {e[-1, 1]:.12g}, floor added {added:.6g}, "
             f"imbalance {balance:.2e}")
    # The MFM exchange conserves energy to round-off (docs/validation.md: <= 1e-12 on Sod 1D);
    # 1e-10 leaves room for the sums over 450 particles and the energy.txt digits.
    c.check(added > 0 and balance < 1e-10,
            f"MinEgySpec: E(end) - E(0) = floor energy to {balance:.2e} < 1e-10")
    t_min = u_min / u_of_temperature(1.0, ionised=False)
    got = floor_run(c, runner, work, "MinGasTemp", ic, u_min, 1e-15, MinGasTemp=t_min)
    if got is None:
        return
    out2, _, logged2 = got
    rel = abs(logged2 / u_min - 1)
    c.figure(f"MinGasTemp {t_min:.8g} K -> u_min {logged2!r} (rel {rel:.1e})")
    c.check(rel < 1e-12, f"MinGasTemp: u_min = {logged2!r} equals {u_min} to {rel:.1e}")
    e2 = energy_rows(out2)
    same = abs(e2[-1, 1] - e[-1, 1]) / abs(e[-1, 1])
    # Floors equal to ~1e-16: the two runs differ at round-off only.
    c.check(same < 1e-9,
            f"MinGasTemp: the same run as MinEgySpec (final energies differ by {same:.1e})")


def case_floor_sph(args, c: Checker) -> None:
    """SPH evolves the entropic function: the floor must raise A so that u = u_min."""
    work, ic = sod_ics_1d(args)
    # u = A rho^(gamma-1) / (gamma-1) of the raised A: u_min to the last bits (1e-12).
    floor_run(c, Runner(args), work, "SPH MinEgySpec", ic, 1.35, 1e-12, MinEgySpec=1.35)


def case_maxmem(args, c: Checker) -> None:
    from gadfly_ics import lattice_ics, write_ics
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "ics")
    write_ics(lattice_ics(dim=3, n=8), ic)
    runner = Runner(args)
    p = {"InitCondFile": ic, "TimeBegin": 0.0, "TimeMax": 0.1, "TimeBetSnapshot": 1.0,
         "MaxMemSize": 1}
    r, out, _ = run(runner, 2, os.path.join(work, "run"), p, expect_ok=False)
    text = r.stdout + r.stderr
    c.check(r.returncode != 0, f"exit status {r.returncode} != 0")
    n = text.count("above MaxMemSize = 1 MB")
    c.check(n == 1, f"one message naming MaxMemSize ({n} found)")
    m = re.search(r"MaxMemSize: rank \d+'s peak resident memory reached \S+ MB in phase '(\w+)' "
                  r"of step \d+ \((\d+) particles, (\S+) bytes each\)", text)
    c.check(m is not None, "the message names the rank, the phase and the sizes")
    if m:
        c.figure(f"MaxMemSize 1: phase '{m.group(1)}', {m.group(2)} particles, "
                 f"{m.group(3)} bytes each")
    p["MaxMemSize"] = 100000
    r, out, _ = run(runner, 2, os.path.join(work, "large"), p)
    c.check(r.returncode == 0, f"MaxMemSize 100000: exit status {r.returncode} == 0")
    m = re.search(r"^MEMORY: peak resident memory per rank (\S+) to (\S+) MB, (\S+) to (\S+) "
                  r"bytes per local particle \(the particle store holds (\d+) bytes", r.stdout,
                  re.M)
    c.check(m is not None, "the MEMORY line at the end of the run")
    if m:
        c.figure(m.group(0))
        # The process's resident memory holds the store and more (the MPI library alone is
        # tens of MB), so per particle it is at least the store's bytes.
        c.check(float(m.group(3)) >= int(m.group(5)),
                "peak bytes per particle >= the store's bytes per particle")


def case_activefrac(args, c: Checker) -> None:
    work, ic = sod_ics_1d(args)
    runner = Runner(args)
    counts = {}
    for frac in (0.0, 1.0):
        r, out, _ = run(runner, 2, os.path.join(work, f"frac{frac:g}"),
                        sod_params(ic, 0.1, DomainImbalanceTolerance=1.0,
                                   ActivePartFracForNewDomainDecomp=frac))
        c.check(r.returncode == 0, f"fraction {frac:g}: exit status {r.returncode} == 0")
        counts[frac] = len(re.findall(r"^DOMAIN: new decomposition", r.stdout, re.M))
    c.figure(f"new decompositions: {counts[0.0]} with fraction 0, {counts[1.0]} with fraction 1")
    c.check(counts[0.0] > counts[1.0], "fewer decompositions when only full sync points may")


CASES = {"initgastemp": case_initgastemp, "floor": case_floor, "floor_sph": case_floor_sph,
         "maxmem": case_maxmem, "activefrac": case_activefrac}


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--case", required=True, choices=sorted(CASES))
    args = ap.parse_args()
    setup_paths(args.source_dir)
    c = Checker(f"run control: {args.case}")
    CASES[args.case](args, c)
    c.finish()


if __name__ == "__main__":
    main()
