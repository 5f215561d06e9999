"""Self-gravity ICs (ics/gadfly_ics/gravity.py): glass, cold and Evrard spheres, N-body Plummer."""

import math

import h5py
import numpy as np
import pytest

from gadfly_ics.cli import main
from gadfly_ics.gravity import (HENON_A, bond_order_q6, cold_sphere_ics, evrard_ics,
                                glass_quality, glass_sphere, make_glass, plummer_analytic,
                                plummer_lagrangian_radii, plummer_nbody_ics,
                                sample_plummer_speeds)
from gadfly_py.gravity import direct_potential, direct_potential_energy, lagrangian_radii

N_GLASS = 4096


@pytest.fixture(scope="module")
def glass():
    return make_glass(N_GLASS, seed=3)


def _fcc(m):
    base = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]])
    g = np.stack(np.meshgrid(*[np.arange(m)] * 3, indexing="ij"), axis=-1).reshape(-1, 3)
    return ((g[:, None, :] + base[None] + 0.25) / m).reshape(-1, 3)


# ----------------------------------------------------------------------------- glass

def test_glass_deterministic_and_in_unit_cube(glass):
    assert glass.shape == (N_GLASS, 3) and np.all(glass >= 0) and np.all(glass < 1)
    small = make_glass(1000, seed=3, iterations=20)
    assert np.array_equal(small, make_glass(1000, seed=3, iterations=20, workers=1))  # threads
    assert not np.array_equal(small, make_glass(1000, seed=4, iterations=20))


def test_quality_metrics_on_references():
    # The metrics themselves, on a Poisson sample of the same size and on a perfect fcc crystal.
    poisson = glass_quality(np.random.default_rng(0).random((N_GLASS, 3)))
    # closest of N^2/2 Poisson pairs: min/mean nn ~ 1.26 N^(-1/3) = 0.08; cell counts and the
    # 62 lowest modes are Poisson: 1 within sqrt(2/512) = 0.06 and 1/sqrt(62) = 0.13 (1 sigma)
    assert poisson["nn_min_over_mean"] < 0.3
    assert poisson["cell_sigma_over_poisson"] == pytest.approx(1.0, abs=0.25)
    assert poisson["lowk_power"] == pytest.approx(1.0, abs=0.6)
    assert poisson["q6_mean"] == pytest.approx(0.29, abs=0.03)  # random bond directions
    fcc = bond_order_q6(_fcc(6))
    assert np.allclose(fcc, 0.57452, atol=5e-5)  # Steinhardt et al. 1983, Table I


def test_glass_is_uniform_but_not_a_lattice(glass):
    q = glass_quality(glass)
    # Thresholds (seeds 1-3 give 0.88-0.90, 0.47-0.50, 7e-4-8e-4, 0.315 for the four figures):
    # * no close pairs: min/mean nn distance > 0.6, 7.5 times the Poisson mean 0.08;
    assert q["nn_min_over_mean"] > 0.6
    # * counts in cells of 8 points fluctuate < 0.65 of Poisson's (Poisson: 1 +- 0.06; in
    #   cells this small the glass's points near the cell faces set the noise);
    assert q["cell_sigma_over_poisson"] < 0.65
    # * large scales relaxed by the mesh gravity: the lowest modes carry < 1% of Poisson power
    #   (Poisson: 1 +- 0.13);
    assert q["lowk_power"] < 0.01
    # * no crystal: mean q6 < 0.42, well below the least ordered close packing (hcp 0.485;
    #   fcc 0.575, bcc 0.51), and a spread of nearest-neighbour distances (a lattice has 0).
    assert q["q6_mean"] < 0.42
    assert q["nn_cv"] > 0.01


def test_glass_sphere_tiling_and_count():
    pos, meta = glass_sphere(20000, radius=2.0, seed=1, iterations=16, glass_max=8000)
    assert meta["GlassTiles"] == 2 and meta["GlassN"] == round(20000 * 6 / math.pi / 8)
    r = np.linalg.norm(pos, axis=1)
    assert r.max() < 2.0 and len(pos) == pytest.approx(20000, rel=0.01)


# ----------------------------------------------------------------------------- spheres

def test_cold_sphere():
    ics = cold_sphere_ics(npart=3000)
    f = ics.particles[1]
    x, m = f["Coordinates"], f["Masses"]
    r = np.linalg.norm(x, axis=1)
    assert not ics.periodic and ics.box.max() == 0 and list(ics.particles) == [1]
    # glass count in the sphere: the surface shell alone (~N^(2/3) points) decides it
    assert len(m) == pytest.approx(3000, rel=0.02)
    assert m.sum() == pytest.approx(1.0, rel=1e-12) and np.all(m == m[0])
    assert r.max() < 1.0 and np.all(f["Velocities"] == 0)
    assert "InternalEnergy" not in f
    # centre of mass: Poisson's rms offset is sqrt(3/5)/sqrt(N) = 0.014; seeds 42, 1, 2 of
    # the glass give 0.002-0.004
    assert np.linalg.norm(x.mean(axis=0)) < 0.01
    frac = np.array([0.1, 0.25, 0.5, 0.75, 0.9])
    # Uniform sphere: r_f = R f^(1/3).  Poisson sampling scatters r_f by
    # sqrt((1-f)/(f N))/3 (1.8% at f = 0.1, N = 3000).  The glass's count in a sphere
    # fluctuates with its surface only: 8 seeds give at most 0.85% (at f = 0.1) and 0.3% at
    # f = 0.9 (the total count in the cut sphere, +-0.5%, shifts r_f by a third of it).
    # Allow 1.5%, still below Poisson's 1 sigma where the glass noise is largest.
    assert np.allclose(lagrangian_radii(x, m, frac), frac ** (1 / 3), rtol=0.015)
    # Potential energy -3/5 G M^2/R, less the glass's correlation-hole deficit (each particle
    # misses the mass of its own neighbourhood; measured 1.5 N^(-2/3) = 0.7% at N = 3000 and
    # 0.33% at 1e4): allow 3 N^(-2/3).
    w = direct_potential_energy(x, m, 1e-4)
    assert w / ics.info["PotentialEnergy"] == pytest.approx(1.0, abs=3 * len(m) ** (-2 / 3))
    assert ics.info["FreeFallTime"] == pytest.approx(1.11072, abs=5e-6)  # numerics.md 8.11


def test_cold_sphere_gas_u_and_scaling():
    ics = cold_sphere_ics(npart=500, ptype=0, mass=2.0, radius=3.0)
    assert list(ics.particles) == [0]
    gas = ics.particles[0]
    assert np.allclose(gas["InternalEnergy"], 1e-6 * 2.0 / 3.0)  # 1e-6 G M / R
    assert np.linalg.norm(gas["Coordinates"], axis=1).max() < 3.0
    assert gas["Masses"].sum() == pytest.approx(2.0)
    assert ics.info["Density"] == pytest.approx(3 * 2.0 / (4 * math.pi * 27.0))


def test_evrard():
    ics = evrard_ics(npart=3000)
    gas = ics.particles[0]
    x, m = gas["Coordinates"], gas["Masses"]
    r = np.linalg.norm(x, axis=1)
    assert not ics.periodic and list(ics.particles) == [0]
    assert r.max() < 1.0 and m.sum() == pytest.approx(1.0) and np.all(m == m[0])
    assert np.all(gas["InternalEnergy"] == 0.05) and np.all(gas["Velocities"] == 0)
    frac = np.array([0.1, 0.25, 0.5, 0.75, 0.9])
    # M(<r) = M (r/R)^2: r_f = R f^(1/2).  The remap multiplies the glass sphere's relative
    # radius errors (allowance 1.5%, test_cold_sphere) by 3/2: allow 2.25% (8 seeds: <= 1.1%).
    assert np.allclose(lagrangian_radii(x, m, frac, center=np.zeros(3)), frac ** 0.5,
                       rtol=0.0225)
    assert np.allclose(gas["_density"], 1.0 / (2 * math.pi * r))  # M / (2 pi R^2 r)
    info = ics.info
    assert info["PotentialEnergy"] == pytest.approx(-2 / 3)  # numerics.md 8.8
    assert info["TotalEnergy"] == pytest.approx(-0.61667, abs=5e-6)
    # direct sum, same correlation-hole allowance as for the uniform sphere
    w = direct_potential_energy(x, m, 1e-4)
    assert w / info["PotentialEnergy"] == pytest.approx(1.0, abs=3 * len(m) ** (-2 / 3))


# ----------------------------------------------------------------------------- Plummer

def test_plummer_analytic_closed_forms():
    ref = plummer_analytic(a=1.0, mass=1.0)
    assert ref["W"] == pytest.approx(-3 * math.pi / 32, rel=1e-14)
    assert ref["W_trunc"] == pytest.approx(ref["W"], rel=1e-14)  # theta = pi/2
    assert ref["K_trunc"] == pytest.approx(-ref["W"] / 2, rel=1e-14)
    assert ref["virial_ratio"] == pytest.approx(1.0, rel=1e-14)
    assert ref["r_half"] == pytest.approx(1.3048, abs=1e-4)
    # truncated integrals against the trapezoidal rule on a fine grid (error ~ 1e-12)
    s = np.linspace(0.0, 20.0, 2_000_001)
    t = plummer_analytic(a=1.0, mass=1.0, rmax=20.0)
    assert t["W_trunc"] == pytest.approx(-np.trapezoid(3 * s ** 4 / (1 + s * s) ** 4, s), rel=1e-9)
    assert t["K_trunc"] == pytest.approx(0.75 * np.trapezoid(s ** 2 / (1 + s * s) ** 3, s),
                                         rel=1e-9)
    # Henon units: E = W/2 = -1/4, crossing time 2 sqrt(2)
    h = plummer_analytic(a=HENON_A)
    assert h["E"] == pytest.approx(-0.25) and h["t_cross"] == pytest.approx(2 * math.sqrt(2))
    assert plummer_lagrangian_radii(0.5, 2.0) == pytest.approx(2.0 * ref["r_half"])


def test_plummer_speed_distribution():
    # q = v/v_e follows g(q) = q^2 (1-q^2)^(7/2): Kolmogorov-Smirnov at the 1% level.
    rng = np.random.default_rng(11)
    r = rng.uniform(0.0, 5.0, 20000)
    q = np.sort(sample_plummer_speeds(r, 1.0, 1.0, rng) / (math.sqrt(2) * (r * r + 1) ** -0.25))
    grid = np.linspace(0.0, 1.0, 100001)
    cdf = np.cumsum(grid ** 2 * (1 - grid ** 2) ** 3.5)
    cdf /= cdf[-1]
    ks = np.max(np.abs(np.interp(q, grid, cdf) - (np.arange(len(q)) + 0.5) / len(q)))
    assert ks < 1.63 / math.sqrt(len(q))


def test_plummer_nbody_virial_equilibrium():
    n = 4000
    ics = plummer_nbody_ics(npart=n, seed=42)
    f = ics.particles[1]
    x, v, m = f["Coordinates"], f["Velocities"], f["Masses"]
    assert np.allclose(x.mean(axis=0), 0, atol=1e-13) and np.allclose(v.mean(axis=0), 0, atol=1e-15)
    phi = direct_potential(x, m, 0.0)  # Newtonian, direct summation
    w = 0.5 * float((m * phi).sum())
    v2 = (v ** 2).sum(axis=1)
    k = 0.5 * float((m * v2).sum())
    ratio = 2 * k / -w
    # Sampling noise of 2K/|W| by the delta method: ln(2K) and ln|W| have per-particle
    # influences v_i^2/<v^2> and 2 phi_i/<phi> (W is a pair sum, hence the 2), so
    # sigma = ratio std(z)/sqrt(N), z = v^2/<v^2> - 2 phi/<phi> (about 0.8/sqrt(N); 40 seeds at
    # N = 2000 scatter by 0.83 of this estimate).  The (1 - 1/N) biases of the pair sum and of
    # the mean-velocity subtraction cancel in the ratio.  Allow 4 sigma about the expected
    # 2 K_trunc/|W_trunc| (1.0002 at rmax = 20 a).
    sigma = ratio * np.std(v2 / v2.mean() - 2 * phi / phi.mean()) / math.sqrt(n)
    assert ratio == pytest.approx(ics.info["VirialRatio"], abs=4 * sigma)
    assert sigma < 1.5 / math.sqrt(n)
    # W itself: relative noise sqrt(4 Var(phi)/<phi>^2 / N) = 0.78/sqrt(N) (exact Plummer
    # moments <phi^2> = 0.4, <phi> = 3 pi/16): allow 4 of these.
    assert w / ((1 - 1 / n) * ics.info["PotentialEnergyTruncated"]) == pytest.approx(
        1.0, abs=4 * 0.78 / math.sqrt(n))


def test_plummer_nbody_lagrangian_radii():
    n = 10000
    ics = plummer_nbody_ics(npart=n, seed=42)
    f = ics.particles[1]
    frac = ics.info["LagrangianFractions"]
    r_num = lagrangian_radii(f["Coordinates"], f["Masses"], frac)
    r_ref = ics.info["LagrangianRadii"]
    assert np.allclose(r_ref, plummer_lagrangian_radii(frac, 1.0, 20.0))
    # The f-quantile of N draws scatters by sqrt(f(1-f)/N) in X; d ln r / d ln X =
    # X^(-2/3) / (3 (X^(-2/3) - 1)) turns it into a relative radius error (60 seeds: std of
    # the deviations 0.9-1.1 sigma, largest 3.5 sigma).  Allow 4 sigma.
    x = frac * ics.info["TotalParticleMass"]
    sig = np.sqrt(frac * (1 - frac) / n) / frac * x ** (-2 / 3) / (3 * (x ** (-2 / 3) - 1))
    assert np.all(np.abs(r_num / r_ref - 1) < 4 * sig)


def test_plummer_nbody_options():
    a = plummer_nbody_ics(npart=2000, seed=5)
    b = plummer_nbody_ics(npart=2000, seed=5)
    assert np.array_equal(a.particles[1]["Velocities"], b.particles[1]["Velocities"])
    assert not a.periodic and a.box.max() == 0
    x = a.particles[1]["Coordinates"]
    assert np.linalg.norm(x, axis=1).max() < 20.0 + 1.0  # rmax = 20a, plus the COM shift
    assert a.particles[1]["Masses"].sum() == pytest.approx(20 ** 3 / 401 ** 1.5)  # M X_max
    h = plummer_nbody_ics(npart=500, henon=True, rmax=0)
    assert h.info["PlummerScaleRadius"] == pytest.approx(3 * math.pi / 16)
    assert h.particles[1]["Masses"].sum() == pytest.approx(1.0)
    with pytest.raises(ValueError):
        plummer_nbody_ics(npart=10, henon=True, a=2.0)


# ----------------------------------------------------------------------------- CLI

@pytest.mark.parametrize("argv,ptype,box", [
    (["glass", "--npart", "512", "--iterations", "8"], 1, 1.0),
    (["glass", "--npart", "512", "--iterations", "8", "--ptype", "0", "--box", "2"], 0, 2.0),
    (["cold-sphere", "--npart", "800", "--iterations", "8"], 1, 0.0),
    (["cold-sphere", "--npart", "800", "--type", "0", "--hsml", "--iterations", "8"], 0, 0.0),
    (["evrard", "--npart", "800", "--hsml", "--iterations", "8"], 0, 0.0),
    (["plummer-nbody", "--npart", "300", "--henon"], 1, 0.0),
])
def test_cli(tmp_path, argv, ptype, box):
    out = str(tmp_path / "ic")
    assert main(argv + ["-o", out, "-q"]) == 0
    with h5py.File(out + ".hdf5", "r") as f:
        assert f["Header"].attrs["BoxSize"] == box
        counts = f["Header"].attrs["NumPart_Total"]
        assert counts[ptype] > 0 and counts.sum() == counts[ptype]
        g = f[f"PartType{ptype}"]
        assert ("InternalEnergy" in g) == (ptype == 0)
        if "--hsml" in argv:
            assert np.all(g["SmoothingLength"][:] > 0)
        assert f["ICInfo"].attrs["Command"].decode().startswith("make_ics.py " + argv[0])
