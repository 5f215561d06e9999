"""Sedov-Taylor solution (gadfly_py.sedov) against numerics.md 8.2 and conservation laws."""

import math

import numpy as np
import pytest

from gadfly_py import sedov

# numerics.md 8.2 table (the 3D values agree with Kamm & Timmes 2007).  D = 1, gamma = 5/3:
# the integral of Pi/(gamma-1) over 0 < xi < 1e-5, left out by a plain integration to
# xi = 1e-5, moves the 6th digit (1.183706 -> 1.183704; this module adds that tail).
XI0_TABLE = {(5 / 3, 1): 1.18371, (5 / 3, 2): 1.15379, (5 / 3, 3): 1.15167,
             (1.4, 1): 0.97543, (1.4, 2): 1.00402, (1.4, 3): 1.03278}
CASES = sorted(XI0_TABLE)


@pytest.mark.parametrize("gamma,dim", CASES)
def test_xi0_table(gamma, dim):
    assert sedov.xi0(gamma, dim) == pytest.approx(XI0_TABLE[(gamma, dim)], abs=1e-5)


def test_shock_radius_values():
    assert sedov.shock_radius(0.05) == pytest.approx(0.3475, abs=5e-5)
    assert sedov.shock_radius(0.1) == pytest.approx(0.4585, abs=5e-5)
    # Scaling R ~ (E t^2 / rho0)^(1/(D+2)).
    assert sedov.shock_radius(0.1, E=8.0, rho0=2.0, gamma=1.4, dim=2) == pytest.approx(
        sedov.xi0(1.4, 2) * (8.0 * 0.01 / 2.0) ** 0.25)
    assert sedov.shock_speed(0.1) == pytest.approx(0.4 * sedov.shock_radius(0.1) / 0.1)


@pytest.mark.parametrize("gamma,dim", CASES)
def test_post_shock_and_centre(gamma, dim):
    t, E, rho0 = 0.1, 2.0, 0.5
    sol = sedov.sedov_solution(gamma, dim)
    R = sol.shock_radius(t, E, rho0)
    rho, v, P = sol.profile(np.array([R * (1 - 1e-10), R * (1 + 1e-10)]), t, E, rho0, p0=1e-6)
    rho2, v2, P2 = sol.post_shock_state(t, E, rho0)
    assert rho2 == pytest.approx((gamma + 1) / (gamma - 1) * rho0)
    assert rho[0] == pytest.approx(rho2, rel=1e-7)
    assert v[0] == pytest.approx(v2, rel=1e-7) and P[0] == pytest.approx(P2, rel=1e-7)
    assert (rho[1], v[1], P[1]) == (rho0, 0.0, 1e-6)
    # Centre: V -> 1/gamma, G -> 0, Pi -> const (finite central pressure).
    V, G, Pi = sol.functions(np.array([1e-6, 1e-3, 1e-2]))
    assert V == pytest.approx(1.0 / gamma, rel=1e-6)
    assert G[0] < 1e-6 and np.all(np.diff(G) > 0)
    assert Pi[0] == pytest.approx(Pi[2], rel=1e-5) and Pi[0] > 0


def _quad(f, a, b, n=4000):
    """Composite 8-point Gauss-Legendre on [a, b] split into n cells (geometric towards 0)."""
    x, w = np.polynomial.legendre.leggauss(8)
    edges = np.concatenate([[0.0], np.geomspace(1e-6, 1.0, n)]) * (b - a) + a
    lo, hi = edges[:-1, None], edges[1:, None]
    pts = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
    return float(np.sum(0.5 * (hi - lo) * w * f(pts)))


@pytest.mark.parametrize("gamma,dim", CASES)
def test_mass_and_energy_of_profile(gamma, dim):
    """The swept-up mass is inside R_s (continuity: S_D int G xi^(D-1) = S_D / D, an
    independent check of the ODE integration) and the profile carries the energy E."""
    t, E, rho0 = 0.05, 1.5, 2.0
    sol = sedov.sedov_solution(gamma, dim)
    R = float(sol.shock_radius(t, E, rho0))
    S = sedov.surface_factor(dim)

    def mass(r):
        return S * r ** (dim - 1) * sol.profile(r, t, E, rho0)[0]

    def energy(r):
        rho, v, P = sol.profile(r, t, E, rho0)
        return S * r ** (dim - 1) * (0.5 * rho * v * v + P / (gamma - 1.0))

    assert _quad(mass, 0.0, R) == pytest.approx(rho0 * S * R ** dim / dim, rel=2e-7)
    assert _quad(energy, 0.0, R) == pytest.approx(E, rel=2e-7)


def test_dopri45_accuracy():
    t, y, _ = sedov.dopri45(lambda t, y: np.array([-y[0], np.cos(t)]), 0.0, [1.0, 0.0], 3.0,
                            rtol=1e-11, atol=1e-14)
    assert y[-1, 0] == pytest.approx(math.exp(-3.0), rel=1e-9)
    assert y[-1, 1] == pytest.approx(math.sin(3.0), rel=1e-9)
