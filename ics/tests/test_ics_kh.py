"""McNally et al. (2012) Kelvin-Helmholtz ICs (numerics.md 8.3)."""

import math

import numpy as np
import pytest

from gadfly_ics import kh_density, kh_ics, kh_velocity_x


def _m4(q):
    """1D cubic spline M4 with support 1 (numerics.md 1.1, C_1 = 4/3)."""
    w = np.where(q < 0.5, 1 - 6 * q ** 2 + 6 * q ** 3, np.where(q < 1, 2 * (1 - q) ** 3, 0.0))
    return 4.0 / 3.0 * w


def _smoothed_density_in_bins(y, m, n, nbins=64):
    """Mass per unit y-length (= density, box width 1) at bin centres, kernel-binned.

    Plain histograms of a row lattice have +-1 row discreteness noise per bin; smoothing
    with an M4 kernel of support H = 4/n (several rows) removes it.  The analytic profile is
    smoothed with the same kernel, so the comparison is like for like.
    """
    H = 4.0 / n
    yc = (np.arange(nbins) + 0.5) / nbins
    est = np.empty(nbins)
    for k, c in enumerate(yc):
        d = (y - c + 0.5) % 1.0 - 0.5
        est[k] = np.sum(m * _m4(np.abs(d) / H)) / H
    s = np.linspace(-H, H, 2001)
    w = _m4(np.abs(s) / H) / H
    ref = np.array([np.trapezoid(kh_density(c + s) * w, s) for c in yc])
    return est, ref


@pytest.mark.parametrize("method", ["rows", "stretch", "masses"])
def test_density_profile_follows_rho_y(method):
    n = 64
    ics = kh_ics(n=n, method=method)
    gas = ics.particles[0]
    y, m = gas["Coordinates"][:, 1], gas["Masses"]
    if method != "masses":
        assert np.all(m == m[0])  # equal masses: number density carries the profile
    est, ref = _smoothed_density_in_bins(y, m, n)
    # Tolerance 1%: the "rows" method rounds the row length c = n sqrt(rho/rho1) to an
    # integer (relative error <= 1/(2c) ~ 0.8% for one row at n = 64, averaged over the
    # ~8 rows under the kernel); measured max deviation 0.17% (rows), 0.03% (others).
    assert np.max(np.abs(est / ref - 1.0)) < 1e-2
    assert m.sum() == pytest.approx(1.5, rel=1e-9)  # int_0^1 rho dy = 1.5


@pytest.mark.parametrize("method", ["rows", "stretch"])
def test_cumulative_distribution(method):
    ics = kh_ics(n=48, method=method)
    y = np.sort(ics.particles[0]["Coordinates"][:, 1])
    grid = np.linspace(0, 1, 20001)
    cdf = np.concatenate([[0], np.cumsum(0.5 * (kh_density(grid[1:]) + kh_density(grid[:-1]))
                                          * np.diff(grid))]) / 1.5
    empirical = (np.arange(len(y)) + 0.5) / len(y)
    # within one row of particles (the largest row holds <= n sqrt(2) / N of the total)
    assert np.max(np.abs(np.interp(y, grid, cdf) - empirical)) < 48 * math.sqrt(2) / len(y)


def test_rows_method_is_locally_isotropic():
    n = 64
    y = np.unique(kh_ics(n=n, method="rows").particles[0]["Coordinates"][:, 1])
    dy = np.diff(y)
    low = (y[:-1] < 0.15) | (y[:-1] > 0.85)
    high = (y[:-1] > 0.35) & (y[:-1] < 0.65)
    assert np.allclose(dy[low], 1.0 / n, rtol=0.02)
    assert np.allclose(dy[high], 1.0 / (n * math.sqrt(2)), rtol=0.02)


def test_velocities_and_pressure():
    gamma = 5.0 / 3.0
    ics = kh_ics(n=32, gamma=gamma)
    gas = ics.particles[0]
    x, y = gas["Coordinates"][:, 0], gas["Coordinates"][:, 1]
    v = gas["Velocities"]
    assert np.allclose(v[:, 1], 0.01 * np.sin(4 * math.pi * x), atol=1e-15)
    assert np.allclose(v[:, 0], kh_velocity_x(y), atol=1e-15)
    assert np.all(v[:, 2] == 0) and np.all(gas["Coordinates"][:, 2] == 0)
    p = (gamma - 1.0) * kh_density(y) * gas["InternalEnergy"]
    assert np.allclose(p, 2.5, rtol=1e-14)
    assert np.all((x >= 0) & (x < 1) & (y >= 0) & (y < 1))


def test_profile_definition():
    # numerics.md 8.3: continuous at y = 1/4, 3/4 (rho = 1.5, v_x = 0), plateaus 1 and 2
    for yi in (0.25, 0.75):
        assert kh_density(yi - 1e-12) == pytest.approx(1.5) and kh_density(yi) == pytest.approx(1.5)
        assert abs(kh_velocity_x(yi)) < 1e-12 and abs(kh_velocity_x(yi - 1e-12)) < 1e-9
    assert kh_density(0.0) == pytest.approx(1.0, abs=1e-4)
    assert kh_density(0.5) == pytest.approx(2.0, abs=1e-4)
    assert kh_velocity_x(0.0) == pytest.approx(0.5, abs=1e-4)
    assert kh_velocity_x(0.5) == pytest.approx(-0.5, abs=1e-4)
    y = np.linspace(0, 1, 101)
    assert np.allclose(kh_density(y), kh_density(1 - y), atol=1e-12)  # mirror symmetric
