#!/usr/bin/env python3
"""Regression: the Zel'dovich pancake, dark matter or gas, before the caustic (comoving TreePM).

numerics.md 8.10: Einstein-de Sitter (Omega0 = 1, h = 1), a periodic box of 64 Mpc/h, one mode
along x with its caustic at z_c = 1, from z = 100 (`make_ics.py zeldovich --dm`, a 16^3
lattice of cell centres, GADGET units kpc/h, 1e10 Msun/h, km/s). Before shells cross the
Zel'dovich solution is exact in 1D: x = q - (1 + z_c) / (1 + z) sin(k q) / k and
v_pec = -H0 (1 + z_c) / sqrt(1 + z) sin(k q) / k. ComovingIntegrationOn 1, TreePM with PMGRID 64
(ASMTH 1.25, RCUT 7), softening 64 kpc/h (L / 1000), MaxSizeTimestep 0.02 in ln a, to z = 3,
on 1 and 2 ranks.

Asserted (issue 12):

* exit 0; the progress lines give a, z and the step in ln a; the snapshots carry Time = a and Redshift = 1/a - 1, and their velocities GADGET's
  v_pec / sqrt(a) (the ICs' convention, read back through the same formula);
* at z = 5.3 and z = 3 the rms errors of the positions and the velocities along x, in units of
  the displacement amplitude (1 + z_c) / (1 + z) / k and the velocity amplitude, within 2 %
  (the issue's target; GADGET-4 with PMGRID 64 on 32^3: 1.6 % and 1.7 %). Measured 0.97 % and
  1.2 % at z = 5.3, 1.1 % and 1.8 % at z = 3: the mesh, whose CIC deconvolution over-corrects
  the lattice harmonics of particles that sit on mesh points (the tree with Ewald's correction
  instead gives 0.17 % and 0.38 % at z = 24);
* no motion across: the transverse velocities below 1e-4 of the velocity amplitude;
* 1 and 2 ranks agree to 1e-6 of the displacement amplitude.

With ``--gas`` the same pancake is gas (`make_ics.py zeldovich`, T_i = 100 K at the mean
density) with this build's scheme (SPH or MFM, numerics.md 7.3-7.4), softening class 0, and
GIZMO's particle-level EnergyEntropySwitch (numerics.md 4.11: the gravitational energy across a
particle dwarfs its thermal energy, so its u follows the adiabat; without it the Riemann problem
of the supersonically converging cold gas heats MFM's u by 100x by z = 5, docs/validation-cosmology.md).
Also asserted for gas: the cold gas stays adiabatic, u / [u_i (rho/rho_i)^(2/3) ((1+z)/(1+z_i))^2]
within 10 % of 1 for every particle (numerics.md 8.10; the exact rho of the Zel'dovich solution).
"""

from __future__ import annotations

import math
import os

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

N_SIDE = 16
BOX = 64.0  # Mpc/h
Z_START, Z_C = 100.0, 1.0
K = 2 * math.pi / BOX


def state(path: str, ptype: int = 1):
    """a, z, x (Mpc/h), v_pec (km/s) and u (gas; else None) by ID."""
    with h5py.File(path, "r") as f:
        a = float(f["Header"].attrs["Time"])
        z = float(f["Header"].attrs["Redshift"])
        g = f[f"PartType{ptype}"]
        order = np.argsort(g["ParticleIDs"][:])
        x = g["Coordinates"][:][order] / 1000.0  # kpc/h -> Mpc/h
        v = g["Velocities"][:][order] * math.sqrt(a)  # GADGET's u -> v_pec (km/s)
        u = g["InternalEnergy"][:][order] if ptype == 0 else None
    return a, z, x, v, u


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--np", type=int, nargs="+", default=[1, 2], dest="ranks")
    ap.add_argument("--pmgrid", type=int, default=64)
    ap.add_argument("--gas", action="store_true", help="a gas pancake (this build's scheme)")
    args = ap.parse_args()
    ptype = 0 if args.gas else 1
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics  # noqa: F401  (the path is set up)
    from gadfly_ics.cosmo import _lattice, write_cosmo_ics, zeldovich_ics, zeldovich_solution
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "pancake")
    write_cosmo_ics(zeldovich_ics(n=N_SIDE, box=BOX, z_start=Z_START, z_c=Z_C,
                                  dm=not args.gas), ic)
    q = _lattice(N_SIDE, BOX, 0.5)[:, 0]  # Lagrangian x of IDs 1..N
    with h5py.File(ic + ".hdf5", "r") as f:
        if args.gas:
            g = f["PartType0"]
            u_start = g["InternalEnergy"][:][np.argsort(g["ParticleIDs"][:])]
    runner = Runner(args)
    what = "gas" if args.gas else "dark matter"
    c = Checker(f"Zel'dovich pancake, {what}, comoving TreePM (PMGRID {args.pmgrid})")
    finals = {}
    for n in args.ranks:
        out = os.path.join(work, f"np{n}", "output")
        os.makedirs(os.path.dirname(out))
        param = write_params(os.path.join(work, f"np{n}", "pancake.param"), {
            "InitCondFile": ic, "OutputDir": out, "ComovingIntegrationOn": 1,
            "TimeBegin": 1 / (1 + Z_START), "TimeMax": 0.25, "TimeOfFirstSnapshot": 1 / 6.3125,
            "TimeBetSnapshot": 6.3125 / 4, "TimeBetStatistics": 2.0,
            "Omega0": 1.0, "OmegaLambda": 0.0, "HubbleParam": 1.0, "SelfGravityOn": 1,
            "PMGRID": args.pmgrid, f"SofteningComovingClass{ptype}": 64.0,
            "MaxSizeTimestep": 0.02, **({"EnergyEntropySwitch": 1} if args.gas else {})})
        r = runner.run_ok(n, [param], work, log=os.path.join(work, f"np{n}", "gadfly.log"),
                          timeout=1800)
        c.check("COSMOLOGY: Omega0 1" in r.stdout, f"np{n}: the COSMOLOGY line in the log")
        steps = [ln for ln in r.stdout.splitlines() if ln.startswith("Step ")]
        c.check(bool(steps) and all(" a=" in ln and " z=" in ln and " dlna=" in ln
                                    for ln in steps),
                f"np{n}: every progress line gives a, z and the step in ln a "
                f"({steps[1] if len(steps) > 1 else 'none'!r})")
        for snap, z_want in ((0, 5.3125), (1, 3.0)):
            path = os.path.join(out, f"snapshot_{snap:03d}.hdf5")
            if not c.check(os.path.isfile(path), f"np{n}: snapshot {snap:03d} exists"):
                continue
            a, z, x, v, u = state(path, ptype)
            c.check(abs(z - (1 / a - 1)) <= 1e-9 * (1 + z) and abs(z - z_want) <= 1e-6 * (1 + z),
                    f"np{n}: snapshot {snap:03d} at a = {a:.6f}, Redshift {z:.4f} = 1/a - 1")
            sol = zeldovich_solution(q, z, BOX, Z_C, Z_START)
            dx = x[:, 0] - sol["x"]
            dx -= BOX * np.rint(dx / BOX)
            amp_x = (1 + Z_C) / (1 + z) / K
            amp_v = 100.0 * (1 + Z_C) / math.sqrt(1 + z) / K
            ex = float(np.sqrt(np.mean(dx ** 2))) / amp_x
            ev = float(np.sqrt(np.mean((v[:, 0] - sol["v_pec"]) ** 2))) / amp_v
            across = float(np.max(np.abs(v[:, 1:]))) / amp_v
            tag = f"np{n}, z = {z:.2f}"
            c.check(ex <= 0.02, f"{tag}: rms position error {100 * ex:.2f} % of the amplitude "
                                "<= 2 %")
            c.check(ev <= 0.02, f"{tag}: rms velocity error {100 * ev:.2f} % <= 2 %")
            c.check(across <= 1e-4, f"{tag}: transverse velocity {across:.1e} <= 1e-4")
            if args.gas:
                rho_i = zeldovich_solution(q, Z_START, BOX, Z_C, Z_START)["rho_over_mean"]
                adiabat = u_start * (sol["rho_over_mean"] / rho_i) ** (2.0 / 3.0) * (
                    (1 + z) / (1 + Z_START)) ** 2
                ratio = u / adiabat
                c.check(float(np.max(np.abs(ratio - 1))) <= 0.1,
                        f"{tag}: u on the adiabat within 10 % (u / u_adiabatic from "
                        f"{ratio.min():.4f} to {ratio.max():.4f}, median "
                        f"{float(np.median(ratio)):.4f})")
            if snap == 1:
                finals[n] = (x, amp_x)
    if len(finals) == 2:
        (x1, amp), (x2, _) = finals.values()
        d = x1 - x2
        d -= BOX * np.rint(d / BOX)
        worst = float(np.max(np.abs(d))) / amp
        c.check(worst <= 1e-6, f"np1 vs np2: positions agree to {worst:.1e} of the amplitude")
    c.finish()


if __name__ == "__main__":
    main()
