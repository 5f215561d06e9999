"""Sod shock tube (numerics.md 8.1), 1D and 3D, equal particle masses.

Geometry: a periodic tube [0, 2] (x [0, W] x [0, W] in 3D) with interfaces at x = 0 and
x = 1; dense (left) state for 0 <= x < 1, sparse (right) state for 1 <= x < 2.

* 3D: cubic lattices, ``n_dense`` particles across W on the dense side (spacing
  d = W / n_dense) and spacing 2d on the sparse side: equal masses give the density ratio
  2^3 = 8.  Defaults (W = 0.25, n_dense = 32): 32*32*128 + 16*16*64 = 147456 particles.
* 1D: spacing ratio 8 (``n_left = 8 n_right``), N = 9 n_right particles.

Left state rho_L = 1, P_L = 1, right rho_R = rho_L / 8 = 0.125 and P_R either given or
chosen for a target shock Mach number (:func:`pressure_for_mach`).  u = P / ((gamma-1) rho).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .ictypes import ICs, gas_fields, make_box
from .lattice import cubic_lattice

DENSITY_RATIO = 8.0


def left_wave_velocity(p_star: float, rho_l: float, p_l: float, gamma: float) -> float:
    """Gas velocity behind the left-facing wave for a left state at rest (Toro 2009, ch. 4).

    Rarefaction (p* <= P_L): u* = G4 c_L [1 - (p*/P_L)^G1], G1 = (gamma-1)/(2 gamma),
    G4 = 2/(gamma-1).  Shock (p* > P_L): u* = -(p* - P_L) sqrt(A_L / (p* + B_L)),
    A_L = 2/((gamma+1) rho_L), B_L = (gamma-1)/(gamma+1) P_L.  (numerics.md 8.1.)
    """
    if p_star <= p_l:
        c_l = math.sqrt(gamma * p_l / rho_l)
        g1 = (gamma - 1.0) / (2.0 * gamma)
        g4 = 2.0 / (gamma - 1.0)
        return g4 * c_l * (1.0 - (p_star / p_l) ** g1)
    a_l = 2.0 / ((gamma + 1.0) * rho_l)
    b_l = (gamma - 1.0) / (gamma + 1.0) * p_l
    return -(p_star - p_l) * math.sqrt(a_l / (p_star + b_l))


def right_shock_state(p_r: float, rho_r: float, mach: float, gamma: float):
    """(p*, u*) behind a right-moving shock of Mach number ``mach`` into (rho_R, P_R) at rest.

    p* = P_R [1 + 2 gamma/(gamma+1) (M^2 - 1)],  u* = 2/(gamma+1) c_R (M - 1/M),
    c_R = sqrt(gamma P_R / rho_R)  (numerics.md 8.1; Rankine-Hugoniot relations).
    """
    p_star = p_r * (1.0 + 2.0 * gamma / (gamma + 1.0) * (mach * mach - 1.0))
    c_r = math.sqrt(gamma * p_r / rho_r)
    u_star = 2.0 / (gamma + 1.0) * c_r * (mach - 1.0 / mach)
    return p_star, u_star


def pressure_for_mach(mach: float, rho_l: float = 1.0, p_l: float = 1.0, rho_r: float = 0.125,
                      gamma: float = 5.0 / 3.0, tol: float = 1e-14) -> float:
    """Right pressure P_R for which the Riemann problem has a shock of Mach ``mach``.

    Solves u*_shock(P_R) = u*_left(p*(P_R)) (numerics.md 8.1) by bisection on ln P_R in
    [-40, ln P_L]; the residual is negative at the lower end (the shock velocity vanishes
    like sqrt(P_R) while the left rarefaction tends to its vacuum speed) and positive at
    the upper end (p* > P_L turns the left wave into a shock moving left).
    """
    if mach <= 1.0:
        raise ValueError("the shock Mach number must be > 1")

    def residual(lnp: float) -> float:
        p_r = math.exp(lnp)
        p_star, u_star = right_shock_state(p_r, rho_r, mach, gamma)
        return u_star - left_wave_velocity(p_star, rho_l, p_l, gamma)

    lo, hi = -40.0, math.log(p_l)
    f_lo, f_hi = residual(lo), residual(hi)
    if not (f_lo < 0.0 < f_hi):
        raise ValueError(f"no bracket for Mach {mach}: residuals {f_lo}, {f_hi}")
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if residual(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    return math.exp(0.5 * (lo + hi))


def sod_counts_3d(n_dense: int = 32, width: float = 0.25):
    """Lattice counts ``((nx, n, n), (nx/2, n/2, n/2))`` of the 3D tube and the spacing d.

    Requires an even ``n_dense`` and 1/d = n_dense/W integral (so the lattices tile [0,1)).
    """
    if n_dense < 2 or n_dense % 2:
        raise ValueError("n_dense must be even and >= 2 (the sparse side has n_dense/2)")
    d = width / n_dense
    nx = 1.0 / d
    if abs(nx - round(nx)) > 1e-9 * nx or round(nx) % 2:
        raise ValueError(f"n_dense / width = {nx} must be an even integer")
    nx = int(round(nx))
    return (nx, n_dense, n_dense), (nx // 2, n_dense // 2, n_dense // 2), d


def sod_ics(dim: int = 3, n_dense: int = 32, width: float = 0.25, npart: int = 450,
            gamma: float = 5.0 / 3.0, p_r: Optional[float] = None, mach: Optional[float] = None,
            rho_l: float = 1.0, p_l: float = 1.0) -> ICs:
    """Sod tube ICs (see module docstring).

    Parameters
    ----------
    dim:
        1 or 3.
    n_dense, width:
        3D: particles across the tube width W on the dense side, and W.
    npart:
        1D: total number of particles (a multiple of 9).
    gamma:
        Adiabatic index (default 5/3; the classic Sod test uses 1.4).
    p_r, mach:
        Right pressure, or a target shock Mach number (exclusive); default P_R = 0.1.
    rho_l, p_l:
        Left state; rho_R = rho_L / 8 follows from the equal-mass lattices.
    """
    if p_r is not None and mach is not None:
        raise ValueError("give either p_r or mach, not both")
    rho_r = rho_l / DENSITY_RATIO
    if mach is not None:
        p_r = pressure_for_mach(mach, rho_l, p_l, rho_r, gamma)
    elif p_r is None:
        p_r = 0.1
    if p_r <= 0:
        raise ValueError("P_R must be > 0")
    if dim == 3:
        (nxl, nyl, nzl), (nxr, nyr, nzr), d = sod_counts_3d(n_dense, width)
        left = cubic_lattice([nxl, nyl, nzl], [d, d, d])
        right = cubic_lattice([nxr, nyr, nzr], [2 * d] * 3, origin=[1.0, 0.0, 0.0])
        mass = rho_l * d ** 3
        box = make_box([2.0, width, width], 3)
        geometry = {"TubeWidth": width, "NDense": n_dense, "SpacingLeft": d,
                    "SpacingRight": 2 * d}
    elif dim == 1:
        if npart % 9:
            raise ValueError(f"1D Sod needs a multiple of 9 particles (8:1 split), got {npart};"
                             f" try {9 * max(1, round(npart / 9))}")
        n_r = npart // 9
        n_l = 8 * n_r
        d = 1.0 / n_l
        left = cubic_lattice([n_l], [d])
        right = cubic_lattice([n_r], [8 * d], origin=[1.0])
        mass = rho_l * d
        box = make_box([2.0], 1)
        geometry = {"NLeft": n_l, "NRight": n_r, "SpacingLeft": d, "SpacingRight": 8 * d}
    else:
        raise ValueError("Sod ICs exist in 1D and 3D (dim = 1 or 3)")
    pos = np.concatenate([left, right])
    nl = len(left)
    rho = np.where(np.arange(len(pos)) < nl, rho_l, rho_r)
    pres = np.where(np.arange(len(pos)) < nl, p_l, p_r)
    u = pres / ((gamma - 1.0) * rho)
    gas = gas_fields(pos, mass, u, density=rho)
    info = {"Generator": "sod", "Dimension": dim, "Gamma": gamma, "RhoLeft": rho_l,
            "PressureLeft": p_l, "RhoRight": rho_r, "PressureRight": p_r,
            "MachTarget": -1.0 if mach is None else float(mach), "ParticleMass": mass,
            "Interfaces": np.array([0.0, 1.0]), "BoxSides": box}
    info.update(geometry)
    return ICs(dim=dim, box=box, particles={0: gas}, info=info)
