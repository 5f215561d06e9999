"""Exact Riemann solver (gadfly_py.riemann) against published values.

References: Toro (2009), Riemann Solvers and Numerical Methods for Fluid Dynamics, 3rd ed.,
Table 4.1 (initial data of tests 1-5, gamma = 1.4) and Table 4.3 (exact p*, u*, rho*L, rho*R);
numerics.md 8.1 (Sod, GIZMO variant, Mach-parametrised P_R).
"""

import math

import numpy as np
import pytest

from gadfly_py import riemann
from gadfly_py.riemann import (GIZMO_RIGHT, SOD_LEFT, SOD_RIGHT, TORO_TESTS, RiemannSolver,
                               periodic_tube_solution, pressure_for_mach, sod_solution,
                               tube_valid_until)

# Toro (2009) Table 4.3: p*, u*, rho*L, rho*R as published (strings: the number of digits
# sets the tolerance, one unit in the last digit, as Toro's 1691.64 for 1691.647 is truncated
# and the test-5 inputs are themselves rounded to 6 digits).
TORO_STAR = {
    1: ("0.30313", "0.92745", "0.42632", "0.26557"),
    2: ("0.00189", "0.00000", "0.02185", "0.02185"),
    3: ("460.894", "19.5975", "0.57506", "5.99924"),
    4: ("46.0950", "-6.19633", "5.99242", "0.57511"),
    5: ("1691.64", "8.68975", "14.2823", "31.0426"),
}


def _unit(published: str) -> float:
    """One unit in the last digit of a published decimal number."""
    return 10.0 ** -(len(published.split(".")[1]) if "." in published else 0)


@pytest.mark.parametrize("test", [1, 2, 3, 4, 5])
def test_toro_star_states(test):
    left, right = TORO_TESTS[test]
    rs = RiemannSolver(left, right, 1.4)
    got = (rs.p_star, rs.u_star, rs.rho_star_l, rs.rho_star_r)
    # Test 5 with the 6-digit inputs of Table 4.1 moves u* by 2.4e-5 (8.68977).
    units = 3 if test == 5 else 1
    for value, pub in zip(got, TORO_STAR[test]):
        assert abs(value - float(pub)) <= units * _unit(pub), (test, value, pub)


def test_toro_test5_from_unrounded_states():
    """Toro's test 5 collides the shocked states of tests 3 and 4; built from the unrounded
    star states it reproduces Table 4.3 to the last published digit."""
    a = RiemannSolver(*TORO_TESTS[3], 1.4)
    b = RiemannSolver(*TORO_TESTS[4], 1.4)
    rs = RiemannSolver((a.rho_star_r, a.u_star, a.p_star), (b.rho_star_l, b.u_star, b.p_star), 1.4)
    got = (rs.p_star, rs.u_star, rs.rho_star_l, rs.rho_star_r)
    for value, pub in zip(got, TORO_STAR[5]):
        assert abs(value - float(pub)) <= _unit(pub), (value, pub)


def test_star_state_is_root_and_waves_consistent():
    for left, right in TORO_TESTS.values():
        rs = RiemannSolver(left, right, 1.4)
        f, _ = rs._F(rs.p_star)
        assert abs(f) < 1e-10 * max(1.0, abs(rs.u_l) + abs(rs.u_r) + rs.c_l + rs.c_r)
        # The sampled solution is continuous in p and u across the contact.
        eps = 1e-9
        _, u_a, p_a = rs.sample(np.array([rs.u_star - eps]))
        _, u_b, p_b = rs.sample(np.array([rs.u_star + eps]))
        assert p_a[0] == pytest.approx(rs.p_star) and p_b[0] == pytest.approx(rs.p_star)
        assert u_a[0] == pytest.approx(u_b[0], abs=1e-9)


def test_sod_values_numerics_8_1():
    rs = RiemannSolver(SOD_LEFT, SOD_RIGHT, 1.4)
    w = rs.wave_speeds()
    assert rs.rho_star_l == pytest.approx(0.42632, abs=5e-6)
    assert rs.rho_star_r == pytest.approx(0.26557, abs=5e-6)
    assert w["right_shock"] == pytest.approx(1.75216, abs=5e-6)
    assert rs.shock_mach() == pytest.approx(1.656, abs=5e-4)
    assert rs.c_l == pytest.approx(1.18322, abs=5e-6)
    assert rs.c_l * (rs.p_star / 1.0) ** rs.g1 == pytest.approx(0.99773, abs=5e-6)
    pos = [0.5 + 0.2 * w[k] for k in ("left_head", "left_tail", "contact", "right_shock")]
    assert pos == pytest.approx([0.2634, 0.4859, 0.6855, 0.8504], abs=5e-5)
    # Sampled plateaux.
    rho, u, p = sod_solution(np.array([0.1, 0.6, 0.75, 0.95]), 0.2)
    assert rho == pytest.approx([1.0, rs.rho_star_l, rs.rho_star_r, 0.125])
    assert u == pytest.approx([0.0, rs.u_star, rs.u_star, 0.0])
    assert p == pytest.approx([1.0, rs.p_star, rs.p_star, 0.1])


def test_gizmo_variant():
    rs = RiemannSolver(SOD_LEFT, GIZMO_RIGHT, 1.4)
    assert rs.p_star == pytest.approx(0.42935, abs=5e-6)
    assert rs.u_star == pytest.approx(0.67310, abs=5e-6)
    assert rs.rho_star_l == pytest.approx(0.54666, abs=5e-6)
    assert rs.rho_star_r == pytest.approx(0.45733, abs=5e-6)
    assert rs.wave_speeds()["right_shock"] == pytest.approx(1.48474, abs=5e-6)
    assert rs.shock_mach() == pytest.approx(1.481, abs=5e-4)


# numerics.md 8.1 table (rho_L = P_L = 1, gamma = 1.4).
MACH_TABLE = {
    0.125: [1.3601e-1, 5.9240e-2, 2.2453e-2, 7.4952e-3, 1.8170e-3, 4.5081e-4, 2.0008e-4,
            7.1977e-5, 1.7989e-5],
    0.25: [1.7247e-1, 7.7708e-2, 3.0016e-2, 1.0105e-2, 2.4579e-3, 6.1032e-4, 2.7091e-4,
           9.7466e-5, 2.4360e-5],
}
MACHS = [1.5, 2, 3, 5, 10, 20, 30, 50, 100]


@pytest.mark.parametrize("rho_r", [0.125, 0.25])
def test_mach_parametrised_pressure_round_trip(rho_r):
    for mach, p_tab in zip(MACHS, MACH_TABLE[rho_r]):
        p_r = pressure_for_mach(mach, 1.0, 1.0, rho_r, 1.4)
        assert p_r == pytest.approx(p_tab, rel=6e-5), (mach, p_r, p_tab)
        assert riemann.shock_mach((1.0, 0.0, 1.0), (rho_r, 0.0, p_r), 1.4) == pytest.approx(
            mach, rel=1e-9)


def test_mach_agrees_with_ic_generator():
    sod = pytest.importorskip("gadfly_ics.sod")
    for mach in (2.0, 30.0):
        assert pressure_for_mach(mach, gamma=5 / 3) == pytest.approx(
            sod.pressure_for_mach(mach, gamma=5 / 3), rel=1e-10)


def _integrals(x, rho, u, p, gamma):
    dx = x[1] - x[0]
    e = p / (gamma - 1.0) + 0.5 * rho * u * u
    return np.sum(rho) * dx, np.sum(rho * u) * dx, np.sum(e) * dx


@pytest.mark.parametrize("test", [1, 2, 3, 4, 5])
def test_conservation_in_closed_box(test):
    """Mass and energy in [0, 1] are conserved while the waves stay inside; the momentum
    changes by the boundary pressure and momentum fluxes, (P + rho u^2)_L - (...)_R per unit time.
    Integrals of the sampled solution on a fine midpoint grid."""
    gamma = 1.4
    left, right = TORO_TESTS[test]
    rs = RiemannSolver(left, right, gamma)
    w = rs.wave_speeds()
    t = 0.45 / max(abs(w["min"]), abs(w["max"]))
    n = 400000
    x = (np.arange(n) + 0.5) / n
    m0, q0, e0 = _integrals(x, *sod_solution(x, 0.0, left, right, 0.5, gamma), gamma)
    m1, q1, e1 = _integrals(x, *sod_solution(x, t, left, right, 0.5, gamma), gamma)
    (rl, ul, pl), (rr, ur, pr) = left, right
    el = pl / (gamma - 1) + 0.5 * rl * ul ** 2
    er = pr / (gamma - 1) + 0.5 * rr * ur ** 2
    flux_m = rl * ul - rr * ur
    flux_q = (pl + rl * ul ** 2) - (pr + rr * ur ** 2)
    flux_e = ul * (el + pl) - ur * (er + pr)
    scale_m, scale_q, scale_e = rl + rr, abs(q0) + pl + pr, e0
    assert abs(m1 - m0 - flux_m * t) < 1e-5 * scale_m
    assert abs(q1 - q0 - flux_q * t) < 1e-5 * max(scale_q, 1.0)
    assert abs(e1 - e0 - flux_e * t) < 1e-5 * scale_e


def test_vacuum_cases():
    g = 1.4
    # Right vacuum: rarefaction to vacuum, front at u_L + 2 c_L/(gamma-1) (Toro 4.6).
    rs = RiemannSolver((1.0, 0.0, 1.0), (0.0, 0.0, 0.0), g)
    c = math.sqrt(1.4)
    assert rs.vacuum == "right" and rs.p_star == 0.0
    assert rs.u_star == pytest.approx(5 * c)
    rho, u, p = rs.sample(np.array([-2.0, -c, 0.0, 5 * c - 1e-9, 5 * c + 1.0]))
    assert rho[0] == 1.0 and rho[1] == pytest.approx(1.0) and p[-1] == 0.0 and rho[-1] == 0.0
    assert rho[3] == pytest.approx(0.0, abs=1e-8)
    # Left vacuum: mirror image.
    ls = RiemannSolver((0.0, 0.0, 0.0), (1.0, 0.0, 1.0), g)
    xi = np.linspace(-7, 7, 101)
    r1, u1, p1 = rs.sample(xi)
    r2, u2, p2 = ls.sample(-xi)
    assert np.allclose(r1, r2) and np.allclose(p1, p2) and np.allclose(u1, -u2)
    # Generated vacuum: du >= G4 (cL + cR).
    gs = RiemannSolver((1.0, -4.0, 0.4), (1.0, 4.0, 0.4), g)
    assert gs.vacuum == "generated" and gs.p_star == 0.0
    rho, u, p = gs.sample(np.array([-10.0, 0.0, 10.0]))
    assert rho.tolist() == [1.0, 0.0, 1.0] and p[1] == 0.0
    # Mass conservation still holds with vacuum present.
    x = (np.arange(200000) + 0.5) / 200000
    t = 0.4 / 4.75
    mr = np.mean(sod_solution(x, t, (1.0, -4.0, 0.4), (1.0, 4.0, 0.4), 0.5, g)[0])
    assert mr == pytest.approx(1.0 - 8.0 * t, rel=1e-5)  # fluxes rho u out at both ends
    # Just below the generation threshold a (tiny-pressure) star region exists.
    ns = RiemannSolver((1.0, -3.7, 0.4), (1.0, 3.7, 0.4), g)
    assert ns.vacuum is None and 0.0 < ns.p_star < 1e-4


def test_periodic_tube_matches_single_interfaces():
    g = 5.0 / 3.0
    left, right = (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)
    t = 0.15
    assert tube_valid_until(left, right, g) > 0.25
    x = np.linspace(0.0, 2.0, 4001)[:-1]
    rho, u, p = periodic_tube_solution(x, t, left, right, g)
    near1 = (x > 0.5) & (x < 1.5)
    r1, u1, p1 = sod_solution(x[near1], t, left, right, 1.0, g)
    assert np.allclose(rho[near1], r1) and np.allclose(u[near1], u1) and np.allclose(p[near1], p1)
    # Mirror symmetry about x = 1 vs x = 0 (= 2): rho(1 + s) = rho(-s), u(1 + s) = -u(-s).
    s = np.linspace(-0.45, 0.45, 301)
    ra, ua, pa = periodic_tube_solution(1.0 + s, t, left, right, g)
    rb, ub, pb = periodic_tube_solution(np.mod(-s, 2.0), t, left, right, g)
    assert np.allclose(ra, rb) and np.allclose(ua, -ub) and np.allclose(pa, pb)
    with pytest.raises(ValueError):
        periodic_tube_solution(x, 5.0, left, right, g)
