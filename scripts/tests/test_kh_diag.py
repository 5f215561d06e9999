"""McNally et al. (2012) mode amplitude and growth-rate fit (gadfly_py.kh)."""

import math

import numpy as np
import pytest

from gadfly_py import kh


def _uniform(n=64):
    a = (np.arange(n) + 0.5) / n
    x, y = np.meshgrid(a, a, indexing="ij")
    pos = np.stack([x.ravel(), y.ravel(), np.zeros(n * n)], axis=1)
    m = np.full(n * n, 1.0 / n ** 2)
    return pos, m, np.ones(n * n)


def test_amplitude_of_pure_mode():
    pos, m, rho = _uniform()
    for amp, phase in ((0.01, 0.0), (0.2, 0.7)):
        vel = np.zeros_like(pos)
        vel[:, 1] = amp * np.sin(4 * math.pi * pos[:, 0] + phase)
        assert kh.mode_amplitude(pos, vel, m, rho) == pytest.approx(amp, rel=1e-10)
    # Other modes and v_x do not contribute.
    vel = np.zeros_like(pos)
    vel[:, 1] = 0.3 * np.sin(2 * math.pi * pos[:, 0]) + 0.1 * np.cos(8 * math.pi * pos[:, 0])
    vel[:, 0] = 0.5
    assert kh.mode_amplitude(pos, vel, m, rho) < 1e-12
    # Box scaling: the same set-up in a box of side 2.
    vel[:] = 0.0
    vel[:, 1] = 0.05 * np.sin(4 * math.pi * pos[:, 0])
    assert kh.mode_amplitude(2 * pos, vel, 4 * m, rho, box=(2.0, 2.0)) == pytest.approx(0.05)


def test_amplitude_of_generated_ics():
    kh_ics = pytest.importorskip("gadfly_ics.kh")
    for method in ("rows", "masses"):
        ics = kh_ics.kh_ics(n=64, method=method)
        g = ics.particles[0]
        M = kh.mode_amplitude(g["Coordinates"], g["Velocities"], g["Masses"], g["_density"])
        assert M == pytest.approx(0.01, rel=2e-2), method


def test_growth_rate_fit_and_reference_compare(tmp_path):
    t = np.linspace(0.0, 2.0, 21)
    sigma = 1.0 / 0.7
    M = 0.01 * np.exp(sigma * t)
    M_sat = np.minimum(M, 0.15)  # saturation after the linear phase
    fit = kh.growth_rate(t, M_sat, 0.2, 1.2)
    assert fit["sigma"] == pytest.approx(sigma, rel=1e-10)
    assert fit["growth_time"] == pytest.approx(0.7) and fit["M0"] == pytest.approx(0.01)
    assert fit["npoints"] == 11
    with pytest.raises(ValueError):
        kh.growth_rate(t, M, 5.0, 6.0)
    path = tmp_path / "ref.txt"
    kh.write_reference(str(path), t, M, comment="synthetic")
    t_ref, M_ref = kh.load_reference(str(path))
    same = kh.compare_to_reference(t, M, t_ref, M_ref)
    assert same["max_rel"] < 1e-12 and same["npoints"] == 16
    off = kh.compare_to_reference(t, 1.1 * M, t_ref, M_ref)
    assert off["max_rel"] == pytest.approx(0.1)
    # Reference on a coarser grid: interpolation in ln M is exact for an exponential.
    coarse = kh.compare_to_reference(t, M, t_ref[::4], M_ref[::4])
    assert coarse["max_rel"] < 1e-12
