"""plot_density.py: the Plummer demo plot and its printed deviation table."""

import h5py
import numpy as np
import pytest

import plot_density
from gadfly_ics import plummer_ics, write_ics
from gadfly_py.analytic import (plummer_density, plummer_enclosed_mass,
                                plummer_half_mass_radius)
from gadfly_py.snapshot import read_snapshot


def _snapshot_with_density(tmp_path, noise=0.02):
    (path,) = write_ics(plummer_ics(npart=3000, a=1.0, mass=2.0, seed=9), str(tmp_path / "snap_000"))
    rng = np.random.default_rng(0)
    with h5py.File(path, "r+") as f:
        x = f["PartType0/Coordinates"][...]
        r = np.linalg.norm(x, axis=1)
        f["PartType0/Density"] = plummer_density(r, 2.0, 1.0) * (1 + noise * rng.normal(size=len(r)))
    return path


def test_demo_plot_and_table(tmp_path, capsys):
    path = _snapshot_with_density(tmp_path)
    out = tmp_path / "plots" / "density.png"
    assert plot_density.main([path, "-o", str(out), "--plummer-mass", "2", "--plummer-a", "1",
                              "--center", "0", "0", "0"]) == 0
    text = capsys.readouterr().out
    assert "median (rho-rho_P)/rho_P" in text and "wrote" in text
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000
    prof = plot_density.density_profile(read_snapshot(path), mass=2.0, a=1.0, centre=[0, 0, 0])
    well_sampled = prof["counts"] >= 50
    assert well_sampled.sum() >= 8
    assert np.all(np.abs(prof["median_dev"][well_sampled]) < 0.01)  # 2% noise, median


def test_defaults_fit_mass_and_scale_radius(tmp_path):
    path = _snapshot_with_density(tmp_path, noise=0.0)
    prof = plot_density.density_profile(read_snapshot(path))
    assert prof["M"] == pytest.approx(2.0, rel=1e-12)  # total gas mass
    assert abs(prof["a"] - 1.0) < 0.05  # from the half-mass radius of 3000 particles
    assert abs(np.linalg.norm(prof["centre"])) < 0.1  # centre of mass (isolated)


def test_shell_average_without_density(tmp_path, capsys):
    (path,) = write_ics(plummer_ics(npart=4000, seed=3), str(tmp_path / "ic"))
    out = tmp_path / "ic.png"
    assert plot_density.main([path, "-o", str(out), "--plummer-mass", "1", "--plummer-a", "1"]) == 0
    assert "shell-averaged" in capsys.readouterr().out and out.exists()


def test_analytic_helpers():
    a = 1.7
    rh = plummer_half_mass_radius(a)
    assert plummer_enclosed_mass(rh, 3.0, a) == pytest.approx(1.5, rel=1e-12)
    assert plummer_density(0.0, 3.0, a) == pytest.approx(9.0 / (4 * np.pi * a ** 3))
