"""Sound-wave ICs and their reference solutions (ics/gadfly_ics/soundwave.py)."""

import math

import h5py
import numpy as np
import pytest

from gadfly_ics.cli import main
from gadfly_ics.soundwave import (LinearReference, Medium, StretchMap, cell_masses,
                                  exact_state, soundwave_ics, wave_state)

GAMMA = 5.0 / 3.0


def _state(ics):
    g = ics.particles[0]
    x = g["Coordinates"][:, 0]
    rho = g["_density"]
    P = (GAMMA - 1.0) * rho * g["InternalEnergy"]
    return x, g["Masses"], g["Velocities"][:, 0], rho, P


def test_uniform_wave_is_the_linear_wave_to_second_order():
    A, n = 1e-4, 64
    ics = soundwave_ics(dim=1, n=n, amplitude=A)
    x, m, v, rho, P = _state(ics)
    s = np.sin(2 * np.pi * x)
    assert np.allclose(x, (np.arange(n) + 0.5) / n, rtol=0, atol=1e-15)
    assert np.max(np.abs(v - A * s)) < 1e-15          # v = c A sin(2 pi x), c = 1
    assert np.max(np.abs(rho - (1 + A * s))) < A ** 2  # + O(A^2)
    assert np.max(np.abs(P - (0.6 + A * s))) < A ** 2  # P0 + c^2 delta rho
    # uniform lattice: the masses carry the density (m = rho / n)
    assert np.allclose(m, rho / n, rtol=1e-15)
    assert ics.info["Generator"] == "soundwave" and ics.info["Profile"] == "simple"


def test_simple_wave_invariants_and_isentropy():
    A = 1e-3
    x = np.linspace(0, 1, 101)
    rho, v, P = wave_state(x, A)
    c = np.sqrt(GAMMA * P / rho)
    J_minus = v - 2 * c / (GAMMA - 1)
    assert np.ptp(J_minus) < 1e-14
    assert np.ptp(P / rho ** GAMMA) < 1e-14


def test_exact_state_translates_and_steepens():
    A = 1e-4
    x = np.linspace(0, 1, 257)
    r0 = wave_state(x, A)
    rt = exact_state(x, 0.0, A)
    for a, b in zip(r0, rt):
        assert np.max(np.abs(a - b)) < 1e-15
    # one period: the translated wave up to the O(A^2 t) steepening (k (gamma+1)/2 A^2 t)
    _, v1, _ = exact_state(x, 1.0, A)
    dev = np.max(np.abs(v1 - A * np.sin(2 * np.pi * (x - 1.0))))
    bound = 2 * np.pi * (GAMMA + 1) / 2 * A ** 2
    assert 0.3 * bound < dev < 1.01 * bound
    # characteristics: v is constant along x = xi + (c0 + (gamma+1)/2 v0) t
    xi = np.linspace(0, 1, 33)
    v0 = A * np.sin(2 * np.pi * xi)
    xt = np.mod(xi + (1 + (GAMMA + 1) / 2 * v0) * 0.7, 1.0)
    assert np.max(np.abs(exact_state(xt, 0.7, A)[1] - v0)) < 1e-16


def test_stratified_background_is_in_pressure_equilibrium():
    ratio = 4.0
    ics = soundwave_ics(dim=1, n=64, amplitude=0.0, c_ratio=ratio)
    x, m, v, rho, P = _state(ics)
    assert np.all(v == 0)
    assert np.max(np.abs(P - 0.6)) < 1e-15
    c = np.sqrt(GAMMA * P / rho)
    med = Medium(ratio)
    assert np.allclose(c, med.c0(x), rtol=1e-14)
    assert med.c0(0.0) / med.c0(0.5) == pytest.approx(ratio, rel=1e-14)
    assert np.allclose(m, rho / 64, rtol=1e-15)
    assert ics.info["Profile"] == "linear" and ics.info["SoundSpeedRatio"] == ratio
    with pytest.raises(ValueError):
        soundwave_ics(c_ratio=ratio, profile="simple")


def test_stratified_wave_is_locally_right_moving():
    A, ratio = 1e-6, 4.0
    ics = soundwave_ics(dim=1, n=32, amplitude=A, c_ratio=ratio)
    x, m, v, rho, P = _state(ics)
    med = Medium(ratio)
    Z = med.rho0(x) * med.c0(x)
    assert np.allclose(P - 0.6, Z * v, rtol=1e-9, atol=1e-22)  # delta P = Z v
    assert np.allclose(rho / med.rho0(x) - 1, A * np.sin(2 * np.pi * x), rtol=0, atol=1e-14)


def test_linear_reference_uniform_medium_is_the_translated_wave():
    A = 1e-6
    ref = LinearReference(A, Medium(1.0), modes=32)
    x = np.linspace(0, 1, 50)
    for t in (0.0, 0.3, 1.0):
        v, P = ref.state(x, t)
        assert np.max(np.abs(v - A * np.sin(2 * np.pi * (x - t)))) < 1e-6 * A
        assert np.max(np.abs(P - 0.6 - A * np.sin(2 * np.pi * (x - t)))) < 1e-15


def test_linear_reference_stratified_energy_and_modes():
    A = 1e-6
    med = Medium(4.0)
    ref = LinearReference(A, med, modes=128)
    x = np.arange(128) / 128
    v0, P0 = ref.state(x, 0.0)
    _, v_ic, p_ic = wave_state(x, A, med, "linear")
    assert np.max(np.abs(v0 - v_ic)) < 1e-15 * A * 1e3
    assert np.max(np.abs(P0 - p_ic)) < 1e-12 * A

    def acoustic_energy(t):
        dv, dP = ref.grid_state(t)
        return np.mean(0.5 * ref.rho0 * dv ** 2 + dP ** 2 / (2 * GAMMA * med.P0))

    e0 = acoustic_energy(0.0)
    for t in (0.4, 1.0, 3.0):
        assert acoustic_energy(t) == pytest.approx(e0, rel=1e-10)
    # the stratification reflects part of the wave: the solution is not the translated one
    v1, _ = ref.state(x, 1.0)
    assert np.max(np.abs(v1 - v_ic)) > 0.05 * A
    # spectral convergence: 96 and 128 modes agree to 1e-6 relative (128 and 256: 1e-9)
    v96, _ = LinearReference(A, med, modes=96).state(x, 1.0)
    assert np.max(np.abs(v96 - v1)) < 1e-6 * A


def test_stretched_lattice_spacing_and_cell_masses():
    n, s = 40, 0.6
    ics = soundwave_ics(dim=1, n=n, amplitude=1e-3, stretch=s)
    x, m, *_ = _state(ics)
    xs = np.sort(x)
    d = np.diff(np.concatenate([xs, [xs[0] + 1.0]]))
    assert d.min() == pytest.approx((1 - s) / n, rel=0.02)
    assert d.max() == pytest.approx((1 + s) / n, rel=0.02)
    assert ics.info["SpacingRatio"] == pytest.approx((1 + s) / (1 - s))
    # the cell masses integrate the density exactly (5-point Gauss of a smooth integrand)
    rho_int = np.mean(wave_state(np.linspace(0, 1, 100001)[:-1], 1e-3)[0])
    assert m.sum() == pytest.approx(rho_int, rel=1e-12)
    # uniform density, stretched map: each mass is the cell length
    xm = StretchMap(s)
    lengths = xm((np.arange(n) + 1) / n) - xm(np.arange(n) / n)
    assert np.allclose(cell_masses(n, xm, lambda y: np.ones_like(y)), lengths, rtol=1e-13)


def test_3d_lattice_and_box():
    n, nt = 16, 4
    ics = soundwave_ics(dim=3, n=n, amplitude=1e-4, c_ratio=2.0, n_trans=nt)
    g = ics.particles[0]
    pos = g["Coordinates"]
    assert len(pos) == n * nt * nt
    assert np.allclose(ics.box, [1.0, nt / n, nt / n])
    assert len(np.unique(np.round(pos[:, 1], 12))) == nt
    assert np.all(g["Velocities"][:, 1:] == 0)
    # mass per unit area along x equals the 1D one
    g1 = soundwave_ics(dim=1, n=n, amplitude=1e-4, c_ratio=2.0).particles[0]
    assert g["Masses"].sum() / (nt / n) ** 2 == pytest.approx(g1["Masses"].sum(), rel=1e-13)


def test_cli_soundwave_writes_icinfo(tmp_path):
    out = str(tmp_path / "sw")
    assert main(["soundwave", "--n", "32", "--c-ratio", "4", "--amplitude", "1e-6", "-o", out,
                 "-q"]) == 0
    with h5py.File(out + ".hdf5", "r") as f:
        info = f["ICInfo"].attrs
        assert info["Generator"].decode() == "soundwave"
        assert info["SoundSpeedRatio"] == 4.0 and info["Amplitude"] == 1e-6
        assert info["Profile"].decode() == "linear"
        assert info["Command"].decode().startswith("make_ics.py soundwave")
        assert int(f["Header"].attrs["Dimension"]) == 1
        assert int(np.sum(f["Header"].attrs["NumPart_Total"])) == 32


@pytest.mark.parametrize("bad", [dict(dim=2), dict(n=2), dict(stretch=1.0), dict(c_ratio=0.5),
                                 dict(direction=0), dict(profile="cosine")])
def test_rejects_bad_input(bad):
    with pytest.raises(ValueError):
        soundwave_ics(**bad)
