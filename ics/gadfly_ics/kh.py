"""Kelvin-Helmholtz instability, smooth set-up of McNally, Lyra & Passy (2012), numerics.md 8.3.

2D periodic unit box, gamma = 5/3, uniform P = 2.5, rho_1 = 1, rho_2 = 2, U_1 = 0.5,
U_2 = -0.5, smoothing length L = 0.025, seed perturbation v_y = 0.01 sin(4 pi x), and with
rho_m = (rho_1 - rho_2)/2, U_m = (U_1 - U_2)/2:

    0   <= y < 1/4:  rho = rho_1 - rho_m e^{(y - 1/4)/L},   v_x = U_1 - U_m e^{(y - 1/4)/L}
    1/4 <= y < 1/2:  rho = rho_2 + rho_m e^{(1/4 - y)/L},   v_x = U_2 + U_m e^{(1/4 - y)/L}
    1/2 <= y < 3/4:  rho = rho_2 + rho_m e^{-(3/4 - y)/L},  v_x = U_2 + U_m e^{-(3/4 - y)/L}
    3/4 <= y < 1:    rho = rho_1 - rho_m e^{-(y - 3/4)/L},  v_x = U_1 - U_m e^{-(y - 3/4)/L}

Particle placements (``n`` = particles per unit length in the low-density phase):

``rows`` (default, equal masses, locally square spacing): a row at height y holds
  c(y) = round(n sqrt(rho(y)/rho_1)) evenly spaced particles, and rows are placed with a
  row density r(y) proportional to rho(y)/c(y), by inverting its cumulative integral; the
  number density c r is then proportional to rho(y), with near-isotropic spacing in both
  phases.  Odd rows are shifted by half a spacing.
``stretch`` (equal masses): an n x 1.5n lattice whose y coordinates are remapped by the
  inverse of the normalised cumulative density C(y) = int_0^y rho / int_0^1 rho (stretch
  mapping, monotone, per x column); spacing is 2:1 anisotropic in the dense phase.
``masses`` (unequal masses, GIZMO ``kh_mcnally_2dgrid`` style): an n x n lattice with
  m_i = rho(y_i) / n^2.
"""

from __future__ import annotations

import math

import numpy as np

from .ictypes import ICs, gas_fields, make_box

_FINE = 1 << 18  # grid points for the numerical cumulative integrals


def kh_density(y, rho1: float = 1.0, rho2: float = 2.0, L: float = 0.025):
    """McNally et al. (2012) density profile rho(y) on [0, 1) (numerics.md 8.3)."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    rm = 0.5 * (rho1 - rho2)
    return np.select(
        [y < 0.25, y < 0.5, y < 0.75],
        [rho1 - rm * np.exp((y - 0.25) / L),
         rho2 + rm * np.exp((0.25 - y) / L),
         rho2 + rm * np.exp(-(0.75 - y) / L)],
        rho1 - rm * np.exp(-(y - 0.75) / L))


def kh_velocity_x(y, u1: float = 0.5, u2: float = -0.5, L: float = 0.025):
    """McNally et al. (2012) shear flow v_x(y) on [0, 1) (numerics.md 8.3)."""
    y = np.mod(np.asarray(y, dtype=np.float64), 1.0)
    um = 0.5 * (u1 - u2)
    return np.select(
        [y < 0.25, y < 0.5, y < 0.75],
        [u1 - um * np.exp((y - 0.25) / L),
         u2 + um * np.exp((0.25 - y) / L),
         u2 + um * np.exp(-(0.75 - y) / L)],
        u1 - um * np.exp(-(y - 0.75) / L))


def _cumulative(f_values: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Cumulative trapezoidal integral of samples on ``grid`` (starts at 0)."""
    dy = np.diff(grid)
    return np.concatenate([[0.0], np.cumsum(0.5 * (f_values[1:] + f_values[:-1]) * dy)])


def inverse_cdf(weight_values: np.ndarray, grid: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Points y with C(y) = q for the normalised cumulative integral C of a positive weight."""
    c = _cumulative(weight_values, grid)
    return np.interp(q * c[-1], c, grid)


def _even(x: float) -> int:
    return max(2, 2 * int(round(x / 2.0)))


def kh_positions(n: int, method: str, rho1: float, rho2: float, L: float):
    """Particle positions (N, 2) and masses for one of the placements of the module doc."""
    grid = np.linspace(0.0, 1.0, _FINE + 1)
    rho_f = kh_density(grid, rho1, rho2, L)
    total_mass = float(_cumulative(rho_f, grid)[-1])  # box area is 1
    if method == "rows":
        m0 = rho1 / n ** 2
        count = np.maximum(1, np.rint(n * np.sqrt(rho_f / rho1)))
        rows_f = rho_f / (m0 * count)  # rows per unit length
        n_rows = _even(float(_cumulative(rows_f, grid)[-1]))
        y_rows = inverse_cdf(rows_f, grid, (np.arange(n_rows) + 0.5) / n_rows)
        c_rows = np.maximum(1, np.rint(n * np.sqrt(kh_density(y_rows, rho1, rho2, L) / rho1)))
        c_rows = c_rows.astype(np.int64)
        xs, ys = [], []
        for j, (yj, cj) in enumerate(zip(y_rows, c_rows)):
            xs.append((np.arange(cj) + 0.25 + 0.5 * (j % 2)) / cj)
            ys.append(np.full(cj, yj))
        pos = np.stack([np.concatenate(xs), np.concatenate(ys)], axis=1)
        mass = np.full(len(pos), total_mass / len(pos))
    elif method == "stretch":
        nx = n
        ny = _even(n * total_mass / rho1)
        y_rows = inverse_cdf(rho_f, grid, (np.arange(ny) + 0.5) / ny)
        i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
        x = (i + 0.25 + 0.5 * (j % 2)) / nx
        pos = np.stack([x.ravel(), y_rows[j.ravel()]], axis=1)
        mass = np.full(len(pos), total_mass / len(pos))
    elif method == "masses":
        axis = (np.arange(n) + 0.5) / n
        x, y = np.meshgrid(axis, axis, indexing="ij")
        pos = np.stack([x.ravel(), y.ravel()], axis=1)
        mass = kh_density(pos[:, 1], rho1, rho2, L) / n ** 2
    else:
        raise ValueError(f"unknown KH method {method!r} (rows, stretch or masses)")
    pos[:, 0] = np.mod(pos[:, 0], 1.0)
    return pos, mass, total_mass


def kh_ics(n: int = 128, method: str = "rows", gamma: float = 5.0 / 3.0,
           pressure: float = 2.5, rho1: float = 1.0, rho2: float = 2.0, u1: float = 0.5,
           u2: float = -0.5, L: float = 0.025, vy_amp: float = 0.01) -> ICs:
    """McNally et al. (2012) Kelvin-Helmholtz ICs (see module docstring).

    ``n`` is the number of particles per unit length in the low-density phase
    (numerics.md 8.3 quotes resolutions 128^2, 256^2, 512^2 in this sense).
    """
    if n < 4:
        raise ValueError("n must be >= 4")
    pos, mass, total_mass = kh_positions(n, method, rho1, rho2, L)
    y = pos[:, 1]
    rho = kh_density(y, rho1, rho2, L)
    vel = np.zeros_like(pos)
    vel[:, 0] = kh_velocity_x(y, u1, u2, L)
    vel[:, 1] = vy_amp * np.sin(4.0 * math.pi * pos[:, 0])
    u = pressure / ((gamma - 1.0) * rho)
    gas = gas_fields(pos, mass, u, vel=vel, density=rho)
    box = make_box([1.0, 1.0], 2)
    info = {"Generator": "kh", "Method": method, "NLowDensity": n, "Gamma": gamma,
            "Pressure": pressure, "Rho1": rho1, "Rho2": rho2, "U1": u1, "U2": u2,
            "SmoothingWidth": L, "VyAmplitude": vy_amp, "TotalMass": total_mass,
            "ParticleMass": float(mass.mean()), "Dimension": 2}
    return ICs(dim=2, box=box, particles={0: gas}, info=info)
