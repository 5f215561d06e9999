"""Plotting helpers shared by the ``scripts/plot_*.py`` tools.

All functions work headless (the Agg backend is selected unless a backend was already
chosen), take and return plain numpy arrays, and leave figure layout to the caller.
"""

from __future__ import annotations

import os
from typing import Optional, Sequence, Tuple

import matplotlib

if "MPLBACKEND" not in os.environ and matplotlib.get_backend().lower() != "agg":
    matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = ["STYLE", "plt", "radii", "centre_of_mass", "log_bins", "binned_percentiles",
           "scatter_style", "save_figure"]

#: rcParams used by the gadfly plots (a clean, print-friendly look).
STYLE = {
    "figure.dpi": 110,
    "savefig.dpi": 150,
    "font.size": 10.5,
    "axes.titlesize": 11.5,
    "axes.labelsize": 11,
    "axes.grid": True,
    "grid.alpha": 0.25,
    "grid.linestyle": ":",
    "legend.frameon": False,
    "legend.fontsize": 9.5,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "xtick.top": True,
    "ytick.right": True,
}


def radii(pos: np.ndarray, centre: Sequence[float], box: Optional[Sequence[float]] = None,
          dim: int = 3) -> np.ndarray:
    """Distances of ``pos`` (N, 3) from ``centre``, nearest image if ``box`` sides are > 0."""
    d = np.asarray(pos, dtype=np.float64)[:, :dim] - np.asarray(centre, dtype=np.float64)[:dim]
    if box is not None:
        box = np.asarray(box, dtype=np.float64)[:dim]
        periodic = box > 0
        d[:, periodic] -= box[periodic] * np.round(d[:, periodic] / box[periodic])
    return np.sqrt(np.sum(d * d, axis=1))


def centre_of_mass(pos: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Mass-weighted mean position (no periodic unwrapping; for isolated systems)."""
    return np.sum(pos * mass[:, None], axis=0) / np.sum(mass)


def log_bins(x: np.ndarray, nbins: int = 20, xmin: Optional[float] = None,
             xmax: Optional[float] = None) -> np.ndarray:
    """``nbins + 1`` logarithmic bin edges spanning the positive values of ``x``."""
    pos = x[x > 0]
    xmin = float(pos.min()) if xmin is None else xmin
    xmax = float(pos.max()) if xmax is None else xmax
    return np.logspace(np.log10(xmin), np.log10(xmax) * (1 + 1e-12), nbins + 1)


def binned_percentiles(x: np.ndarray, y: np.ndarray, edges: np.ndarray,
                       q: Sequence[float] = (16, 50, 84)) -> Tuple[np.ndarray, np.ndarray,
                                                                    np.ndarray]:
    """Percentiles ``q`` of ``y`` in bins of ``x``.

    Returns ``(centres, values, counts)``: geometric bin centres, an array (nbins, len(q))
    (NaN for empty bins) and the number of points per bin.
    """
    idx = np.digitize(x, edges) - 1
    nb = len(edges) - 1
    values = np.full((nb, len(q)), np.nan)
    counts = np.zeros(nb, dtype=np.int64)
    for b in range(nb):
        sel = y[idx == b]
        counts[b] = len(sel)
        if len(sel):
            values[b] = np.percentile(sel, q)
    centres = np.sqrt(edges[:-1] * edges[1:]) if edges[0] > 0 else 0.5 * (edges[:-1] + edges[1:])
    return centres, values, counts


def scatter_style(n: int) -> dict:
    """Marker size and opacity for a scatter plot of ``n`` points (every particle shown)."""
    if n <= 2000:
        return {"s": 6.0, "alpha": 0.6}
    if n <= 50000:
        return {"s": 2.0, "alpha": 0.3}
    return {"s": 0.5, "alpha": 0.12}


def save_figure(fig, path: str) -> str:
    """Save ``fig`` to ``path`` (creating the directory), close it, return the path."""
    d = os.path.dirname(os.path.abspath(path))
    os.makedirs(d, exist_ok=True)
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    return path
