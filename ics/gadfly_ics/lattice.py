"""Lattices (cubic and hexagonal close packed) and the ``lattice`` / ``perturbed-lattice`` ICs.

Cubic lattice: particles at the cell centres ``(i + 1/2) dx`` of a periodic box, so no
particle sits on a face of the box (or on an interface of the Sod tube).

Hexagonal close packing (hcp): in 2D the triangular lattice (rows a sqrt(3)/2 apart, odd
rows shifted by a/2), in 3D layers of that lattice a sqrt(2/3) apart stacked ABAB, the B
layer shifted by (a/2, a sqrt(3)/6) onto the centroids of the A triangles.  Every particle
has 6 (2D) or 12 (3D) neighbours at distance a.  Periodicity needs an even number of rows
and of layers, so the box is adjusted to ``nx a`` x ``ny a sqrt(3)/2`` x ``nz a sqrt(2/3)``
with even ``ny``, ``nz`` chosen to make it as close as possible to the requested cube.
In 1D both lattices are the uniform one.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Tuple

import numpy as np

from .ictypes import ICs, collisionless_fields, gas_fields, make_box, wrap_periodic


def cubic_lattice(counts: Sequence[int], spacing: Sequence[float],
                  origin: Optional[Sequence[float]] = None) -> np.ndarray:
    """Cell-centred cubic lattice: (N, D) positions ``origin + (i + 1/2) * spacing``.

    ``counts`` and ``spacing`` have one entry per dimension; the x index varies slowest.
    """
    counts = [int(c) for c in counts]
    dim = len(counts)
    spacing = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (dim,))
    origin = np.zeros(dim) if origin is None else np.asarray(origin, dtype=np.float64)
    axes = [origin[d] + (np.arange(counts[d]) + 0.5) * spacing[d] for d in range(dim)]
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)


def _even_at_least_2(x: float) -> int:
    return max(2, 2 * int(round(x / 2.0)))


def hcp_lattice(n: int, dim: int, side: float = 1.0) -> Tuple[np.ndarray, np.ndarray, float]:
    """Hexagonal close packed lattice with ``n`` particles along x in a box of about ``side``.

    Returns ``(pos, sides, a)``: (N, D) positions wrapped into the box, the D box sides
    actually used (consistent with the lattice periodicity) and the nearest-neighbour
    distance ``a = side / n``.
    """
    a = side / n
    if dim == 1:
        return cubic_lattice([n], [a]), np.array([side]), a
    dy = a * math.sqrt(3.0) / 2.0
    ny = _even_at_least_2(side / dy)
    if dim == 2:
        i, j = np.meshgrid(np.arange(n), np.arange(ny), indexing="ij")
        x = (i + 0.25 + 0.5 * (j % 2)) * a
        y = (j + 0.5) * dy
        pos = np.stack([x.ravel(), y.ravel()], axis=1)
        sides = np.array([n * a, ny * dy])
    elif dim == 3:
        dz = a * math.sqrt(2.0 / 3.0)
        nz = _even_at_least_2(side / dz)
        i, j, k = np.meshgrid(np.arange(n), np.arange(ny), np.arange(nz), indexing="ij")
        b = k % 2  # B layers are shifted onto the triangle centroids of the A layers
        x = (i + 0.25 + 0.5 * (j % 2) + 0.5 * b) * a
        y = (j + 0.5) * dy + b * a * math.sqrt(3.0) / 6.0
        z = (k + 0.5) * dz
        pos = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
        sides = np.array([n * a, ny * dy, nz * dz])
    else:
        raise ValueError("dim must be 1, 2 or 3")
    box = np.zeros(3)
    box[:dim] = sides
    pos3 = np.zeros((len(pos), 3))
    pos3[:, :dim] = pos
    wrap_periodic(pos3, box, dim)
    return pos3[:, :dim], sides, a


def resolve_n(dim: int, n: Optional[int], npart: Optional[int], kind: str) -> int:
    """Particles per side from either ``n`` or a total ``npart`` (exact for cubic lattices)."""
    if n is not None:
        if n < 1:
            raise ValueError("n must be >= 1")
        return int(n)
    if npart is None:
        raise ValueError("give n (per side) or npart (total)")
    if kind == "cubic":
        m = int(round(npart ** (1.0 / dim)))
        if m ** dim != npart:
            raise ValueError(f"npart={npart} is not a {dim}-th power; nearest is {m ** dim}")
        return m
    # hcp: volume per particle a^D * (1, sqrt(3)/2, 1/sqrt(2)) for D = 1, 2, 3
    cell = {1: 1.0, 2: math.sqrt(3.0) / 2.0, 3: 1.0 / math.sqrt(2.0)}[dim]
    return max(2, int(round((npart * cell) ** (1.0 / dim))))


def lattice_positions(dim: int, n: int, kind: str = "cubic",
                      side: float = 1.0) -> Tuple[np.ndarray, np.ndarray, float]:
    """Positions (N, D), the D box sides and the nearest-neighbour spacing of a lattice."""
    if kind == "cubic":
        dx = side / n
        return cubic_lattice([n] * dim, [dx] * dim), np.full(dim, side), dx
    if kind == "hcp":
        return hcp_lattice(n, dim, side)
    raise ValueError(f"unknown lattice kind {kind!r} (cubic or hcp)")


def lattice_ics(dim: int = 3, n: Optional[int] = None, npart: Optional[int] = None,
                kind: str = "cubic", box: float = 1.0, rho: float = 1.0, u: float = 1.0,
                ptype: int = 0, amplitude: float = 0.0, seed: int = 42) -> ICs:
    """Uniform periodic lattice of equal-mass particles with mean density ``rho``.

    Parameters
    ----------
    dim, n, npart:
        Dimension and either particles per side ``n`` or the total ``npart``.
    kind:
        ``"cubic"`` or ``"hcp"`` (box adjusted to the hcp periodicity, see module doc).
    box:
        Requested box side.
    rho, u:
        Density and (gas only) specific internal energy.
    ptype:
        Particle type (0 gas, 1 dark matter, ...).
    amplitude:
        If > 0, displace every particle by a uniform random offset in
        ``[-amplitude, amplitude] * spacing`` along each used axis (perturbed lattice).
    seed:
        Seed of the random generator (``numpy.random.default_rng``).
    """
    n = resolve_n(dim, n, npart, kind)
    pos, sides, dx = lattice_positions(dim, n, kind, box)
    N = len(pos)
    volume = float(np.prod(sides))
    mass = rho * volume / N
    boxv = make_box(sides, dim)
    pos3 = np.zeros((N, 3))
    pos3[:, :dim] = pos
    if amplitude > 0:
        rng = np.random.default_rng(seed)
        pos3[:, :dim] += rng.uniform(-amplitude, amplitude, size=(N, dim)) * dx
        wrap_periodic(pos3, boxv, dim)
    if ptype == 0:
        fields = gas_fields(pos3, mass, u, density=rho)
    else:
        fields = collisionless_fields(pos3, mass, density=rho)
    name = "perturbed-lattice" if amplitude > 0 else "lattice"
    info = {"Generator": name, "Lattice": kind, "Dimension": dim, "NPerSide": n,
            "Density": rho, "Spacing": dx, "ParticleMass": mass, "BoxSides": boxv,
            "ParticleType": ptype}
    if ptype == 0:
        info["InternalEnergy"] = u
    if amplitude > 0:
        info.update({"Amplitude": amplitude, "Seed": seed})
    return ICs(dim=dim, box=boxv, particles={ptype: fields}, info=info)


def perturbed_lattice_ics(amplitude: float = 0.1, **kwargs) -> ICs:
    """A :func:`lattice_ics` lattice displaced randomly by ``amplitude`` x spacing per axis."""
    if amplitude <= 0:
        raise ValueError("amplitude must be > 0 for a perturbed lattice")
    return lattice_ics(amplitude=amplitude, **kwargs)
