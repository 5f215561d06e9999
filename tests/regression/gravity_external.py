#!/usr/bin/env python3
"""Regression: static external fields (scene options) act as their formulas say.

Cases (--case):

* ``uniform_mfm``: a uniform gas at rest (8^3 cubic lattice, periodic unit box, gamma 5/3,
  u = 1) in a constant field ExternalAcceleration (0.3, -0.2, 0.1), MFM (build/mfm), to t = 1.
  Asserted: u unchanged to round-off over all steps, max |u / u0 - 1| <= 1e-10 (the gravity
  kick changes E by exactly the kinetic-energy change, numerics.md 6.4; the pressure forces of
  a uniform lattice cancel), and every velocity equal to g t within 1e-10 |g| t (a uniform
  field accelerates every particle alike).
* ``orbits``: test particles (type 1, no self-gravity) on circular orbits of radius 0.5, 1 and
  2 about the centre (0.1, -0.2, 0.3) of a point mass (softening 0.05), a Hernquist (1990)
  sphere (M = 1, a = 0.5) and an NFW halo (M_200 = 1, r_s = 0.4, c = 5), with the circular
  speeds v_c^2 = G M(<r) r^2 / (r^2 + eps^2)^(3/2) (point mass) or G M(<r) / r computed here
  from the enclosed-mass formulas, for two orbits of the outer particle. Asserted: each radius
  stays within 1e-3 of its start (only the right force keeps the orbit circular; leapfrog with
  dt / T < 1e-3 keeps it within ~1e-5), and E_total of energy.txt (kinetic + the external
  potential energy) is conserved to 1e-4.
* ``frozen``: 100 dark-matter (type 1) and 100 star (type 4) particles at rest in a constant
  field g = (0, -1, 0), open box, to t = 1: with FrozenParticleIDMin 1 / FrozenParticleIDMax 50
  the particles with IDs 1..50 keep their positions bit for bit and zero velocity, and every
  other one is at x0 + g t^2 / 2 within 1e-12; with FrozenParticleType 1 all type-1 particles
  stay and all type-4 particles fall.
"""

from __future__ import annotations

import math
import os

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

G_CONST = (0.3, -0.2, 0.1)
CENTRE = np.array([0.1, -0.2, 0.3])
RADII = np.array([0.5, 1.0, 2.0])


def uniform_mfm(args, work: str, c: Checker) -> None:
    from gadfly_ics import ICs, write_ics
    from gadfly_ics.ictypes import gas_fields
    from gadfly_ics.lattice import cubic_lattice
    n = 8
    pos = cubic_lattice([n, n, n], [1.0 / n] * 3)
    ic = os.path.join(work, "uniform")
    write_ics(ICs(dim=3, box=[1.0, 1.0, 1.0], particles={0: gas_fields(pos, 1.0 / n ** 3, 1.0)}), ic)
    out = os.path.join(work, "output")
    t_end = 1.0
    param = write_params(os.path.join(work, "uniform.param"), {
        "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": t_end,
        "TimeBetSnapshot": t_end, "TimeOfFirstSnapshot": 0.0, "MaxSizeTimestep": 0.005,
        "ExternalAcceleration": list(G_CONST), "GravityConstantInternal": 1.0})
    r = Runner(args).run_ok(2, [param], work, log=os.path.join(work, "gadfly.log"))
    steps = r.stdout.count("\nStep ")
    with h5py.File(os.path.join(out, "snapshot_001.hdf5"), "r") as f:
        t = float(f["Header"].attrs["Time"])
        u = f["PartType0/InternalEnergy"][:]
        v = f["PartType0/Velocities"][:]
    du = float(np.max(np.abs(u - 1.0)))
    c.check(du <= 1e-10, f"max |u / u0 - 1| = {du:.2e} <= 1e-10 after {steps} steps")
    g = np.array(G_CONST)
    dv = float(np.max(np.abs(v - g * t))) / (np.linalg.norm(g) * t)
    c.check(t == t_end and dv <= 1e-10, f"max |v - g t| / (|g| t) = {dv:.2e} <= 1e-10 at t = {t}")
    c.figure(f"uniform gas in a constant field, MFM: {steps} steps, du/u {du:.2e}, dv {dv:.2e}")


def enclosed(kind: str, r: np.ndarray) -> np.ndarray:
    if kind == "point":
        return np.ones_like(r)
    if kind == "hernquist":
        return r ** 2 / (r + 0.5) ** 2
    m = lambda x: np.log1p(x) - x / (1 + x)  # NFW
    return m(r / 0.4) / m(5.0)


def orbits(args, work: str, c: Checker) -> None:
    from gadfly_ics import ICs, write_ics
    from gadfly_ics.ictypes import collisionless_fields
    # Circular orbits in three planes, tangential velocities.
    pos = np.array([[RADII[0], 0, 0], [0, RADII[1], 0], [0, 0, RADII[2]]]) + CENTRE
    tangent = np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]], dtype=float)
    settings = {"point": {"ExternalPotentialType": 1, "ExternalPotentialMass": 1.0,
                          "ExternalPotentialSoftening": 0.05},
                "hernquist": {"ExternalPotentialType": 2, "ExternalPotentialMass": 1.0,
                              "ExternalPotentialScaleRadius": 0.5},
                "nfw": {"ExternalPotentialType": 3, "ExternalPotentialMass": 1.0,
                        "ExternalPotentialScaleRadius": 0.4,
                        "ExternalPotentialConcentration": 5.0}}
    runner = Runner(args)
    for kind, keys in settings.items():
        d = os.path.join(work, kind)
        os.makedirs(d)
        m_enc = enclosed(kind, RADII)
        eps2 = 0.05 ** 2 if kind == "point" else 0.0
        vc = np.sqrt(m_enc * RADII ** 2 / (RADII ** 2 + eps2) ** 1.5)
        ic = os.path.join(d, "orbits")
        write_ics(ICs(dim=3, box=[0, 0, 0], particles={
            1: collisionless_fields(pos, 1e-6, tangent * vc[:, None])}), ic)
        t_end = float(2 * 2 * math.pi * RADII[2] / vc[2])
        out = os.path.join(d, "output")
        param = write_params(os.path.join(d, "orbits.param"), {
            "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": t_end,
            "TimeBetSnapshot": t_end, "TimeOfFirstSnapshot": 0.0,
            "TimeBetStatistics": t_end / 20, "MaxSizeTimestep": float(1e-3 * 2 * math.pi * RADII[0] / vc[0]),
            "ExternalPotentialCentre": list(CENTRE), "GravityConstantInternal": 1.0,
            "BoxSize": 0.0, **keys})  # 0 = open boundaries, as GADGET-4 files of isolated runs
        runner.run_ok(1, [param], d, log=os.path.join(d, "gadfly.log"))
        with h5py.File(os.path.join(out, "snapshot_001.hdf5"), "r") as f:
            order = np.argsort(f["PartType1/ParticleIDs"][:])
            x = f["PartType1/Coordinates"][:][order]
        r = np.linalg.norm(x - CENTRE, axis=1)
        for k in range(3):
            c.check(abs(r[k] / RADII[k] - 1) <= 1e-3,
                    f"{kind}: orbit r = {RADII[k]:g} -> {r[k]:.6f} after t = {t_end:.3g}")
        e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
        de = float(np.max(np.abs(e[:, 1] - e[0, 1])) / abs(e[0, 1]))
        c.check(e[0, 8] < 0 and de <= 1e-4, f"{kind}: E_total conserved to {de:.2e} <= 1e-4 "
                                            f"(E_potential(0) = {e[0, 8]:.4g} < 0)")


def frozen(args, work: str, c: Checker) -> None:
    from gadfly_ics import ICs, write_ics
    from gadfly_ics.ictypes import collisionless_fields
    rng = np.random.default_rng(4)
    x1, x4 = rng.random((100, 3)), rng.random((100, 3))
    ic = os.path.join(work, "frozen")
    write_ics(ICs(dim=3, box=[0, 0, 0], particles={1: collisionless_fields(x1, 0.01),
                                                   4: collisionless_fields(x4, 0.01)}), ic)
    runner = Runner(args)
    g = np.array([0.0, -1.0, 0.0])
    for name, keys in (("ids", {"FrozenParticleIDMin": 1, "FrozenParticleIDMax": 50}),
                       ("type", {"FrozenParticleType": 1})):
        d = os.path.join(work, name)
        os.makedirs(d)
        out = os.path.join(d, "output")
        param = write_params(os.path.join(d, "frozen.param"), {
            "InitCondFile": ic, "OutputDir": out, "TimeBegin": 0.0, "TimeMax": 1.0,
            "TimeBetSnapshot": 1.0, "TimeOfFirstSnapshot": 0.0, "MaxSizeTimestep": 0.01,
            "ExternalAcceleration": list(g), **keys})
        r = runner.run_ok(2, [param], d, log=os.path.join(d, "gadfly.log"))
        c.check("FROZEN:" in r.stdout, f"{name}: the FROZEN line is printed")
        with h5py.File(os.path.join(out, "snapshot_000.hdf5"), "r") as f0, \
                h5py.File(os.path.join(out, "snapshot_001.hdf5"), "r") as f1:
            for t in (1, 4):
                o0 = np.argsort(f0[f"PartType{t}/ParticleIDs"][:])
                o1 = np.argsort(f1[f"PartType{t}/ParticleIDs"][:])
                ids = f0[f"PartType{t}/ParticleIDs"][:][o0]
                p0 = f0[f"PartType{t}/Coordinates"][:][o0]
                p1 = f1[f"PartType{t}/Coordinates"][:][o1]
                v1 = f1[f"PartType{t}/Velocities"][:][o1]
                held = ids <= 50 if name == "ids" else np.full(len(ids), t == 1)
                if held.any():
                    c.check(np.array_equal(p0[held], p1[held]) and not v1[held].any(),
                            f"{name}: {int(held.sum())} type-{t} particles held fixed, v = 0")
                if (~held).any():
                    err = float(np.max(np.abs(p1[~held] - (p0[~held] + 0.5 * g))))
                    c.check(err <= 1e-12, f"{name}: {int((~held).sum())} type-{t} particles fell "
                                          f"to x0 + g t^2/2 within {err:.1e}")


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--case", choices=["uniform_mfm", "orbits", "frozen"], required=True)
    args = ap.parse_args()
    setup_paths(args.source_dir)
    work = fresh_dir(args.workdir)
    c = Checker(f"external field, {args.case}")
    {"uniform_mfm": uniform_mfm, "orbits": orbits, "frozen": frozen}[args.case](args, work, c)
    c.finish()


if __name__ == "__main__":
    main()
