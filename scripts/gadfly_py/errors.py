"""Error norms and profile diagnostics for the validation problems (numerics.md 8 intro, 8.1, 8.2).

Conventions (numerics.md 8): the per-particle norm is L1(q) = (1/N) sum_i |q_i - q_exact(x_i)|.
The *binned* norm used for the Sod targets bins the particles in x, averages q per bin and
takes L1 = mean over the non-empty bins of |<q>_bin - q_exact(x_bin centre)| (option
``exact="average"``: the exact solution averaged over the bin instead, which removes the
pure binning error at discontinuities).  Bins: ``nbins = round((hi - lo)/width)`` equal bins
covering [lo, hi) exactly, so the width is the requested one up to rounding (the default
0.70 < x < 1.40 with width 1/64 gives 45 bins of 0.01556).

All functions are numpy-vectorised and take plain arrays.
"""

from __future__ import annotations

import math
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np

__all__ = ["bin_edges", "binned_mean", "l1_binned", "l1_particles", "sod_l1",
           "periodic_offsets", "radial_profile", "peak_radius", "sedov_density_l1",
           "sector_index", "shock_radius_scatter", "density_scatter_near_peak",
           "sector_density_scatter", "shock_edge_radius"]

#: Default Sod L1 window and bin width for the 3D tube (numerics.md 8.1, brief).
SOD_RANGE = (0.70, 1.40)
SOD_BIN_WIDTH = 1.0 / 64.0


def bin_edges(lo: float, hi: float, width: float) -> np.ndarray:
    """Edges of ``round((hi-lo)/width)`` (at least 1) equal bins covering [lo, hi]."""
    if not hi > lo or width <= 0:
        raise ValueError("need hi > lo and width > 0")
    n = max(1, int(round((hi - lo) / width)))
    return np.linspace(lo, hi, n + 1)


def binned_mean(x, q, edges, weights=None) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centres, mean of q per bin, counts); empty bins get NaN.  Points outside are ignored.

    ``weights`` (e.g. particle volumes m/rho) make it a weighted mean.
    """
    x = np.asarray(x, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    edges = np.asarray(edges, dtype=np.float64)
    w = np.ones_like(x) if weights is None else np.asarray(weights, dtype=np.float64)
    idx = np.searchsorted(edges, x, side="right") - 1
    ok = (idx >= 0) & (idx < len(edges) - 1)
    nb = len(edges) - 1
    counts = np.bincount(idx[ok], minlength=nb)
    wsum = np.bincount(idx[ok], weights=w[ok], minlength=nb)
    qsum = np.bincount(idx[ok], weights=(w * q)[ok], minlength=nb)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(wsum > 0, qsum / np.where(wsum > 0, wsum, 1.0), np.nan)
    return 0.5 * (edges[1:] + edges[:-1]), mean, counts


def _exact_on_bins(exact: Callable, edges: np.ndarray, mode: str, sub: int = 32):
    centres = 0.5 * (edges[1:] + edges[:-1])
    if mode == "centre":
        return np.asarray(exact(centres), dtype=np.float64)
    if mode == "average":
        frac = (np.arange(sub) + 0.5) / sub
        pts = edges[:-1, None] + (edges[1:] - edges[:-1])[:, None] * frac[None, :]
        return np.asarray(exact(pts.ravel()), dtype=np.float64).reshape(pts.shape).mean(axis=1)
    raise ValueError("mode must be 'centre' or 'average'")


def l1_binned(x, q, exact: Callable, lo: float, hi: float, width: float,
              mode: str = "centre", min_count: int = 1) -> float:
    """Binned L1: mean over bins (with >= ``min_count`` points) of |<q> - q_exact|.

    ``exact(x)`` returns the exact field at positions x; ``mode`` 'centre' or 'average'.
    """
    edges = bin_edges(lo, hi, width)
    _, mean, counts = binned_mean(x, q, edges)
    ref = _exact_on_bins(exact, edges, mode)
    ok = counts >= min_count
    if not np.any(ok):
        return math.nan
    return float(np.mean(np.abs(mean[ok] - ref[ok])))


def l1_particles(x, q, exact, lo: Optional[float] = None, hi: Optional[float] = None) -> float:
    """Per-particle L1 = mean |q_i - q_exact(x_i)| over particles with lo <= x < hi.

    ``exact`` is a callable of x or an array of exact values at the particles.
    """
    x = np.asarray(x, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    sel = np.ones(len(x), dtype=bool)
    if lo is not None:
        sel &= x >= lo
    if hi is not None:
        sel &= x < hi
    if not np.any(sel):
        return math.nan
    ref = exact(x[sel]) if callable(exact) else np.asarray(exact, dtype=np.float64)[sel]
    return float(np.mean(np.abs(q[sel] - ref)))


def sod_l1(x, rho, u, p, exact: Callable, x_range: Sequence[float] = SOD_RANGE,
           bin_width: float = SOD_BIN_WIDTH, rho_ref: float = 1.0, p_ref: float = 1.0,
           u_ref: float = 1.0, mode: str = "centre") -> Dict[str, float]:
    """Sod L1 norms (numerics.md 8.1) of density, velocity and pressure.

    ``exact(x)`` returns the exact (rho, u, P) at x.  Binned norms are ``l1_density``,
    ``l1_velocity``, ``l1_pressure``; the per-particle ones ``l1p_*``, all over
    ``x_range`` and divided by ``rho_ref`` (rho_L), ``u_ref`` (u*) and ``p_ref`` (P_L).
    """
    lo, hi = x_range
    out: Dict[str, float] = {}
    for k, (name, q, ref) in enumerate((("density", rho, rho_ref), ("velocity", u, u_ref),
                                       ("pressure", p, p_ref))):
        def f(xx, k=k):
            return exact(xx)[k]
        out[f"l1_{name}"] = l1_binned(x, q, f, lo, hi, bin_width, mode) / abs(ref)
        out[f"l1p_{name}"] = l1_particles(x, q, f, lo, hi) / abs(ref)
    out["nbins"] = len(bin_edges(lo, hi, bin_width)) - 1
    out["nparticles"] = int(np.sum((np.asarray(x) >= lo) & (np.asarray(x) < hi)))
    return out


# --- spherical blasts (numerics.md 8.2) -------------------------------------------------------
def periodic_offsets(pos, centre, box=None, dim: int = 3) -> np.ndarray:
    """(N, dim) offsets pos - centre, minimum image in a periodic ``box`` (sides) if given."""
    d = np.asarray(pos, dtype=np.float64)[:, :dim] - np.asarray(centre, dtype=np.float64)[:dim]
    if box is not None:
        L = np.asarray(box, dtype=np.float64).ravel()
        L = np.broadcast_to(L, (3,))[:dim] if L.size in (1, 3) else L[:dim]
        per = L > 0
        d[:, per] -= L[per] * np.round(d[:, per] / L[per])
    return d


def radial_profile(r, q, r_max: float, nbins: int = 64, r_min: float = 0.0):
    """(centres, mean q, counts) in ``nbins`` equal radial bins on [r_min, r_max)."""
    return binned_mean(r, q, np.linspace(r_min, r_max, nbins + 1))


def peak_radius(r, rho, r_max: float, nbins: int = 64, refine: bool = True) -> float:
    """Radius of the maximum of the radially binned density (the simulated shock radius).

    With ``refine`` the vertex of the parabola through the maximum bin and its neighbours
    is returned (sub-bin precision); NaN if no bin has particles.
    """
    c, m, n = radial_profile(r, rho, r_max, nbins)
    if not np.any(n > 0):
        return math.nan
    mm = np.where(n > 0, m, -np.inf)
    i = int(np.argmax(mm))
    if not refine or i == 0 or i == nbins - 1 or not np.isfinite(mm[i - 1] + mm[i + 1]):
        return float(c[i])
    y0, y1, y2 = mm[i - 1], mm[i], mm[i + 1]
    den = y0 - 2.0 * y1 + y2
    if den >= 0:
        return float(c[i])
    dr = c[1] - c[0]
    return float(c[i] + 0.5 * dr * (y0 - y2) / den)


def shock_edge_radius(r, rho, r_max: float, nbins: int = 64, rho0: float = 1.0) -> float:
    """Outer half-maximum radius: where the binned density falls through (peak + rho0)/2
    outside its maximum (linear interpolation between bin centres).  Less biased than the
    peak radius for a sharp shock, where the maximum bin lies inside the discontinuity."""
    c, m, n = radial_profile(r, rho, r_max, nbins)
    ok = n > 0
    if not np.any(ok):
        return math.nan
    c, m = c[ok], m[ok]
    i = int(np.argmax(m))
    level = 0.5 * (m[i] + rho0)
    below = np.nonzero(m[i:] < level)[0]
    if len(below) == 0:
        return math.nan
    j = i + int(below[0])
    return float(c[j - 1] + (level - m[j - 1]) * (c[j] - c[j - 1]) / (m[j] - m[j - 1]))


def sedov_density_l1(r, rho, exact_rho: Callable, r_s: float, nbins: int = 32,
                     rho0: float = 1.0, mode: str = "centre") -> Dict[str, float]:
    """Density-profile L1 inside the analytic shock radius ``r_s``, in units of rho0.

    Returns ``l1_density`` (binned, ``nbins`` over [0, r_s)) and ``l1p_density``
    (per particle with r < r_s).
    """
    width = r_s / nbins
    return {"l1_density": l1_binned(r, rho, exact_rho, 0.0, r_s, width, mode) / rho0,
            "l1p_density": l1_particles(r, rho, exact_rho, 0.0, r_s) / rho0}


def sector_index(d: np.ndarray, n_phi: int = 8, n_theta: int = 4) -> Tuple[np.ndarray, int]:
    """Angular sector of each offset (N, dim): 2D ``n_phi`` azimuthal wedges; 3D ``n_theta``
    equal-area bands in cos(theta) times ``n_phi`` wedges.  Returns (index, n_sectors)."""
    d = np.asarray(d, dtype=np.float64)
    phi = np.mod(np.arctan2(d[:, 1], d[:, 0]), 2.0 * math.pi)
    ip = np.minimum((phi / (2.0 * math.pi) * n_phi).astype(np.int64), n_phi - 1)
    if d.shape[1] == 2:
        return ip, n_phi
    r = np.sqrt(np.sum(d * d, axis=1))
    mu = np.where(r > 0, d[:, 2] / np.where(r > 0, r, 1.0), 0.0)
    it = np.minimum(((mu + 1.0) * 0.5 * n_theta).astype(np.int64), n_theta - 1)
    return it * n_phi + ip, n_phi * n_theta


def shock_radius_scatter(d, rho, r_max: float, nbins: int = 64, n_phi: int = 8,
                         n_theta: int = 4) -> Dict[str, object]:
    """Angular scatter of the shock radius: density-peak radius per angular sector.

    ``d``: (N, dim) offsets from the blast centre.  Returns ``mean`` and ``rms`` of the
    per-sector peak radii, ``scatter`` = rms deviation / mean, and ``radii``.
    """
    d = np.asarray(d, dtype=np.float64)
    r = np.sqrt(np.sum(d * d, axis=1))
    idx, ns = sector_index(d, n_phi, n_theta)
    radii = np.array([peak_radius(r[idx == k], rho[idx == k], r_max, nbins) if np.any(idx == k)
                      else math.nan for k in range(ns)])
    good = radii[np.isfinite(radii)]
    mean = float(np.mean(good)) if len(good) else math.nan
    rms = float(np.sqrt(np.mean((good - mean) ** 2))) if len(good) else math.nan
    return {"mean": mean, "rms": rms, "scatter": rms / mean if mean else math.nan,
            "radii": radii}


def sector_density_scatter(d, rho, r_lo: float, r_hi: float, nbins: int = 3, n_phi: int = 8,
                           n_theta: int = 4) -> float:
    """Angular asymmetry: in each radial bin of [r_lo, r_hi), the rms over angular sectors of
    the sector-mean density divided by the bin mean, averaged over the radial bins.  Unlike
    :func:`density_scatter_near_peak` it does not count the radial gradient inside a bin."""
    d = np.asarray(d, dtype=np.float64)
    rho = np.asarray(rho, dtype=np.float64)
    r = np.sqrt(np.sum(d * d, axis=1))
    sec, ns = sector_index(d, n_phi, n_theta)
    ib = np.floor((r - r_lo) / (r_hi - r_lo) * nbins).astype(np.int64)
    ok = (ib >= 0) & (ib < nbins)
    key = ib[ok] * ns + sec[ok]
    cnt = np.bincount(key, minlength=nbins * ns).reshape(nbins, ns)
    tot = np.bincount(key, weights=rho[ok], minlength=nbins * ns).reshape(nbins, ns)
    vals = []
    for b in range(nbins):
        good = cnt[b] > 0
        if np.count_nonzero(good) < 2:
            continue
        means = tot[b, good] / cnt[b, good]
        vals.append(np.std(means) / np.mean(means))
    return float(np.mean(vals)) if vals else math.nan


def density_scatter_near_peak(r, rho, r_peak: float, half_width: float,
                              nbins: int = 4) -> float:
    """Mean over radial bins in [r_peak - w, r_peak + w] of std(rho)/mean(rho) (numerics.md 8.2
    'rms scatter of rho in radial bins near the peak')."""
    r = np.asarray(r, dtype=np.float64)
    rho = np.asarray(rho, dtype=np.float64)
    edges = np.linspace(r_peak - half_width, r_peak + half_width, nbins + 1)
    _, m, n = binned_mean(r, rho, edges)
    _, m2, _ = binned_mean(r, rho * rho, edges)
    ok = n > 1
    if not np.any(ok):
        return math.nan
    std = np.sqrt(np.maximum(m2[ok] - m[ok] ** 2, 0.0))
    return float(np.mean(std / m[ok]))
