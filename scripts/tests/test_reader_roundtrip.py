"""ICs written by gadfly_ics (single and multi-file) read back identically by read_snapshot."""

import numpy as np
import pytest

from gadfly_ics import lattice_ics, plummer_ics, sod_ics, write_ics
from gadfly_ics.ictypes import ICs
from gadfly_py.snapshot import read_ics, read_snapshot


@pytest.mark.parametrize("flavour", ["gadget", "swift"])
@pytest.mark.parametrize("num_files", [1, 4])
def test_sod_roundtrip(tmp_path, flavour, num_files):
    ics = sod_ics(dim=3, n_dense=8)
    base = str(tmp_path / "sod")
    paths = write_ics(ics, base, num_files=num_files, flavour=flavour)
    for entry in (base, paths[-1]):
        snap = read_ics(entry)
        assert snap.files == paths
        gas = ics.particles[0]
        for name in ("Coordinates", "Velocities", "Masses", "InternalEnergy"):
            assert np.array_equal(snap.gas[name], gas[name]), name
        assert np.array_equal(snap.gas["ParticleIDs"], np.arange(1, len(gas["Masses"]) + 1))
        assert snap.npart[0] == len(gas["Masses"])
        assert np.allclose(snap.boxsize, [2.0, 0.25, 0.25])
        assert snap.dimension == 3 and snap.icinfo["Generator"] == "sod"


def test_two_types_multifile(tmp_path):
    gas = lattice_ics(dim=3, n=4).particles[0]
    dm = plummer_ics(npart=50, box=1.0, rmax=0.4, ptype=1).particles[1]
    ics = ICs(dim=3, box=[1.0, 1.0, 1.0], particles={0: gas, 1: dm}, info={"Generator": "mix"})
    write_ics(ics, str(tmp_path / "mix"), num_files=3)
    snap = read_snapshot(str(tmp_path / "mix"))
    assert list(snap.npart) == [64, 50, 0, 0, 0, 0]
    assert np.array_equal(snap.part(1)["Coordinates"], dm["Coordinates"])
    ids = np.concatenate([snap.gas["ParticleIDs"], snap.dm["ParticleIDs"]])
    assert np.array_equal(ids, np.arange(1, 115))
    assert "InternalEnergy" not in snap.dm
