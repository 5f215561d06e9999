#!/usr/bin/env python3
"""Regression: GADGET legacy binary ICs (ICFormat 1 and 2) start the same run as HDF5 ICs.

A small cosmological box (``gadfly_ics.cosmo.cosmo_ics(n=8, gas=True)``: 8^3 gas and 8^3 dark
matter, 2LPT at z = 49) is written as GADGET-flavour HDF5 (ICFormat 3, ``write_cosmo_ics``) and
with ``gadfly_ics.gadget_binary.write_gadget_binary`` in double precision as

  fmt1          format 1, one file, GADGET-2 header, this machine's byte order, 32-bit IDs
  fmt2          format 2, one file, GADGET-2 header
  fmt1-2files   format 1, a set of two files <base>.0, <base>.1, big-endian, 64-bit IDs
  fmt2-gadget4  format 2, GADGET-4's 192-byte header, little-endian, all masses in MASS

(the uniform masses go to the header's massarr except in the last, as GADGET does). gadfly runs
each on --np ranks with ComovingIntegrationOn 1 and TimeOfFirstSnapshot = TimeBegin = a_start,
so it writes a snapshot at the start (snapshot_000, before the first step), and TimeMax = 1.001
a_start (a comoving run refuses TimeMax = TimeBegin), which adds the final snapshot_001 a few
steps later. Asserted: every run exits 0 and reads the expected number of files; every binary
run's snapshot_000 holds, for every type, exactly the Coordinates, Velocities, Masses,
ParticleIDs and (gas) InternalEnergy of the HDF5 run's, bit for bit; every other dataset of
snapshot_000 (Density, SmoothingLength, ... computed from them), and every dataset of
snapshot_001 are identical too; and Header Time, Redshift, BoxSize and NumPart_Total agree.
"""

from __future__ import annotations

import os

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

REQUIRED = ("Coordinates", "Velocities", "Masses", "ParticleIDs")
HEADER = ("Time", "Redshift", "BoxSize", "NumPart_Total")


def load(path: str):
    """{group/dataset: array sorted by ParticleIDs} and the compared header attributes."""
    data, header = {}, {}
    with h5py.File(path, "r") as f:
        for key in HEADER:
            header[key] = np.asarray(f["Header"].attrs[key])
        for name in sorted(f):
            if not name.startswith("PartType"):
                continue
            g = f[name]
            order = np.argsort(g["ParticleIDs"][:], kind="stable")
            for dname, dset in g.items():
                data[f"{name}/{dname}"] = dset[:][order]
    return data, header


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--n", type=int, default=8, help="particles per side and type (default 8)")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    from gadfly_ics.cosmo import cosmo_ics, write_cosmo_ics
    from gadfly_ics.gadget_binary import write_gadget_binary

    work = fresh_dir(args.workdir)
    ics = cosmo_ics(n=args.n, gas=True)
    a0 = float(ics.time)
    info = ics.info
    ic_dir = os.path.join(work, "ics")
    os.makedirs(ic_dir)
    # name -> (ICFormat, InitCondFile, files expected)
    cases = {"hdf5": (3, os.path.join(ic_dir, "box"), 1)}
    write_cosmo_ics(ics, cases["hdf5"][1])
    variants = {
        "fmt1": dict(fmt=1),
        "fmt2": dict(fmt=2),
        "fmt1-2files": dict(fmt=1, num_files=2, byteorder="big", id_bytes=8),
        "fmt2-gadget4": dict(fmt=2, header="gadget4", byteorder="little", mass_table=False),
    }
    for name, kw in variants.items():
        base = os.path.join(ic_dir, name)
        paths = write_gadget_binary(ics, base, float_bytes=8, **kw)
        cases[name] = (kw["fmt"], base, len(paths))

    runner = Runner(args)
    c = Checker(f"binary ICs (ICFormat 1, 2) = HDF5 ICs, {args.np} rank(s)")
    snaps = {}
    for name, (fmt, ic, nfiles) in cases.items():
        run_dir = fresh_dir(os.path.join(work, name))
        out = os.path.join(run_dir, "output")
        param = write_params(os.path.join(run_dir, "run.param"), {
            "InitCondFile": ic, "ICFormat": fmt, "OutputDir": out, "SnapshotFileBase": "snapshot",
            "ComovingIntegrationOn": 1, "TimeBegin": a0, "TimeMax": 1.001 * a0,
            "TimeOfFirstSnapshot": a0, "TimeBetSnapshot": 2.0,
            "Omega0": float(info["Omega0"]), "OmegaLambda": float(info["OmegaLambda"]),
            "OmegaBaryon": float(info["OmegaBaryon"]), "HubbleParam": float(info["HubbleParam"]),
            "DesNumNgb": 32, "MaxNumNgbDeviation": 0.05})
        r = runner.run(args.np, [param], run_dir, log=os.path.join(run_dir, "gadfly.log"))
        if not c.check(r.returncode == 0, f"{name}: ICFormat {fmt}, exit status {r.returncode}"):
            print("\n".join((r.stdout + r.stderr).splitlines()[-15:]))
            continue
        readic = [l for l in r.stdout.splitlines() if l.startswith("READIC:")]
        c.check(any(f"READIC: {nfiles} file(s)" in l for l in readic),
                f"{name}: read {nfiles} file(s): {readic}")
        files = sorted(os.listdir(out)) if os.path.isdir(out) else []
        written = [f for f in files if f.startswith("snapshot_")]
        if c.check(written == ["snapshot_000.hdf5", "snapshot_001.hdf5"],
                   f"{name}: snapshots {written}"):
            snaps[name] = [load(os.path.join(out, f)) for f in written]

    if "hdf5" not in snaps:
        c.finish()
    (ref, ref_header), (ref_end, _) = snaps["hdf5"]
    n_total = sum(len(v) for k, v in ref.items() if k.endswith("/ParticleIDs"))
    c.figure(f"{n_total} particles, {len(ref)} datasets in the HDF5 run's snapshot at a = {a0:.6g}")
    required = [k for k in ref if k.split("/")[1] in REQUIRED] + ["PartType0/InternalEnergy"]
    c.check(len(required) == 9 and all(k in ref for k in required),
            f"the HDF5 snapshot holds {sorted(required)}")
    for name, ((data, header), (end, _)) in snaps.items():
        if name == "hdf5":
            continue
        same = [k for k in required if k in data and data[k].dtype == ref[k].dtype and
                data[k].shape == ref[k].shape and data[k].tobytes() == ref[k].tobytes()]
        c.check(len(same) == len(required),
                f"{name}: positions, velocities, masses, IDs, u identical to the HDF5 run "
                f"(differ: {sorted(set(required) - set(same))})")
        others = [k for k in ref if k not in required]
        differ = [k for k in others if k not in data or data[k].tobytes() != ref[k].tobytes()]
        c.check(not differ and set(data) == set(ref),
                f"{name}: the other {len(others)} datasets of snapshot_000 identical too "
                f"(differ: {differ})")
        differ = [k for k in ref_end if k not in end or end[k].tobytes() != ref_end[k].tobytes()]
        c.check(not differ and set(end) == set(ref_end),
                f"{name}: snapshot_001 (after the first steps) identical (differ: {differ})")
        bad = [k for k in HEADER if not np.array_equal(header[k], ref_header[k])]
        c.check(not bad, f"{name}: Header {', '.join(HEADER)} identical (differ: {bad})")
    c.finish()


if __name__ == "__main__":
    main()
