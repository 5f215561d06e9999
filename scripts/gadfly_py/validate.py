"""Check HDF5 snapshots / ICs against the profiles of docs/formats.md 1.9.

``check_snapshot(path)`` returns a list of human-readable problems (empty = conforming) for
all files of a snapshot, including cross-file checks (unique IDs, totals).  Usable on ICs
from ``ics/make_ics.py`` and on snapshots written by the C++ code::

    python3 -m gadfly_py.validate output/snap_000 [--swift]
"""

from __future__ import annotations

import sys
from typing import List, Optional

import h5py
import numpy as np

from .snapshot import find_snapshot_files

__all__ = ["check_file", "check_snapshot"]

_FORBIDDEN_GROUPS = ("Units", "Policy", "Constants", "FOF", "Group", "Subhalo")
_GADGET_FLAGS = ("Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals", "Flag_Feedback",
                 "Flag_DoublePrecision", "Flag_IC_Info")


def _is_vlen_string(attr_id) -> bool:
    tid = attr_id.get_type()
    return isinstance(tid, h5py.h5t.TypeStringID) and tid.is_variable_str()


def _check_strings(obj, where: str, problems: List[str]) -> None:
    for key in obj.attrs:
        aid = h5py.h5a.open(obj.id, key.encode())
        if _is_vlen_string(aid):
            problems.append(f"{where}/{key}: variable-length string (write fixed-length ASCII)")


def _attr(h, key, problems, where, dtypes, shape):
    if key not in h.attrs:
        problems.append(f"{where}: missing Header/{key}")
        return None
    v = np.asarray(h.attrs[key])
    if dtypes is not None and v.dtype not in [np.dtype(d) for d in dtypes]:
        problems.append(f"{where}: Header/{key} has dtype {v.dtype}, expected one of {dtypes}")
    if shape is not None and v.shape not in shape:
        problems.append(f"{where}: Header/{key} has shape {v.shape}, expected {shape}")
    return v


def check_file(path: str, flavour: str = "gadget") -> List[str]:
    """Problems of one file with respect to the GADGET (or SWIFT-flavour) profile."""
    p: List[str] = []
    ntypes_ok = [(6,)] if flavour == "gadget" else [(6,), (7,)]
    scalar = [()] if flavour == "gadget" else [(1,)]
    with h5py.File(path, "r") as f:
        if "Header" not in f:
            return [f"{path}: no Header group"]
        h = f["Header"]
        this = _attr(h, "NumPart_ThisFile", p, path,
                     ["u4", "u8"] if flavour == "gadget" else ["i8", "u8", "i4", "u4"], ntypes_ok)
        _attr(h, "NumPart_Total", p, path, ["u4"] if flavour == "gadget" else ["u4", "u8"],
              ntypes_ok)
        _attr(h, "NumPart_Total_HighWord", p, path, ["u4"], ntypes_ok)
        _attr(h, "MassTable", p, path, ["f8"], ntypes_ok)
        _attr(h, "Flag_Entropy_ICs", p, path, ["u4"], ntypes_ok)
        for key in ("Time", "Redshift"):
            _attr(h, key, p, path, ["f8"], scalar)
        _attr(h, "BoxSize", p, path, ["f8"], [()] if flavour == "gadget" else [(), (3,)])
        _attr(h, "NumFilesPerSnapshot", p, path, ["i4"], scalar)
        if flavour == "gadget":
            for key in _GADGET_FLAGS:
                _attr(h, key, p, path, ["i4"], [()])
        if "Code" in h.attrs:
            p.append(f"{path}: Header/Code present (only full SWIFT-profile files may have it)")
        for g in _FORBIDDEN_GROUPS:
            if g in f:
                p.append(f"{path}: root group /{g} must not be in a snapshot or ICs")
        for g in ("Header", "Parameters", "Config"):
            if g in f:
                _check_strings(f[g], f"{path}:/{g}", p)
        if "Config" in f and any(k in f["Config"].attrs for k in ("VORONOI", "AMR")):
            p.append(f"{path}: /Config contains VORONOI or AMR (selects AREPO readers)")
        if this is None:
            return p
        this = this.astype(np.int64)
        box = np.atleast_1d(np.asarray(h.attrs.get("BoxSize", 0.0), dtype=np.float64))
        if "Parameters" in f and "BoxSize" in f["Parameters"].attrs:
            pb = np.atleast_1d(np.asarray(f["Parameters"].attrs["BoxSize"], dtype=np.float64))
            if pb.size != 1 and "Code_Name" in h.attrs:
                # yt merges /Parameters over the header and needs a scalar BoxSize there.
                p.append(f"{path}: /Parameters/BoxSize has {pb.size} values; yt needs a scalar "
                         "(the three sides belong in /Parameters/BoxSizeSides)")
            if "BoxSizeSides" in f["Parameters"].attrs:
                pb = np.atleast_1d(np.asarray(f["Parameters"].attrs["BoxSizeSides"],
                                              dtype=np.float64))
            if pb.size == 3:
                if box.size == 1 and not np.isclose(box[0], pb.max()):
                    p.append(f"{path}: Header/BoxSize {box[0]} is not the largest side of "
                             f"/Parameters/BoxSize {pb}")
                box = pb
        box = np.full(3, box[0]) if box.size == 1 else box
        for name in f:
            if name.startswith("PartType"):
                t = int(name[8:])
                if t >= len(this) or this[t] == 0:
                    p.append(f"{path}: group {name} present but NumPart_ThisFile says 0")
        for t in range(len(this)):
            g = f"PartType{t}"
            if this[t] == 0:
                continue
            if g not in f:
                p.append(f"{path}: NumPart_ThisFile[{t}] = {this[t]} but no group {g}")
                continue
            grp, n = f[g], int(this[t])
            need = {"Coordinates": (n, 3), "Velocities": (n, 3), "ParticleIDs": (n,),
                    "Masses": (n,)}
            if t == 0:
                need["InternalEnergy"] = (n,)
            for dname, shape in need.items():
                if dname not in grp:
                    p.append(f"{path}: {g}/{dname} missing")
                elif grp[dname].shape != shape:
                    p.append(f"{path}: {g}/{dname} shape {grp[dname].shape}, expected {shape}")
            if "ParticleIDs" in grp and grp["ParticleIDs"].dtype != np.uint64:
                p.append(f"{path}: {g}/ParticleIDs dtype {grp['ParticleIDs'].dtype}, want uint64")
            for dname in ("Coordinates", "Velocities", "Masses", "InternalEnergy"):
                if dname in grp and grp[dname].dtype.kind != "f":
                    p.append(f"{path}: {g}/{dname} is not floating point")
            if "Coordinates" in grp and np.all(box > 0):
                x = grp["Coordinates"][...]
                if np.any(x < 0) or np.any(x >= box):
                    p.append(f"{path}: {g}/Coordinates outside [0, BoxSize)")
    return p


def check_snapshot(path: str, flavour: str = "gadget") -> List[str]:
    """Problems of all files of a snapshot/ICs plus cross-file consistency."""
    files = find_snapshot_files(path)
    problems: List[str] = []
    sums, ids = None, []
    for fp in files:
        problems += check_file(fp, flavour)
        with h5py.File(fp, "r") as f:
            h = f["Header"].attrs
            if int(np.asarray(h.get("NumFilesPerSnapshot", 1)).ravel()[0]) != len(files):
                problems.append(f"{fp}: NumFilesPerSnapshot differs from the number of files")
            this = np.asarray(h["NumPart_ThisFile"], dtype=np.int64)
            sums = this if sums is None else sums + this
            for name in f:
                if name.startswith("PartType") and "ParticleIDs" in f[name]:
                    ids.append(f[name]["ParticleIDs"][...].astype(np.int64))
    with h5py.File(files[0], "r") as f:
        h = f["Header"].attrs
        total = np.asarray(h["NumPart_Total"], dtype=np.int64)
        if "NumPart_Total_HighWord" in h:
            total = total + (np.asarray(h["NumPart_Total_HighWord"], dtype=np.int64) << 32)
    if sums is not None and (total.shape != sums.shape or np.any(total != sums)):
        problems.append(f"NumPart_Total {total} != sum of NumPart_ThisFile {sums}")
    if ids:
        allids = np.concatenate(ids)
        if len(np.unique(allids)) != len(allids):
            problems.append("duplicate ParticleIDs")
        if np.any(allids <= 0):
            problems.append("ParticleIDs must be >= 1")
    return problems


def main(argv: Optional[List[str]] = None) -> int:
    """``python3 -m gadfly_py.validate PATH [--swift]``: print problems, exit 1 if any."""
    argv = sys.argv[1:] if argv is None else argv
    flavour = "swift" if "--swift" in argv else "gadget"
    paths = [a for a in argv if a != "--swift"]
    bad = 0
    for path in paths:
        problems = check_snapshot(path, flavour)
        print(f"{path}: {'OK' if not problems else f'{len(problems)} problem(s)'}")
        for q in problems:
            print("  " + q)
        bad += bool(problems)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
