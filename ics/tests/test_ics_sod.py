"""Sod tube ICs (numerics.md 8.1): counts, equal masses, density ratio, Mach-parametrised P_R."""

import math

import numpy as np
import pytest

from gadfly_ics.sod import (left_wave_velocity, pressure_for_mach, right_shock_state,
                            sod_counts_3d, sod_ics)

# numerics.md 8.1 table: P_R for a target shock Mach number, rho_L = P_L = 1, gamma = 1.4.
MACH = [1.5, 2, 3, 5, 10, 20, 30, 50, 100]
TABLE = {
    0.125: ["1.3601e-1", "5.9240e-2", "2.2453e-2", "7.4952e-3", "1.8170e-3", "4.5081e-4",
            "2.0008e-4", "7.1977e-5", "1.7989e-5"],
    0.25: ["1.7247e-1", "7.7708e-2", "3.0016e-2", "1.0105e-2", "2.4579e-3", "6.1032e-4",
           "2.7091e-4", "9.7466e-5", "2.4360e-5"],
}


def _spacing(x):
    """Lattice spacing along one axis from the distinct coordinate values."""
    u = np.unique(np.round(x, 12))
    d = np.diff(u)
    assert np.allclose(d, d[0], rtol=1e-9)
    return d[0]


def test_default_3d_count_is_project_target():
    ics = sod_ics()
    gas = ics.particles[0]
    x = gas["Coordinates"]
    left = x[:, 0] < 1.0
    assert len(x) == 147456
    assert left.sum() == 32 * 32 * 128 == 131072
    assert (~left).sum() == 16 * 16 * 64 == 16384
    assert np.allclose(ics.box, [2.0, 0.25, 0.25])


def test_3d_equal_masses_and_density_ratio_from_spacing():
    ics = sod_ics(dim=3, n_dense=8, width=0.25)
    gas = ics.particles[0]
    m, x = gas["Masses"], gas["Coordinates"]
    assert np.all(m == m[0])
    left = x[:, 0] < 1.0
    for axis in range(3):
        dl, dr = _spacing(x[left, axis]), _spacing(x[~left, axis])
        assert dr / dl == pytest.approx(2.0, rel=1e-12)
    dl, dr = _spacing(x[left, 0]), _spacing(x[~left, 0])
    rho_l, rho_r = m[0] / dl ** 3, m[0] / dr ** 3
    assert rho_l == pytest.approx(1.0, rel=1e-12)
    assert rho_l / rho_r == pytest.approx(8.0, rel=1e-12)
    # mass per volume of each half agrees with the lattice estimate
    assert m[left].sum() / (1.0 * 0.25 ** 2) == pytest.approx(1.0, rel=1e-12)
    assert m[~left].sum() / (1.0 * 0.25 ** 2) == pytest.approx(0.125, rel=1e-12)
    # no particle on an interface (x = 0, 1) and all inside the tube
    assert np.all(np.abs(x[:, 0] - 1.0) > 0.25 * dl) and np.all(x[:, 0] > 0)
    assert np.all(x[:, 0] < 2.0) and np.all(x[:, 1:] < 0.25)


def test_3d_internal_energy_gives_pressures():
    gamma = 1.4
    ics = sod_ics(dim=3, n_dense=4, gamma=gamma, p_r=0.1)
    gas = ics.particles[0]
    left = gas["Coordinates"][:, 0] < 1.0
    rho = np.where(left, 1.0, 0.125)
    p = (gamma - 1.0) * rho * gas["InternalEnergy"]
    assert np.allclose(p[left], 1.0, rtol=1e-14) and np.allclose(p[~left], 0.1, rtol=1e-14)


def test_1d_counts_spacing_and_ratio():
    ics = sod_ics(dim=1, npart=450)
    gas = ics.particles[0]
    x = gas["Coordinates"][:, 0]
    left = x < 1.0
    assert left.sum() == 400 and (~left).sum() == 50
    assert np.all(gas["Coordinates"][:, 1:] == 0.0)
    dl, dr = _spacing(x[left]), _spacing(x[~left])
    assert dr / dl == pytest.approx(8.0, rel=1e-12)
    m = gas["Masses"]
    assert np.all(m == m[0]) and m[0] / dl == pytest.approx(1.0)
    assert (m[0] / dl) / (m[0] / dr) == pytest.approx(8.0, rel=1e-12)


@pytest.mark.parametrize("rho_r", [0.125, 0.25])
def test_mach_table_gamma_1_4(rho_r):
    # The table in numerics.md 8.1 prints P_R to 5 significant digits, so a correct solver
    # must agree to within half a unit of the last printed digit (the table's own rounding
    # error); that is the tolerance used here (plus 1e-12 relative slack for round-off).
    for mach, text in zip(MACH, TABLE[rho_r]):
        ref = float(text)
        mantissa, exponent = text.split("e")
        half_ulp = 0.5 * 10.0 ** (int(exponent) - (len(mantissa) - 2))
        p_r = pressure_for_mach(mach, rho_l=1.0, p_l=1.0, rho_r=rho_r, gamma=1.4)
        assert abs(p_r - ref) <= half_ulp * (1 + 1e-12), (mach, p_r, ref)


@pytest.mark.parametrize("gamma", [1.4, 5.0 / 3.0])
@pytest.mark.parametrize("mach", [1.2, 3.0, 30.0])
def test_mach_solution_is_consistent(gamma, mach):
    p_r = pressure_for_mach(mach, rho_r=0.125, gamma=gamma)
    p_star, u_shock = right_shock_state(p_r, 0.125, mach, gamma)
    u_left = left_wave_velocity(p_star, 1.0, 1.0, gamma)
    assert u_shock == pytest.approx(u_left, rel=1e-10)
    assert p_r < p_star < 1.0  # left wave is a rarefaction, right wave a shock
    # shock speed S = u* rho*/(rho* - rho_R) from mass conservation gives back the Mach number
    ratio = ((gamma + 1) * mach ** 2) / ((gamma - 1) * mach ** 2 + 2)  # rho*_R / rho_R
    speed = u_shock * ratio / (ratio - 1.0)
    assert speed / math.sqrt(gamma * p_r / 0.125) == pytest.approx(mach, rel=1e-10)


def test_sod_with_mach_option():
    ics = sod_ics(dim=1, npart=90, gamma=1.4, mach=10.0)
    assert ics.info["PressureRight"] == pytest.approx(1.8170e-3, abs=0.5e-7)
    gas = ics.particles[0]
    right = gas["Coordinates"][:, 0] >= 1.0
    p = 0.4 * 0.125 * gas["InternalEnergy"][right]
    assert np.allclose(p, ics.info["PressureRight"], rtol=1e-14)


def test_sod_errors():
    with pytest.raises(ValueError):
        sod_counts_3d(n_dense=31)
    with pytest.raises(ValueError):
        sod_ics(dim=3, n_dense=32, width=0.3)  # 1/d = 106.7 does not tile [0, 1)
    with pytest.raises(ValueError, match="multiple of 9"):
        sod_ics(dim=1, npart=100)
    with pytest.raises(ValueError):
        sod_ics(p_r=0.1, mach=2.0)
    with pytest.raises(ValueError):
        sod_ics(dim=2)
    with pytest.raises(ValueError):
        pressure_for_mach(0.9)
