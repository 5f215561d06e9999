"""Self-gravity analysis: Lagrangian radii, homologous free fall, direct-summation references.

Used by the regression checkers of the self-gravity tests (numerics.md 6, 8.8, 8.11);
numpy only, G = 1 unless given.

Free fall of a cold sphere from rest (numerics.md 8.11): a shell of initial radius r0 and
initial mean enclosed density rho0 follows the radial Kepler orbit (cycloid) of
d^2r/dt^2 = -G M/r^2, M = 4 pi rho0 r0^3 / 3, as long as shells do not cross:

    r = r0 cos^2(zeta),   t = sqrt(3 / (8 pi G rho0)) (zeta + sin(zeta) cos(zeta)),

zeta in [0, pi/2]; it reaches r = 0 at the free-fall time t_ff = sqrt(3 pi / (32 G rho0))
(1.11072 for G = M = R = 1).  t(zeta) is increasing (dt/dzeta = 2 cos^2 zeta >= 0), so zeta(t)
is found by bisection, vectorised.

Softened gravity (numerics.md 6.1; the spline softening of GADGET, Springel, Yoshida & White
2001, New Astron. 6, 79, and Springel 2005, MNRAS 364, 1105): Plummer-equivalent softening eps,
spline support h = 2.8 eps, u = r/h; pair potential phi(r) = G m W2(u) / h with

    W2 = 16/3 u^2 - 48/5 u^4 + 32/5 u^5 - 14/5                            0 <= u < 1/2
       = 1/(15u) + 32/3 u^2 - 16 u^3 + 48/5 u^4 - 32/15 u^5 - 16/5          1/2 <= u < 1
       = -1/u                                                            u >= 1

(phi(0) = -G m / eps, the Plummer value) and acceleration a_i = -sum_j G m_j x_ij g(u) / h^3,

    g = 32/3 - 192/5 u^2 + 32 u^3                                          u < 1/2
      = 64/3 - 48 u + 192/5 u^2 - 32/3 u^3 - 1/(15 u^3)                    1/2 <= u < 1
      = 1/u^3                                                            u >= 1,

g = W2'(u)/u.  Per-particle softenings combine as h_ij = max(h_i, h_j) (GADGET-2).  Direct
sums are chunked (a million pairs at a time): fine up to ~2e4 particles.
"""

from __future__ import annotations

import math
from typing import Optional, Sequence, Union

import numpy as np

__all__ = ["lagrangian_radii", "free_fall_radius", "free_fall_time", "spline_potential_kernel",
           "spline_force_kernel", "direct_potential", "direct_potential_energy",
           "direct_accelerations", "SPLINE_SUPPORT"]

#: Spline support h_s / Plummer-equivalent eps (numerics.md 6.1).
SPLINE_SUPPORT = 2.8
#: Pair evaluations per chunk of the direct sums.
_CHUNK_PAIRS = 1_000_000

ArrayLike = Union[float, Sequence[float], np.ndarray]


def lagrangian_radii(pos: np.ndarray, mass: ArrayLike, fractions: ArrayLike,
                     center: Optional[ArrayLike] = None) -> np.ndarray:
    """Radii about ``center`` (default: centre of mass) enclosing the mass ``fractions``."""
    pos = np.asarray(pos, dtype=np.float64)
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (len(pos),))
    c = (m[:, None] * pos).sum(axis=0) / m.sum() if center is None else np.asarray(center)
    r = np.sqrt(((pos - c) ** 2).sum(axis=1))
    order = np.argsort(r, kind="stable")
    r, m = r[order], m[order]
    cum = (np.cumsum(m) - 0.5 * m) / m.sum()  # mid-point rule: particle k at (k + 1/2)/N
    return np.interp(np.asarray(fractions, dtype=np.float64), cum, r)


def free_fall_time(rho0: ArrayLike, G: float = 1.0):
    """Free-fall time sqrt(3 pi / (32 G rho0)) of a cold uniform sphere (numerics.md 8.11)."""
    return np.sqrt(3.0 * math.pi / (32.0 * G * np.asarray(rho0, dtype=np.float64)))


def free_fall_radius(r0: ArrayLike, t: ArrayLike, rho0: ArrayLike, G: float = 1.0):
    """Radius r0 cos^2(zeta) at time t of a shell falling from rest (module docstring)."""
    r0, t, rho0 = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (r0, t, rho0)))
    if np.any(t < 0) or np.any(rho0 <= 0):
        raise ValueError("need t >= 0 and rho0 > 0")
    tau = t / np.sqrt(3.0 / (8.0 * math.pi * G * rho0))  # = zeta + sin zeta cos zeta
    lo = np.zeros_like(tau)
    hi = np.full_like(tau, 0.5 * math.pi)
    for _ in range(60):  # bisection: 2^-60 of pi/2, below double-precision spacing
        mid = 0.5 * (lo + hi)
        below = mid + np.sin(mid) * np.cos(mid) < tau
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    zeta = 0.5 * (lo + hi)
    r = r0 * np.cos(zeta) ** 2
    r = np.where(tau >= 0.5 * math.pi * (1 - 4e-16), 0.0, r)  # at (up to round-off) and after t_ff
    return r if r.ndim else float(r)


def spline_potential_kernel(u: ArrayLike) -> np.ndarray:
    """W2(u) of numerics.md 6.1: phi = G m W2(r/h) / h (-1/u for u >= 1)."""
    u = np.asarray(u, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        inner = 16.0 / 3.0 * u ** 2 - 48.0 / 5.0 * u ** 4 + 32.0 / 5.0 * u ** 5 - 14.0 / 5.0
        outer = (1.0 / (15.0 * u) + 32.0 / 3.0 * u ** 2 - 16.0 * u ** 3 + 48.0 / 5.0 * u ** 4
                 - 32.0 / 15.0 * u ** 5 - 16.0 / 5.0)
        return np.where(u < 0.5, inner, np.where(u < 1.0, outer, -1.0 / u))


def spline_force_kernel(u: ArrayLike) -> np.ndarray:
    """g(u) of numerics.md 6.1: a = -G m x g(r/h) / h^3 (1/u^3 for u >= 1)."""
    u = np.asarray(u, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        inner = 32.0 / 3.0 - 192.0 / 5.0 * u ** 2 + 32.0 * u ** 3
        outer = (64.0 / 3.0 - 48.0 * u + 192.0 / 5.0 * u ** 2 - 32.0 / 3.0 * u ** 3
                 - 1.0 / (15.0 * u ** 3))
        return np.where(u < 0.5, inner, np.where(u < 1.0, outer, 1.0 / u ** 3))


def _prepare(pos, mass, eps):
    pos = np.asarray(pos, dtype=np.float64)
    n = len(pos)
    m = np.broadcast_to(np.asarray(mass, dtype=np.float64), (n,))
    h = SPLINE_SUPPORT * np.broadcast_to(np.asarray(eps, dtype=np.float64), (n,))
    if np.any(h < 0):
        raise ValueError("softening must be >= 0")
    return pos, m, h


def _targets(targets, n: int) -> np.ndarray:
    if targets is None:
        return np.arange(n)
    t = np.asarray(targets)
    return np.flatnonzero(t) if t.dtype == bool else t.astype(np.int64).ravel()


def _pair_terms(xi, hi, pos, h, want_force: bool):
    """Separations r (block of pairs) and the potential factor W2/h or force factor g/h^3.

    Newtonian -1/r or 1/r^3 everywhere, replaced by the spline only for the (few) pairs with
    r < h_ij; r = 0 gives a zero force factor (self-pairs: no force) and W2(0)/h.
    """
    r2 = np.zeros((len(xi), len(pos)))
    for d in range(3):
        dx = np.subtract.outer(xi[:, d], pos[:, d])
        dx *= dx
        r2 += dx
    r = np.sqrt(r2)
    uniform = len(h) == 0 or np.ptp(np.concatenate([h, hi])) == 0
    with np.errstate(divide="ignore", invalid="ignore"):
        if want_force:
            r2 *= r
            val = np.divide(1.0, r2, out=r2)
        else:
            val = np.divide(-1.0, r)
        if uniform and len(h) and h[0] > 0:
            inside = r < h[0]
            hh = h[0]
            u = r[inside] / hh
        elif not uniform:
            hij = np.maximum(hi[:, None], h[None, :])
            inside = r < hij
            hh = hij[inside]
            u = r[inside] / hh
        else:
            inside = None
        if inside is not None:
            if want_force:
                val[inside] = spline_force_kernel(u) / hh ** 3
            else:
                val[inside] = spline_potential_kernel(u) / hh
    if want_force:
        val[r == 0] = 0.0
    return r, val


def direct_potential(pos: np.ndarray, mass: ArrayLike, eps: ArrayLike, G: float = 1.0,
                     targets=None) -> np.ndarray:
    """Softened potential phi_i = sum_{j != i} G m_j W2(r_ij/h_ij)/h_ij at the ``targets``."""
    pos, m, h = _prepare(pos, mass, eps)
    tg = _targets(targets, len(pos))
    out = np.empty(len(tg))
    step = max(1, _CHUNK_PAIRS // max(len(pos), 1))
    for lo in range(0, len(tg), step):
        ti = tg[lo:lo + step]
        _, val = _pair_terms(pos[ti], h[ti], pos, h, want_force=False)
        val[np.arange(len(ti)), ti] = 0.0  # no self-interaction
        out[lo:lo + step] = G * (val @ m)
    return out


def direct_potential_energy(pos: np.ndarray, mass: ArrayLike, eps: ArrayLike,
                            G: float = 1.0) -> float:
    """Softened potential energy W = sum_{i<j} G m_i m_j W2(r_ij/h_ij)/h_ij by direct summation."""
    pos, m, h = _prepare(pos, mass, eps)
    n = len(pos)
    total = 0.0
    step = max(1, _CHUNK_PAIRS // max(n, 1))
    for lo in range(0, n, step):
        hi_ = min(n, lo + step)
        _, val = _pair_terms(pos[lo:hi_], h[lo:hi_], pos[lo:], h[lo:], want_force=False)
        k = hi_ - lo
        block = val[:, :k]
        block[np.tril_indices(k)] = 0.0  # diagonal block: pairs i < j only
        total += float(m[lo:hi_] @ (val @ m[lo:]))
    return G * total


def direct_accelerations(pos: np.ndarray, mass: ArrayLike, eps: ArrayLike, G: float = 1.0,
                         targets=None) -> np.ndarray:
    """Softened accelerations -sum_j G m_j x_ij g(u)/h^3 at ``targets`` (indices, mask or all)."""
    pos, m, h = _prepare(pos, mass, eps)
    pos = pos - pos.mean(axis=0)  # sum_j w_ij (x_i - x_j) is evaluated as x_i sum w - w @ x
    tg = _targets(targets, len(pos))
    out = np.empty((len(tg), 3))
    step = max(1, _CHUNK_PAIRS // max(len(pos), 1))
    for lo in range(0, len(tg), step):
        ti = tg[lo:lo + step]
        _, val = _pair_terms(pos[ti], h[ti], pos, h, want_force=True)
        val *= m[None, :]
        out[lo:lo + step] = -G * (pos[ti] * val.sum(axis=1)[:, None] - val @ pos)
    return out
