"""Relaxation of 3D particle positions towards a target density profile.

A radial remap of a glass (``r_u -> r`` preserving the enclosed mass) keeps the angular positions,
so in a profile rho ~ r^-alpha it stretches the glass radially by d ln r / d ln r_u = 3 / (3 -
alpha) more than tangentially: six times at the NFW slope alpha = 2.5. The particles then lie in
sheets, and a kernel density estimate over 32 neighbours reads 5-15 % above the profile (the
NFW gas sphere of numerics.md 8.9). :func:`relax_to_density` removes that anisotropy: every
particle is pushed away from its neighbours with a weight of compact support on the local
target spacing, so that the particles settle into a glass whose local spacing follows the target
density (the weighted-Voronoi-tessellation idea of Diehl et al. 2015, PASA 32, e048, sec. 3,
with a smooth weight (1 - r / H)^2 in place of theirs).
"""

from __future__ import annotations

import math
from typing import Callable, Optional, Tuple

import numpy as np
from scipy.spatial import cKDTree

DEFAULT_RELAX_ITERATIONS = 40
DEFAULT_RELAX_STEP = 0.1
DEFAULT_RELAX_NGB = 32


def target_support(rho: np.ndarray, mass: float, n_ngb: int = DEFAULT_RELAX_NGB) -> np.ndarray:
    """Kernel support H with (4 pi / 3) H^3 rho = n_ngb m (GADGET's neighbour-number rule)."""
    return (3.0 * n_ngb * mass / (4.0 * math.pi * np.asarray(rho, dtype=float))) ** (1.0 / 3.0)


def relax_to_density(pos: np.ndarray, mass: float, rho_target: Callable[[np.ndarray], np.ndarray],
                     iterations: int = DEFAULT_RELAX_ITERATIONS, step: float = DEFAULT_RELAX_STEP,
                     n_ngb: int = DEFAULT_RELAX_NGB,
                     r_max: Optional[float] = None) -> np.ndarray:
    """Positions of equal masses ``mass`` relaxed towards ``rho_target(r)`` (r about the origin).

    Each iteration moves particle i by ``step`` H_i sum_j (1 - r_ij / H_ij)^2 (x_i - x_j) / r_ij
    over its n_ngb + 8 nearest neighbours with r_ij < H_ij = (H_i + H_j) / 2, H the target
    support (:func:`target_support`). Particles pushed beyond ``r_max`` are put back just inside.
    """
    x = np.array(pos, dtype=float, copy=True)
    if iterations <= 0 or len(x) <= n_ngb + 8:
        return x
    k = n_ngb + 8
    for _ in range(iterations):
        r = np.sqrt((x ** 2).sum(axis=1))
        h = target_support(rho_target(r), mass, n_ngb)
        d, j = cKDTree(x).query(x, k=k)
        d, j = d[:, 1:], j[:, 1:]  # the first neighbour is the particle itself
        h_ij = 0.5 * (h[:, None] + h[j])
        w = np.where(d < h_ij, (1.0 - d / h_ij) ** 2, 0.0) / np.maximum(d, 1e-300)
        x += step * h[:, None] * np.einsum("ij,ijk->ik", w, x[:, None, :] - x[j])
        if r_max is not None:
            r = np.sqrt((x ** 2).sum(axis=1))
            out = r >= r_max
            x[out] *= (r_max * (1.0 - 1e-9) / r[out])[:, None]
    return x


def kernel_density(pos: np.ndarray, mass: float,
                   n_ngb: int = DEFAULT_RELAX_NGB) -> Tuple[np.ndarray, np.ndarray]:
    """The cubic-spline density estimate with (4 pi / 3) H^3 rho = n_ngb m, and H (support).

    As gadfly's density loop defines them (3D M4 kernel of support H), solved by damped fixed-
    point iteration on the 2.5 n_ngb nearest neighbours; for checking ICs from outside the code.
    """
    x = np.asarray(pos, dtype=float)
    d, _ = cKDTree(x).query(x, k=min(len(x), int(2.5 * n_ngb)))
    h = d[:, n_ngb - 1].copy()
    rho = np.zeros(len(x))
    for _ in range(40):
        q = d / h[:, None]
        w = np.where(q < 0.5, 1 - 6 * q ** 2 + 6 * q ** 3, np.where(q < 1, 2 * (1 - q) ** 3, 0.0))
        rho = mass * (8.0 / math.pi) * w.sum(axis=1) / h ** 3
        h = 0.5 * (h + target_support(rho, mass, n_ngb))
    return rho, h
