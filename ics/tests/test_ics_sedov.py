"""Sedov blast ICs (numerics.md 8.2): injected energy, injection region, background state."""

import numpy as np
import pytest

from gadfly_ics import injected_energy, sedov_ics


@pytest.mark.parametrize("dim,n,ninj", [(3, 32, 32), (2, 32, 16), (3, 16, 40), (2, 20, 7)])
def test_injected_energy_is_exact(dim, n, ninj):
    ics = sedov_ics(dim=dim, n=n, n_inj=ninj)
    gas = ics.particles[0]
    u0 = ics.info["U0"]
    # E = sum_i m_i (u_i - u0): thermal energy above the background, to 1e-12
    assert abs(injected_energy(gas["Masses"], gas["InternalEnergy"], u0) - 1.0) < 1e-12
    assert np.count_nonzero(gas["InternalEnergy"] > u0) == ninj


@pytest.mark.parametrize("dim,ninj", [(3, 32), (2, 16)])
def test_default_injection_is_a_symmetric_shell(dim, ninj):
    ics = sedov_ics(dim=dim, n=16)
    gas = ics.particles[0]
    assert ics.info["NInject"] == ninj and ics.info["InjectionTies"] == 0
    hot = gas["InternalEnergy"] > ics.info["U0"]
    x = gas["Coordinates"][hot, :dim]
    assert np.allclose(x.mean(axis=0), 0.5, atol=1e-12)  # centred on the box centre
    r = np.linalg.norm(gas["Coordinates"][:, :dim] - 0.5, axis=1)
    assert r[hot].max() < r[~hot].min()  # exactly the nearest particles
    assert np.all(gas["Velocities"] == 0.0)


def test_background_state():
    gamma, p0 = 5.0 / 3.0, 1e-6
    ics = sedov_ics(dim=3, n=16, p0=p0, gamma=gamma)
    gas = ics.particles[0]
    assert len(gas["Masses"]) == 16 ** 3
    assert gas["Masses"].sum() == pytest.approx(1.0, rel=1e-12)  # rho0 = 1 in the unit box
    cold = gas["InternalEnergy"] == ics.info["U0"]
    assert np.allclose((gamma - 1.0) * 1.0 * gas["InternalEnergy"][cold], p0, rtol=1e-14)


def test_ties_are_reported():
    ics = sedov_ics(dim=3, n=16, n_inj=20)  # cuts through the 24-particle second shell
    assert ics.info["InjectionTies"] == 12
    gas = ics.particles[0]
    assert abs(injected_energy(gas["Masses"], gas["InternalEnergy"], ics.info["U0"]) - 1) < 1e-12


def test_hcp_lattice_energy():
    ics = sedov_ics(dim=3, n=12, kind="hcp")
    gas = ics.particles[0]
    assert abs(injected_energy(gas["Masses"], gas["InternalEnergy"], ics.info["U0"]) - 1) < 1e-12
    assert gas["Masses"].sum() == pytest.approx(np.prod(ics.box), rel=1e-12)


def test_sedov_rejects_1d():
    with pytest.raises(ValueError):
        sedov_ics(dim=1)
