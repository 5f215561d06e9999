"""Rayleigh-Taylor ICs, H15 set-up after Abel (2011) (numerics.md 8.7)."""

import math

import numpy as np
import pytest

from gadfly_ics import write_ics
from gadfly_ics.rayleigh_taylor import (bubble_tip, rayleigh_taylor_ics, rt_density,
                                        rt_pressure, rt_seed_vy, rt_wall_profile)


def _m4(q):
    """1D cubic spline M4 with support 1 (numerics.md 1.1, C_1 = 4/3)."""
    w = np.where(q < 0.5, 1 - 6 * q ** 2 + 6 * q ** 3, np.where(q < 1, 2 * (1 - q) ** 3, 0.0))
    return 4.0 / 3.0 * w


@pytest.fixture(scope="module")
def ics():
    return rayleigh_taylor_ics(nx=64, ny=128)


@pytest.fixture(scope="module")
def ics_seam():
    return rayleigh_taylor_ics(nx=64, ny=128, seam=0.05)


def test_shape_box_and_counts(ics):
    ics.validate()
    assert ics.dim == 2
    assert np.allclose(ics.box[:2], [0.5, 1.0])
    gas = ics.particles[0]
    n = len(gas["Masses"])
    # a box full of rho1 would hold nx ny; the mean density is 1.5 rho1
    assert abs(n / (1.5 * 64 * 128) - 1) < 0.01
    assert np.all(gas["Masses"] == gas["Masses"][0])
    assert abs(gas["Masses"].sum() - ics.info["TotalMass"]) < 1e-12
    # 0.5 * (1 + 2) / 2 for the plain profile; the seam blend moves mass inside the walls only
    assert ics.info["TotalMass"] == pytest.approx(0.75, rel=1e-6)
    assert rayleigh_taylor_ics(nx=16, ny=32, seam=0.05).info["TotalMass"] == pytest.approx(
        0.75, rel=0.02)


@pytest.mark.parametrize("seam", [0.0, 0.05])
def test_binned_density_follows_profile(ics, ics_seam, seam):
    """Kernel-binned mass per unit y / L_x against the identically smoothed rho(y).

    Periodic in y, over the whole box: the live region 0.1 < y < 0.9 and the wall rows up to
    y = 0.05 / 0.95 follow rho(y), the outer wall rows the seam blend of rt_wall_profile.
    """
    gas = (ics_seam if seam else ics).particles[0]
    y, m = gas["Coordinates"][:, 1], gas["Masses"]
    H = 4.0 / 128
    yc = np.linspace(0.0, 1.0, 101)
    est = np.array([np.sum(m * _m4(np.abs((y - c + 0.5) % 1.0 - 0.5) / H)) / H / 0.5
                    for c in yc])
    s = np.linspace(-H, H, 2001)
    w = _m4(np.abs(s) / H) / H
    ref = np.array([np.trapezoid(rt_wall_profile((c + s) % 1.0, seam)[0] * w, s) for c in yc])
    assert np.max(np.abs(est / ref - 1)) < 0.02
    live = (yc > 0.05 + H) & (yc < 0.95 - H)
    ref_plain = np.array([np.trapezoid(rt_density(c + s) * w, s) for c in yc[live]])
    assert np.allclose(ref[live], ref_plain, rtol=1e-9)
    # the intended density stored for the smoothing-length estimate is the profile
    assert np.allclose(gas["_density"], rt_wall_profile(y, seam)[0])
    inner = (y > 0.05) & (y < 0.95)
    assert np.allclose(gas["_density"][inner], rt_density(y[inner]))


def test_seam_blend_is_continuous_and_exact_near_the_fluid():
    eps = 1e-9
    for f in (0, 1):
        a, b = rt_wall_profile(0.05 - eps, 0.05)[f], rt_wall_profile(0.05 + eps, 0.05)[f]
        assert a == pytest.approx(b)
        a, b = rt_wall_profile(0.95 - eps, 0.05)[f], rt_wall_profile(0.95 + eps, 0.05)[f]
        assert a == pytest.approx(b)
        a, b = rt_wall_profile(eps, 0.05)[f], rt_wall_profile(1 - eps, 0.05)[f]
        assert a == pytest.approx(b, rel=1e-6)
    y = np.linspace(0.05, 0.95, 1001)
    rho, p = rt_wall_profile(y, 0.05)
    assert np.allclose(rho, rt_density(y)) and np.allclose(p, rt_pressure(y))
    rho0, p0 = rt_wall_profile(np.linspace(0, 1, 11), seam=0.0)
    assert np.allclose(rho0, rt_density(np.linspace(0, 1, 11)))


def test_density_profile_limits():
    assert rt_density(0.0) == pytest.approx(1.0, abs=1e-8)
    assert rt_density(1.0) == pytest.approx(2.0, abs=1e-8)
    assert rt_density(0.5) == pytest.approx(1.5)


def test_pressure_is_hydrostatic():
    """dP/dy = rho g_y with g_y = -1/2, and P(1/2) = rho2 / gamma = 10/7."""
    assert rt_pressure(0.5) == pytest.approx(10.0 / 7.0)
    y = np.linspace(0.0, 1.0, 4001)
    eps = 1e-6
    dpdy = (rt_pressure(y + eps) - rt_pressure(y - eps)) / (2 * eps)
    assert np.allclose(dpdy, -0.5 * rt_density(y), rtol=1e-6, atol=1e-8)
    assert np.all(rt_pressure(y) > 0)


def test_internal_energy_and_seed(ics):
    gas = ics.particles[0]
    x, y = gas["Coordinates"][:, 0], gas["Coordinates"][:, 1]
    rho, p = rt_wall_profile(y)
    assert np.allclose(gas["InternalEnergy"], p / (0.4 * rho))
    v = gas["Velocities"]
    assert np.allclose(v[:, 0], 0) and np.allclose(v[:, 2], 0)
    assert np.allclose(v[:, 1], rt_seed_vy(x, y))
    inside = (y > 0.3) & (y < 0.7)
    assert np.all(v[~inside, 1] == 0)
    assert v[:, 1].max() == pytest.approx(0.1, rel=0.01)
    assert rt_seed_vy(0.0, 0.5) == pytest.approx(0.1)
    assert rt_seed_vy(0.125, 0.5) == pytest.approx(0.0, abs=1e-15)


def test_boundary_ids_first_then_light_then_heavy(ics, tmp_path):
    info = ics.info
    y = ics.particles[0]["Coordinates"][:, 1]
    nb = info["NBoundary"]
    assert info["BoundaryIDMin"] == 1 and info["BoundaryIDMax"] == nb
    wall = (y < 0.1) | (y > 0.9)
    assert nb == int(wall.sum()) and np.all(wall[:nb]) and not np.any(wall[nb:])
    assert info["LightIDMin"] == nb + 1 and info["HeavyIDMin"] == info["LightIDMax"] + 1
    assert info["HeavyIDMax"] == len(y)
    light = slice(info["LightIDMin"] - 1, info["LightIDMax"])
    heavy = slice(info["HeavyIDMin"] - 1, info["HeavyIDMax"])
    assert np.all(y[light] < 0.5) and np.all(y[heavy] >= 0.5)
    assert np.all(ics.particles[0]["Velocities"][:nb] == 0)
    # the writer numbers in array order: the walls are IDs 1..N_b in the file
    import h5py
    write_ics(ics, str(tmp_path / "rt"))
    with h5py.File(tmp_path / "rt.hdf5", "r") as f:
        ids = f["PartType0/ParticleIDs"][:]
        yf = f["PartType0/Coordinates"][:, 1]
        assert np.array_equal(ids, np.arange(1, len(y) + 1))
        assert np.all((yf[ids <= nb] < 0.1) | (yf[ids <= nb] > 0.9))
        assert np.allclose(f["Parameters"].attrs["BoxSize"][:2], [0.5, 1.0])


def test_bubble_tip_of_the_initial_state(ics):
    gas = ics.particles[0]
    x, y = gas["Coordinates"][:, 0], gas["Coordinates"][:, 1]
    ids = np.arange(1, len(x) + 1)
    light = (ids >= ics.info["LightIDMin"]) & (ids <= ics.info["LightIDMax"])
    tip, spike, heights = bubble_tip(x, y, gas["Masses"], light)
    assert tip == pytest.approx(0.5, abs=0.01) and spike == pytest.approx(0.5, abs=0.01)
    assert np.all(np.abs(heights - 0.5) < 0.01)
    # lifting a column of light fluid to 0.7 moves the tip there
    x2, y2, m2 = np.array([0.01, 0.01]), np.array([0.695, 0.2]), np.array([1.0, 1.0])
    tip2, _, _ = bubble_tip(np.concatenate([x, x2]), np.concatenate([y, y2]),
                            np.concatenate([gas["Masses"], m2]),
                            np.concatenate([light, [True, True]]))
    assert tip2 == pytest.approx(0.7, abs=0.011)


def test_resolution_scaling():
    a = rayleigh_taylor_ics(nx=16, ny=32)
    b = rayleigh_taylor_ics(nx=32, ny=64)
    ratio = len(b.particles[0]["Masses"]) / len(a.particles[0]["Masses"])
    assert abs(ratio - 4) < 0.1
    with pytest.raises(ValueError):
        rayleigh_taylor_ics(nx=2, ny=4)
    assert math.isclose(a.info["PressureMid"], 10 / 7)
