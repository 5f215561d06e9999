"""Lattices (cubic, hcp, perturbed) and the Plummer clump."""

import math

import numpy as np
import pytest

from gadfly_ics import hcp_lattice, lattice_ics, plummer_density, plummer_ics
from gadfly_ics.plummer import plummer_enclosed_mass


def _neighbour_distances(pos, sides, k):
    d = pos[:, None, :] - pos[None, :, :]
    d -= np.round(d / sides) * sides
    r = np.sqrt((d ** 2).sum(-1))
    np.fill_diagonal(r, np.inf)
    return np.sort(r, axis=1)[:, :k]


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_cubic_lattice(dim):
    ics = lattice_ics(dim=dim, n=6, box=3.0, rho=2.0, u=0.7)
    gas = ics.particles[0]
    assert len(gas["Masses"]) == 6 ** dim
    assert gas["Masses"].sum() == pytest.approx(2.0 * 3.0 ** dim)
    assert np.allclose(_neighbour_distances(gas["Coordinates"][:, :dim], 3.0, 2 * dim), 0.5)
    assert np.all(gas["InternalEnergy"] == 0.7)
    assert ics.cubic and np.allclose(ics.box, 3.0)


def test_npart_resolution():
    assert len(lattice_ics(dim=3, npart=512).particles[0]["Masses"]) == 512
    with pytest.raises(ValueError, match="power"):
        lattice_ics(dim=3, npart=500)


@pytest.mark.parametrize("dim,nn", [(2, 6), (3, 12)])
def test_hcp_periodic_neighbours(dim, nn):
    pos, sides, a = hcp_lattice(6, dim, 1.0)
    r = _neighbour_distances(pos, sides, nn + 1)
    assert np.allclose(r[:, :nn], a, rtol=1e-12)  # 6 (2D) / 12 (3D) nearest at distance a
    assert np.all(r[:, nn] > 1.4 * a)
    # box consistent with the periodicity: even numbers of rows (and layers)
    ny = sides[1] / (a * math.sqrt(3) / 2)
    assert abs(ny - round(ny)) < 1e-9 and round(ny) % 2 == 0
    if dim == 3:
        nz = sides[2] / (a * math.sqrt(2.0 / 3.0))
        assert abs(nz - round(nz)) < 1e-9 and round(nz) % 2 == 0


def test_hcp_ics_box_and_density():
    ics = lattice_ics(dim=3, n=8, kind="hcp", rho=1.0)
    gas = ics.particles[0]
    assert not ics.cubic
    assert gas["Masses"].sum() == pytest.approx(np.prod(ics.box), rel=1e-12)
    assert np.allclose(ics.info["BoxSides"], ics.box)
    x = gas["Coordinates"]
    assert np.all(x >= 0) and np.all(x < ics.box)


def test_perturbed_lattice():
    a = lattice_ics(dim=3, n=8, amplitude=0.1, seed=3)
    b = lattice_ics(dim=3, n=8, amplitude=0.1, seed=3)
    c = lattice_ics(dim=3, n=8, amplitude=0.1, seed=4)
    base = lattice_ics(dim=3, n=8)
    xa, x0 = a.particles[0]["Coordinates"], base.particles[0]["Coordinates"]
    assert np.array_equal(xa, b.particles[0]["Coordinates"])  # deterministic
    assert not np.array_equal(xa, c.particles[0]["Coordinates"])
    d = xa - x0
    d -= np.round(d)  # unit box, nearest image
    assert np.max(np.abs(d)) <= 0.1 / 8 + 1e-15 and np.max(np.abs(d)) > 0.05 / 8
    assert np.all(xa >= 0) and np.all(xa < 1)


def test_plummer_density_normalisation():
    r = np.linspace(0, 2000, 2_000_001)
    mass = np.trapezoid(4 * math.pi * r ** 2 * plummer_density(r, 2.5, 1.3), r)
    assert mass == pytest.approx(2.5, rel=1e-5)
    assert plummer_density(0.0, 1.0, 1.0) == pytest.approx(3 / (4 * math.pi))


def test_plummer_sample_follows_mass_profile():
    ics = plummer_ics(npart=20000, a=1.0, mass=1.0, seed=1)
    gas = ics.particles[0]
    x = gas["Coordinates"]
    r = np.sort(np.linalg.norm(x, axis=1))
    assert ics.box.max() == 0 and not ics.periodic
    assert gas["Masses"].sum() == pytest.approx(1.0)
    ks = np.max(np.abs(plummer_enclosed_mass(r, 1.0, 1.0) - (np.arange(len(r)) + 0.5) / len(r)))
    assert ks < 1.63 / math.sqrt(len(r))  # Kolmogorov-Smirnov at the 1% level
    assert np.allclose(x.mean(axis=0), 0.0, atol=0.1)
    assert np.all(gas["Velocities"] == 0) and np.all(gas["InternalEnergy"] == 0.05)


def test_plummer_in_box_truncated():
    ics = plummer_ics(npart=5000, a=1.0, mass=1.0, box=8.0, seed=2)
    gas = ics.particles[0]
    x = gas["Coordinates"]
    r = np.linalg.norm(x - 4.0, axis=1)
    assert r.max() <= 4.0 + 1e-12 and np.all(x >= 0) and np.all(x < 8.0)
    xmax = plummer_enclosed_mass(4.0, 1.0, 1.0)
    assert gas["Masses"].sum() == pytest.approx(xmax)  # density inside r_max is rho(r; M, a)
    with pytest.raises(ValueError):
        plummer_ics(npart=10, box=4.0, rmax=3.0)


def test_plummer_velocities_and_seed():
    a = plummer_ics(npart=3000, sigma_v=2.0, seed=5)
    b = plummer_ics(npart=3000, sigma_v=2.0, seed=5)
    v = a.particles[0]["Velocities"]
    assert np.array_equal(v, b.particles[0]["Velocities"])
    assert np.std(v) == pytest.approx(2.0, rel=0.05)


def test_plummer_density_matches_analysis_package():
    from gadfly_py.analytic import plummer_density as ref
    r = np.logspace(-3, 2, 50)
    assert np.allclose(plummer_density(r, 3.0, 0.7), ref(r, 3.0, 0.7), rtol=1e-15)
