#!/usr/bin/env python3
"""Regression: gravitational free-fall collapse of a uniform cold sphere (numerics.md 8.11).

A glass sphere (ics/gadfly_ics/gravity.py cold_sphere_ics), G = M = R = 1, rho0 = 3 / (4 pi),
t_ff = sqrt(3 pi / (32 G rho0)) = 1.1107, softening eps = 0.005, ErrTolIntAccuracy 0.01,
MaxSizeTimestep 0.01, snapshots at 0.3, 0.6, 0.8 and 0.9 t_ff. Cases (--case):

* ``dm``: 10^4 dark-matter particles;
* ``sph`` / ``mfm``: 10^4 gas particles with u0 = 1e-6 G M / R (pressure negligible), in the
  build given by --gadfly (SPH: build/release, MFM: build/mfm); --adaptive-softening,
  --entropy-switch (GIZMO's particle-level switch, EnergyEntropySwitch 1) and, for SPH,
  --viscosity-reconstruction (ViscosityReconstruction 1) are options.

Asserted (issue 11):

* the Lagrangian radii of 10 and 50 % of the mass within 1 %, and of 90 % within 3 % (the free
  surface), of the homologous solution r0 cos^2(zeta), t = sqrt(3 / (8 pi G rho0)) (zeta +
  sin zeta cos zeta), at every snapshot up to 0.9 t_ff (scripts/gadfly_py/gravity.py); for
  gas up to 0.6 t_ff or --u-asserted-until, later ones go to --summary;
* K + U + W of energy.txt conserved to 0.5 % up to 0.9 t_ff, on the rows at the snapshot
  times, where every particle is synchronised (rows between them hold predicted velocities);
* gas: the mass-weighted mean u of the inner half of the mass follows the adiabatic
  compression u0 (rho / rho0)^(2/3) = u0 (r0_50 / r_50)^2 within 10 %, asserted up to
  --u-asserted-until (in t_ff); the later ratios go to --summary for the known-failure targets
  of tests/regression/CMakeLists.txt.

Why the cold gas heats: the glass's density noise and two-body encounters (eps << spacing) give
velocity noise of 2-6 % of the infall speed, 3-20 times c_s, and SPH's viscosity also acts on
the smooth homologous compression. A conservative scheme turns the collisions of the noise into
heat. With adaptive softening and the entropy switch, MFM follows the adiabat to 5 % by 0.8 t_ff
(near 0.9 t_ff resolution-scale clumps shock within one step, above the switch's threshold);
SPH, whose viscosity then sees only the reconstructed jump, to 9 % by 0.9 t_ff.
"""

from __future__ import annotations

import json
import math
import os

import h5py
import numpy as np

from gadfly_testlib import (Checker, Runner, add_param_option, common_parser, extra_params,
                            fresh_dir, setup_paths, write_params)

N_PART = 10000
T_FF = math.sqrt(3 * math.pi / (32 * 0.75 / math.pi))
TIMES = [0.3 * T_FF, 0.6 * T_FF, 0.8 * T_FF, 0.9 * T_FF]
FRACTIONS = [0.1, 0.5, 0.9]
U0 = 1e-6


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--case", choices=["dm", "sph", "mfm"], required=True)
    ap.add_argument("--np", type=int, default=1, dest="ranks")
    ap.add_argument("--summary", default="", help="JSON file for the known-failure targets")
    ap.add_argument("--adaptive-softening", action="store_true",
                    help="gas softened at its kernel support (AdaptiveGasSoftening 1)")
    ap.add_argument("--entropy-switch", action="store_true",
                    help="GIZMO's particle-level energy-entropy switch (EnergyEntropySwitch 1)")
    ap.add_argument("--viscosity-reconstruction", action="store_true",
                    help="SPH: viscosity on the reconstructed velocity jump "
                         "(ViscosityReconstruction 1)")
    ap.add_argument("--u-asserted-until", type=float, default=0.0,
                    help="assert the adiabatic u up to this fraction of t_ff (later: --summary)")
    add_param_option(ap)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics import write_ics
    from gadfly_ics.gravity import cold_sphere_ics
    from gadfly_py.gravity import free_fall_radius, lagrangian_radii
    work = fresh_dir(args.workdir)
    gas = args.case != "dm"
    ic = os.path.join(work, "sphere")
    write_ics(cold_sphere_ics(npart=N_PART, ptype=0 if gas else 1, u=U0, seed=3), ic)
    out = os.path.join(work, "output")
    param = write_params(os.path.join(work, "free_fall.param"), {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": TIMES[-1],
        "OutputListOn": 1, "OutputListFilename": write_list(work), "TimeBetStatistics": 0.05,
        "SelfGravityOn": 1, "GravityConstantInternal": 1.0, "SofteningComovingClass0": 0.005,
        "SofteningComovingClass1": 0.005, "ErrTolIntAccuracy": 0.01, "MaxSizeTimestep": 0.01,
        **({"AdaptiveGasSoftening": 1} if args.adaptive_softening else {}),
        **({"EnergyEntropySwitch": 1} if args.entropy_switch else {}),
        **({"ViscosityReconstruction": 1} if args.viscosity_reconstruction else {}),
        **extra_params(ap, args)})
    Runner(args).run_ok(args.ranks, [param], work, log=os.path.join(work, "gadfly.log"),
                        timeout=900)
    c = Checker(f"free-fall collapse, {args.case}, {args.ranks} rank(s)")
    group = "PartType0" if gas else "PartType1"

    def read(k: int):
        with h5py.File(os.path.join(out, f"snapshot_{k:03d}.hdf5"), "r") as f:
            g = f[group]
            u = g["InternalEnergy"][:] if gas else None
            return float(f["Header"].attrs["Time"]), g["Coordinates"][:], g["Masses"][:], u

    _, x0, m, _ = read(0)
    r0 = lagrangian_radii(x0, m, FRACTIONS)
    rho0 = 3.0 / (4.0 * math.pi)
    summary = {"u_ratio_dev": 0.0, "radius_dev_late": 0.0}
    for k, t_want in enumerate(TIMES, start=1):
        t, x, m, u = read(k)
        r = lagrangian_radii(x, m, FRACTIONS)
        want = free_fall_radius(r0, t, rho0)
        late = gas and t_want > max(0.6, args.u_asserted_until) * T_FF * (1 + 1e-9)
        for f, a, b in zip(FRACTIONS, r, want):
            lim = 0.03 if f == 0.9 else 0.01
            what = (f"t = {t / T_FF:.1f} t_ff: r_{int(100 * f)} {a:.4f} vs {b:.4f} "
                    f"({100 * (a / b - 1):+.2f} %, limit {100 * lim:g} %)")
            if late:
                summary["radius_dev_late"] = max(summary["radius_dev_late"], abs(a / b - 1) / lim)
                c.figure(what + " [known-failure target]")
            else:
                c.check(abs(a / b - 1) <= lim, what)
        if gas:
            com = (m[:, None] * x).sum(0) / m.sum()
            inner = np.linalg.norm(x - com, axis=1) < r[1]
            ratio = float(np.sum(m[inner] * u[inner]) / np.sum(m[inner])) / (
                U0 * (r0[1] / r[1]) ** 2)
            what = f"t = {t / T_FF:.1f} t_ff: <u> of the inner half / adiabatic = {ratio:.3f}"
            if t_want <= args.u_asserted_until * T_FF * (1 + 1e-9):
                c.check(abs(ratio - 1) <= 0.1, what + " (within 10 %)")
            else:
                summary["u_ratio_dev"] = max(summary["u_ratio_dev"], abs(ratio - 1))
                c.figure(what + " (target within 10 %: known failure)")
    e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
    synced = [int(np.argmin(np.abs(e[:, 0] - t))) for t in [0.0] + TIMES]
    de = float(np.max(np.abs(e[synced, 1] - e[0, 1])) / abs(e[0, 1]))
    c.check(de <= 5e-3, f"max |E - E0| / |E0| = {de:.2e} <= 5e-3 at the snapshot times")
    c.figure("largest |E - E0| / |E0| on any row (predicted between syncs): "
             f"{float(np.max(np.abs(e[:, 1] - e[0, 1])) / abs(e[0, 1])):.2e}")
    if args.summary:
        with open(args.summary, "w") as f:
            json.dump(summary, f, indent=1)
    c.finish()


def write_list(work: str) -> str:
    path = os.path.join(work, "outputs.txt")
    with open(path, "w") as f:
        f.write("".join(f"{t:.17g}\n" for t in [0.0] + TIMES))
    return path


if __name__ == "__main__":
    main()
