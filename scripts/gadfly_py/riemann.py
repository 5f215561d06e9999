"""Exact Riemann solver for the 1D Euler equations of an ideal gas (numerics.md 4.9.1, 8.1).

Written from Toro (2009), *Riemann Solvers and Numerical Methods for Fluid Dynamics*, 3rd ed.,
chapter 4: the pressure function f_K(p) (sec. 4.2-4.3), Newton iteration for the star pressure
with the adaptive initial guess (sec. 4.3.2, 9.5.2), sampling of the self-similar solution
(sec. 4.5) and vacuum states (sec. 4.6: vacuum right, vacuum left, generated vacuum).

Usage::

    from gadfly_py.riemann import RiemannSolver, sod_solution
    rs = RiemannSolver((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), gamma=1.4)  # (rho, u, P) states
    rs.p_star, rs.u_star, rs.rho_star_l, rs.rho_star_r, rs.wave_speeds()
    rho, u, p = rs.sample(xi)                    # xi = (x - x0) / t, any array
    rho, u, p = sod_solution(x, 0.2)             # Sod (1978) tube, x0 = 0.5

The project's periodic tube (ics/gadfly_ics/sod.py: [0, 2], dense side [0, 1), interfaces
at x = 0 and x = 1) is :func:`periodic_tube_solution`.
"""

from __future__ import annotations

import math
from typing import Dict, Sequence, Tuple

import numpy as np

__all__ = ["RiemannSolver", "sod_solution", "periodic_tube_solution", "tube_valid_until",
           "pressure_for_mach", "shock_mach", "SOD_LEFT", "SOD_RIGHT", "GIZMO_RIGHT",
           "TORO_TESTS"]

#: Sod (1978) states (rho, u, P); gamma = 1.4, x0 = 0.5, t = 0.2 (numerics.md 8.1).
SOD_LEFT = (1.0, 0.0, 1.0)
SOD_RIGHT = (0.125, 0.0, 0.1)
#: Right state of the GIZMO / Hopkins (2015) variant (rho, u, P) = (0.25, 0, 0.1795).
GIZMO_RIGHT = (0.25, 0.0, 0.1795)

#: Toro (2009) Table 4.1 tests 1-5: (left (rho, u, P), right (rho, u, P)), gamma = 1.4.
#: Exact star values in Toro Table 4.3 (see scripts/tests/test_riemann.py).
TORO_TESTS = {
    1: ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1)),
    2: ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4)),
    3: ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)),
    4: ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0)),
    5: ((5.99924, 19.5975, 460.894), (5.99242, -6.19633, 46.0950)),
}


class RiemannSolver:
    """Exact solution of the Riemann problem with states ``left``/``right`` = (rho, u, P).

    The solution is computed on construction.  Attributes:

    ``p_star``, ``u_star``: star-region pressure and velocity (0 and the vacuum-front speed,
    or NaN for u, where a vacuum forms); ``rho_star_l``, ``rho_star_r``: densities either side
    of the contact; ``left_wave``, ``right_wave``: ``"shock"``, ``"rarefaction"`` or
    ``"none"`` (a vacuum side); ``vacuum``: ``None``, ``"left"``, ``"right"``,
    ``"generated"``; ``iterations``: Newton iterations used.

    A side with rho = 0 (or P = 0) is a vacuum (Toro 2009, sec. 4.6).
    """

    def __init__(self, left: Sequence[float], right: Sequence[float], gamma: float = 1.4,
                 tol: float = 1e-13, max_iter: int = 200):
        if gamma <= 1.0:
            raise ValueError("gamma must be > 1")
        self.gamma = g = float(gamma)
        self.rho_l, self.u_l, self.p_l = (float(v) for v in left)
        self.rho_r, self.u_r, self.p_r = (float(v) for v in right)
        if min(self.rho_l, self.rho_r, self.p_l, self.p_r) < 0:
            raise ValueError("densities and pressures must be >= 0")
        # Toro's constants (numerics.md 4.9 notation).
        self.g1 = (g - 1.0) / (2.0 * g)
        self.g2 = (g + 1.0) / (2.0 * g)
        self.g4 = 2.0 / (g - 1.0)
        self.g5 = 2.0 / (g + 1.0)
        self.g6 = (g - 1.0) / (g + 1.0)
        vac_l = self.rho_l == 0.0 or self.p_l == 0.0
        vac_r = self.rho_r == 0.0 or self.p_r == 0.0
        self.c_l = 0.0 if vac_l else math.sqrt(g * self.p_l / self.rho_l)
        self.c_r = 0.0 if vac_r else math.sqrt(g * self.p_r / self.rho_r)
        self.iterations = 0
        self.vacuum = None
        if vac_l and vac_r:
            raise ValueError("both states are vacuum")
        # Vacuum fronts: a rarefaction into vacuum ends at u + G4 c (Toro eqs. 4.77-4.83).
        self.front_l = self.u_l + self.g4 * self.c_l   # left gas -> vacuum front
        self.front_r = self.u_r - self.g4 * self.c_r   # vacuum <- right gas front
        if vac_r:
            self.vacuum = "right"
        elif vac_l:
            self.vacuum = "left"
        elif self.u_r - self.u_l >= self.g4 * (self.c_l + self.c_r):  # Toro eq. 4.40
            self.vacuum = "generated"
        if self.vacuum is None:
            self.p_star = self._solve_pressure(tol, max_iter)
            fl, _ = self._f(self.p_star, self.rho_l, self.p_l, self.c_l)
            fr, _ = self._f(self.p_star, self.rho_r, self.p_r, self.c_r)
            self.u_star = 0.5 * (self.u_l + self.u_r) + 0.5 * (fr - fl)  # Toro eq. 4.9
            self.left_wave = "shock" if self.p_star > self.p_l else "rarefaction"
            self.right_wave = "shock" if self.p_star > self.p_r else "rarefaction"
            self.rho_star_l = self._rho_star(self.p_star, self.rho_l, self.p_l)
            self.rho_star_r = self._rho_star(self.p_star, self.rho_r, self.p_r)
        else:
            self.p_star = 0.0
            self.rho_star_l = self.rho_star_r = 0.0
            self.left_wave = "none" if vac_l else "rarefaction"
            self.right_wave = "none" if vac_r else "rarefaction"
            self.u_star = {"right": self.front_l, "left": self.front_r,
                           "generated": math.nan}[self.vacuum]
        # Contact positions bounding the left and right parts of the fan (equal unless a
        # vacuum lies between them).
        if self.vacuum is None:
            self.xi_cl = self.xi_cr = self.u_star
        elif self.vacuum == "right":
            self.xi_cl = self.xi_cr = self.front_l
        elif self.vacuum == "left":
            self.xi_cl = self.xi_cr = self.front_r
        else:
            self.xi_cl, self.xi_cr = self.front_l, self.front_r

    # -- pressure function and star state ------------------------------------------------
    def _f(self, p: float, rho_k: float, p_k: float, c_k: float) -> Tuple[float, float]:
        """Toro's f_K(p) and f_K'(p) (eqs. 4.6-4.7, 4.37), numerics.md 4.9.1."""
        if p > p_k:  # shock
            a = self.g5 / rho_k
            b = self.g6 * p_k
            q = math.sqrt(a / (p + b))
            return (p - p_k) * q, q * (1.0 - 0.5 * (p - p_k) / (b + p))
        # rarefaction
        r = p / p_k
        return (self.g4 * c_k * (r ** self.g1 - 1.0),
                (r ** (-self.g2)) / (rho_k * c_k) if p > 0 else math.inf)

    def _F(self, p: float) -> Tuple[float, float]:
        fl, dl = self._f(p, self.rho_l, self.p_l, self.c_l)
        fr, dr = self._f(p, self.rho_r, self.p_r, self.c_r)
        return fl + fr + (self.u_r - self.u_l), dl + dr

    def initial_guess(self) -> float:
        """Toro's adaptive guess (sec. 9.5.2; numerics.md 4.9.1): PVRS, TRRS or TSRS."""
        du = self.u_r - self.u_l
        pmin, pmax = min(self.p_l, self.p_r), max(self.p_l, self.p_r)
        p_pv = max(0.0, 0.5 * (self.p_l + self.p_r)
                   - 0.125 * du * (self.rho_l + self.rho_r) * (self.c_l + self.c_r))
        if pmax / pmin < 2.0 and pmin <= p_pv <= pmax:
            return max(p_pv, 1e-300)
        if p_pv < pmin:  # two-rarefaction
            num = self.c_l + self.c_r - 0.5 * (self.gamma - 1.0) * du
            den = self.c_l * self.p_l ** (-self.g1) + self.c_r * self.p_r ** (-self.g1)
            return (num / den) ** (1.0 / self.g1)
        gl = math.sqrt(self.g5 / self.rho_l / (p_pv + self.g6 * self.p_l))
        gr = math.sqrt(self.g5 / self.rho_r / (p_pv + self.g6 * self.p_r))
        return max((gl * self.p_l + gr * self.p_r - du) / (gl + gr), 1e-300)

    def _solve_pressure(self, tol: float, max_iter: int) -> float:
        """Root of F(p) = f_L + f_R + du: Newton (Toro sec. 4.3.2) safeguarded by bisection.

        F is monotone increasing and concave; F(0) = du - G4 (c_L + c_R) < 0 without vacuum
        generation, so a bracket [lo, hi] is kept and a Newton step leaving it is replaced
        by bisection.  Converged when the relative change is below ``tol``.
        """
        lo, hi = 0.0, max(self.p_l, self.p_r)
        while self._F(hi)[0] < 0.0:
            lo, hi = hi, 2.0 * hi
        p = min(max(self.initial_guess(), lo), hi)
        for it in range(1, max_iter + 1):
            f, df = self._F(p)
            if f == 0.0:
                self.iterations = it
                return p
            if f < 0.0:
                lo = p
            else:
                hi = p
            p_new = p - f / df if df > 0 and math.isfinite(df) else 0.5 * (lo + hi)
            if not lo < p_new < hi:
                p_new = 0.5 * (lo + hi)
            if abs(p_new - p) <= tol * 0.5 * (p_new + p) or hi - lo <= tol * hi:
                self.iterations = it
                return p_new
            p = p_new
        raise RuntimeError("exact Riemann solver: no convergence")

    def _rho_star(self, p: float, rho_k: float, p_k: float) -> float:
        """Density behind the K wave: shock adiabat (Toro 4.50/4.57) or isentrope (4.53/4.60)."""
        r = p / p_k
        if p > p_k:
            return rho_k * (r + self.g6) / (self.g6 * r + 1.0)
        return rho_k * r ** (1.0 / self.gamma)

    # -- waves -----------------------------------------------------------------------------
    def wave_speeds(self) -> Dict[str, float]:
        """Speeds of all wave fronts.

        Keys: ``left_head``/``left_tail`` (left rarefaction) or ``left_shock``; ``contact``
        (or ``vacuum_left``/``vacuum_right`` fronts); ``right_tail``/``right_head`` or
        ``right_shock``; ``min``/``max``: slowest and fastest front (the disturbed region).
        """
        s: Dict[str, float] = {}
        g = self
        if self.left_wave == "shock":
            s["left_shock"] = self.u_l - self.c_l * math.sqrt(g.g2 * self.p_star / self.p_l + g.g1)
        elif self.left_wave == "rarefaction":
            s["left_head"] = self.u_l - self.c_l
            c_star = self.c_l * (self.p_star / self.p_l) ** g.g1
            s["left_tail"] = self.xi_cl - c_star
        if self.right_wave == "shock":
            s["right_shock"] = self.u_r + self.c_r * math.sqrt(g.g2 * self.p_star / self.p_r + g.g1)
        elif self.right_wave == "rarefaction":
            s["right_head"] = self.u_r + self.c_r
            c_star = self.c_r * (self.p_star / self.p_r) ** g.g1
            s["right_tail"] = self.xi_cr + c_star
        if self.vacuum is None:
            s["contact"] = self.u_star
        else:
            s["vacuum_left"], s["vacuum_right"] = self.xi_cl, self.xi_cr
        vals = list(s.values())
        s["min"], s["max"] = min(vals), max(vals)
        return s

    # -- sampling --------------------------------------------------------------------------
    def sample(self, xi) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(rho, u, P) of the self-similar solution at ``xi = (x - x0)/t`` (Toro sec. 4.5).

        Vectorised over ``xi``.  In a vacuum rho = P = 0 and u = 0 (u is undefined there).
        """
        xi = np.asarray(xi, dtype=np.float64)
        rho = np.zeros_like(xi)
        u = np.zeros_like(xi)
        p = np.zeros_like(xi)
        left = xi < self.xi_cl
        right = xi >= self.xi_cr
        if self.left_wave != "none":
            self._sample_side(xi, left, rho, u, p, side=-1)
        if self.right_wave != "none":
            self._sample_side(xi, right, rho, u, p, side=+1)
        return rho, u, p

    def _sample_side(self, xi, mask, rho, u, p, side: int) -> None:
        """Fill the part of the fan on one side of the contact (side -1 left, +1 right)."""
        g = self
        if side < 0:
            rk, uk, pk, ck = self.rho_l, self.u_l, self.p_l, self.c_l
            wave, rho_s = self.left_wave, self.rho_star_l
        else:
            rk, uk, pk, ck = self.rho_r, self.u_r, self.p_r, self.c_r
            wave, rho_s = self.right_wave, self.rho_star_r
        u_s = self.xi_cl if side < 0 else self.xi_cr
        sp = self.wave_speeds()
        # side * (xi - S) > 0  <=>  xi is beyond the outermost front (unperturbed state).
        if wave == "shock":
            s_out = sp["left_shock" if side < 0 else "right_shock"]
            s_in = s_out
        else:
            s_out = sp["left_head" if side < 0 else "right_head"]
            s_in = sp["left_tail" if side < 0 else "right_tail"]
        outer = mask & (side * (xi - s_out) >= 0)
        star = mask & (side * (xi - s_in) < 0)
        fan = mask & ~outer & ~star
        rho[outer], u[outer], p[outer] = rk, uk, pk
        rho[star], u[star], p[star] = rho_s, u_s, self.p_star
        if np.any(fan):  # inside the rarefaction fan (Toro eqs. 4.56 and 4.63)
            x = xi[fan]
            base = np.maximum(g.g5 - side * g.g6 / ck * (uk - x), 0.0)
            rho[fan] = rk * base ** g.g4
            u[fan] = g.g5 * (-side * ck + 0.5 * (self.gamma - 1.0) * uk + x)
            p[fan] = pk * base ** (g.g4 * self.gamma)

    def shock_mach(self, side: str = "right") -> float:
        """Mach number of the ``side`` shock relative to the unshocked gas (NaN if none)."""
        sp = self.wave_speeds()
        if side == "right":
            return (sp["right_shock"] - self.u_r) / self.c_r if "right_shock" in sp else math.nan
        return (self.u_l - sp["left_shock"]) / self.c_l if "left_shock" in sp else math.nan

    def __repr__(self) -> str:
        return (f"RiemannSolver(p*={self.p_star:.6g}, u*={self.u_star:.6g}, "
                f"rho*L={self.rho_star_l:.6g}, rho*R={self.rho_star_r:.6g}, "
                f"{self.left_wave}/{self.right_wave}, vacuum={self.vacuum})")


def sod_solution(x, t: float, left: Sequence[float] = SOD_LEFT,
                 right: Sequence[float] = SOD_RIGHT, x0: float = 0.5, gamma: float = 1.4):
    """(rho, u, P) of a single-interface shock tube at positions ``x`` and time ``t``.

    Defaults: the Sod (1978) problem of numerics.md 8.1.  At ``t <= 0`` the initial states.
    """
    x = np.asarray(x, dtype=np.float64)
    rs = RiemannSolver(left, right, gamma)
    if t <= 0:
        xi = np.where(x < x0, -np.inf, np.inf)
    else:
        xi = (x - x0) / t
    return rs.sample(xi)


def _tube_solvers(left, right, gamma):
    # Interface at x = 1: dense side left.  Interface at x = 0 (= length): dense side right.
    return RiemannSolver(left, right, gamma), RiemannSolver(right, left, gamma)


def tube_valid_until(left: Sequence[float], right: Sequence[float], gamma: float,
                     interfaces: Tuple[float, float] = (0.0, 1.0), length: float = 2.0) -> float:
    """Time until which :func:`periodic_tube_solution` is exact (the waves have not met)."""
    a, b = interfaces
    s1, s0 = _tube_solvers(left, right, gamma)
    w1, w0 = s1.wave_speeds(), s0.wave_speeds()
    t = math.inf
    # Inside [a, b): fronts from a move right with w0 max, from b left with w1 min.
    closing = w0["max"] - w1["min"]
    if closing > 0:
        t = min(t, (b - a) / closing)
    # Inside [b, a + length): from b right (w1 max), from a + length left (w0 min).
    closing = w1["max"] - w0["min"]
    if closing > 0:
        t = min(t, (a + length - b) / closing)
    return t


def periodic_tube_solution(x, t: float, left: Sequence[float], right: Sequence[float],
                           gamma: float, interfaces: Tuple[float, float] = (0.0, 1.0),
                           length: float = 2.0, check: bool = True):
    """(rho, u, P) in the project's periodic tube (ics/gadfly_ics/sod.py, numerics.md 8.1).

    The ``left`` (dense) state fills [a, b) and the ``right`` state [b, a + length), with
    ``interfaces = (a, b)`` (default (0, 1) in [0, 2)).  Waves leave both interfaces: the one
    at b is the Riemann problem (left | right), the one at a is (right | left).  Each point
    is assigned to the nearer fan, split between the fronts, which is exact while the waves
    have not met (:func:`tube_valid_until`; ``check`` raises ValueError after that).
    """
    a, b = interfaces
    x = np.mod(np.asarray(x, dtype=np.float64) - a, length) + a
    s1, s0 = _tube_solvers(left, right, gamma)
    if t <= 0:
        inside = x < b
        rho = np.where(inside, left[0], right[0])
        return rho, np.where(inside, left[1], right[1]), np.where(inside, left[2], right[2])
    if check and t > tube_valid_until(left, right, gamma, interfaces, length) * (1 + 1e-12):
        raise ValueError(f"t = {t}: the waves from the two interfaces have met")
    w1, w0 = s1.wave_speeds(), s0.wave_speeds()
    # Split points between the fronts in each region (midway between them).
    split_in = 0.5 * ((a + w0["max"] * t) + (b + w1["min"] * t))
    split_out = 0.5 * ((b + w1["max"] * t) + (a + length + w0["min"] * t))
    use_b = (x >= split_in) & (x < split_out)
    # Distance from the interface a (periodic image), for points assigned to it.
    xa = np.where(x >= split_out, x - (a + length), x - a)
    rho1, u1, p1 = s1.sample((x - b) / t)
    rho0, u0, p0 = s0.sample(xa / t)
    return (np.where(use_b, rho1, rho0), np.where(use_b, u1, u0), np.where(use_b, p1, p0))


def _left_wave_velocity(p_star, rho_l, p_l, gamma):
    """u behind the left wave for a left state at rest (numerics.md 8.1)."""
    g1, g4 = (gamma - 1.0) / (2.0 * gamma), 2.0 / (gamma - 1.0)
    if p_star <= p_l:
        return g4 * math.sqrt(gamma * p_l / rho_l) * (1.0 - (p_star / p_l) ** g1)
    a, b = 2.0 / ((gamma + 1.0) * rho_l), (gamma - 1.0) / (gamma + 1.0) * p_l
    return -(p_star - p_l) * math.sqrt(a / (p_star + b))


def pressure_for_mach(mach: float, rho_l: float = 1.0, p_l: float = 1.0, rho_r: float = 0.125,
                      gamma: float = 1.4, tol: float = 1e-14) -> float:
    """Right pressure P_R giving a right shock of Mach ``mach`` (left state at rest).

    numerics.md 8.1: behind the shock P* = P_R [1 + 2 gamma/(gamma+1) (M^2 - 1)] and
    u* = 2/(gamma+1) c_R (M - 1/M) (Rankine-Hugoniot); the left wave must give the same u*.
    The residual u*_shock - u*_left is bracketed on ln P_R in [-40, ln P_L] and bisected.
    """
    if mach <= 1.0:
        raise ValueError("the shock Mach number must be > 1")

    def residual(lnp):
        p_r = math.exp(lnp)
        p_s = p_r * (1.0 + 2.0 * gamma / (gamma + 1.0) * (mach ** 2 - 1.0))
        u_s = 2.0 / (gamma + 1.0) * math.sqrt(gamma * p_r / rho_r) * (mach - 1.0 / mach)
        return u_s - _left_wave_velocity(p_s, rho_l, p_l, gamma)

    lo, hi = -40.0 + math.log(p_l), math.log(p_l)
    if not residual(lo) < 0.0 < residual(hi):
        raise ValueError(f"no bracket for Mach {mach}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if residual(mid) < 0.0 else (lo, mid)
    return math.exp(0.5 * (lo + hi))


def shock_mach(left: Sequence[float], right: Sequence[float], gamma: float) -> float:
    """Mach number of the right-moving shock of the Riemann problem (NaN if there is none)."""
    return RiemannSolver(left, right, gamma).shock_mach("right")
