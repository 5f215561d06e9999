"""Rayleigh-Taylor instability, H15 set-up after Abel (2011), numerics.md 8.7.

2D, 0 < x < 1/2 periodic, 0 < y < 1, gamma = 1.4, uniform external acceleration g_y = -1/2,

    rho(y) = rho1 + (rho2 - rho1) / (1 + exp(-(y - 1/2)/Delta)),  rho1 = 1, rho2 = 2,
    Delta = 0.025,
    P(y)   = 10/7 - 1/2 [F(y) - F(1/2)],
    F(y)   = rho1 y + (rho2 - rho1) Delta ln(1 + exp((y - 1/2)/Delta))   (F' = rho),

so dP/dy = -rho/2 = rho g_y (hydrostatic) and P(1/2) = rho2/gamma = 10/7; u = P/((gamma-1) rho).
Seed, for 0.3 < y < 0.7 only: v_y = dv [1 + cos(8 pi (x + 1/4))] [1 + cos(5 pi (y - 1/2))],
dv = 0.025 (peak 4 dv = 0.1).  Rising light bubbles at x = 0 and x = 1/4.

Particles: equal-mass gas (type 0), density set by the spacing with the ``rows`` placement of
:mod:`gadfly_ics.kh`: a row at height y holds c(y) = round(nx sqrt(rho(y)/rho1)) evenly spaced
particles (odd rows shifted by half a spacing), and the rows are placed with a row density
r(y) = rho(y) L_x / (m c(y)) by inverting its cumulative integral, so the number density c r / L_x
is rho / m with a near-isotropic spacing in both fluids.  ``nx`` x ``ny`` is the resolution in
the light fluid (m = rho1 (L_x / nx) (1 / ny)): a box filled with rho1 would hold nx ny
particles; the whole box holds about 1.5 nx ny.  A lattice rather than a glass: the
hydrostatic state is then exactly row-symmetric in x, so the only x-dependent perturbation is
the seed mode (a glass adds a broadband seed that the 5 % convergence check would see as
resolution-dependent noise); Abel (2011) and the GIZMO example also start from lattices.

Boundary: the particles at y < 0.1 and y > 0.9 are the frozen walls (held fixed by the engine
with ``FrozenParticleIDMin 1`` / ``FrozenParticleIDMax N_b``).  The particles are ordered (and
so numbered by the writer, IDs 1..N in array order) as: boundary rows (bottom, then top) with
IDs 1..N_b, then the light fluid (y < 1/2 at t = 0), then the heavy fluid; the ID ranges are in
``info`` (``BoundaryIDMin/Max``, ``LightIDMin/Max``, ``HeavyIDMin/Max``) and define the passive
tracer of the light fluid.  gadfly's boxes are periodic on all axes, so the box is 0.5 x 1
periodic in y too: the bottom (y < 0.1) and top (y > 0.9) walls touch across y = 0 = 1, and the
0.1 thickness of each (several kernel supports, > 3 H at 64 x 128) keeps the live fluid from
seeing through the seam.

Seam: no state of rest exists across y = 0 = 1 (a periodic column under a uniform field cannot
be hydrostatic: P(0) - P(1) = int rho |g| dy = 0.75, and rho jumps from 1 to 2 there).  The
frozen rows next to the seam therefore feel a net force, take a kick every step, and the engine
removes it again (it prints the total as "FROZEN: the frozen particles absorbed kinetic energy
..."): an energy sink of about 2 % of E0 per unit time at 64 x 128 (MFM; first order in dt, about
independent of the resolution), which the regression driver adds back.  ``seam`` > 0 blends the
placement density and the pressure of the outer ``seam`` of each wall linearly across y = 0 = 1
(:func:`rt_wall_profile`; the ``wall - seam`` next to the live fluid keeps the exact profile);
that spreads the imbalance out, but at seam = 0.05 the walls absorbed twice as much (2.1e-3 vs
1.1e-3 by t = 0.1), so the default is 0 (the plain profile).
"""

from __future__ import annotations

import math
from typing import Dict

import numpy as np

from .ictypes import ICs, gas_fields, make_box
from .kh import _cumulative, inverse_cdf

LX, LY = 0.5, 1.0
WALL = 0.1
_FINE = 1 << 18


def rt_density(y, rho1: float = 1.0, rho2: float = 2.0, delta: float = 0.025):
    """rho(y) = rho1 + (rho2 - rho1) / (1 + exp(-(y - 1/2)/Delta))."""
    s = (np.asarray(y, dtype=np.float64) - 0.5) / delta
    return rho1 + (rho2 - rho1) * 0.5 * (1.0 + np.tanh(0.5 * s))


def _F(y, rho1: float, rho2: float, delta: float):
    """F(y) = rho1 y + (rho2 - rho1) Delta ln(1 + exp((y - 1/2)/Delta)), overflow-safe."""
    y = np.asarray(y, dtype=np.float64)
    return rho1 * y + (rho2 - rho1) * delta * np.logaddexp(0.0, (y - 0.5) / delta)


def rt_pressure(y, rho1: float = 1.0, rho2: float = 2.0, delta: float = 0.025,
                g: float = 0.5, p_mid: float = 10.0 / 7.0):
    """Hydrostatic P(y) = p_mid - g [F(y) - F(1/2)] (g = |g_y|; numerics.md 8.7)."""
    return p_mid - g * (_F(y, rho1, rho2, delta) - _F(0.5, rho1, rho2, delta))


def rt_seed_vy(x, y, dv: float = 0.025):
    """Seed v_y = dv [1 + cos(8 pi (x + 1/4))] [1 + cos(5 pi (y - 1/2))] for 0.3 < y < 0.7."""
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    v = dv * (1.0 + np.cos(8.0 * math.pi * (x + 0.25))) * (1.0 + np.cos(5.0 * math.pi * (y - 0.5)))
    return np.where((y > 0.3) & (y < 0.7), v, 0.0)


def rt_wall_profile(y, seam: float = 0.0, rho1: float = 1.0, rho2: float = 2.0,
                    delta: float = 0.025, g: float = 0.5, p_mid: float = 10.0 / 7.0):
    """(rho, P) of the ICs: the analytic profile, blended linearly across the periodic seam.

    For y < seam and y > 1 - seam both are linear in s = y (+1 for y < seam) between their
    values at s = 1 - seam and s = 1 + seam (module doc); ``seam = 0`` gives the plain profile.
    """
    y = np.asarray(y, dtype=np.float64)
    rho = np.array(rt_density(y, rho1, rho2, delta), dtype=np.float64)
    p = np.array(rt_pressure(y, rho1, rho2, delta, g, p_mid), dtype=np.float64)
    if seam > 0:
        s = np.where(y < seam, y + LY, y)
        w = np.clip((s - (LY - seam)) / (2.0 * seam), 0.0, 1.0)
        zone = (y < seam) | (y > LY - seam)
        for arr, f in ((rho, lambda q: rt_density(q, rho1, rho2, delta)),
                       (p, lambda q: rt_pressure(q, rho1, rho2, delta, g, p_mid))):
            lo, hi = f(LY - seam), f(seam)
            arr[...] = np.where(zone, lo + w * (hi - lo), arr)
    return rho, p


def rt_positions(nx: int, ny: int, rho1: float, rho2: float, delta: float, seam: float = 0.0):
    """Positions (N, 2) of the ``rows`` placement (module doc) and the particle mass."""
    grid = np.linspace(0.0, LY, _FINE + 1)
    rho_f = rt_wall_profile(grid, seam, rho1, rho2, delta)[0]
    total_mass = LX * float(_cumulative(rho_f, grid)[-1])
    m0 = rho1 * (LX / nx) * (LY / ny)
    count_f = np.maximum(1, np.rint(nx * np.sqrt(rho_f / rho1)))
    rows_f = rho_f * LX / (m0 * count_f)
    n_rows = max(2, int(round(float(_cumulative(rows_f, grid)[-1]))))
    y_rows = inverse_cdf(rows_f, grid, (np.arange(n_rows) + 0.5) / n_rows)
    c_rows = np.maximum(1, np.rint(nx * np.sqrt(rt_wall_profile(y_rows, seam, rho1, rho2,
                                                                delta)[0] / rho1)))
    xs, ys = [], []
    for j, (yj, cj) in enumerate(zip(y_rows, c_rows.astype(np.int64))):
        xs.append(LX * (np.arange(cj) + 0.25 + 0.5 * (j % 2)) / cj)
        ys.append(np.full(cj, yj))
    pos = np.stack([np.concatenate(xs), np.concatenate(ys)], axis=1)
    pos[:, 0] = np.mod(pos[:, 0], LX)
    pos[pos[:, 0] >= LX, 0] = 0.0
    return pos, total_mass / len(pos), total_mass


def rayleigh_taylor_ics(nx: int = 64, ny: int = 128, gamma: float = 1.4, g: float = 0.5,
                        rho1: float = 1.0, rho2: float = 2.0, delta: float = 0.025,
                        dv: float = 0.025, wall: float = WALL, seam: float = 0.0) -> ICs:
    """Rayleigh-Taylor ICs of numerics.md 8.7 (module docstring), dim 2, box 0.5 x 1."""
    if nx < 4 or ny < 8:
        raise ValueError("need nx >= 4 and ny >= 8")
    if not 0 <= seam < wall:
        raise ValueError("need 0 <= seam < wall")
    pos, mass, total_mass = rt_positions(nx, ny, rho1, rho2, delta, seam)
    y = pos[:, 1]
    bottom, top = y < wall, y > LY - wall
    fluid = ~(bottom | top)
    light = fluid & (y < 0.5)
    heavy = fluid & (y >= 0.5)
    order = np.concatenate([np.flatnonzero(bottom), np.flatnonzero(top),
                            np.flatnonzero(light), np.flatnonzero(heavy)])
    pos = pos[order]
    y = pos[:, 1]
    nb, nl, nh = int(bottom.sum() + top.sum()), int(light.sum()), int(heavy.sum())
    rho, p = rt_wall_profile(y, seam, rho1, rho2, delta, g, rho2 / gamma)
    u = p / ((gamma - 1.0) * rho)
    vel = np.zeros_like(pos)
    vel[:, 1] = rt_seed_vy(pos[:, 0], y, dv)
    vel[:nb] = 0.0  # walls are at rest (the seed vanishes there anyway)
    gas = gas_fields(pos, mass, u, vel=vel, density=rho)
    box = make_box([LX, LY], 2)
    info: Dict[str, object] = {
        "Generator": "rayleigh-taylor", "Method": "rows", "NX": nx, "NY": ny, "Gamma": gamma,
        "GravityY": -g, "Rho1": rho1, "Rho2": rho2, "Delta": delta, "SeedAmplitude": dv,
        "PressureMid": rho2 / gamma, "WallThickness": wall, "SeamBlend": seam,
        "TotalMass": total_mass,
        "ParticleMass": float(mass), "Dimension": 2, "NBoundary": nb,
        "BoundaryIDMin": 1, "BoundaryIDMax": nb,
        "LightIDMin": nb + 1, "LightIDMax": nb + nl,
        "HeavyIDMin": nb + nl + 1, "HeavyIDMax": nb + nl + nh}
    return ICs(dim=2, box=box, particles={0: gas}, info=info)


def light_fraction_columns(x, y, m, light, nxb: int = 16, nyb: int = 100,
                           lx: float = LX, ly: float = LY):
    """Mass-weighted mean of the light tracer on an nxb x nyb grid: (f[nxb, nyb], y centres).

    Empty cells get NaN.
    """
    ix = np.clip((np.asarray(x) / lx * nxb).astype(np.int64), 0, nxb - 1)
    iy = np.clip((np.asarray(y) / ly * nyb).astype(np.int64), 0, nyb - 1)
    mt = np.zeros((nxb, nyb))
    ml = np.zeros((nxb, nyb))
    np.add.at(mt, (ix, iy), m)
    np.add.at(ml, (ix, iy), np.where(light, m, 0.0))
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(mt > 0, ml / mt, np.nan)
    return f, (np.arange(nyb) + 0.5) * ly / nyb


def bubble_tip(x, y, m, light, nxb: int = 16, nyb: int = 100, ymin: float = WALL,
               ymax: float = LY - WALL):
    """Height of the rising-bubble tip and depth of the falling-spike tip.

    In each of ``nxb`` columns the mass-weighted mean f(y) of the light tracer is taken in
    ``nyb`` cells; the column's light-fluid height is the highest y in [ymin, ymax] where f
    still reaches 50 % (linear interpolation to the 0.5 crossing with the cell above), and the
    bubble tip is the largest of these over the columns.  The spike tip is likewise the lowest
    y where f has dropped to 50 % or below, minimised over the columns.
    Returns ``(tip, spike, heights[nxb])``.
    """
    f, yc = light_fraction_columns(x, y, m, light, nxb, nyb)
    live = (yc > ymin) & (yc < ymax)
    f, yc = f[:, live], yc[live]
    heights, depths = np.full(nxb, np.nan), np.full(nxb, np.nan)
    for i in range(nxb):
        fi = np.nan_to_num(f[i], nan=0.0)
        above = np.flatnonzero(fi >= 0.5)
        if above.size:
            k = int(above[-1])
            if k + 1 < len(yc):
                w = (fi[k] - 0.5) / max(fi[k] - fi[k + 1], 1e-300)
                heights[i] = yc[k] + w * (yc[k + 1] - yc[k])
            else:
                heights[i] = yc[k]
        fi = np.nan_to_num(f[i], nan=1.0)
        below = np.flatnonzero(fi <= 0.5)
        if below.size:
            k = int(below[0])
            if k > 0:
                w = (0.5 - fi[k]) / max(fi[k - 1] - fi[k], 1e-300)
                depths[i] = yc[k] - w * (yc[k] - yc[k - 1])
            else:
                depths[i] = yc[k]
    return float(np.nanmax(heights)), float(np.nanmin(depths)), heights
