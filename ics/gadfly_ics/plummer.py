"""Plummer (1911) sphere of gas: the project's default demo problem.

Density and enclosed mass of a Plummer sphere of mass M and scale radius a:

    rho(r) = 3 M / (4 pi a^3) * (1 + r^2/a^2)^(-5/2)
    M(<r)  = M r^3 / (r^2 + a^2)^(3/2)

Radii are drawn by inverting M(<r)/M = X:  r = a / sqrt(X^(-2/3) - 1).  If the sphere is
truncated at ``rmax`` (always inside a periodic box), X is drawn from [0, X_max) with
X_max = M(<rmax)/M, and every particle gets the mass M X_max / N: the sampled density
inside rmax is then exactly ``plummer_density(r, M, a)`` and the total particle mass is
M X_max (= M without truncation).
"""

from __future__ import annotations

import math
from typing import Optional

import numpy as np

from .ictypes import ICs, collisionless_fields, gas_fields, make_box


def plummer_density(r, M: float, a: float):
    """Analytic Plummer density rho(r) = 3M/(4 pi a^3) (1 + r^2/a^2)^(-5/2)."""
    r = np.asarray(r, dtype=np.float64)
    return 3.0 * M / (4.0 * math.pi * a ** 3) * (1.0 + (r / a) ** 2) ** -2.5


def plummer_enclosed_mass(r, M: float, a: float):
    """Mass inside radius r: M r^3 / (r^2 + a^2)^(3/2)."""
    r = np.asarray(r, dtype=np.float64)
    return M * r ** 3 / (r ** 2 + a ** 2) ** 1.5


def sample_plummer_radii(n: int, a: float, rmax: Optional[float],
                         rng: np.random.Generator) -> np.ndarray:
    """Draw ``n`` radii from the Plummer mass profile, truncated at ``rmax`` (None: none)."""
    xmax = 1.0 if rmax is None else float(plummer_enclosed_mass(rmax, 1.0, a))
    x = np.maximum(rng.random(n) * xmax, 1e-300)
    return a / np.sqrt(x ** (-2.0 / 3.0) - 1.0)


def isotropic_directions(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` unit vectors uniformly distributed on the sphere, (n, 3)."""
    cos_t = rng.uniform(-1.0, 1.0, n)
    phi = rng.uniform(0.0, 2.0 * math.pi, n)
    sin_t = np.sqrt(1.0 - cos_t ** 2)
    return np.stack([sin_t * np.cos(phi), sin_t * np.sin(phi), cos_t], axis=1)


def stretched_lattice_positions(npart: int, a: float, rmax: Optional[float]) -> np.ndarray:
    """Radially stretched cubic lattice following the Plummer mass profile, (n, 3) about 0.

    Lattice points inside a unit sphere are ranked by radius; the k-th gets the enclosed mass
    fraction X_k = (k + 1/2)/n X_max and moves along its direction to r = a/sqrt(X_k^(-2/3) - 1).
    The local order of the lattice survives the map, so kernel density estimates carry none
    of the self-contribution bias of Poisson sampling (about +50% with 32 neighbours in 3D).
    The particle number is the lattice count inside the sphere, close to ``npart``.
    """
    spacing = (4.0 * math.pi / 3.0 / npart) ** (1.0 / 3.0)
    k = int(math.ceil(1.0 / spacing)) + 1
    g = (np.arange(-k, k + 1) + 0.5) * spacing
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    s = np.sqrt((pts ** 2).sum(axis=1))
    pts, s = pts[s < 1.0], s[s < 1.0]
    order = np.argsort(s, kind="stable")
    pts, s = pts[order], s[order]
    xmax = 1.0 if rmax is None else float(plummer_enclosed_mass(rmax, 1.0, a))
    x = (np.arange(len(s)) + 0.5) / len(s) * xmax
    r = a / np.sqrt(x ** (-2.0 / 3.0) - 1.0)
    return pts / s[:, None] * r[:, None]


def plummer_ics(npart: int = 10000, a: float = 1.0, mass: float = 1.0, box: float = 0.0,
                rmax: Optional[float] = None, u: float = 0.05, sigma_v: float = 0.0,
                ptype: int = 0, seed: int = 42, method: str = "random") -> ICs:
    """Plummer clump of ``npart`` equal-mass particles.

    Parameters
    ----------
    npart, a, mass:
        Particle number, scale radius and Plummer mass parameter M.
    box:
        0 for an isolated system centred on the origin (``BoxSize`` 0); otherwise the side
        of a periodic cubic box, the clump centred at ``box/2``.
    rmax:
        Truncation radius; default none when isolated, ``box/2`` in a box (must be <= box/2).
    u:
        Constant specific internal energy (gas).
    sigma_v:
        One-dimensional dispersion of random Gaussian velocities (default 0: at rest).
    ptype:
        Particle type (0 gas, 1 dark matter).
    seed:
        Seed of ``numpy.random.default_rng``.
    method:
        "random" (Poisson sampling of the profile) or "lattice" (a radially stretched
        lattice, see :func:`stretched_lattice_positions`; the particle number then follows
        the lattice and is close to ``npart``).
    """
    if npart < 1 or a <= 0 or mass <= 0:
        raise ValueError("need npart >= 1, a > 0, mass > 0")
    if box > 0:
        rmax = 0.5 * box if rmax is None else rmax
        if rmax > 0.5 * box * (1 + 1e-12):
            raise ValueError(f"rmax={rmax} does not fit in the box of side {box}")
        centre = np.full(3, 0.5 * box)
    else:
        centre = np.zeros(3)
    if rmax is not None and rmax <= 0:
        raise ValueError("rmax must be > 0")
    rng = np.random.default_rng(seed)
    if method == "lattice":
        offset = stretched_lattice_positions(npart, a, rmax)
        npart = len(offset)
        r = np.sqrt((offset ** 2).sum(axis=1))
        pos = centre + offset
    elif method == "random":
        r = sample_plummer_radii(npart, a, rmax, rng)
        pos = centre + r[:, None] * isotropic_directions(npart, rng)
    else:
        raise ValueError(f"method {method!r}: expected 'random' or 'lattice'")
    if box > 0:  # guard against round-off at the faces when rmax = box/2
        pos = np.clip(pos, 0.0, np.nextafter(box, 0.0))
    xmax = 1.0 if rmax is None else float(plummer_enclosed_mass(rmax, 1.0, a))
    m = mass * xmax / npart
    vel = rng.normal(0.0, sigma_v, size=(npart, 3)) if sigma_v > 0 else None
    rho = plummer_density(r, mass, a)
    if ptype == 0:
        fields = gas_fields(pos, m, u, vel=vel, density=rho)
    else:
        fields = collisionless_fields(pos, m, vel=vel, density=rho)
    boxv = make_box([box] * 3, 3)
    info = {"Generator": "plummer", "PlummerMass": mass, "PlummerScaleRadius": a,
            "TruncationRadius": -1.0 if rmax is None else float(rmax),
            "ParticleMass": m, "TotalParticleMass": m * npart, "Centre": centre,
            "VelocityDispersion": sigma_v, "Seed": seed, "ParticleType": ptype,
            "Method": method}
    if ptype == 0:
        info["InternalEnergy"] = u
    return ICs(dim=3, box=boxv, particles={ptype: fields}, info=info)
