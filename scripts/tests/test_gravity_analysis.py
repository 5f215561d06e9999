"""Self-gravity analysis functions (scripts/gadfly_py/gravity.py)."""

import math

import numpy as np
import pytest

from gadfly_py import gravity as grav
from gadfly_py.gravity import (direct_accelerations, direct_potential, direct_potential_energy,
                               free_fall_radius, free_fall_time, lagrangian_radii,
                               spline_force_kernel, spline_potential_kernel)

RHO0 = 3.0 / (4.0 * math.pi)  # G = M = R = 1 (numerics.md 8.11)


# ----------------------------------------------------------------------------- free fall

def test_free_fall_time():
    assert free_fall_time(RHO0) == pytest.approx(1.11072, abs=5e-6)  # quoted in numerics.md 8.11
    assert free_fall_time(4 * RHO0, G=2.0) == pytest.approx(1.11072 / math.sqrt(8), abs=5e-6)


def test_free_fall_radius_end_points_and_vectorisation():
    tff = free_fall_time(RHO0)
    assert free_fall_radius(0.7, 0.0, RHO0) == 0.7
    assert free_fall_radius(0.7, tff, RHO0) == 0.0
    assert free_fall_radius(0.7, 2 * tff, RHO0) == 0.0
    # close to t_ff, zeta = pi/2 - delta: t_ff - t = (2/3) delta^3 sqrt(3/(8 pi G rho0)), so
    # r / r0 = sin^2 delta ~ (3 pi/4 (1 - t/t_ff))^(2/3); the next order is ~delta^2 ~ 2e-4
    eps = 1e-6
    r = free_fall_radius(1.0, (1 - eps) * tff, RHO0)
    assert r == pytest.approx((0.75 * math.pi * eps) ** (2 / 3), rel=1e-3)
    r0 = np.array([0.1, 0.5, 1.0])
    t = np.array([[0.0], [0.3], [0.9]])
    out = free_fall_radius(r0, t, RHO0)
    assert out.shape == (3, 3) and np.allclose(out[0], r0)
    assert np.allclose(out / r0, out[:, :1] / r0[0])  # homologous: same r/r0 for all shells
    with pytest.raises(ValueError):
        free_fall_radius(1.0, -0.1, RHO0)


def test_free_fall_radius_inverts_the_parametric_solution():
    zeta = np.linspace(0.0, 0.5 * math.pi * 0.999, 200)
    t = math.sqrt(3 / (8 * math.pi * RHO0)) * (zeta + np.sin(zeta) * np.cos(zeta))
    # bisection to 2^-60 of pi/2: zeta exact to double precision, r to ~1e-15 absolute
    assert np.allclose(free_fall_radius(2.0, t, RHO0), 2.0 * np.cos(zeta) ** 2, rtol=0, atol=1e-12)


def test_free_fall_radius_against_orbit_integration():
    # r'' = -G M / r^2 from rest at r0 = 1 (M = 4 pi rho0 / 3 = 1), RK4 with dt = 1e-4 to
    # t = 0.9 t_ff: the global error ~ dt^4 r'''' is far below 1e-9 while r > 0.3.
    dt, t_end = 1e-4, 0.9 * free_fall_time(RHO0)
    y = np.array([1.0, 0.0])

    def rhs(s):
        return np.array([s[1], -1.0 / s[0] ** 2])

    n = int(round(t_end / dt))
    for _ in range(n):
        k1 = rhs(y)
        k2 = rhs(y + 0.5 * dt * k1)
        k3 = rhs(y + 0.5 * dt * k2)
        k4 = rhs(y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert y[0] == pytest.approx(free_fall_radius(1.0, n * dt, RHO0), rel=1e-9)


# ----------------------------------------------------------------------------- Lagrangian radii

def test_lagrangian_radii_exact_and_centre_of_mass():
    n = 1000
    rng = np.random.default_rng(1)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    r = (np.arange(n) + 0.5) / n  # mid-point rule: particle k holds mass fraction (k + 1/2)/N
    pos = np.concatenate([r[:, None] * d, -r[:, None] * d])  # symmetric: centre of mass 0
    frac = np.array([0.1, 0.5, 0.9])
    assert np.allclose(lagrangian_radii(pos, 1.0, frac), frac, atol=1e-12)
    shift = np.array([3.0, -1.0, 2.0])
    assert np.allclose(lagrangian_radii(pos + shift, 2.0, frac), frac, atol=1e-12)
    assert np.allclose(lagrangian_radii(pos + shift, 2.0, frac, center=shift), frac, atol=1e-12)
    # unequal masses: a heavy inner half holding 3/4 of the mass
    m = np.where(np.concatenate([r, r]) < 0.5, 3.0, 1.0)
    assert lagrangian_radii(pos, m, 0.75) == pytest.approx(0.5, abs=2e-3)


# ----------------------------------------------------------------------------- softening

def test_spline_kernel_continuity_and_limits():
    for u0 in (0.5, 1.0):  # the pieces meet (W2 and g continuous; numerics.md 6.1)
        lo, hi = u0 - 1e-12, u0 + 1e-12
        assert spline_potential_kernel(lo) == pytest.approx(spline_potential_kernel(hi), abs=1e-9)
        assert spline_force_kernel(lo) == pytest.approx(spline_force_kernel(hi), abs=1e-9)
    assert spline_potential_kernel(0.0) == pytest.approx(-2.8)  # -h/eps
    u = np.linspace(0.01, 1.5, 400)
    # g = W2'(u)/u (a = -grad phi): central differences, truncation error ~ 1e-12 at step 1e-6
    du = 1e-6
    dw = (spline_potential_kernel(u + du) - spline_potential_kernel(u - du)) / (2 * du)
    assert np.allclose(spline_force_kernel(u), dw / u, rtol=1e-6, atol=1e-6)


def test_pair_potential_newtonian_and_plummer_limits():
    eps = 0.05
    h = 2.8 * eps
    m1, m2, G = 2.0, 3.0, 1.5
    for r in (1.0001 * h, 2 * h, 10.0):
        pos = np.array([[0.0, 0.0, 0.0], [r, 0.0, 0.0]])
        w = direct_potential_energy(pos, [m1, m2], eps, G=G)
        assert w == pytest.approx(-G * m1 * m2 / r, rel=1e-13)  # Newtonian beyond h
    pos = np.zeros((2, 3))
    assert direct_potential_energy(pos, [m1, m2], eps, G=G) == pytest.approx(-G * m1 * m2 / eps)
    assert direct_potential(pos, [m1, m2], eps, G=G)[0] == pytest.approx(-G * m2 / eps)
    # inside h it is shallower than Newton, and eps = 0 gives Newton
    pos = np.array([[0.0, 0.0, 0.0], [0.5 * h, 0.0, 0.0]])
    w = direct_potential_energy(pos, [m1, m2], eps, G=G)
    assert w > -G * m1 * m2 / eps and w > -G * m1 * m2 / (0.5 * h)
    newton = -G * m1 * m2 / (0.5 * h)
    assert direct_potential_energy(pos, [m1, m2], 0.0, G=G) == pytest.approx(newton)
    # per-particle softening: the pair uses the larger h (GADGET-2)
    big = direct_potential_energy(pos, [m1, m2], [eps, 2 * eps], G=G)
    assert big == pytest.approx(G * m1 * m2 * spline_potential_kernel(0.25) / (2 * h))


def _cloud(n=60, seed=2):
    rng = np.random.default_rng(seed)
    pos = rng.normal(scale=0.3, size=(n, 3))
    mass = rng.uniform(0.5, 1.5, n)
    eps = rng.uniform(0.02, 0.08, n)  # pair supports 0.06-0.22: all three kernel regimes occur
    return pos, mass, eps


def test_accelerations_are_minus_gradient_of_potential():
    pos, mass, eps = _cloud()
    G = 0.7
    acc = direct_accelerations(pos, mass, eps, G=G)
    d = 1e-6
    # central differences of the particle's potential (and of the total energy / m_i):
    # truncation ~ d^2 phi''' ~ 1e-12 * 1e3, round-off ~ 1e-16 phi / d ~ 1e-9 (relative)
    for i in range(0, len(pos), 7):
        grad = np.empty(3)
        grad_w = np.empty(3)
        for k in range(3):
            p, q = pos.copy(), pos.copy()
            p[i, k] += d
            q[i, k] -= d
            grad[k] = (direct_potential(p, mass, eps, G, targets=[i])[0]
                       - direct_potential(q, mass, eps, G, targets=[i])[0]) / (2 * d)
            grad_w[k] = (direct_potential_energy(p, mass, eps, G)
                         - direct_potential_energy(q, mass, eps, G)) / (2 * d * mass[i])
        scale = np.abs(acc[i]).max()
        assert np.allclose(acc[i], -grad, rtol=0, atol=1e-6 * scale)
        assert np.allclose(acc[i], -grad_w, rtol=0, atol=1e-6 * scale)
    # Newton's third law (the pair softening max(h_i, h_j) is symmetric)
    force = mass[:, None] * acc
    assert np.allclose(force.sum(axis=0), 0.0, atol=1e-12 * np.abs(force).max())


def test_targets_energy_identity_and_chunking(monkeypatch):
    pos, mass, eps = _cloud(n=200, seed=5)
    phi = direct_potential(pos, mass, eps)
    w = direct_potential_energy(pos, mass, eps)
    assert w == pytest.approx(0.5 * float((mass * phi).sum()), rel=1e-12)
    acc = direct_accelerations(pos, mass, eps)
    sel = np.zeros(len(pos), dtype=bool)
    sel[[3, 50, 199]] = True
    assert np.allclose(direct_accelerations(pos, mass, eps, targets=sel), acc[sel], rtol=1e-14)
    assert np.allclose(direct_accelerations(pos, mass, eps, targets=[199, 3]), acc[[199, 3]])
    monkeypatch.setattr(grav, "_CHUNK_PAIRS", 700)  # blocks of 3 rows, ragged last block
    assert direct_potential_energy(pos, mass, eps) == pytest.approx(w, rel=1e-12)
    assert np.allclose(direct_potential(pos, mass, eps), phi, rtol=1e-12)
    assert np.allclose(direct_accelerations(pos, mass, eps), acc, rtol=1e-12)


def test_uniform_sphere_potential_energy():
    # Poisson sample of a uniform sphere: W -> -3/5 G M^2/R (1 - 1/N); relative noise of the
    # pair sum ~ 2 std(phi)/<phi>/sqrt(N) = 0.22/sqrt(N) (phi = -(3 - r^2)/2: <r^2> = 3/5,
    # <r^4> = 3/7, std/mean 0.109); allow 5 of these plus the softening (eps/R = 1e-3: ~1e-5).
    n = 3000
    rng = np.random.default_rng(4)
    d = rng.normal(size=(n, 3))
    pos = d / np.linalg.norm(d, axis=1, keepdims=True) * rng.random(n)[:, None] ** (1 / 3)
    w = direct_potential_energy(pos, 1.0 / n, 1e-3)
    assert w / (-0.6 * (1 - 1 / n)) == pytest.approx(1.0, abs=5 * 0.22 / math.sqrt(n) + 1e-4)
