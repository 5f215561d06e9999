"""IC files obey the GADGET profile of docs/formats.md 1.9 (and the SWIFT flavour)."""

import h5py
import numpy as np
import pytest

from gadfly_ics import kh_ics, lattice_ics, plummer_ics, sedov_ics, sod_ics, write_ics
from gadfly_ics.writer import hsml_factor
from gadfly_py.validate import check_snapshot

GENERATORS = {
    "lattice": lambda: lattice_ics(dim=3, n=6),
    "hcp2d": lambda: lattice_ics(dim=2, n=8, kind="hcp"),
    "perturbed": lambda: lattice_ics(dim=3, n=5, amplitude=0.2, ptype=1),
    "plummer": lambda: plummer_ics(npart=500),
    "plummer_box": lambda: plummer_ics(npart=300, box=10.0),
    "sod3d": lambda: sod_ics(dim=3, n_dense=4, width=0.25),
    "sod1d": lambda: sod_ics(dim=1, npart=90),
    "sedov2d": lambda: sedov_ics(dim=2, n=8),
    "kh": lambda: kh_ics(n=16),
}


def _header_checks(path, ics):
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        for key in ("NumPart_ThisFile", "NumPart_Total", "NumPart_Total_HighWord",
                    "Flag_Entropy_ICs"):
            assert h[key].shape == (6,) and h[key].dtype == np.uint32, key
        assert h["MassTable"].shape == (6,) and h["MassTable"].dtype == np.float64
        assert np.all(h["MassTable"] == 0)
        for key in ("Time", "Redshift", "BoxSize"):
            assert h[key].shape == () and h[key].dtype == np.float64, key
        assert h["BoxSize"] == ics.box.max() if ics.periodic else h["BoxSize"] == 0.0
        assert h["NumFilesPerSnapshot"].dtype == np.int32 and h["NumFilesPerSnapshot"] == 1
        for key in ("Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals",
                    "Flag_Feedback", "Flag_DoublePrecision", "Flag_IC_Info"):
            assert h[key].dtype == np.int32 and h[key].shape == (), key
        assert "Code" not in h
        n = np.asarray(h["NumPart_ThisFile"], dtype=np.int64)
        assert np.array_equal(n, ics.npart())
        assert np.array_equal(np.asarray(h["NumPart_Total"], dtype=np.int64), n)
        groups = sorted(k for k in f if k.startswith("PartType"))
        assert groups == [f"PartType{t}" for t in range(6) if n[t] > 0]
        ids = []
        for t in range(6):
            if n[t] == 0:
                continue
            g = f[f"PartType{t}"]
            assert g["Coordinates"].shape == (n[t], 3) and g["Coordinates"].dtype == np.float64
            assert g["Velocities"].shape == (n[t], 3) and g["Velocities"].dtype == np.float64
            assert g["ParticleIDs"].dtype == np.uint64 and g["ParticleIDs"].shape == (n[t],)
            assert g["Masses"].dtype == np.float64 and g["Masses"].shape == (n[t],)
            if t == 0:
                assert g["InternalEnergy"].dtype == np.float64
            x = g["Coordinates"][...]
            assert np.all(x[:, ics.dim:] == 0.0)  # unused dimensions are zero
            ids.append(g["ParticleIDs"][...])
        ids = np.concatenate(ids)
        assert np.array_equal(np.sort(ids), np.arange(1, len(ids) + 1, dtype=np.uint64))
        if ics.cubic:
            assert "Parameters" not in f
        else:
            assert np.array_equal(f["Parameters"].attrs["BoxSize"], ics.box)


@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_gadget_profile(tmp_path, name):
    ics = GENERATORS[name]()
    (path,) = write_ics(ics, str(tmp_path / name))
    assert path == str(tmp_path / name) + ".hdf5"
    _header_checks(path, ics)
    assert check_snapshot(path) == []


def test_noncubic_box_parameters(tmp_path):
    ics = sod_ics(dim=3, n_dense=4)
    (path,) = write_ics(ics, str(tmp_path / "sod"))
    with h5py.File(path, "r") as f:
        assert f["Header"].attrs["BoxSize"] == 2.0
        assert f["Parameters"].attrs["BoxSize"].shape == (3,)
        assert np.allclose(f["Parameters"].attrs["BoxSize"], [2.0, 0.25, 0.25])


def test_isolated_boxsize_zero(tmp_path):
    (path,) = write_ics(plummer_ics(npart=100), str(tmp_path / "p"))
    with h5py.File(path, "r") as f:
        assert f["Header"].attrs["BoxSize"] == 0.0 and "Parameters" not in f


def test_swift_flavour(tmp_path):
    ics = sod_ics(dim=3, n_dense=4)
    (path,) = write_ics(ics, str(tmp_path / "sod_swift"), flavour="swift")
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        assert h["BoxSize"].shape == (3,) and np.allclose(h["BoxSize"], [2.0, 0.25, 0.25])
        for key in ("Time", "Redshift", "NumFilesPerSnapshot", "Dimension"):
            assert h[key].shape == (1,), key
        for key in ("NumPart_ThisFile", "NumPart_Total", "NumPart_Total_HighWord",
                    "MassTable", "Flag_Entropy_ICs"):
            assert h[key].shape == (7,), key
        assert h["NumPart_ThisFile"].dtype == np.int64
        assert h["NumPart_ThisFile"][0] == ics.npart()[0] and h["NumPart_ThisFile"][6] == 0
        assert "Code" not in h and "Parameters" not in f
        assert "Masses" in f["PartType0"]
    assert check_snapshot(path, flavour="swift") == []
    assert check_snapshot(path, flavour="gadget") != []  # the two profiles really differ


@pytest.mark.parametrize("flavour", ["gadget", "swift"])
def test_multi_file_layout(tmp_path, flavour):
    ics = plummer_ics(npart=1001)
    paths = write_ics(ics, str(tmp_path / "plummer"), num_files=3, flavour=flavour)
    assert paths == [str(tmp_path / f"plummer.{k}.hdf5") for k in range(3)]
    counts, ids = [], []
    for p in paths:
        with h5py.File(p, "r") as f:
            h = f["Header"].attrs
            assert int(np.ravel(h["NumFilesPerSnapshot"])[0]) == 3
            assert int(h["NumPart_Total"][0]) == 1001
            counts.append(int(h["NumPart_ThisFile"][0]))
            ids.append(f["PartType0/ParticleIDs"][...])
    assert counts == [334, 334, 333]
    assert np.array_equal(np.concatenate(ids), np.arange(1, 1002))
    assert check_snapshot(paths[0], flavour=flavour) == []


def test_multi_file_type_missing_in_some_files(tmp_path):
    ics = lattice_ics(dim=1, n=2)  # 2 particles in 3 files: the last file has none
    paths = write_ics(ics, str(tmp_path / "tiny"), num_files=3)
    with h5py.File(paths[2], "r") as f:
        assert "PartType0" not in f and int(f["Header"].attrs["NumPart_ThisFile"][0]) == 0
    assert check_snapshot(paths[0]) == []


def test_hsml_estimate(tmp_path):
    ics = lattice_ics(dim=3, n=8, box=2.0)
    (path,) = write_ics(ics, str(tmp_path / "lat"), hsml=True)
    with h5py.File(path, "r") as f:
        h = f["PartType0/SmoothingLength"][...]
    # numerics.md 1.2: N_ngb = V_D (H/dx)^D; 32 neighbours in 3D give H/dx = 1.969
    assert hsml_factor(3) == pytest.approx(1.969, abs=1e-3)
    assert hsml_factor(2) == pytest.approx(2.257, abs=1e-3)
    assert hsml_factor(1) == pytest.approx(2.0)
    assert np.allclose(h, hsml_factor(3) * 0.25)


def test_private_fields_not_written(tmp_path):
    (path,) = write_ics(lattice_ics(dim=2, n=4), str(tmp_path / "l"))
    with h5py.File(path, "r") as f:
        assert sorted(f["PartType0"]) == ["Coordinates", "InternalEnergy", "Masses",
                                          "ParticleIDs", "Velocities"]
        assert f["ICInfo"].attrs["Generator"] == b"lattice"


def test_bad_output_names(tmp_path):
    with pytest.raises(ValueError, match="dot"):
        write_ics(lattice_ics(dim=1, n=4), str(tmp_path / "a.b"))
    # a trailing .hdf5 is accepted and stripped
    assert write_ics(lattice_ics(dim=1, n=4), str(tmp_path / "c.hdf5")) == [str(tmp_path / "c.hdf5")]
