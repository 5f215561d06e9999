"""Sedov-Taylor point explosion: self-similar solution for D = 1, 2, 3 and any gamma.

numerics.md 8.2; Sedov (1959), *Similarity and Dimensional Methods in Mechanics*, ch. IV;
Taylor (1950); Kamm & Timmes (2007), "On efficient generation of numerically robust Sedov
solutions", LA-UR-07-2849 (used only as the source of reference values).

Blast of energy E in a uniform medium rho0 (zero pressure), with alpha = 2/(D+2):

    R_s(t) = xi_0 (E t^2 / rho0)^(1/(D+2)),    xi = r / R_s,
    v = alpha (r/t) V(xi),   rho = rho0 G(xi),   P = rho0 (alpha R_s / t)^2 Pi(xi),

with the similarity ODEs (continuity, momentum, entropy) of numerics.md 8.2 and the strong-
shock values V = Pi = 2/(gamma+1), G = (gamma+1)/(gamma-1) at xi = 1.  Solved for the
derivatives, with A = xi (V - 1) and s = ln xi:

    dV/ds       = W = [G xi A (V - alpha V^2) + Pi (alpha gamma D V + 2 (alpha - 1))]
                      / [alpha (G A^2 - gamma Pi)]
    d ln G/ds   = -(D V + W) / (V - 1)
    d ln Pi/ds  = -[gamma (D V + W) + 2 (alpha - 1)/alpha] / (V - 1)

integrated inwards from s = 0 with an adaptive Dormand-Prince 5(4) Runge-Kutta scheme
(rtol 1e-11).  Centre: V tends to V_0 = 1/gamma (the numerator vanishes there), Pi to a
constant and G ~ xi^(D/(gamma-1)); but V_0 is an *unstable* point of the inward integration
(perturbations grow like xi^-D), so once V - V_0 < 1e-8 V_0, or V starts to grow again
(round-off amplified), the integration stops and the
solution is continued with this asymptotic form (also in the energy integral).  Then

    xi_0 = [alpha^2 S_D int_0^1 (G V^2 xi^2 / 2 + Pi/(gamma - 1)) xi^(D-1) dxi]^(-1/(D+2)),

S_D = 2, 2 pi, 4 pi (D = 1: E is the energy of both half-spaces).
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Callable, Optional, Tuple

import numpy as np

__all__ = ["SedovSolution", "sedov_solution", "xi0", "shock_radius", "shock_speed",
           "profile", "post_shock_state", "surface_factor", "dopri45"]


def surface_factor(dim: int) -> float:
    """S_D: 'surface' of the unit sphere in D dimensions (2, 2 pi, 4 pi)."""
    return {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[dim]


# Dormand & Prince (1980) RK5(4)7M coefficients (Hairer, Norsett & Wanner 1993, Table II.5.2).
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = [[],
      [1 / 5],
      [3 / 40, 9 / 40],
      [44 / 45, -56 / 15, 32 / 9],
      [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729],
      [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
      [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84]]
_B5 = np.array([35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84, 0.0])
_B4 = np.array([5179 / 57600, 0.0, 7571 / 16695, 393 / 640, -92097 / 339200, 187 / 2100,
                1 / 40])


def dopri45(f: Callable, t0: float, y0, t1: float, rtol: float = 1e-10, atol: float = 1e-12,
            h0: Optional[float] = None, hmax: float = math.inf,
            stop: Optional[Callable] = None):
    """Adaptive Dormand-Prince 5(4) integration of y' = f(t, y) from t0 to t1 (either way).

    Returns (t, y, dy): arrays of the accepted steps (including t0), dy = f(t, y), for
    cubic-Hermite dense output.  ``stop(t, y)`` returning True ends the integration after
    an accepted step.
    """
    direction = 1.0 if t1 >= t0 else -1.0
    t, y = float(t0), np.array(y0, dtype=np.float64)
    k1 = np.asarray(f(t, y), dtype=np.float64)
    h = min(abs(h0) if h0 else 1e-3 * abs(t1 - t0), hmax)
    ts, ys, ds = [t], [y.copy()], [k1.copy()]
    for _ in range(1000000):
        if direction * (t1 - t) <= 0:
            break
        h = min(h, abs(t1 - t), hmax)
        k = [k1]
        for i in range(1, 7):
            yi = y + direction * h * sum(a * kj for a, kj in zip(_A[i], k))
            k.append(np.asarray(f(t + direction * h * _C[i], yi), dtype=np.float64))
        ks = np.array(k)
        y5 = y + direction * h * (_B5 @ ks)
        err = direction * h * ((_B5 - _B4) @ ks)
        scale = atol + rtol * np.maximum(np.abs(y), np.abs(y5))
        en = float(np.sqrt(np.mean((err / scale) ** 2)))
        if en <= 1.0 and np.all(np.isfinite(y5)):
            t += direction * h
            y = y5
            k1 = ks[6]  # FSAL
            ts.append(t)
            ys.append(y.copy())
            ds.append(k1.copy())
            if stop is not None and stop(t, y):
                break
            h *= min(5.0, 0.9 * en ** -0.2) if en > 0 else 5.0
        else:
            h *= max(0.1, 0.9 * en ** -0.25) if np.isfinite(en) else 0.1
            if h < 1e-14 * max(1.0, abs(t)):
                raise RuntimeError("dopri45: step size underflow")
    else:
        raise RuntimeError("dopri45: too many steps")
    return np.array(ts), np.array(ys), np.array(ds)


def _hermite(x, xs, ys, ds):
    """Cubic Hermite interpolation of samples (xs ascending, ys, ds = dy/dx) at x."""
    x = np.asarray(x, dtype=np.float64)
    i = np.clip(np.searchsorted(xs, x) - 1, 0, len(xs) - 2)
    h = xs[i + 1] - xs[i]
    u = (x - xs[i]) / h
    h00 = (1 + 2 * u) * (1 - u) ** 2
    h10 = u * (1 - u) ** 2
    h01 = u * u * (3 - 2 * u)
    h11 = u * u * (u - 1)
    return h00 * ys[i] + h10 * h * ds[i] + h01 * ys[i + 1] + h11 * h * ds[i + 1]


class SedovSolution:
    """Self-similar Sedov-Taylor solution for one (gamma, dim); see the module docstring.

    Attributes: ``gamma``, ``dim``, ``alpha``, ``xi0``, ``V0`` = 1/gamma, ``xi_c`` (where the
    central asymptotic form takes over), ``energy_integral``, and the tables ``s`` (ln xi,
    ascending), ``y`` (columns V, ln G, ln Pi).
    """

    def __init__(self, gamma: float = 5.0 / 3.0, dim: int = 3, rtol: float = 1e-11,
                 xi_min: float = 1e-5):
        if dim not in (1, 2, 3):
            raise ValueError("dim must be 1, 2 or 3")
        if gamma <= 1.0:
            raise ValueError("gamma must be > 1")
        self.gamma = g = float(gamma)
        self.dim = D = int(dim)
        self.alpha = a = 2.0 / (D + 2.0)
        self.V0 = 1.0 / g
        self.slope_G = D / (g - 1.0)  # G ~ xi^(D/(gamma-1)) at the centre

        def rhs(s, y):
            V, lnG, lnP = y[0], y[1], y[2]
            xi = math.exp(s)
            G, P = math.exp(lnG), math.exp(lnP)
            x2 = xi * xi
            W = ((G * x2 * (V - 1.0) * (V - a * V * V) + P * (a * g * D * V + 2.0 * (a - 1.0)))
                 / (a * (G * x2 * (V - 1.0) ** 2 - g * P)))
            dlnG = -(D * V + W) / (V - 1.0)
            dlnP = -(g * (D * V + W) + 2.0 * (a - 1.0) / a) / (V - 1.0)
            dI = (0.5 * G * V * V * x2 + P / (g - 1.0)) * xi ** D
            return (W, dlnG, dlnP, dI)

        y0 = (2.0 / (g + 1.0), math.log((g + 1.0) / (g - 1.0)), math.log(2.0 / (g + 1.0)), 0.0)
        v_tol = 1e-8 * self.V0

        last = [math.inf]

        def stop(s, y):  # V decreases from 2/(gamma+1) towards V0 = 1/gamma ...
            turned = y[0] > last[0]  # ... until the unstable mode takes over
            last[0] = y[0]
            return y[0] - self.V0 < v_tol or turned

        s, y, dy = dopri45(rhs, 0.0, y0, math.log(xi_min), rtol=rtol, atol=1e-14,
                           h0=1e-4, hmax=0.05, stop=stop)
        # Ascending order in s for interpolation.
        self.s, self.y, self.dy = s[::-1], y[::-1, :3], dy[::-1, :3]
        self.xi_c = math.exp(self.s[0])
        V_c, lnG_c, lnP_c = self.y[0]
        self._lnG_c, self._lnP_c = lnG_c, lnP_c
        # Energy integral: int_xi_c^1 from the ODE (I(s) accumulated inwards, so -I at the
        # end) plus the central tail with V = V0, Pi = Pi_c, G = G_c (xi/xi_c)^k.
        k = self.slope_G
        tail = (0.5 * self.V0 ** 2 * math.exp(lnG_c) * self.xi_c ** (D + 2) / (k + D + 2)
                + math.exp(lnP_c) * self.xi_c ** D / (D * (g - 1.0)))
        self.energy_integral = -y[-1, 3] + tail
        self.xi0 = (a * a * surface_factor(D) * self.energy_integral) ** (-1.0 / (D + 2))

    # -- similarity functions ----------------------------------------------------------------
    def functions(self, xi) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(V, G, Pi) at ``xi`` in (0, 1]; 0 <= xi < xi_c uses the central asymptotics.

        Outside the shock (xi > 1) G = 1 and V = Pi = 0 (cold, resting gas).
        """
        xi = np.asarray(xi, dtype=np.float64)
        V = np.zeros_like(xi)
        G = np.ones_like(xi)
        P = np.zeros_like(xi)
        inner = (xi > 0) & (xi <= 1.0)
        mid = inner & (xi >= self.xi_c)
        core = (xi < self.xi_c) & (xi >= 0)
        if np.any(mid):
            s = np.log(xi[mid])
            V[mid] = _hermite(s, self.s, self.y[:, 0], self.dy[:, 0])
            G[mid] = np.exp(_hermite(s, self.s, self.y[:, 1], self.dy[:, 1]))
            P[mid] = np.exp(_hermite(s, self.s, self.y[:, 2], self.dy[:, 2]))
        if np.any(core):
            V[core] = self.V0
            G[core] = math.exp(self._lnG_c) * (xi[core] / self.xi_c) ** self.slope_G
            P[core] = math.exp(self._lnP_c)
        return V, G, P

    # -- dimensional solution ----------------------------------------------------------------
    def shock_radius(self, t, E: float = 1.0, rho0: float = 1.0):
        """R_s(t) = xi_0 (E t^2 / rho0)^(1/(D+2))."""
        t = np.asarray(t, dtype=np.float64)
        return self.xi0 * (E * t ** 2 / rho0) ** (1.0 / (self.dim + 2))

    def shock_speed(self, t, E: float = 1.0, rho0: float = 1.0):
        """dR_s/dt = alpha R_s / t."""
        return self.alpha * self.shock_radius(t, E, rho0) / np.asarray(t, dtype=np.float64)

    def post_shock_state(self, t, E: float = 1.0, rho0: float = 1.0):
        """(rho_2, v_2, P_2) just behind the strong shock (numerics.md 8.2)."""
        g = self.gamma
        us = self.shock_speed(t, E, rho0)
        return (g + 1.0) / (g - 1.0) * rho0, 2.0 / (g + 1.0) * us, 2.0 / (g + 1.0) * rho0 * us ** 2

    def profile(self, r, t: float, E: float = 1.0, rho0: float = 1.0, p0: float = 0.0):
        """(rho, v_r, P) at radii ``r`` and time ``t`` (ambient rho0, 0, p0 outside R_s).

        The similarity solution assumes a cold medium; ``p0`` is only used outside the shock.
        """
        r = np.asarray(r, dtype=np.float64)
        R = float(self.shock_radius(t, E, rho0))
        xi = np.abs(r) / R
        V, G, Pi = self.functions(xi)
        rho = rho0 * G
        v = self.alpha * (r / t) * V
        P = np.where(xi > 1.0, p0, rho0 * (self.alpha * R / t) ** 2 * Pi)
        return rho, v, P


@lru_cache(maxsize=32)
def sedov_solution(gamma: float = 5.0 / 3.0, dim: int = 3) -> SedovSolution:
    """Cached :class:`SedovSolution` for (gamma, dim)."""
    return SedovSolution(float(gamma), int(dim))


def xi0(gamma: float = 5.0 / 3.0, dim: int = 3) -> float:
    """The constant xi_0 of R_s = xi_0 (E t^2/rho0)^(1/(D+2)) (numerics.md 8.2 table)."""
    return sedov_solution(gamma, dim).xi0


def shock_radius(t, E: float = 1.0, rho0: float = 1.0, gamma: float = 5.0 / 3.0, dim: int = 3):
    """Sedov-Taylor shock radius R_s(t) (numerics.md 8.2)."""
    return sedov_solution(gamma, dim).shock_radius(t, E, rho0)


def shock_speed(t, E: float = 1.0, rho0: float = 1.0, gamma: float = 5.0 / 3.0, dim: int = 3):
    """Shock speed dR_s/dt = 2/(D+2) R_s/t."""
    return sedov_solution(gamma, dim).shock_speed(t, E, rho0)


def post_shock_state(t, E: float = 1.0, rho0: float = 1.0, gamma: float = 5.0 / 3.0,
                     dim: int = 3):
    """(rho_2, v_2, P_2) behind the shock at time t."""
    return sedov_solution(gamma, dim).post_shock_state(t, E, rho0)


def profile(r, t: float, E: float = 1.0, rho0: float = 1.0, gamma: float = 5.0 / 3.0,
            dim: int = 3, p0: float = 0.0):
    """(rho, v_r, P) of the Sedov-Taylor solution at radii ``r`` and time ``t``."""
    return sedov_solution(gamma, dim).profile(r, t, E, rho0, p0)
