"""Hydrostatic gas sphere in an NFW halo (ics/gadfly_ics/nfw.py, numerics.md 8.9)."""

import math

import h5py
import numpy as np
import pytest

from gadfly_ics import write_ics
from gadfly_ics.nfw import (entropy, internal_energy, mass_gas, nfw_gas_sphere,
                            nfw_gas_sphere_ics, nfw_m, pressure, rho_gas, sound_speed)
from gadfly_ics.relax import kernel_density

N = 4000


@pytest.fixture(scope="module", params=[False, True], ids=["nfw-only", "self-gravity"])
def ics(request):
    return nfw_gas_sphere_ics(N, self_gravity=request.param, seed=7, iterations=32)


def test_nfw_mass_function():
    x = np.array([1e-6, 1e-4, 1e-3, 0.1, 1.0, 5.0])
    exact = np.log1p(x) - x / (1 + x)
    # the small-x series and the closed form agree where both are accurate
    np.testing.assert_allclose(nfw_m(x[2:]), exact[2:], rtol=1e-12)
    np.testing.assert_allclose(nfw_m(x[:2]), x[:2] ** 2 / 2 * (1 - 4 * x[:2] / 3), rtol=1e-6)
    model = nfw_gas_sphere()
    assert model.mass_nfw(1.0) == pytest.approx(1.0)  # M(<r_200) = M_200
    # mean density 200 rho_crit inside r_200
    assert 1.0 / (4 * math.pi / 3) == pytest.approx(200 * model.rho_crit)
    # rho = dM/dr / (4 pi r^2)
    r = np.logspace(-3, 0, 7)
    dr = 1e-6 * r
    dm = (model.mass_nfw(r + dr) - model.mass_nfw(r - dr)) / (2 * dr)
    np.testing.assert_allclose(dm / (4 * math.pi * r ** 2), model.rho_nfw(r), rtol=1e-6)


def test_enclosed_mass_follows_profile(ics):
    f = ics.particles[0]
    r = np.sort(np.linalg.norm(f["Coordinates"], axis=1))
    m = f["Masses"]
    assert np.allclose(m, m[0]) and m.sum() == pytest.approx(0.15, rel=1e-12)
    assert r.max() < 1.0 and np.all(f["Velocities"] == 0)
    n = len(r)
    model = nfw_gas_sphere(self_gravity=bool(ics.info["SelfGravity"]))
    q = np.arange(1, n + 1) / n
    want = model.mass_gas(r) / model.mass_gas(1.0)
    # the relaxed radii are set by rank: the k-th innermost (k = 1..n) encloses (k - 1/2) / n,
    # so q - want = 1 / (2 n) up to the root finder's round-off
    assert np.max(np.abs(q - want)) < 0.5 / n + 1e-9
    for frac in (0.1, 0.5, 0.9):
        k = int(frac * n)
        assert want[k] == pytest.approx(frac, abs=2.0 / math.sqrt(n))


def test_relaxed_positions_give_the_profile_to_the_kernel_estimate():
    """The remapped glass reads 15 % high in a kernel estimate; the relaxed one within 1 %.

    2e4 particles to r_max = 2 r_200 (the regression set-up), the code's own estimate (cubic
    spline, 32 neighbours) in three radial ranges clear of the centre (r > 3 H) and the edge.
    """
    model = nfw_gas_sphere(r_max_over_r200=2.0)
    bins = ((0.1, 0.2), (0.2, 0.4), (0.4, 1.6))
    means = {}
    for it in (0, 40):
        f = nfw_gas_sphere_ics(20000, r_max_over_r200=2.0, seed=7, iterations=32,
                               relax_iterations=it).particles[0]
        rho, h = kernel_density(f["Coordinates"], f["Masses"][0])
        r = np.linalg.norm(f["Coordinates"], axis=1)
        ratio = rho / model.rho_gas(r)
        for lo, hi in bins:
            sel = (r > lo) & (r < hi) & (r > 3 * h)
            assert sel.sum() > 500
            means[it, lo] = (ratio[sel].mean(), ratio[sel].std())
    for lo, _ in bins:
        mean, scatter = means[40, lo]
        # measured +0.8 to +1.0 % (the M4 kernel's own bias on a glass), scatter 1.3-1.4 %;
        # bin means of >= 745 particles carry < 0.1 % noise: 2 % and 2.5 % leave a margin
        assert abs(mean - 1) < 0.02 and scatter < 0.025, (lo, mean, scatter)
    # the remap alone: +7 % inside, +15 % outside with 18 % scatter (sheets of particles)
    assert means[0, 0.4][0] > 1.10 and means[0, 0.4][1] > 0.1


def test_hydrostatic_equilibrium():
    for sg in (False, True):
        halo = dict(self_gravity=sg)
        model = nfw_gas_sphere(**halo)
        r = np.logspace(-4, math.log10(0.999), 60)
        h = 1e-4 * r
        dpdr = (pressure(r + h, **halo) - pressure(r - h, **halo)) / (2 * h)
        want = -rho_gas(r, **halo) * model.gravity(r)
        np.testing.assert_allclose(dpdr, want, rtol=1e-4)
        mtot = model.mass_nfw(r) * (1.15 if sg else 1.0)
        np.testing.assert_allclose(model.gravity(r), mtot / r ** 2, rtol=1e-12)
        # below the tabulated range the continuation keeps dP/dr right to leading order
        r0 = np.array([1e-9, 3e-9])
        dp = (pressure(r0 * (1 + 1e-3), **halo) - pressure(r0 * (1 - 1e-3), **halo)) / (2e-3 * r0)
        np.testing.assert_allclose(dp, -rho_gas(r0, **halo) * model.gravity(r0), rtol=1e-4)


def test_edge_temperature_and_derived_profiles():
    for sg in (False, True):
        halo = dict(self_gravity=sg)
        model = nfw_gas_sphere(**halo)
        u_vir = 1.0 / 2.0  # G M_200 / (2 r_200)
        assert internal_energy(1.0, **halo) == pytest.approx(u_vir / 2, rel=1e-12)
        assert pressure(1.0, **halo) == pytest.approx(2.0 / 3.0 * rho_gas(1.0, **halo) * 0.25)
        r = np.logspace(-3, 0, 9)
        p, rho = pressure(r, **halo), rho_gas(r, **halo)
        np.testing.assert_allclose(internal_energy(r, **halo), 1.5 * p / rho, rtol=1e-12)
        np.testing.assert_allclose(entropy(r, **halo), p / rho ** (5.0 / 3.0), rtol=1e-12)
        np.testing.assert_allclose(sound_speed(r, **halo), np.sqrt(5.0 / 3.0 * p / rho),
                                   rtol=1e-12)
        assert model.sound_crossing_time() == pytest.approx(0.2 / sound_speed(0.2, **halo))
        assert np.all(np.diff(p) < 0)
        assert np.all(rho_gas(np.array([1.01, 2.0]), **halo) == 0)
        assert mass_gas(2.0, **halo) == pytest.approx(0.15)


def test_ics_fields_and_info(ics, tmp_path):
    f = ics.particles[0]
    r = np.linalg.norm(f["Coordinates"], axis=1)
    model = nfw_gas_sphere(self_gravity=bool(ics.info["SelfGravity"]))
    np.testing.assert_allclose(f["InternalEnergy"], model.u(r), rtol=1e-12)
    np.testing.assert_allclose(f["_density"], model.rho_gas(r), rtol=1e-12)
    info = ics.info
    assert info["NfwM200"] == 1.0 and info["NfwConcentration"] == 5.0
    assert info["NfwScaleRadius"] == pytest.approx(0.2) and info["TruncationRadius"] == 1.0
    assert info["BaryonFraction"] == 0.15 and info["NPart"] == len(r)
    assert info["SoundCrossingTime"] == pytest.approx(model.sound_crossing_time())
    path = write_ics(ics, str(tmp_path / "nfw"))[0]
    with h5py.File(path, "r") as h:
        assert h["Header"].attrs["NumPart_Total"][0] == len(r)
        assert h["ICInfo"].attrs["NfwConcentration"] == 5.0
