"""Sedov-Taylor blast wave (numerics.md 8.2), 2D and 3D.

A periodic box of side ``box`` filled with a cubic (or hcp) lattice, density rho0, pressure
P0 (default 1e-6: initial Mach >> 100), gamma 5/3, velocities 0.  The blast energy E is added
as thermal energy, top-hat in u, to the ``n_inj`` particles nearest the box centre:
every injected particle gets du = E / (n_inj m), so sum_i m_i (u_i - u0) = E.

With an even number of particles per side the centre lies between lattice points and the
defaults n_inj = 32 (3D: the 8 + 24 particles of the two innermost shells) and 16 (2D:
4 + 8 + 4) are complete, symmetric shells.  Ties at the cut are broken by particle index
and reported in ``ICInfo/InjectionTies``.
"""

from __future__ import annotations

import numpy as np

from .ictypes import ICs, gas_fields, make_box
from .lattice import lattice_positions

DEFAULT_NINJ = {2: 16, 3: 32}


def sedov_ics(dim: int = 3, n: int = 64, n_inj=None, energy: float = 1.0, rho0: float = 1.0,
              p0: float = 1e-6, gamma: float = 5.0 / 3.0, box: float = 1.0,
              kind: str = "cubic") -> ICs:
    """Sedov blast ICs with ``n`` particles per side (``n**dim`` for a cubic lattice)."""
    if dim not in DEFAULT_NINJ:
        raise ValueError("Sedov ICs are 2D or 3D (dim = 2 or 3)")
    n_inj = DEFAULT_NINJ[dim] if n_inj is None else int(n_inj)
    pos, sides, dx = lattice_positions(dim, n, kind, box)
    N = len(pos)
    if not 1 <= n_inj <= N:
        raise ValueError(f"n_inj={n_inj} must be in 1..{N}")
    mass = rho0 * float(np.prod(sides)) / N
    u0 = p0 / ((gamma - 1.0) * rho0)
    centre = 0.5 * sides
    r2 = np.sum((pos - centre) ** 2, axis=1)
    order = np.lexsort((np.arange(N), r2))  # by distance, ties by index (deterministic)
    inj = order[:n_inj]
    # Number of particles outside the cut at exactly the same distance as the last one in.
    ties = 0
    if n_inj < N:
        r_cut = r2[order[n_inj - 1]]
        same = np.isclose(r2[order[n_inj:]], r_cut, rtol=1e-12, atol=0.0)
        ties = int(np.argmin(same)) if not same.all() else len(same)
    u = np.full(N, u0)
    du = energy / (n_inj * mass)
    u[inj] += du
    gas = gas_fields(pos, mass, u, density=rho0)
    boxv = make_box(sides, dim)
    info = {"Generator": "sedov", "Dimension": dim, "NPerSide": n, "Lattice": kind,
            "Gamma": gamma, "Rho0": rho0, "P0": p0, "Energy": energy, "NInject": n_inj,
            "InjectionRadius": float(np.sqrt(r2[inj].max())), "InjectedU": du, "U0": u0,
            "InjectionTies": ties, "ParticleMass": mass, "Centre": centre, "Spacing": dx,
            "BoxSides": boxv}
    return ICs(dim=dim, box=boxv, particles={0: gas}, info=info)


def injected_energy(masses: np.ndarray, u: np.ndarray, u0: float) -> float:
    """Thermal energy above the background: sum m (u - u0) (the injected E)."""
    return float(np.sum(masses * (u - u0)))
