#!/usr/bin/env python3
"""Format tests: gadfly snapshots load unmodified in yt, pynbody and h5py (formats.md 1.5-1.9).

Cases (--case):

  plummer     isolated Plummer clump (2000 gas particles, BoxSize 0), 2 ranks, TimeBegin =
              TimeMax = 0.25
  lattice     periodic 12^3 gas lattice in a box of side 3, 2 ranks, TimeBegin = TimeMax = 0.25
  multifile   the isolated Plummer clump with NumFilesPerSnapshot 3 on 3 ranks
  outputlist  an 8^3 lattice run from 0 to 0.8 with OutputListOn 1 and a list file

Asserted for plummer / lattice / multifile:

* h5py, the GADGET profile of formats.md 1.9: gadfly_py.validate finds no problem; Header
  arrays have six entries; Header/BoxSize is a scalar (0 when isolated, the side otherwise); no
  Header/Code attribute; /Parameters and /Config groups exist; no Units/Policy/Constants/FOF/
  Group/Subhalo group; OmegaLambda = 0 in Header and /Parameters (non-comoving run);
* yt: ``yt.load`` (isolated: with bounding_box) returns a GadgetHDF5Dataset with the right
  domain (the box, or the bounding box), periodicity, current_time = Header/Time in code_time,
  not cosmological, the right particle count, and ("PartType0", "Density") equal to the file's
  Density per particle ID to 1e-15 relative (the same float64 values, at most one rounding in a
  unit conversion that is the identity);
* pynbody: ``pynbody.load`` returns a GadgetHDFSnap with the right number of gas particles,
  ``rho`` equal to the file's Density per ID (``iord``) to 1e-15 relative, carrying the unit
  UnitMass_in_g / UnitLength_in_cm^3 from /Parameters (to 1e-10 relative: pynbody stores unit
  factors in decimal-rounded form), and properties["boxsize"] a single length (the box side in
  UnitLength_in_cm, 0 when isolated; 1e-10 relative for the same reason);
* multifile also: exactly the files snapdir_000/snapshot_000.{0,1,2}.hdf5 exist (no single-file
  snapshot), each with NumFilesPerSnapshot 3, and gadfly_py and yt (loading the .0 file) read
  back the total particle count with every ID once; pynbody (``snapdir_000/snapshot_000``) too.

Asserted for outputlist: snapshots 000..003 exist and no more, at Header/Time exactly 0.1,
0.35, 0.6 (the listed times, as parsed from the list file, which has comments and a flag
column) and 0.8 (the final snapshot at TimeMax, GADGET-2 style); every snapshot holds Density.
"""

from __future__ import annotations

import glob
import os
import shutil
import sys
import traceback
import warnings

import h5py
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "regression"))
from gadfly_testlib import (Checker, Runner, base_params, common_parser, fresh_dir,  # noqa: E402
                            max_rel_diff, setup_paths, sorted_by_id, write_params)

TIME = 0.25
LATTICE_BOX = 3.0
N_PLUMMER = 2000


def file_profile(c: Checker, path: str, tag: str, periodic_side: float) -> None:
    """h5py checks of one snapshot file against formats.md 1.9."""
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        for key in ("NumPart_ThisFile", "NumPart_Total", "NumPart_Total_HighWord", "MassTable",
                    "Flag_Entropy_ICs"):
            shape = np.shape(h[key]) if key in h else None
            c.check(shape == (6,), f"{tag}: Header/{key} has six entries (shape {shape})")
        box = h.get("BoxSize")
        c.check(box is not None and np.shape(box) == () and float(box) == periodic_side,
                f"{tag}: Header/BoxSize is the scalar {periodic_side} (got {box!r})")
        c.check("Code" not in h, f"{tag}: no Header/Code attribute")
        c.check("Parameters" in f and "Config" in f, f"{tag}: /Parameters and /Config groups")
        bad = [g for g in ("Units", "Policy", "Constants", "FOF", "Group", "Subhalo") if g in f]
        c.check(not bad, f"{tag}: no Units/Policy/Constants/FOF/Group/Subhalo group ({bad})")
        ol_h = float(h.get("OmegaLambda", np.nan))
        ol_p = float(f["Parameters"].attrs.get("OmegaLambda", np.nan)) if "Parameters" in f else np.nan
        c.check(ol_h == 0 and ol_p == 0, f"{tag}: OmegaLambda = 0 in Header ({ol_h}) and "
                                         f"/Parameters ({ol_p})")


def check_h5py(c: Checker, snap_path: str, files, periodic_side: float) -> None:
    from gadfly_py.validate import check_snapshot
    problems = check_snapshot(snap_path)
    c.check(not problems, f"h5py: gadfly_py.validate finds no problem {problems}")
    for fp in files:
        file_profile(c, fp, f"h5py {os.path.basename(fp)}", periodic_side)


class Diagnostic(Checker):
    """A Checker whose results are printed but never counted."""

    def __init__(self):
        super().__init__("diagnostic")

    def check(self, ok: bool, what: str) -> bool:
        print(f"    diagnostic [{'ok' if ok else 'FAIL'}] {what}")
        return bool(ok)

    def figure(self, what: str) -> None:
        print(f"    diagnostic measured: {what}")


def check_yt(c: Checker, load_path: str, n_gas: int, ref_ids, ref_rho, time: float,
             periodic_side: float, bbox=None, diagnose: bool = True) -> None:
    import yt
    yt.set_log_level(40)
    try:
        kw = {"bounding_box": bbox} if bbox is not None else {}
        ds = yt.load(load_path, **kw)
    except Exception as e:  # report, do not stop the other checks
        c.check(False, f"yt: yt.load({os.path.basename(load_path)}"
                       f"{', bounding_box' if bbox is not None else ''}) raised "
                       f"{type(e).__name__}: {e}")
        traceback.print_exc(limit=3)
        if diagnose:
            # Rerun the remaining yt checks on a copy whose /Parameters/BoxSize is a scalar, to
            # show whether that attribute alone breaks yt (the failure above stays a failure).
            copy = os.path.join(os.path.dirname(load_path), "..", "diag_scalar_boxsize.hdf5")
            shutil.copyfile(load_path, copy)
            with h5py.File(copy, "r+") as f:
                if "BoxSize" in f["Parameters"].attrs:
                    sides = np.atleast_1d(f["Parameters"].attrs["BoxSize"])
                    f["Parameters"].attrs["BoxSize"] = float(np.max(sides))
            print("  diagnostic: the same yt checks on a copy with a scalar /Parameters/BoxSize "
                  "(not counted):")
            check_yt(Diagnostic(), copy, n_gas, ref_ids, ref_rho, time, periodic_side, bbox,
                     diagnose=False)
        return
    c.check(type(ds).__name__ == "GadgetHDF5Dataset",
            f"yt: loaded as {type(ds).__name__} (expected GadgetHDF5Dataset)")
    le = ds.domain_left_edge.to("code_length").d
    re_ = ds.domain_right_edge.to("code_length").d
    if bbox is None:
        want_le, want_re = np.zeros(3), np.full(3, periodic_side)
    else:
        want_le, want_re = np.array(bbox)[:, 0], np.array(bbox)[:, 1]
    c.check(np.allclose(le, want_le, rtol=0, atol=1e-12) and np.allclose(re_, want_re, rtol=1e-12),
            f"yt: domain [{le}, {re_}] == [{want_le}, {want_re}] code_length")
    want_periodic = (bbox is None,) * 3
    c.check(tuple(bool(p) for p in ds.periodicity) == want_periodic,
            f"yt: periodicity {tuple(ds.periodicity)} == {want_periodic}")
    t = float(ds.current_time.to("code_time").d)
    c.check(abs(t - time) <= 1e-12 * max(time, 1), f"yt: current_time {t} code_time == {time}")
    c.check(not ds.cosmological_simulation, "yt: not a cosmological simulation")
    counts = ds.particle_type_counts
    c.check(int(counts.get("PartType0", -1)) == n_gas,
            f"yt: particle_type_counts PartType0 = {counts.get('PartType0')} == {n_gas}")
    ad = ds.all_data()
    rho = ad["PartType0", "Density"]
    ids = ad["PartType0", "ParticleIDs"].d.astype(np.uint64)
    c.check(str(rho.units) == "code_mass/code_length**3",
            f"yt: Density in {rho.units} (code_mass/code_length**3)")
    ids, rho = sorted_by_id(ids, rho.to("code_mass/code_length**3").d)
    same = len(ids) == len(ref_ids) and np.array_equal(ids, ref_ids)
    c.check(same, f"yt: {len(ids)} PartType0 IDs, the same as the file's")
    if same:
        d = max_rel_diff(rho, ref_rho)
        c.figure(f"yt: max rel diff of PartType0/Density vs file {d:.2e}")
        c.check(d <= 1e-15, f"yt: Density equals the file's ({d:.2e} <= 1e-15)")


def check_pynbody(c: Checker, load_path: str, n_gas: int, ref_ids, ref_rho, params,
                  periodic_side: float) -> None:
    import pynbody
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            s = pynbody.load(load_path)
            rho = s.gas["rho"]
            iord = np.asarray(s.gas["iord"]).astype(np.uint64)
    except Exception as e:
        c.check(False, f"pynbody: load({os.path.basename(load_path)}) / gas['rho'] raised "
                       f"{type(e).__name__}: {e}")
        traceback.print_exc(limit=3)
        return
    c.check(type(s).__name__ == "GadgetHDFSnap",
            f"pynbody: loaded as {type(s).__name__} (expected GadgetHDFSnap)")
    c.check(len(s.gas) == n_gas, f"pynbody: {len(s.gas)} gas particles == {n_gas}")
    L, M = float(params["UnitLength_in_cm"]), float(params["UnitMass_in_g"])
    unit = float(rho.units.in_units("g cm**-3"))
    want = M / L ** 3
    c.check(abs(unit / want - 1) < 1e-10, f"pynbody: rho unit {unit:.6e} g/cm^3 == "
                                          f"UnitMass/UnitLength^3 = {want:.6e}")
    ids, vals = sorted_by_id(iord, np.asarray(rho))
    same = len(ids) == len(ref_ids) and np.array_equal(ids, ref_ids)
    c.check(same, f"pynbody: iord holds the file's {len(ref_ids)} IDs")
    if same:
        d = max_rel_diff(vals, ref_rho)
        c.figure(f"pynbody: max rel diff of rho vs file Density {d:.2e}")
        c.check(d <= 1e-15, f"pynbody: rho equals the file's Density ({d:.2e} <= 1e-15)")
    box = s.properties.get("boxsize")
    try:
        box_cm = float(box.in_units("cm"))
        ok = abs(box_cm - periodic_side * L) <= 1e-10 * max(periodic_side * L, 1)
    except Exception as e:  # e.g. an array of units instead of one unit
        box_cm, ok = f"{type(box).__name__} {box!r} ({type(e).__name__})", False
    c.check(ok, f"pynbody: properties['boxsize'] is one length = {periodic_side} x "
                f"UnitLength_in_cm (got {box_cm})")


def run_density(args, work: str, ic_maker, np_: int, **extra):
    ic = os.path.join(work, "ics")
    ic_maker(ic)
    out = os.path.join(work, "output")
    p = base_params(ic, out, TimeBegin=TIME, TimeMax=TIME, TimeOfFirstSnapshot=TIME, **extra)
    param = write_params(os.path.join(work, "run.param"), p)
    Runner(args).run_ok(np_, [param], work, log=os.path.join(work, "gadfly.log"))
    return out


def reference(files):
    """IDs and Density of the gas, over all files, sorted by ID; the /Parameters attributes."""
    ids, rho = [], []
    for fp in files:
        with h5py.File(fp, "r") as f:
            if "PartType0" in f:
                ids.append(f["PartType0/ParticleIDs"][:])
                rho.append(f["PartType0/Density"][:])
            params = {k: v for k, v in f["Parameters"].attrs.items()}
    ids, rho = sorted_by_id(np.concatenate(ids).astype(np.uint64), np.concatenate(rho))
    return ids, rho, params


def case_single(args, c: Checker, kind: str) -> None:
    from gadfly_ics import lattice_ics, plummer_ics, write_ics
    work = fresh_dir(args.workdir)
    if kind == "plummer":
        out = run_density(args, work, lambda p: write_ics(
            plummer_ics(npart=N_PLUMMER, method="random", seed=3), p), 2)
        n, side, bbox = N_PLUMMER, 0.0, [[-200.0, 200.0]] * 3
    else:
        out = run_density(args, work, lambda p: write_ics(
            lattice_ics(dim=3, n=12, box=LATTICE_BOX), p), 2)
        n, side, bbox = 12 ** 3, LATTICE_BOX, None
    path = os.path.join(out, "snapshot_000.hdf5")
    c.check(os.path.isfile(path), f"snapshot {path} written")
    ids, rho, params = reference([path])
    c.figure(f"{kind}: {len(ids)} gas particles, Density in [{rho.min():.4g}, {rho.max():.4g}], "
             f"Header/BoxSize {side}, /Parameters/BoxSize {params.get('BoxSize')}")
    check_h5py(c, path, [path], side)
    check_yt(c, path, n, ids, rho, TIME, side, bbox)
    check_pynbody(c, path, n, ids, rho, params, side)


def case_multifile(args, c: Checker) -> None:
    from gadfly_ics import plummer_ics, write_ics
    from gadfly_py.snapshot import read_snapshot
    work = fresh_dir(args.workdir)
    out = run_density(args, work, lambda p: write_ics(
        plummer_ics(npart=N_PLUMMER, method="random", seed=3), p), 3, NumFilesPerSnapshot=3)
    files = [os.path.join(out, "snapdir_000", f"snapshot_000.{k}.hdf5") for k in range(3)]
    found = sorted(glob.glob(os.path.join(out, "snapdir_000", "*")))
    c.check(found == files, f"files in snapdir_000: {[os.path.basename(f) for f in found]}")
    c.check(not os.path.exists(os.path.join(out, "snapshot_000.hdf5")),
            "no single-file snapshot_000.hdf5 besides the snapdir")
    if not all(os.path.isfile(f) for f in files):
        return
    per_file = []
    for fp in files:
        with h5py.File(fp, "r") as f:
            nf = int(f["Header"].attrs["NumFilesPerSnapshot"])
            per_file.append(int(f["Header"].attrs["NumPart_ThisFile"][0]))
            c.check(nf == 3, f"{os.path.basename(fp)}: NumFilesPerSnapshot = {nf} == 3")
    c.figure(f"multifile: gas per file {per_file}, total {sum(per_file)}")
    c.check(sum(per_file) == N_PLUMMER and min(per_file) > 0,
            f"NumPart_ThisFile over the files {per_file} sums to {N_PLUMMER}, none empty")
    snap = read_snapshot(files[0])
    g_ids = np.sort(snap.gas["ParticleIDs"].astype(np.uint64))
    c.check(snap.num_files == 3 and len(g_ids) == N_PLUMMER and
            np.array_equal(g_ids, np.arange(1, N_PLUMMER + 1, dtype=np.uint64)),
            f"gadfly_py: {snap.num_files} files, {len(g_ids)} gas particles, IDs 1..{N_PLUMMER} once")
    ids, rho, params = reference(files)
    check_h5py(c, files[0], files, 0.0)
    check_yt(c, files[0], N_PLUMMER, ids, rho, TIME, 0.0, [[-200.0, 200.0]] * 3)
    check_pynbody(c, os.path.join(out, "snapdir_000", "snapshot_000"), N_PLUMMER, ids, rho,
                  params, 0.0)


def case_outputlist(args, c: Checker) -> None:
    from gadfly_ics import lattice_ics, write_ics
    work = fresh_dir(args.workdir)
    ic = os.path.join(work, "ics")
    write_ics(lattice_ics(dim=3, n=8), ic)
    listed = [0.1, 0.35, 0.6]
    t_max = 0.8
    lst = os.path.join(work, "outputs.txt")
    with open(lst, "w") as f:
        f.write("% output times of the format test\n0.1\n# a comment line\n0.35 1\n0.6   % last\n")
    out = os.path.join(work, "output")
    param = write_params(os.path.join(work, "run.param"), base_params(
        ic, out, TimeBegin=0.0, TimeMax=t_max, OutputListOn=1, OutputListFilename=lst,
        MaxSizeTimestep=0.05))
    Runner(args).run_ok(2, [param], work, log=os.path.join(work, "gadfly.log"))
    want = listed + [t_max]
    snaps = sorted(f for f in os.listdir(out) if f.startswith("snapshot"))
    names = [f"snapshot_{k:03d}.hdf5" for k in range(len(want))]
    c.check(snaps == names, f"snapshots {snaps} == {names}")
    times = []
    for k, name in enumerate(names):
        p = os.path.join(out, name)
        if not os.path.isfile(p):
            continue
        with h5py.File(p, "r") as f:
            t = float(f["Header"].attrs["Time"])
            times.append(t)
            c.check(t == want[k], f"{name}: Header/Time = {t!r} == {want[k]!r} exactly")
            c.check("PartType0/Density" in f, f"{name}: holds PartType0/Density")
    c.figure(f"outputlist: snapshot times {times}")


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--case", required=True, choices=("plummer", "lattice", "multifile",
                                                      "outputlist"))
    args = ap.parse_args()
    setup_paths(args.source_dir)
    c = Checker(f"formats, {args.case}")
    if args.case in ("plummer", "lattice"):
        case_single(args, c, args.case)
    elif args.case == "multifile":
        case_multifile(args, c)
    else:
        case_outputlist(args, c)
    c.finish()


if __name__ == "__main__":
    main()
