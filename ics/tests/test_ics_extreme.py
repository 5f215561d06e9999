"""ICs of the extremes suite (gadfly_ics.extreme, docs/extremes.md): toro123, noh, coldflow,
deepbins, the Sedov contrast helper, and their make_ics.py subcommands."""

import math

import h5py
import numpy as np
import pytest

from gadfly_ics import sedov_ics
from gadfly_ics.cli import main
from gadfly_ics.extreme import (coldflow_ics, deepbins_ics, noh_exact_density, noh_ics,
                                sedov_p0_for_contrast, toro123_ics)


def test_toro123_states_and_symmetry():
    ics = toro123_ics(npart=200)
    g = ics.particles[0]
    x, v = g["Coordinates"][:, 0], g["Velocities"][:, 0]
    assert ics.dim == 1 and ics.box[0] == 2.0 and len(x) == 200
    assert np.all(v[x < 1] == -2.0) and np.all(v[x > 1] == 2.0)
    assert not np.any(np.isclose(x, 1.0)) and np.all((x > 0) & (x < 2))
    # P = (gamma - 1) rho u = 0.4 with rho = m / dx = 1
    dx = 2.0 / 200
    assert np.allclose(g["Masses"] / dx, 1.0, rtol=1e-14)
    assert np.allclose(0.4 * g["InternalEnergy"], 0.4, rtol=1e-14)  # u = 0.4 / (0.4 * 1) = 1
    # mirror symmetric about x = 1 (x -> 2 - x, v -> -v)
    o = np.argsort(x)
    assert np.allclose(x[o] + x[o][::-1], 2.0, atol=1e-15)
    assert np.array_equal(v[o], -v[o][::-1])
    info = ics.info
    assert info["Gamma"] == 1.4 and tuple(info["LeftState"]) == (1.0, -2.0, 0.4)


def test_toro123_exact_star_state():
    from gadfly_py.riemann import RiemannSolver
    info = toro123_ics(npart=8).info
    rs = RiemannSolver(info["LeftState"], info["RightState"], info["Gamma"])
    # Toro (2009) Table 4.3, test 2: p* = 0.00189, u* = 0
    assert rs.p_star == pytest.approx(0.00189387, rel=1e-5)
    assert abs(rs.u_star) < 1e-12


@pytest.mark.parametrize("dim,n", [(2, 20), (3, 8)])
def test_noh_velocity_field(dim, n):
    ics = noh_ics(dim=dim, n=n, half_width=1.0)
    g = ics.particles[0]
    x = g["Coordinates"][:, :dim] - 1.0
    r = np.linalg.norm(x, axis=1)
    v = g["Velocities"][:, :dim]
    assert r.min() > 0  # no particle at the centre
    assert np.allclose(np.linalg.norm(v, axis=1), 1.0, rtol=1e-14)
    assert np.allclose(np.sum(v * x, axis=1) / r, -1.0, rtol=1e-14)  # v = -r_hat
    assert g["Masses"].sum() == pytest.approx(2.0 ** dim, rel=1e-12)
    assert ics.info["PostShockDensity"] == pytest.approx(4.0 ** dim)
    assert ics.info["ShockSpeed"] == pytest.approx(1.0 / 3.0)
    assert np.allclose(g["Velocities"][:, dim:], 0.0)


def test_noh_exact_density():
    t = 0.6
    assert noh_exact_density(0.1, t, 2) == pytest.approx(16.0)
    assert noh_exact_density(0.1, t, 3) == pytest.approx(64.0)
    assert noh_exact_density(0.3, t, 2) == pytest.approx(3.0)    # 1 + t / r
    assert noh_exact_density(0.3, t, 3) == pytest.approx(9.0)    # (1 + t / r)^2


def test_noh_rejects_odd_n():
    with pytest.raises(ValueError):
        noh_ics(dim=2, n=21)


@pytest.mark.parametrize("dim", [2, 3])
def test_coldflow_energy_ratio(dim):
    ics = coldflow_ics(dim=dim, n=8, ratio=1e6)
    g = ics.particles[0]
    m, u, v = g["Masses"], g["InternalEnergy"], g["Velocities"]
    ekin = 0.5 * np.sum(m * np.sum(v * v, axis=1))
    eth = np.sum(m * u)
    assert ekin / eth == pytest.approx(1e6, rel=1e-12)
    assert np.allclose(v, v[0]) and np.linalg.norm(v[0]) == pytest.approx(1.0)
    assert ics.info["Mach"] == pytest.approx(1.0 / math.sqrt(5 / 3 * 2 / 3 * 5e-7), rel=1e-12)
    d = ics.info["Direction"]
    assert np.count_nonzero(d[:dim]) == dim  # oblique to every lattice axis


def test_coldflow_perturbed_stays_in_box():
    ics = coldflow_ics(dim=2, n=8, amplitude=0.3, seed=3)
    x = ics.particles[0]["Coordinates"]
    assert np.all((x[:, :2] >= 0) & (x[:, :2] < 1))
    assert not np.allclose(x[:, :2] * 8 % 1, 0.5)


def test_deepbins_geometry():
    ics = deepbins_ics(n_core=16, contrast=100.0, ambient_spacing=1.0 / 64, growth=1.5)
    g, info = ics.particles[0], ics.info
    x = np.sort(g["Coordinates"][:, 0])
    gaps = np.diff(np.concatenate([x, [x[0] + 1.0]]))  # last gap across the periodic boundary
    assert np.all(gaps > 0)
    # neighbouring spacings differ by at most the growth factor (periodic)
    ratio = gaps[1:] / gaps[:-1]
    assert ratio.max() <= 1.5 * (1 + 1e-9) and ratio.min() >= 1 / 1.5 * (1 - 1e-9)
    assert gaps.min() == pytest.approx(info["SpacingCore"], rel=1e-9)
    assert gaps.max() == pytest.approx(info["SpacingAmbient"], rel=1e-9)
    assert info["SpacingAmbient"] == pytest.approx(1.0 / 64, rel=0.1)
    assert np.allclose(x + x[::-1], 1.0, atol=1e-15)  # mirror symmetric about 1/2
    assert len(x) == info["NCore"] + 2 * info["NRamp"] + info["NAmbient"]
    assert np.all(g["Masses"] == g["Masses"][0])


def test_deepbins_energy_profile_and_step_ratio():
    ics = deepbins_ics()
    g, info = ics.particles[0], ics.info
    x = g["Coordinates"][:, 0]
    u = g["InternalEnergy"][np.argsort(x)]
    half = u[len(u) // 2:]  # centre outwards
    assert np.all(np.diff(half) <= 0)  # u falls monotonically away from the core
    assert half[0] == 1.0 and half[-1] == 1e-8
    assert np.count_nonzero(u == 1.0) == info["NCore"]
    # the CFL steps of core and ambient differ by more than 2^20
    assert info["StepRatio"] > 2 ** 20
    assert info["ThermalEnergy"] == pytest.approx(np.sum(g["Masses"] * g["InternalEnergy"]))


@pytest.mark.parametrize("dim,n", [(2, 64), (3, 16)])
def test_sedov_contrast_helper(dim, n):
    p0 = sedov_p0_for_contrast(1e8, dim, n)
    ics = sedov_ics(dim=dim, n=n, p0=p0)
    info = ics.info
    assert (info["InjectedU"] + info["U0"]) / info["U0"] == pytest.approx(1e8, rel=1e-12)


@pytest.mark.parametrize("argv,count,gen", [
    (["toro123", "--npart", "40"], 40, "toro123"),
    (["noh", "--dim", "2", "--n", "10"], 100, "noh"),
    (["coldflow", "--dim", "3", "--n", "4", "--ratio", "1e4"], 64, "coldflow"),
    (["deepbins", "--n-core", "8", "--contrast", "50", "--ambient-spacing", "1/32"], None,
     "deepbins"),
])
def test_cli_subcommands(tmp_path, argv, count, gen):
    out = str(tmp_path / "ic")
    assert main(argv + ["-o", out, "-q"]) == 0
    with h5py.File(out + ".hdf5", "r") as f:
        n = int(np.sum(f["Header"].attrs["NumPart_Total"]))
        assert count is None or n == count
        assert f["ICInfo"].attrs["Generator"].decode() == gen
        assert f["ICInfo"].attrs["Command"].decode().startswith("make_ics.py " + argv[0])
