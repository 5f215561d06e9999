"""In-memory representation of a set of initial conditions.

Every generator in this package returns an :class:`ICs` object; :mod:`gadfly_ics.writer`
turns it into GADGET-flavour (or SWIFT-flavour) HDF5 files (docs/formats.md 1.9).

Conventions (docs/DESIGN.md 5, docs/formats.md 1.3-1.4):

* six particle types, 0 = gas, 1 = dark matter, 2-3 extra collisionless, 4 stars, 5 sinks;
* ``Coordinates`` and ``Velocities`` always have three columns; unused dimensions are 0;
* per-particle ``Masses`` are always stored (``MassTable`` stays zero);
* gas carries the specific internal energy ``InternalEnergy`` (not entropy);
* particle IDs are assigned by the writer (unique, 1..N in type order).

Keys of a type's field dictionary that start with an underscore are private to the
generators (for example ``_density``, the intended density used to estimate smoothing
lengths) and are never written.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence

import numpy as np

NTYPES = 6
TYPE_NAMES = {0: "gas", 1: "dm", 2: "type2", 3: "type3", 4: "stars", 5: "sinks"}


@dataclass
class ICs:
    """A set of initial conditions.

    Attributes
    ----------
    dim:
        Spatial dimension (1, 2 or 3).
    box:
        The three box sides (float64[3]).  All zeros means an isolated (non-periodic)
        system.  Sides of unused dimensions are set to the largest used side, so a 1D or
        2D box with equal used sides counts as cubic.
    particles:
        ``{ptype: {field_name: array}}`` for the types present.
    info:
        Generator metadata (name, parameters); written to the ``/ICInfo`` group.
    time:
        Value for ``Header/Time``.
    """

    dim: int
    box: np.ndarray
    particles: Dict[int, Dict[str, np.ndarray]] = field(default_factory=dict)
    info: Dict[str, object] = field(default_factory=dict)
    time: float = 0.0

    def __post_init__(self) -> None:
        if self.dim not in (1, 2, 3):
            raise ValueError(f"dim must be 1, 2 or 3, got {self.dim}")
        self.box = np.asarray(self.box, dtype=np.float64).reshape(3)

    @property
    def periodic(self) -> bool:
        """True if the ICs live in a periodic box (BoxSize != 0)."""
        return bool(np.any(self.box > 0))

    @property
    def boxsize_scalar(self) -> float:
        """``Header/BoxSize`` of the GADGET profile: the largest side (0 if isolated)."""
        return float(self.box.max())

    @property
    def cubic(self) -> bool:
        """True if all three sides are equal (also true for isolated ICs)."""
        return bool(np.all(self.box == self.box[0]))

    def npart(self) -> np.ndarray:
        """Number of particles per type, int64[6]."""
        n = np.zeros(NTYPES, dtype=np.int64)
        for t, fields in self.particles.items():
            n[t] = len(fields["Coordinates"])
        return n

    def total_mass(self, ptype: Optional[int] = None) -> float:
        """Total mass of one type, or of all types if ``ptype`` is None."""
        types = [ptype] if ptype is not None else list(self.particles)
        return float(sum(self.particles[t]["Masses"].sum() for t in types if t in self.particles))

    def validate(self) -> None:
        """Check shapes, dtypes and the presence of the mandatory fields; raise ValueError."""
        for t, f in self.particles.items():
            if not 0 <= t < NTYPES:
                raise ValueError(f"particle type {t} outside 0..{NTYPES - 1}")
            n = len(f["Coordinates"])
            for name in ("Coordinates", "Velocities"):
                a = f[name]
                if a.shape != (n, 3):
                    raise ValueError(f"PartType{t}/{name} has shape {a.shape}, expected ({n}, 3)")
            if f["Masses"].shape != (n,):
                raise ValueError(f"PartType{t}/Masses has shape {f['Masses'].shape}")
            if t == 0 and f.get("InternalEnergy", np.empty(0)).shape != (n,):
                raise ValueError("gas (PartType0) needs an InternalEnergy array of length N")
            if not np.all(np.isfinite(f["Coordinates"])):
                raise ValueError(f"PartType{t}/Coordinates has non-finite values")
            if self.periodic:
                x = f["Coordinates"]
                for d in range(self.dim):
                    if np.any(x[:, d] < 0) or np.any(x[:, d] >= self.box[d]):
                        raise ValueError(
                            f"PartType{t}/Coordinates[:, {d}] outside [0, {self.box[d]})")


def make_box(sides: Sequence[float], dim: int) -> np.ndarray:
    """Return the three box sides for a ``dim``-dimensional box with the given used sides.

    Unused dimensions get the largest used side (so they never hold a zero that a periodic
    wrap could divide by, and a 2D square counts as cubic).
    """
    sides = [float(s) for s in sides][:dim]
    if len(sides) != dim:
        raise ValueError(f"need {dim} box sides, got {len(sides)}")
    big = max(sides)
    return np.array(sides + [big] * (3 - dim), dtype=np.float64)


def pad3(pos: np.ndarray) -> np.ndarray:
    """Return an (N, 3) float64 copy of an (N, D) array, unused columns set to 0."""
    pos = np.asarray(pos, dtype=np.float64)
    if pos.ndim == 1:
        pos = pos[:, None]
    out = np.zeros((len(pos), 3), dtype=np.float64)
    out[:, : pos.shape[1]] = pos
    return out


def wrap_periodic(pos: np.ndarray, box: np.ndarray, dim: int) -> np.ndarray:
    """Map coordinates of the used dimensions into [0, side) (in place) and return them."""
    for d in range(dim):
        L = box[d]
        x = np.mod(pos[:, d], L)
        # np.mod can return exactly L for tiny negative inputs; fold that back to 0.
        x[x >= L] -= L
        pos[:, d] = x
    return pos


def gas_fields(pos: np.ndarray, mass, u, vel: Optional[np.ndarray] = None,
               density=None) -> Dict[str, np.ndarray]:
    """Build a gas field dictionary from positions (N, D or 3), mass and u (scalars or arrays).

    ``density`` (optional, scalar or array) is the intended density, kept as the private
    ``_density`` entry for smoothing-length estimates.
    """
    pos = pad3(pos)
    n = len(pos)
    f = {
        "Coordinates": pos,
        "Velocities": np.zeros((n, 3)) if vel is None else pad3(vel),
        "Masses": np.broadcast_to(np.asarray(mass, dtype=np.float64), (n,)).copy(),
        "InternalEnergy": np.broadcast_to(np.asarray(u, dtype=np.float64), (n,)).copy(),
    }
    if density is not None:
        f["_density"] = np.broadcast_to(np.asarray(density, dtype=np.float64), (n,)).copy()
    return f


def collisionless_fields(pos: np.ndarray, mass, vel: Optional[np.ndarray] = None,
                         density=None) -> Dict[str, np.ndarray]:
    """Like :func:`gas_fields` for a collisionless type (no InternalEnergy)."""
    f = gas_fields(pos, mass, 0.0, vel, density)
    del f["InternalEnergy"]
    return f
