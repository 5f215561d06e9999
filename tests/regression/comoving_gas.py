#!/usr/bin/env python3
"""Regression: comoving SPH and MFM (numerics.md 7.3-7.4) against the physical scheme and the
Hubble expansion of a uniform gas.

Two scenes, each run with this build's scheme (SPH or MFM):

* **Static limit** (the issue's "tested against the non-comoving scheme in the limit a = 1,
  H = 0", taken at a = 0.5 so that every factor of a is tested): a 3D sound wave of amplitude
  2e-2 on a stretched lattice (`make_ics.py soundwave --dim 3 --n 32 --n-trans 8`, 2048 gas
  particles, box 1 x 0.25 x 0.25) is run for t = 0.5 without comoving integration, and the same
  gas written comoving at a = 0.5 (x / a, the box / a, velocities v / sqrt(a), GADGET's
  convention) with an Einstein-de Sitter background whose H0 is 3.5e-8 per time unit (a unit
  system with UnitLength_in_cm = 1.08e10, UnitVelocity_in_cm_per_s = 1), so that the run spans
  d ln a = H t = 1.7e-8: to that order the two runs are the same physics. Asserted: the same
  number of steps, and r = a x, v_pec = sqrt(a) v_snap, rho = rho_c / a^3 and u of every
  particle within 1e-6 of the physical run's scale (the box length, the sound speed, the
  largest density and u; measured 5e-8, 4e-8, 1.5e-7, 1e-7) (a wrong power of a in any
  conversion gives an O(1) difference at a = 0.5; the Hubble terms and the ln a timeline's
  round-off are 1e-8-1e-7). The comoving run on 1 and 2 ranks, which agree to 1e-9; and on 1
  rank from ICs that hold v_pec itself with ICVelocitiesArePeculiar 1, which agrees with the
  GADGET convention's run to 1e-12.
* **Hubble expansion**: a uniform 16^3 lattice of gas at rest, u = 1 (km/s)^2, without
  gravity, from a = 0.1 to a = 1 in Einstein-de Sitter (default GADGET units, MaxSizeTimestep
  0.02 in ln a). Adiabatic expansion gives u = u0 (a0 / a)^(3 (gamma - 1)) = u0 / 100 at a = 1:
  SPH holds the entropic function, which expansion does not change; MFM integrates the Hubble
  cooling -3 (gamma - 1) H u with the pair intervals (second order). Asserted: u / u_exact - 1
  within 1e-3 (measured: SPH 1.4e-5, from the density iteration converging after A was set; MFM 5.2e-4, the midpoint rule of the
  pair intervals over 129 steps of 0.018), the gas stays at rest and on its lattice (1e-5 of
  the sound speed and the spacing), and the thermal energy in energy.txt follows the same law.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, write_params

A0 = 0.5
H0_STATIC = 3.5e-8  # per internal time unit (see the docstring)
T_STATIC = 0.5
HUNDRED_KMS_MPC = 1e7 / 3.085678e24  # 1/s, as cosmology/background.hpp


def make_ics(source_dir: str, work: str, name: str, *argv: str) -> str:
    out = os.path.join(work, name)
    subprocess.run([sys.executable, os.path.join(source_dir, "ics", "make_ics.py"), *argv,
                    "-o", out, "-q"], check=True)
    return out


def to_comoving(src: str, dst: str, a: float, peculiar: bool = False) -> None:
    """The same gas at scale factor a: x / a, box / a, GADGET velocities v_pec / sqrt(a) (or
    v_pec itself, for ICVelocitiesArePeculiar 1)."""
    shutil.copy(src + ".hdf5", dst + ".hdf5")
    with h5py.File(dst + ".hdf5", "r+") as f:
        g = f["PartType0"]
        g["Coordinates"][...] = g["Coordinates"][:] / a
        if not peculiar:
            g["Velocities"][...] = g["Velocities"][:] / math.sqrt(a)
        f["Header"].attrs["BoxSize"] = f["Header"].attrs["BoxSize"] / a
        if "Parameters" in f and "BoxSize" in f["Parameters"].attrs:
            f["Parameters"].attrs["BoxSize"] = f["Parameters"].attrs["BoxSize"] / a
        f["Header"].attrs["Time"] = a


def load(path: str, comoving: bool):
    """Physical r, v_pec, rho, u by ID; and the header's Time."""
    with h5py.File(path, "r") as f:
        t = float(f["Header"].attrs["Time"])
        g = f["PartType0"]
        o = np.argsort(g["ParticleIDs"][:])
        x, v = g["Coordinates"][:][o], g["Velocities"][:][o]
        rho, u = g["Density"][:][o], g["InternalEnergy"][:][o]
    if comoving:
        x, v, rho = x * t, v * math.sqrt(t), rho / t ** 3
    return t, x, v, rho, u


def steps_of(stdout: str) -> int:
    return sum(1 for ln in stdout.splitlines() if ln.startswith("Step "))


def static_limit(args, runner: Runner, work: str, c: Checker) -> None:
    gamma = 5.0 / 3.0
    ic = make_ics(args.source_dir, work, "wave", "soundwave", "--dim", "3", "--n", "32",
                  "--n-trans", "8", "--amplitude", "0.02", "--stretch", "0.1")
    to_comoving(ic, ic + "_comoving", A0)
    to_comoving(ic, ic + "_peculiar", A0, peculiar=True)
    common = {"SnapshotFileBase": "snapshot", "CourantFac": 0.2,
              "GammaAdiabatic": 5.0 / 3.0}
    phys_dir = os.path.join(work, "physical")
    os.makedirs(phys_dir)
    param = write_params(os.path.join(phys_dir, "run.param"), {
        **common, "InitCondFile": ic, "OutputDir": os.path.join(phys_dir, "output"),
        "TimeBegin": 0.0, "TimeMax": T_STATIC, "TimeOfFirstSnapshot": T_STATIC,
        "TimeBetSnapshot": T_STATIC, "MaxSizeTimestep": 0.01})
    r = runner.run_ok(1, [param], phys_dir, log=os.path.join(phys_dir, "gadfly.log"))
    n_phys = steps_of(r.stdout)
    ref = load(os.path.join(phys_dir, "output", "snapshot_000.hdf5"), False)
    # EdS: t = 2 / (3 H0) a^1.5, so a1 = (a0^1.5 + 1.5 H0 t)^(2/3).
    a1 = (A0 ** 1.5 + 1.5 * H0_STATIC * T_STATIC) ** (2.0 / 3.0)
    h_a0 = H0_STATIC * A0 ** -1.5
    c.figure(f"static limit: a = {A0} -> {a1!r}, d ln a = {math.log(a1 / A0):.3e}")
    finals = {}
    for n in args.ranks + ["peculiar"]:
        d = os.path.join(work, f"comoving_np{n}")
        os.makedirs(d)
        peculiar = n == "peculiar"
        param = write_params(os.path.join(d, "run.param"), {
            **common, "InitCondFile": ic + ("_peculiar" if peculiar else "_comoving"),
            "OutputDir": os.path.join(d, "output"),
            **({"ICVelocitiesArePeculiar": 1} if peculiar else {}),
            "ComovingIntegrationOn": 1, "TimeBegin": A0, "TimeMax": a1,
            "TimeOfFirstSnapshot": a1, "TimeBetSnapshot": 2.0, "TimeBetStatistics": 2.0,
            "Omega0": 1.0, "OmegaLambda": 0.0, "HubbleParam": 1.0,
            "UnitLength_in_cm": H0_STATIC / HUNDRED_KMS_MPC, "UnitVelocity_in_cm_per_s": 1.0,
            "UnitMass_in_g": 1.0,
            "MaxSizeTimestep": 0.01 * h_a0})  # the physical run's 0.01, in ln a
        r = runner.run_ok(1 if peculiar else n, [param], d, log=os.path.join(d, "gadfly.log"))
        n_com = steps_of(r.stdout)
        c.check(n_com == n_phys, f"np{n}: {n_com} steps, the physical run {n_phys}")
        got = load(os.path.join(d, "output", "snapshot_000.hdf5"), True)
        finals[n] = got
        # Scales: the box, the sound speed, the largest density and u of the physical run.
        scales = {1: 1.0, 2: math.sqrt(gamma * (gamma - 1) * float(np.max(ref[4]))),
                  3: float(np.max(ref[3])), 4: float(np.max(ref[4]))}
        for k, name in ((1, "position"), (2, "velocity"), (3, "density"), (4, "u")):
            scale = scales[k]
            err = float(np.max(np.abs(got[k] - ref[k]))) / scale
            c.check(err <= 1e-6, f"np{n}: comoving {name} (made physical) within {err:.2e} of "
                                 "the physical run's scale <= 1e-6")
    def worst(a, b):
        return max(float(np.max(np.abs(p - q))) / float(np.max(np.abs(q)))
                   for p, q in zip(finals[a][1:], finals[b][1:]))
    if 1 in finals and 2 in finals:
        c.check(worst(1, 2) <= 1e-9, f"comoving np1 vs np2: {worst(1, 2):.1e} <= 1e-9")
    if 1 in finals:
        c.check(worst(1, "peculiar") <= 1e-12,
                f"ICs with peculiar velocities and ICVelocitiesArePeculiar 1 vs GADGET's "
                f"convention: {worst(1, 'peculiar'):.1e} <= 1e-12")


def expansion(args, runner: Runner, work: str, c: Checker) -> None:
    a_begin, a_end, u0, gamma = 0.1, 1.0, 1.0, 5.0 / 3.0
    ic = make_ics(args.source_dir, work, "uniform", "lattice", "--n", "16", "--box", "1000",
                  "--rho", "1e-6", "--u", str(u0))
    with h5py.File(ic + ".hdf5", "r+") as f:
        f["Header"].attrs["Time"] = a_begin
        x0 = f["PartType0/Coordinates"][:][np.argsort(f["PartType0/ParticleIDs"][:])]
    n = args.ranks[-1]
    d = os.path.join(work, f"expansion_np{n}")
    os.makedirs(d)
    param = write_params(os.path.join(d, "run.param"), {
        "InitCondFile": ic, "OutputDir": os.path.join(d, "output"),
        "SnapshotFileBase": "snapshot", "ComovingIntegrationOn": 1, "TimeBegin": a_begin,
        "TimeMax": a_end, "TimeOfFirstSnapshot": a_begin, "TimeBetSnapshot": math.sqrt(10),
        "TimeBetStatistics": math.sqrt(10), "Omega0": 1.0, "OmegaLambda": 0.0,
        "HubbleParam": 1.0, "GammaAdiabatic": gamma, "MaxSizeTimestep": 0.02})
    r = runner.run_ok(n, [param], d, log=os.path.join(d, "gadfly.log"))
    c.figure(f"expansion (np{n}): {steps_of(r.stdout)} steps from a = {a_begin} to {a_end}")
    for snap in range(3):
        path = os.path.join(d, "output", f"snapshot_{snap:03d}.hdf5")
        if not c.check(os.path.isfile(path), f"snapshot {snap:03d} exists"):
            continue
        a, x, v, _, u = load(path, False)  # comoving x, GADGET velocities
        exact = u0 * (a_begin / a) ** (3 * (gamma - 1))
        err = float(np.max(np.abs(u / exact - 1)))
        c.check(err <= 1e-3, f"a = {a:.4f}: u / (u0 (a0/a)^2) - 1 = {err:.2e} (<= 1e-3)")
        # At rest and on the lattice: to 1e-5 of the sound speed and of the spacing (MFM's
        # pair code leaves a lattice 1e-6 c of noise, with or without expansion: 2e-5 c after
        # the same 129 steps of a static run; SPH 1e-18).
        c_s = math.sqrt(gamma * (gamma - 1) * exact)
        vmax = float(np.max(np.abs(v))) * math.sqrt(a) / c_s
        c.check(vmax <= 1e-5, f"a = {a:.4f}: largest peculiar velocity {vmax:.1e} c <= 1e-5")
        drift = float(np.max(np.abs(x - x0))) / (1000.0 / 16)
        c.check(drift <= 1e-5, f"a = {a:.4f}: largest displacement {drift:.1e} of the spacing "
                               "<= 1e-5")
    # energy.txt: columns time, E_total, E_kinetic, E_thermal, ... (log/log_files.cpp)
    path = os.path.join(d, "output", "energy.txt")
    if c.check(os.path.isfile(path), "energy.txt exists"):
        rows = np.loadtxt(path, ndmin=2)
        a_col, u_col = rows[:, 0], rows[:, 3]
        ratio = u_col / (u_col[0] * (a_col[0] / a_col) ** (3 * (gamma - 1)))
        err = float(np.max(np.abs(ratio - 1)))
        c.check(len(rows) >= 3 and err <= 1e-3,
                f"energy.txt ({len(rows)} rows): the thermal energy follows a^-2 within "
                f"{err:.2e} (<= 1e-3)")


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--np", type=int, nargs="+", default=[1, 2], dest="ranks")
    ap.add_argument("--scene", choices=["static", "expansion", "both"], default="both")
    args = ap.parse_args()
    work = fresh_dir(args.workdir)
    runner = Runner(args)
    c = Checker("comoving gas: the static limit and the Hubble expansion")
    if args.scene in ("static", "both"):
        static_limit(args, runner, work, c)
    if args.scene in ("expansion", "both"):
        expansion(args, runner, work, c)
    c.finish()


if __name__ == "__main__":
    main()
