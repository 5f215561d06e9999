#!/usr/bin/env python3
"""Regression: an LCDM box of dark matter and gas, z = 49 to z = 4 (comoving TreePM + SPH or MFM).

2 x 16^3 particles in 50 Mpc/h (`make_ics.py cosmo --gas`: 2LPT, Planck 2015, the gas offset by
half a cell, T = 45 K), TreePM PMGRID 32, EnergyEntropySwitch 1, statistics every factor 1.05
in a, run by this build's scheme on 2 ranks to a = 0.2. Asserted (measured SPH / MFM):

* the run reaches a = 0.2 with finite positions, velocities and u, and the gas mass is that of
  the ICs (MFM and SPH move mass with the particles: exact);
* the Layzer-Irvine budget (scripts/gadfly_py/layzer_irvine.py, the entropy switch's and the
  floors' energies booked from the log) closes: |R| <= 1e-2 of a |W_s| at every entry from
  a = 0.04 on (measured largest 4.2e-3 / 4.2e-3, at the end 3.7e-4 / 3.9e-4; the 32^3 dark
  matter box of params/cosmo_dm.param reaches 8e-4). The residual grows with the mesh's
  resolution against the particles': 16^3 gas + dark matter on PMGRID 64 starts at 7e-2, on
  PMGRID 128 at 0.35, the same with the gas made collisionless (docs/validation-cosmology.md);
* the gas is still adiabatic at z = 4 (no shock has formed at this resolution): u over
  u_i (a_i / a)^2 (rho / rho_bar)^(2/3) has its median within 2 % of 1 and its 1st and 99th
  percentiles within 10 % (numerics.md 8.10's bound for cold gas; measured median 0.996 /
  0.999, percentiles 0.952-1.046 / 0.953-1.053);
* the gas traces the dark matter on large scales: P_gas / P_dm within 3 % of 1 in the three
  lowest k bins (k <= 3.2 k_f = 0.4 of the particles' Nyquist wavenumber; CIC on 32^3, no
  shot-noise subtraction, which a lattice does not have; measured within 0.6 % for both).
"""

from __future__ import annotations

import os
import subprocess
import sys

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

A_BEGIN, A_END = 0.02, 0.2


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--np", type=int, default=2)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_py.cosmology import power_spectrum
    from gadfly_py.layzer_irvine import budget, read_energy, read_sources

    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "box")
    subprocess.run([sys.executable, os.path.join(args.source_dir, "ics", "make_ics.py"), "cosmo",
                    "--n", "16", "--box", "50", "--z-start", "49", "--gas", "-o", ic, "-q"],
                   check=True)
    out = os.path.join(work, "output")
    param = write_params(os.path.join(work, "box.param"), {
        "InitCondFile": ic, "OutputDir": out, "ComovingIntegrationOn": 1,
        "TimeBegin": A_BEGIN, "TimeMax": A_END, "TimeOfFirstSnapshot": A_BEGIN,
        "TimeBetSnapshot": A_END / A_BEGIN, "TimeBetStatistics": 1.05,
        "Omega0": 0.3089, "OmegaLambda": 0.6911, "OmegaBaryon": 0.0486, "HubbleParam": 0.6774,
        "SelfGravityOn": 1, "PMGRID": 32, "SofteningComovingClass0": 52.0,
        "SofteningComovingClass1": 52.0, "MaxSizeTimestep": 0.025, "EnergyEntropySwitch": 1})
    log = os.path.join(work, "gadfly.log")
    r = Runner(args).run_ok(args.np, [param], work, log=log, timeout=1500)
    c = Checker("LCDM box with gas, z = 49 to 4")

    with h5py.File(os.path.join(out, "snapshot_000.hdf5"), "r") as f:
        g = f["PartType0"]
        o = np.argsort(g["ParticleIDs"][:])
        u_start, mass_start = g["InternalEnergy"][:][o], float(np.sum(g["Masses"][:]))
    with h5py.File(os.path.join(out, "snapshot_001.hdf5"), "r") as f:
        a = float(f["Header"].attrs["Time"])
        box = float(f["Header"].attrs["BoxSize"])
        g = f["PartType0"]
        o = np.argsort(g["ParticleIDs"][:])
        u, rho, m = g["InternalEnergy"][:][o], g["Density"][:][o], g["Masses"][:][o]
        x = {t: f[f"PartType{t}/Coordinates"][:] for t in (0, 1)}
        finite = all(np.all(np.isfinite(f[f"PartType{t}/{k}"][:]))
                     for t in (0, 1) for k in ("Coordinates", "Velocities"))
    c.check(abs(a - A_END) < 1e-12 and finite and bool(np.all(np.isfinite(u))),
            f"snapshot at a = {a:.6g}, finite")
    c.check(abs(np.sum(m) - mass_start) <= 1e-12 * mass_start, "gas mass of the ICs")

    b = budget(read_energy(os.path.join(out, "energy.txt")), 5.0 / 3.0, read_sources(log))
    sel = b["a"] >= 2 * A_BEGIN
    li = np.abs(b["R"][sel]) / b["aW"][sel]
    c.figure(f"Layzer-Irvine: largest |R| / (a |W_s|) {li.max():.2e} from a = 0.04, "
             f"{li[-1]:.2e} at a = {b['a'][-1]:.3g} ({len(b['a'])} entries)")
    c.check(li.max() <= 1e-2, f"Layzer-Irvine residual {li.max():.2e} <= 1e-2 of a |W_s|")

    rho_bar = mass_start / box ** 3
    ratio = u / (u_start * (A_BEGIN / a) ** 2 * (rho / rho_bar) ** (2.0 / 3.0))
    p1, p50, p99 = np.percentile(ratio, [1, 50, 99])
    c.figure(f"u / u_adiabat: median {p50:.4f}, 1st-99th percentile {p1:.4f}-{p99:.4f}")
    c.check(abs(p50 - 1) <= 0.02, f"median u / u_adiabat {p50:.4f} within 2 % of 1")
    c.check(abs(p1 - 1) <= 0.1 and abs(p99 - 1) <= 0.1,
            f"1st / 99th percentiles {p1:.4f} / {p99:.4f} within 10 %")

    pk = {t: power_spectrum(x[t], box, ngrid=32, shot_noise=False) for t in (0, 1)}
    q = pk[0]["pk"][:3] / pk[1]["pk"][:3]
    c.figure("P_gas / P_dm at k / k_f = " + ", ".join(
        f"{k:.2f}: {v:.4f}" for k, v in zip(pk[0]["k"][:3] / pk[0]["k_fundamental"], q)))
    c.check(bool(np.all(np.abs(q - 1) <= 0.03)), "P_gas / P_dm within 3 % in the lowest 3 bins")
    c.check("ENTROPY SWITCH totals" in r.stdout, "the entropy switch reports its totals")
    c.finish()


if __name__ == "__main__":
    main()
