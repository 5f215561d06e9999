"""read_snapshot on hand-made GADGET-4-, GADGET-2- and SWIFT-like files."""

import os

import h5py
import numpy as np
import pytest

from gadfly_py.snapshot import find_snapshot_files, find_snapshots, read_ics, read_snapshot


def _s(text):
    """Fixed-length string attribute (GADGET-4 writes 1-byte strings for Config flags)."""
    b = text.encode()
    return np.array(b, dtype=f"S{max(1, len(b))}")


GAS = [5, 3]  # gas particles per file
DM = [4, 0]   # dark matter per file (none in file 1: no group there)


def make_gadget4_snapshot(outdir, num=5):
    """snapdir_NNN/snap_NNN.{0,1}.hdf5 as GADGET-4 writes them (uint64 counts, no high word,
    /Parameters and /Config, DM mass from the MassTable, float32 fields)."""
    d = os.path.join(outdir, f"snapdir_{num:03d}")
    os.makedirs(d)
    ids = 1
    for k in range(2):
        with h5py.File(os.path.join(d, f"snap_{num:03d}.{k}.hdf5"), "w") as f:
            h = f.create_group("Header")
            h.attrs["NumPart_ThisFile"] = np.array([GAS[k], DM[k], 0, 0, 0, 0], dtype=np.uint64)
            h.attrs["NumPart_Total"] = np.array([sum(GAS), sum(DM), 0, 0, 0, 0], dtype=np.uint64)
            h.attrs["MassTable"] = np.array([0.0, 0.5, 0, 0, 0, 0])
            h.attrs["Time"] = 0.25
            h.attrs["Redshift"] = 3.0
            h.attrs["BoxSize"] = 100.0
            h.attrs["NumFilesPerSnapshot"] = np.int32(2)
            h.attrs["Git_commit"] = _s("abc123")
            p = f.create_group("Parameters")
            p.attrs["BoxSize"] = 100.0
            p.attrs["HubbleParam"] = 0.7
            p.attrs["DesNumNgb"] = np.int32(32)
            p.attrs["OutputDir"] = _s("out/")
            c = f.create_group("Config")
            c.attrs["PERIODIC"] = _s("")
            c.attrs["NTYPES"] = 6.0
            c.attrs["SELFGRAVITY"] = _s("")
            g = f.create_group("PartType0")
            n = GAS[k]
            off = sum(GAS[:k])
            g["Coordinates"] = (np.arange(3 * n, dtype=np.float32).reshape(n, 3) + 3 * off)
            g["Coordinates"].attrs["a_scaling"] = 1.0
            g["Coordinates"].attrs["length_scaling"] = 1.0
            g["Velocities"] = np.zeros((n, 3), dtype=np.float32)
            g["ParticleIDs"] = np.arange(ids, ids + n, dtype=np.uint64)
            ids += n
            g["Masses"] = np.full(n, 0.1, dtype=np.float32)
            g["InternalEnergy"] = np.full(n, 2.0, dtype=np.float32)
            g["Density"] = (np.arange(n) + off + 1).astype(np.float32)
            if DM[k]:
                g = f.create_group("PartType1")
                g["Coordinates"] = np.ones((DM[k], 3), dtype=np.float32)
                g["Velocities"] = np.zeros((DM[k], 3), dtype=np.float32)
                g["ParticleIDs"] = np.arange(ids, ids + DM[k], dtype=np.uint64)
                ids += DM[k]
    return os.path.join(outdir, f"snap_{num:03d}"), d


def _check_g4(snap):
    assert snap.num_files == 2
    assert snap.header["Time"] == 0.25 and snap.time == 0.25 and snap.redshift == 3.0
    assert snap.header["Git_commit"] == "abc123"
    assert list(snap.header["NumPart_ThisFile"]) == [5, 4, 0, 0, 0, 0]  # file 0's header
    assert list(snap.npart) == [8, 4, 0, 0, 0, 0]
    assert snap.parameters["HubbleParam"] == 0.7 and snap.parameters["DesNumNgb"] == 32
    assert snap.parameters["OutputDir"] == "out/"
    assert snap.config == {"PERIODIC": "", "NTYPES": 6.0, "SELFGRAVITY": ""}
    assert np.array_equal(snap.gas["Density"], np.arange(1, 9))  # file order
    assert snap.gas["Coordinates"].shape == (8, 3)
    assert np.array_equal(snap.gas["Coordinates"].ravel(), np.arange(24))
    assert snap.part(0) is snap.gas
    dm = snap.part(1)
    assert dm.n == 4 and "Masses" in dm and np.all(dm["Masses"] == 0.5)  # from MassTable
    ids = np.concatenate([snap.gas["ParticleIDs"], dm["ParticleIDs"]])
    assert sorted(ids) == list(range(1, 13))
    assert np.allclose(snap.boxsize, 100.0) and snap.periodic
    assert snap.gas.attrs("Coordinates")["a_scaling"] == 1.0
    assert snap.types_present() == [0, 1]
    with pytest.raises(KeyError):
        snap.gas["Potential"]


def test_gadget4_multifile_all_entry_points(tmp_path):
    base, d = make_gadget4_snapshot(str(tmp_path))
    for path in (base, d, os.path.join(d, "snap_005.0.hdf5"), os.path.join(d, "snap_005.1.hdf5")):
        snap = read_snapshot(path)
        assert [os.path.basename(p) for p in snap.files] == ["snap_005.0.hdf5", "snap_005.1.hdf5"]
        _check_g4(snap)
    assert read_ics is read_snapshot


def test_gadget2_style_pieces_and_highword_alias(tmp_path):
    for k in range(2):
        with h5py.File(tmp_path / f"snap_007.{k}.hdf5", "w") as f:
            h = f.create_group("Header")
            h.attrs["NumPart_ThisFile"] = np.array([2, 0, 0, 0, 0, 0], dtype=np.int32)
            h.attrs["NumPart_Total"] = np.array([4, 0, 0, 0, 0, 0], dtype=np.uint32)
            h.attrs["NumPart_Total_HW"] = np.zeros(6, dtype=np.uint32)
            h.attrs["MassTable"] = np.zeros(6)
            h.attrs["NumFilesPerSnapshot"] = np.int32(2)
            h.attrs["BoxSize"] = 0.0
            g = f.create_group("PartType0")
            g["Masses"] = np.array([k + 1.0, k + 1.0])
    snap = read_snapshot(str(tmp_path / "snap_007"))
    assert list(snap.gas["Masses"]) == [1, 1, 2, 2] and not snap.periodic
    assert snap.parameters == {} and snap.config == {}


def test_single_file_and_find_snapshots(tmp_path):
    make_gadget4_snapshot(str(tmp_path), num=5)
    with h5py.File(tmp_path / "snap_003.hdf5", "w") as f:
        h = f.create_group("Header")
        h.attrs["NumPart_ThisFile"] = np.array([1, 0, 0, 0, 0, 0], dtype=np.uint32)
        h.attrs["NumFilesPerSnapshot"] = np.int32(1)
        f.create_group("PartType0")["Density"] = np.array([7.0])
    found = find_snapshots(str(tmp_path))
    assert [os.path.basename(p) for p in found] == ["snap_003", "snap_005"]
    snap = read_snapshot(found[0])
    assert snap.files == [str(tmp_path / "snap_003.hdf5")] and snap.gas["Density"][0] == 7.0
    assert read_snapshot(str(tmp_path / "snap_003.hdf5")).gas.n == 1


def test_swift_like_header(tmp_path):
    with h5py.File(tmp_path / "swift.hdf5", "w") as f:
        h = f.create_group("Header")
        h.attrs["NumPart_ThisFile"] = np.array([3, 0, 0, 0, 0, 0, 0], dtype=np.int64)
        h.attrs["NumPart_Total"] = np.array([3, 0, 0, 0, 0, 0, 0], dtype=np.uint32)
        h.attrs["NumPart_Total_HighWord"] = np.zeros(7, dtype=np.uint32)
        h.attrs["BoxSize"] = np.array([1.0, 2.0, 3.0])
        h.attrs["Time"] = np.array([0.5])
        h.attrs["NumFilesPerSnapshot"] = np.array([1], dtype=np.int32)
        f.create_group("PartType0")["Masses"] = np.ones(3)
    snap = read_snapshot(str(tmp_path / "swift"))
    assert snap.time == 0.5 and isinstance(snap.header["Time"], float)
    assert len(snap.npart) == 7 and snap.gas.n == 3
    assert np.array_equal(snap.boxsize, [1.0, 2.0, 3.0])


def test_missing_files_are_reported(tmp_path):
    base, d = make_gadget4_snapshot(str(tmp_path))
    os.remove(os.path.join(d, "snap_005.1.hdf5"))
    with pytest.raises(FileNotFoundError, match="missing"):
        read_snapshot(base)
    with pytest.raises(FileNotFoundError, match="tried"):
        find_snapshot_files(str(tmp_path / "nothing_001"))
