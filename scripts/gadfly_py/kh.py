"""Kelvin-Helmholtz diagnostics after McNally, Lyra & Passy (2012), numerics.md 8.3.

McNally et al. (2012, ApJS 201, 18) measure the growth of the seeded
mode v_y ~ sin(4 pi x) with the volume-weighted, interface-localised amplitude

    d_i = exp(-4 pi |y_i - 1/4|)        (y_i < 1/2)
    d_i = exp(-4 pi |(1 - y_i) - 1/4|)  (y_i >= 1/2)
    s_i = v_y,i sin(4 pi x_i) d_i,   c_i = v_y,i cos(4 pi x_i) d_i,   V_i = m_i / rho_i
    M   = 2 sqrt[ (sum s_i V_i / sum d_i V_i)^2 + (sum c_i V_i / sum d_i V_i)^2 ]

so that M = A for v_y = A sin(4 pi x) (M(0) = 0.01 for the standard seed).

Reference curve.  The paper's converged Pencil Code (4096^2) M(t) data are not available
in this project, so :func:`compare_to_reference` takes any user-supplied (t, M) table
(:func:`load_reference`: two whitespace/comma-separated columns, ``#`` comments).  Until the
published data can be used, a converged high-resolution gadfly run (MFM, >= 512^2, written
with :func:`write_reference`) serves as the reference; numerics.md 8.3 quotes a linear growth
time of about 0.7 (GIZMO users guide) as a rough cross-check of :func:`growth_rate`.
"""

from __future__ import annotations

import math
from typing import Dict, Iterable, Optional, Sequence, Tuple

import numpy as np

__all__ = ["mode_amplitude", "mode_amplitude_snapshot", "mode_amplitude_series",
           "growth_rate", "load_reference", "write_reference", "compare_to_reference"]

KWAVE = 4.0 * math.pi  # the seeded mode: wavelength 1/2 in a unit box


def mode_amplitude(pos, vel, mass, rho, box: Sequence[float] = (1.0, 1.0)) -> float:
    """McNally et al. (2012) mode amplitude M of one particle set (formula in module doc).

    ``pos``/``vel``: (N, >=2) arrays; ``mass``, ``rho``: (N,).  Coordinates are scaled to
    the unit box by ``box`` = (Lx, Ly) (velocities are not rescaled).
    """
    pos = np.asarray(pos, dtype=np.float64)
    vy = np.asarray(vel, dtype=np.float64)[:, 1]
    x = np.mod(pos[:, 0] / box[0], 1.0)
    y = np.mod(pos[:, 1] / box[1], 1.0)
    vol = np.asarray(mass, dtype=np.float64) / np.asarray(rho, dtype=np.float64)
    d = np.where(y < 0.5, np.exp(-KWAVE * np.abs(y - 0.25)),
                 np.exp(-KWAVE * np.abs((1.0 - y) - 0.25)))
    dv = d * vol
    norm = np.sum(dv)
    s = np.sum(vy * np.sin(KWAVE * x) * dv) / norm
    c = np.sum(vy * np.cos(KWAVE * x) * dv) / norm
    return float(2.0 * math.hypot(s, c))


def _box2(snap) -> Tuple[float, float]:
    b = np.asarray(snap.boxsize, dtype=np.float64)
    return (float(b[0]) if b[0] > 0 else 1.0, float(b[1]) if b[1] > 0 else 1.0)


def mode_amplitude_snapshot(snap) -> float:
    """M of a :class:`gadfly_py.snapshot.Snapshot` (gas; needs ``Density``)."""
    g = snap.gas
    return mode_amplitude(g["Coordinates"], g["Velocities"], g["Masses"], g["Density"],
                          _box2(snap))


def mode_amplitude_series(paths: Iterable[str]) -> Tuple[np.ndarray, np.ndarray]:
    """(times, M) for a sequence of snapshot paths (see ``snapshot.find_snapshots``)."""
    from .snapshot import read_snapshot
    ts, ms = [], []
    for p in paths:
        s = read_snapshot(p)
        ts.append(s.time)
        ms.append(mode_amplitude_snapshot(s))
    order = np.argsort(ts)
    return np.asarray(ts)[order], np.asarray(ms)[order]


def growth_rate(t, M, t_min: float = 0.0, t_max: float = 1.0) -> Dict[str, float]:
    """Least-squares fit ln M = ln M_0 + sigma t over t_min <= t <= t_max (linear phase).

    Returns ``sigma``, ``growth_time`` = 1/sigma, ``M0``, ``npoints`` and ``rms_residual``
    (of ln M).  Raises ValueError with fewer than two usable points.
    """
    t = np.asarray(t, dtype=np.float64)
    M = np.asarray(M, dtype=np.float64)
    eps = 1e-9 * max(1.0, abs(t_min), abs(t_max))  # snapshot times carry round-off
    sel = (t >= t_min - eps) & (t <= t_max + eps) & (M > 0) & np.isfinite(M)
    if np.count_nonzero(sel) < 2:
        raise ValueError(f"need >= 2 snapshots with M > 0 in [{t_min}, {t_max}]")
    A = np.stack([np.ones(np.count_nonzero(sel)), t[sel]], axis=1)
    coef, *_ = np.linalg.lstsq(A, np.log(M[sel]), rcond=None)
    res = np.log(M[sel]) - A @ coef
    sigma = float(coef[1])
    return {"sigma": sigma, "growth_time": 1.0 / sigma if sigma != 0 else math.inf,
            "M0": float(math.exp(coef[0])), "npoints": int(np.count_nonzero(sel)),
            "rms_residual": float(np.sqrt(np.mean(res ** 2)))}


def load_reference(path: str) -> Tuple[np.ndarray, np.ndarray]:
    """Read a reference (t, M) table: two columns, whitespace or comma separated."""
    rows = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                rows.append([float(v) for v in line.replace(",", " ").split()[:2]])
    arr = np.array(rows, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != 2 or len(arr) < 2:
        raise ValueError(f"{path}: expected >= 2 rows of 't M'")
    order = np.argsort(arr[:, 0])
    return arr[order, 0], arr[order, 1]


def write_reference(path: str, t, M, comment: str = "") -> None:
    """Write a (t, M) table readable by :func:`load_reference` (e.g. a converged run)."""
    header = "t M  (McNally et al. 2012 mode amplitude)" + (f"\n{comment}" if comment else "")
    np.savetxt(path, np.stack([np.asarray(t), np.asarray(M)], axis=1), header=header)


def compare_to_reference(t, M, t_ref, M_ref, t_max: float = 1.5,
                         t_min: Optional[float] = None) -> Dict[str, float]:
    """Relative deviation of M(t) from a reference curve, at the run's times in the overlap.

    The reference is interpolated linearly in ln M.  Returns ``max_rel`` (max |M/M_ref - 1|),
    ``rms_rel``, ``t_worst`` and ``npoints``; NaNs if no time overlaps.
    """
    t = np.asarray(t, dtype=np.float64)
    M = np.asarray(M, dtype=np.float64)
    t_ref = np.asarray(t_ref, dtype=np.float64)
    M_ref = np.asarray(M_ref, dtype=np.float64)
    lo = t_ref[0] if t_min is None else max(t_min, t_ref[0])
    hi = min(t_max, t_ref[-1])
    eps = 1e-9 * max(1.0, abs(lo), abs(hi))
    sel = (t >= lo - eps) & (t <= hi + eps)
    if not np.any(sel):
        return {"max_rel": math.nan, "rms_rel": math.nan, "t_worst": math.nan, "npoints": 0}
    ref = np.exp(np.interp(np.clip(t[sel], t_ref[0], t_ref[-1]), t_ref, np.log(M_ref)))
    rel = M[sel] / ref - 1.0
    k = int(np.argmax(np.abs(rel)))
    return {"max_rel": float(np.abs(rel[k])), "rms_rel": float(np.sqrt(np.mean(rel ** 2))),
            "t_worst": float(t[sel][k]), "npoints": int(np.count_nonzero(sel))}
