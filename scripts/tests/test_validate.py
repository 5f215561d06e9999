"""gadfly_py.validate flags files that break the GADGET profile (docs/formats.md 1.9)."""

import h5py
import numpy as np

from gadfly_ics import lattice_ics, write_ics
from gadfly_py.validate import check_snapshot


def test_conforming_file_passes(tmp_path):
    (path,) = write_ics(lattice_ics(dim=3, n=4), str(tmp_path / "ok"))
    assert check_snapshot(path) == []


def test_broken_file_is_flagged(tmp_path):
    (path,) = write_ics(lattice_ics(dim=3, n=4), str(tmp_path / "bad"))
    with h5py.File(path, "r+") as f:
        h = f["Header"]
        h.attrs["Code"] = "gadfly"  # variable-length string, and Code is reserved for SWIFT
        del h.attrs["BoxSize"]
        h.attrs["BoxSize"] = np.array([1.0, 1.0, 1.0])  # [3] is SWIFT, not GADGET profile
        ids = f["PartType0/ParticleIDs"]
        ids[1] = ids[0]
        f.create_group("PartType3")
        f.create_group("Units")
    problems = "\n".join(check_snapshot(path))
    for needle in ("Header/Code present", "variable-length string", "BoxSize has shape",
                   "duplicate ParticleIDs", "PartType3 present", "/Units"):
        assert needle in problems, needle
