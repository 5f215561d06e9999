"""Analytic reference solutions used by the plotting and checking scripts.

Kept deliberately modular: one small function (or later one submodule) per problem.  The
exact Riemann (Sod) and Sedov-Taylor solutions of numerics.md 4.9.1 / 8.1 / 8.2 will be
added here by later work; for now it holds the Plummer (1911) sphere.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["plummer_density", "plummer_enclosed_mass", "plummer_half_mass_radius"]


def plummer_density(r, M: float, a: float):
    """Plummer density rho(r) = 3 M / (4 pi a^3) * (1 + r^2/a^2)^(-5/2).

    ``r`` may be a scalar or an array; ``M`` is the total mass, ``a`` the scale radius.
    """
    r = np.asarray(r, dtype=np.float64)
    return 3.0 * M / (4.0 * math.pi * a ** 3) * (1.0 + (r / a) ** 2) ** -2.5


def plummer_enclosed_mass(r, M: float, a: float):
    """Mass inside radius r of a Plummer sphere: M r^3 / (r^2 + a^2)^(3/2)."""
    r = np.asarray(r, dtype=np.float64)
    return M * r ** 3 / (r ** 2 + a ** 2) ** 1.5


def plummer_half_mass_radius(a: float) -> float:
    """Radius enclosing half the mass: a / sqrt(2^(2/3) - 1) ~ 1.3048 a."""
    return a / math.sqrt(2.0 ** (2.0 / 3.0) - 1.0)
