#!/usr/bin/env python3
"""High-resolution 1D reference solution of the gaseous Zel'dovich pancake (numerics.md 8.10).

Independent of gadfly (numpy and scipy only): a Lagrangian Godunov scheme for the plane-parallel
flow of self-gravitating gas in an Einstein-de Sitter universe (Omega_m = 1, h = 1), against
which gadfly's 3D runs are compared after the caustic (shock positions; density, temperature and
velocity profiles).  Set-up as GIZMO's zeldovich test: a periodic slab of L = 64 Mpc/h, one mode
of wavelength L with its caustic at z_c = 1, from z_i = 100, gamma = 5/3, T_i = 100 K at the mean
density, gas only; the pancake sits at q = x = 0.

Equations.  Comoving x [Mpc/h], peculiar velocity v = a dx/dt [km/s], physical time t, H0 = 100
km/s/(Mpc/h), H = H0 a^-1.5.  With the physical pressure P, rho_phys = rho_c / a^3 and the
peculiar potential phi (physical peculiar acceleration g = -(1/a) dphi/dx),

    dx/dt = v / a,   dv/dt = -H v + g - (1/(a rho_phys)) dP/dx,
    du/dt = -(P / rho_phys) (3 H + (1/a) dv/dx),   d^2phi/dx^2 = (4 pi G rho_bar_c / a) delta,

and 4 pi G rho_bar_c = 1.5 H0^2 (EdS, comoving mean density).  Three substitutions make this
ordinary Lagrangian gas dynamics: the momentum p = a v, the comoving thermal energy u_c = a^2 u
and the "superconformal" time dtau = dt / a^2 (tau = -2 / (H0 sqrt(a))).  With the mass
coordinate dm = rho_c dx, the specific volume V = 1/rho_c = dx/dm and the comoving pressure
Pi = a^3 P = (gamma-1) rho_c u_c:

    dx/dtau = p,   dV/dtau = dp/dm,   dp/dtau = -dPi/dm + a^3 g,
    du_c/dtau = -Pi dV/dtau + (5 - 3 gamma) (dln a/dtau) u_c

(d(a v)/dt = a dv/dt + H a v cancels the Hubble drag, and (1/(a rho_phys)) dP/dx = a^-3 dPi/dm;
d(a^2 u)/dt cancels 2 H u against the 3 (gamma-1) H u of the expansion for gamma = 5/3, hence
the last term, zero by default).  The hydrodynamics is then the textbook Lagrangian Godunov
scheme (MUSCL-Hancock, MC-limited slopes, exact Riemann solver); the expansion only appears in
the gravity source.

Gravity.  In 1D the comoving Poisson equation integrates once exactly: with phi_c = a phi and the
mass M(x) from a reference point x_0, dphi_c/dx = 4 pi G F(x),

    F(x) = M(x) - rho_bar_c (x - x_0) - rho_bar_c (L/2 - (x_cm - x_0)),

where the constant makes phi periodic (the volume mean of dphi/dx vanishes, by parts
int_0^L M dx = M_tot (L - x_cm)), x_cm the centre of mass; it also makes the total force vanish.
For the symmetric pancake (x_0 = 0, x_cm = L/2) the constant is zero and F = rho_bar (q - x):
antisymmetric about x = 0 and x = L/2, zero at both.  So a^3 g = -a dphi_c/dx =
-1.5 H0^2 a F / rho_bar_c, exact at each cell's mass centre (F is linear in a cell of uniform
density).  Check: the Zel'dovich solution x = q - D s, D = a/a_c, s = sin(kq)/k, has
p = -H0 a^1.5 s / a_c and dp/dtau = -1.5 H0^2 a^2 s / a_c, while a^3 g = -1.5 H0^2 a (q - x)
= -1.5 H0^2 a D s: the same, so the pressureless solution is exact until shells cross.  Gravity
enters by Strang splitting (half kicks around the hydro step), each kick exact in time for
frozen positions (int a dtau = 2 (sqrt(a2) - sqrt(a1)) / H0).

Domain.  The problem is symmetric about x = 0 and x = L/2, so only 0 <= x <= L/2 is evolved,
N/2 cells of equal mass between two mirror walls (the same solution as the periodic slab, at half
the cost and with no round-off breaking the symmetry); the output is mirrored to [0, L).

Energy.  The hydro step conserves E_c = sum m (p^2/2 + u_c) to round-off; with the comoving
potential energy W_c = (1/2) int phi_c (rho_c - rho_bar) dx = -2 pi G int F^2 dx (exact per
cell), the Layzer-Irvine equation d(E_c + a W_c) = W_c da is the reported budget
("energy_error", relative to E_c at the end; first order in 1/N: 1.7e-3 at N = 1024, 4e-4 at
4096, from the kick's cell-averaged F against dW/dx of the cells' linear F).

Cold gas.  Outside the pancake T falls to ~5e-3 K while p^2/2 ~ 1e6 (km/s)^2: u from the total
energy would be round-off and truncation error (and the Riemann solver's heating of the cold
converging flow).  Every cell therefore carries the entropic function K = u_c V^(gamma-1)
(= P/rho^gamma / (gamma-1) up to a^(3 gamma - 5)), which the hydro step leaves unchanged; the
energy equation's u_E = E - p^2/2 replaces it where the thermal energy matters, u_E > ETA_HOT E
(Bryan et al. 1995's dual energy), or where a shock heats the gas: a face pressure Pi* above
SHOCK_PRESSURE_RATIO times the cell's own, the cell compressed, u_E > ETA_DUAL E and u_E > u(K).
Elsewhere E is reset to p^2/2 + u(K): the gas outside the shocks keeps K to 1e-6 (adiabatic
over the ten decades in T), and the energy so discarded is 2e-6 of E_c (7e-5 more in the merged
core below, kept adiabatic: the numerical heating at its edge).

Core.  At the caustic the innermost shells meet almost at rest; after a short bounce they stay
near the initial entropy and are squeezed to densities that grow without bound as the cells
shrink (isobaric, rho ~ x^(-2/3) and T ~ x^(2/3) down to the first cell: 4e6 rho_bar and
200 K at N = 4096, a few 1e-9 Mpc/h from the centre).  Their sound crossing
time would set the time step, so once subsonic and isobaric they are merged into one cell
(:meth:`Slab.merge_core`, exact for an isobaric core) and split back, hydrostatically, for the
output.  The central density and temperature are therefore the innermost cell's, not converged
values; profiles at fixed |x| converge (to ~2 % from N = 1024 to 4096 down to |x| = 1e-6).

Temperatures.  u = k_B T / ((gamma-1) mu m_p) with the constants and the mu of the project's IC
generator, ics/gadfly_ics/cosmo.py (CODATA 2018 k_B and m_p; mean_molecular_weight: neutral
primordial mu = 4/(1 + 3X), X = 0.76, as the ICs' mean temperature is below 1e4 K).  The same
fixed mu converts u to T at every z, so u <-> T match the 3D ICs exactly (compare u to be free
of the mu convention; "T_ionised" gives T with the ionised mu for codes that use it).

Limitations.  The wall cell at x = 0 shows the usual wall heating (or cooling) of Lagrangian
schemes at a stagnation point (K 0.8-1.4x the initial value); the post-shock velocity carries
the slow-shock oscillations of Godunov schemes (about +-10 km/s on -200 km/s at N = 4096, +-20
at 1024).  The 3D codes cannot resolve the cold core; compare them at |x| >~ their resolution.

Usage: ``python3 zeldovich_ref1d.py --z 0 --n 4096 --out table.txt``; ``--check`` runs the
pre-caustic validation against the Zel'dovich formulas at z = 3 and z = 2.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import brentq

H0 = 100.0  # km/s per Mpc/h (h folded into the length unit)
# CODATA 2018, as ics/gadfly_ics/cosmo.py (K_BOLTZMANN_CGS, PROTON_MASS_CGS, HYDROGEN_FRACTION)
K_BOLTZMANN_CGS = 1.380649e-16
PROTON_MASS_CGS = 1.67262192e-24
HYDROGEN_FRACTION = 0.76
#: cosmo.mean_molecular_weight below 1e4 K (the ICs' T_i = 100 K): neutral primordial gas.
MU_NEUTRAL = 4.0 / (1.0 + 3.0 * HYDROGEN_FRACTION)
#: cosmo.mean_molecular_weight above 1e4 K: fully ionised primordial gas.
MU_IONISED = 4.0 / (8.0 - 5.0 * (1.0 - HYDROGEN_FRACTION))
KMS_CGS = 1e5  # cm/s per km/s

ETA_DUAL = 1e-6  # a shocked cell takes the energy equation where u_E > ETA_DUAL * E
ETA_HOT = 0.1  # any cell where u_E > ETA_HOT * E (thermal energy not small)
SHOCK_PRESSURE_RATIO = 1.5  # a face's Pi* above this times the cell's own pressure: a shock
SHOCK_ENTROPY_FACTOR = 10.0  # "shocked": K above 10x its initial (adiabatic) value
SHOCK_POST_CELLS = 5  # the post-shock pressure: the largest within this many cells inside
CFL = 0.4
SMOOTH_CURVATURE = 1.5  # neighbouring second differences within this factor: smooth
CORE_DLNA_TIMES_N = 0.1  # merge the core while it holds the step below d ln a = this / N
CORE_MACH = 0.1  # ... and only subsonic,
CORE_PRESSURE_TOL = 0.02  # isobaric neighbours
MAX_DLNA = 0.002
RIEMANN_TOL = 1e-9
RIEMANN_MAX_ITER = 60


def specific_energy(t_kelvin, gamma: float = 5.0 / 3.0, mu: float = MU_NEUTRAL):
    """u [(km/s)^2] of an ideal gas at T [K] (cosmo.specific_energy with the ICs' mu)."""
    return K_BOLTZMANN_CGS * np.asarray(t_kelvin) / ((gamma - 1.0) * mu * PROTON_MASS_CGS) / (
        KMS_CGS**2
    )


def temperature(u, gamma: float = 5.0 / 3.0, mu: float = MU_NEUTRAL):
    """T [K] of an ideal gas of specific energy u [(km/s)^2] (inverse of specific_energy)."""
    return np.asarray(u) * KMS_CGS**2 * (gamma - 1.0) * mu * PROTON_MASS_CGS / K_BOLTZMANN_CGS


def zeldovich_formulas(
    q: np.ndarray, z: float, box: float = 64.0, z_c: float = 1.0, z_i: float = 100.0,
    t_i: float = 100.0,
) -> Dict[str, np.ndarray]:
    """The exact pre-caustic solution: x (not wrapped), v_pec, rho/rho_bar, T (module doc)."""
    k = 2.0 * math.pi / box
    amp = (1.0 + z_c) / (1.0 + z)  # D(z) / D(z_c) = a / a_c in EdS
    if amp >= 1.0:
        raise ValueError(f"z = {z} is not before the caustic z_c = {z_c}")
    s = np.sin(k * q) / k
    rho = 1.0 / (1.0 - amp * np.cos(k * q))
    return {
        "x": q - amp * s,
        "v_pec": -H0 * (1.0 + z_c) / math.sqrt(1.0 + z) * s,
        "rho_over_mean": rho,
        "T": t_i * rho ** (2.0 / 3.0) * ((1.0 + z) / (1.0 + z_i)) ** 2,
    }


# ----------------------------------------------------------------------------- time variable


def tau_of_a(a: float) -> float:
    """Superconformal time tau = int dt / a^2 = -2 / (H0 sqrt(a)) in EdS [(Mpc/h)/(km/s)]."""
    return -2.0 / (H0 * math.sqrt(a))


def a_of_tau(tau: float) -> float:
    return 4.0 / (H0 * tau) ** 2


# ----------------------------------------------------------------------------- Riemann solver


def riemann_exact(
    rho_l: np.ndarray, u_l: np.ndarray, p_l: np.ndarray,
    rho_r: np.ndarray, u_r: np.ndarray, p_r: np.ndarray, gamma: float,
) -> Tuple[np.ndarray, np.ndarray]:
    """Star pressure and velocity of the ideal-gas Riemann problem (Toro 2009, ch. 4).

    Newton on f_L(P) + f_R(P) + u_R - u_L = 0 from the two-shock guess; f is increasing and
    concave, so the iterates approach the root from below after at most one step (guarded
    against overshooting to P <= 0).  Vacuum-generating pairs (cold diverging gas) get P* = 0.
    """
    # both sides stacked (row 0 left, row 1 right): one array operation per iteration
    rho = np.stack((rho_l, rho_r))
    pk = np.stack((p_l, p_r))
    ck = np.sqrt(gamma * pk / rho)
    ak = 2.0 / ((gamma + 1.0) * rho)
    bk = (gamma - 1.0) / (gamma + 1.0) * pk
    du = u_r - u_l
    g1 = (gamma - 1.0) / (2.0 * gamma)
    vacuum = du >= 2.0 / (gamma - 1.0) * (ck[0] + ck[1])
    # two-shock guess around the linearised (PVRS) estimate
    floor = 1e-3 * np.min(pk, axis=0)
    p0 = np.maximum(0.5 * (p_l + p_r) - 0.125 * du * (rho_l + rho_r) * (ck[0] + ck[1]), floor)
    g = np.sqrt(ak / (p0 + bk))
    p = np.maximum((g[0] * p_l + g[1] * p_r - du) / (g[0] + g[1]), floor)
    # all faces iterate together (cheaper in numpy than shrinking index sets); a vacuum face
    # only runs idle
    for _ in range(RIEMANN_MAX_ITER):
        f, df = _f_side(p, rho, pk, ck, ak, bk, gamma, g1)
        pn = np.maximum(p - (f[0] + f[1] + du) / (df[0] + df[1]), 0.1 * p)
        change = np.abs(pn - p) > RIEMANN_TOL * (pn + p)
        p = pn
        if not np.any(change & ~vacuum):
            break
    else:
        raise RuntimeError("Riemann solver did not converge")
    f, _ = _f_side(p, rho, pk, ck, ak, bk, gamma, g1)
    u = np.where(vacuum, 0.5 * (u_l + u_r), 0.5 * (u_l + u_r) + 0.5 * (f[1] - f[0]))
    return np.where(vacuum, 0.0, p), u


def _f_side(p, rho_k, p_k, c_k, a_k, b_k, gamma: float, g1: float):
    """Toro's f_K(P) and its derivative: a shock above p_k, a rarefaction below."""
    shock = p > p_k
    sq = np.sqrt(a_k / (p + b_k))
    f_s = (p - p_k) * sq
    df_s = sq * (1.0 - 0.5 * (p - p_k) / (b_k + p))
    ratio = p / p_k
    pw = ratio**g1
    f_r = 2.0 * c_k / (gamma - 1.0) * (pw - 1.0)
    df_r = pw / (ratio * rho_k * c_k)
    return np.where(shock, f_s, f_r), np.where(shock, df_s, df_r)


# ----------------------------------------------------------------------------- the scheme


def _mc_limiter(d_minus: np.ndarray, d_plus: np.ndarray) -> np.ndarray:
    """Monotonised-central limiter: the central slope unless it exceeds twice a one-sided one
    (smooth monotone data keep second order; zero at extrema, edge values stay in range)."""
    central = 0.5 * (d_minus + d_plus)
    lim = 2.0 * np.minimum(np.abs(d_minus), np.abs(d_plus))
    return np.where(d_minus * d_plus > 0.0, np.sign(central) * np.minimum(np.abs(central), lim),
                    0.0)


def _slopes(w: np.ndarray, m: np.ndarray, parity: float, positive: bool = False) -> np.ndarray:
    """Slopes per unit mass of a cell field between two mirror walls (ghost = parity * w).

    MC-limited, but the central slope where the second differences of three neighbours agree in
    sign and to a factor SMOOTH_CURVATURE: the limiter's clipping of smooth extrema (of the
    velocity at q = L/4) is a first-order error in the differences of the face positions, i.e.
    in the density of the cold flow.  Shocks and contacts fail the test.  ``positive``: the edge
    values of a positive field stay above half the cell value (a parabola whose minimum is near
    zero: the specific volume at the caustic).
    """
    we = np.concatenate(([parity * w[0]], w, [parity * w[-1]]))
    me = np.concatenate(([m[0]], m, [m[-1]]))
    d = np.diff(we) / (0.5 * (me[1:] + me[:-1]))
    d_minus, d_plus = d[:-1], d[1:]
    slope = _mc_limiter(d_minus, d_plus)
    curv = d_plus - d_minus
    # the ghosts' second differences mirror the end cells' (sign flipped for an odd field)
    c_lo = np.concatenate(([parity * curv[0]], curv[:-1]))
    c_hi = np.concatenate((curv[1:], [parity * curv[-1]]))
    big = np.maximum(np.maximum(np.abs(curv), np.abs(c_lo)), np.abs(c_hi))
    small = np.minimum(np.minimum(np.abs(curv), np.abs(c_lo)), np.abs(c_hi))
    smooth = (curv * c_lo > 0.0) & (curv * c_hi > 0.0) & (big < SMOOTH_CURVATURE * small)
    slope = np.where(smooth, 0.5 * (d_minus + d_plus), slope)
    if positive:
        slope = np.clip(slope, -w / m, w / m)
    return slope


class Slab:
    """Half of the symmetric slab, 0 <= x <= L/2, between mirror walls at the pancake (x = 0)
    and the void centre (x = L/2): the periodic problem is symmetric about both, so this is the
    same solution at half the cost and without round-off breaking the symmetry.

    N/2 Lagrangian cells of mass dq (rho_bar = 1, q uniform); ``xf`` the n + 1 faces (walls
    fixed); p = a v_pec, e = p^2/2 + u_c and k_ent = u_c V^(gamma-1) per cell.  The innermost
    cells may be merged into one "core" cell (``n_core`` original cells, docstring of
    :meth:`merge_core`); ``k_sub`` keeps their entropies for the output.
    """

    def __init__(self, n_cells: int, box: float, z_c: float, z_i: float, t_i: float,
                 gamma: float) -> None:
        self.n0 = n_cells // 2
        self.n_total, self.box, self.gamma = n_cells, box, gamma
        self.dq = box / n_cells
        self.a = 1.0 / (1.0 + z_i)
        self.tau = tau_of_a(self.a)
        qf = np.arange(self.n0 + 1) * self.dq  # faces at q = j dq: the pancake is the wall
        self.q = qf[:-1] + 0.5 * self.dq
        self.m = np.full(self.n0, self.dq)
        kw = 2.0 * math.pi / box
        amp = (1.0 + z_c) / (1.0 + z_i)
        self.xf = qf - amp * np.sin(kw * qf) / kw  # Zel'dovich, exact at the faces
        self.xf[0], self.xf[-1] = 0.0, 0.5 * box
        # the mass average of sin(kq) over each cell: p is the cell's exact momentum
        sinc = math.sin(0.5 * kw * self.dq) / (0.5 * kw * self.dq)
        v = -H0 * (1.0 + z_c) / math.sqrt(1.0 + z_i) * np.sin(kw * self.q) / kw * sinc
        self.p = self.a * v
        rho = 1.0 / self.vol()
        # T = T_i (rho/rho_bar)^(2/3) at z_i (the brief's and the 3D ICs' initial field)
        u_c = self.a**2 * specific_energy(t_i * rho ** (2.0 / 3.0), gamma)
        self.k_ent = u_c * rho ** (1.0 - gamma)
        self.k_init = self.k_ent.copy()  # per original cell
        self.k_expansion = 1.0  # (a/a_i)^(5 - 3 gamma): adiabatic K = k_init * k_expansion
        self.e = 0.5 * self.p**2 + u_c
        self.n_core = 1
        self.k_sub = self.k_ent[:1].copy()
        self.steps = 0
        self.energy_mode_cells = 0  # cell-steps that took the energy equation
        self.li_integral = 0.0  # int W_c da (Layzer-Irvine)
        self.expansion_work = 0.0  # int of the (5 - 3 gamma) source (zero for gamma = 5/3)
        self.merge_energy = 0.0  # energy changed by merge_core
        self.reset_energy = 0.0  # energy changed by the entropy formulation (cold cells)
        self.w_last = self.potential_energy()
        self.li_start = self.energy_total() + self.a * self.w_last

    # -- geometry, thermodynamics, gravity
    def vol(self) -> np.ndarray:
        """Specific volume V = dx/dm (rho_bar = 1: the inverse density contrast)."""
        return np.diff(self.xf) / self.m

    def u_c(self) -> np.ndarray:
        return self.k_ent * self.vol() ** (1.0 - self.gamma)

    def _f_faces(self) -> np.ndarray:
        """F / rho_bar = M(x) - x at the faces (x_cm = L/2 by symmetry; module docstring)."""
        return np.concatenate(([0.0], np.cumsum(self.m))) - self.xf

    def kick(self, int_a_dtau: float) -> None:
        """p += int a^3 g dtau, positions frozen: a^3 g = -1.5 H0^2 a F / rho_bar, F linear in
        a cell so that its mass average is the mean of the faces'."""
        ff = self._f_faces()
        p_new = self.p - 1.5 * H0**2 * int_a_dtau * 0.5 * (ff[1:] + ff[:-1])
        self.e += 0.5 * (p_new**2 - self.p**2)
        self.p = p_new

    def potential_energy(self) -> float:
        """W_c / rho_bar = -2 pi G int F^2 dx / rho_bar = -0.75 H0^2 int (F/rho_bar)^2 dx."""
        ff = self._f_faces()
        wid = np.diff(self.xf)
        return -0.75 * H0**2 * float(np.sum(wid * (ff[:-1] ** 2 + ff[:-1] * ff[1:]
                                                    + ff[1:] ** 2) / 3.0))

    def energy_total(self) -> float:
        """E_c / rho_bar = sum m (p^2/2 + u_c) over the half slab."""
        return float(np.sum(self.m * self.e))

    # -- time step and the core
    def _cell_dt(self) -> np.ndarray:
        """CFL limit per cell: width / (sound speed + velocity jump to a neighbour)."""
        gam = self.gamma
        c = np.sqrt(gam * (gam - 1.0) * self.u_c())
        pe = np.concatenate(([-self.p[0]], self.p, [-self.p[-1]]))
        jump = np.abs(np.diff(pe))
        dp = np.maximum(jump[:-1], jump[1:])
        return CFL * np.diff(self.xf) / (c + dp + 1e-300)

    def merge_core(self, dt_floor: float) -> np.ndarray:
        """Merge the innermost cells into one while they would hold the step below dt_floor;
        returns the cells' CFL limits (:meth:`_cell_dt`) afterwards.

        At the caustic the innermost shells meet almost at rest; after a short bounce
        (d ln a ~ 0.005) they stay near the initial entropy, squeezed to densities that grow
        without bound as the cells shrink (2e6 rho_bar at N = 1024): their sound crossing
        time, not the flow, would set the step.  Once two neighbouring cells there are
        subsonic (Mach < CORE_MACH) and isobaric (to CORE_PRESSURE_TOL) they are merged: one
        cell of their mass, momentum, volume and of the entropy K = (mean K^(1/gamma))^gamma,
        which keeps V(P) = sum m_i ((gamma-1) K_i / P)^(1/gamma) of the pair, i.e. represents
        the isobaric core exactly (the face between them simply disappears).  The energy this
        changes (5e-5 of E_c by z = 0, with W_c) is booked in ``merge_energy``.  The
        constituents' entropies are kept (``k_sub``) so that the output can split the core
        back (:meth:`expanded`).
        """
        gam = self.gamma
        dts = self._cell_dt()
        while self.m.size > 2:
            if min(dts[0], dts[1]) >= dt_floor:
                break
            uc = self.u_c()[:2]
            pres = (gam - 1.0) * uc / self.vol()[:2]
            mach = np.abs(self.p[:2]) / np.sqrt(gam * (gam - 1.0) * uc)
            if abs(pres[1] / pres[0] - 1.0) > CORE_PRESSURE_TOL or np.max(mach) > CORE_MACH:
                break
            m0, m1 = self.m[0], self.m[1]
            mass = m0 + m1
            energy_before = m0 * self.e[0] + m1 * self.e[1]
            k_new = ((m0 * self.k_ent[0] ** (1.0 / gam) + m1 * self.k_ent[1] ** (1.0 / gam))
                     / mass) ** gam
            p_new = (m0 * self.p[0] + m1 * self.p[1]) / mass
            vol_new = (self.xf[2] - self.xf[0]) / mass
            self.k_sub = np.append(self._core_entropies(), self.k_ent[1])
            self.n_core += 1
            self.k_ent[1] = k_new
            self.p[1], self.m[1] = p_new, mass
            self.e[1] = 0.5 * p_new**2 + k_new * vol_new ** (1.0 - gam)
            self.merge_energy += mass * self.e[1] - energy_before
            self.m, self.p, self.e, self.k_ent = (
                self.m[1:], self.p[1:], self.e[1:], self.k_ent[1:])
            self.xf = np.delete(self.xf, 1)
            w_new = self.potential_energy()  # the core now of uniform density
            self.merge_energy += self.a * (w_new - self.w_last)
            self.w_last = w_new
            dts = self._cell_dt()
        return dts

    def _core_entropies(self) -> np.ndarray:
        """The core constituents' K, scaled to the core cell's present (mean K^(1/gamma))."""
        inv = 1.0 / self.gamma
        return self.k_sub * (self.k_ent[0] ** inv / np.mean(self.k_sub**inv)) ** self.gamma

    def timestep(self, tau_limit: float, cell_dt: np.ndarray) -> float:
        dt_a = MAX_DLNA * 0.5 * abs(self.tau)  # dln a = 2 dtau / |tau|
        return min(float(np.min(cell_dt)), dt_a, tau_limit - self.tau)

    # -- hydrodynamics (MUSCL-Hancock, Lagrangian)
    def hydro(self, dt: float) -> None:
        gam, m = self.gamma, self.m
        vol = self.vol()
        pres = (gam - 1.0) * self.u_c() / vol
        s_v = _slopes(vol, m, 1.0, True) * m  # differences across the cell
        s_p = _slopes(self.p, m, -1.0) * m
        s_pi = _slopes(pres, m, 1.0, True) * m
        # half-step predictor, the same for both edges of a cell; pressure adiabatically
        dv = 0.5 * dt * s_p / m
        dp = -0.5 * dt * s_pi / m
        factor = (vol / (vol + dv)) ** gam
        vol_l = np.maximum(vol - 0.5 * s_v + dv, 0.5 * (vol - 0.5 * s_v))
        vol_r = np.maximum(vol + 0.5 * s_v + dv, 0.5 * (vol + 0.5 * s_v))
        p_l, p_r = self.p - 0.5 * s_p + dp, self.p + 0.5 * s_p + dp
        pi_l, pi_r = (pres - 0.5 * s_pi) * factor, (pres + 0.5 * s_pi) * factor
        # face j: left = right edge of cell j-1, right = left edge of cell j; mirror ghosts
        rho_a = 1.0 / np.concatenate((vol_l[:1], vol_r))
        vel_a = np.concatenate((-p_l[:1], p_r))
        pi_a = np.concatenate((pi_l[:1], pi_r))
        rho_b = 1.0 / np.concatenate((vol_l, vol_r[-1:]))
        vel_b = np.concatenate((p_l, -p_r[-1:]))
        pi_b = np.concatenate((pi_l, pi_r[-1:]))
        pstar, ustar = riemann_exact(rho_a, vel_a, pi_a, rho_b, vel_b, pi_b, gam)
        ustar[0] = ustar[-1] = 0.0  # the walls (symmetric problems: zero up to round-off)
        flux_e = pstar * ustar
        self.xf = self.xf + dt * ustar
        self.p = self.p - dt / m * np.diff(pstar)
        self.e = self.e - dt / m * np.diff(flux_e)
        # dual energy: K unchanged unless the energy equation says a shock heated the cell
        vol = self.vol()
        kin = 0.5 * self.p**2
        u_e = self.e - kin
        u_k = self.k_ent * vol ** (1.0 - gam)
        # a shock runs into the cell: a face pressure well above its own, and it is compressed
        p_face = np.maximum(pstar[:-1], pstar[1:])
        shocked = (p_face > SHOCK_PRESSURE_RATIO * pres) & (ustar[1:] < ustar[:-1])
        hot = u_e > ETA_HOT * self.e
        if self.n_core > 1:  # the merged core is subsonic and isobaric: adiabatic unless shocked
            hot[0] = False
        use_e = hot | (shocked & (u_e > ETA_DUAL * self.e) & (u_e > u_k))
        self.k_ent = np.where(use_e, u_e * vol ** (gam - 1.0), self.k_ent)
        e_new = np.where(use_e, self.e, kin + u_k)
        self.reset_energy += float(np.sum(m * (e_new - self.e)))
        self.e = e_new
        self.energy_mode_cells += int(np.count_nonzero(use_e))

    def step(self, dt: float) -> None:
        a0, tau1 = self.a, self.tau + dt
        a_half, a1 = a_of_tau(self.tau + 0.5 * dt), a_of_tau(tau1)
        w0 = self.w_last  # W_c at the start of the step
        self.kick(2.0 * (math.sqrt(a_half) - math.sqrt(a0)) / H0)
        self.hydro(dt)
        if self.gamma != 5.0 / 3.0:  # u_c ~ a^(5 - 3 gamma) from the expansion (docstring)
            uc = self.u_c()
            fac = (a1 / a0) ** (5.0 - 3.0 * self.gamma)
            self.k_ent *= fac
            self.k_expansion *= fac
            self.e += uc * (fac - 1.0)
            self.expansion_work += float(np.sum(self.m * uc * (fac - 1.0)))
        self.kick(2.0 * (math.sqrt(a1) - math.sqrt(a_half)) / H0)
        self.tau, self.a = tau1, a1
        self.w_last = self.potential_energy()
        self.li_integral += 0.5 * (w0 + self.w_last) * (a1 - a0)
        self.steps += 1

    def evolve_to(self, z: float) -> None:
        tau_end = tau_of_a(1.0 / (1.0 + z))
        core_dlna = CORE_DLNA_TIMES_N / self.n_total
        while self.tau < tau_end * (1.0 + 1e-14):  # tau < 0: the factor moves it towards 0
            cell_dt = self.merge_core(core_dlna * 0.5 * abs(self.tau))
            dt = self.timestep(tau_end, cell_dt)
            if dt <= 0.0:
                break
            self.step(dt)
        self.a = 1.0 / (1.0 + z)  # remove the round-off of the last step's tau
        self.tau = tau_end

    def energy_error(self) -> float:
        """Layzer-Irvine residual of E_c + a W_c - int W_c da, relative to E_c now."""
        now = self.energy_total() + self.a * self.potential_energy()
        resid = now - self.li_start - self.li_integral - self.expansion_work - self.merge_energy
        return resid / self.energy_total()

    # -- output
    def expanded(self) -> Dict[str, np.ndarray]:
        """Per original cell of the half slab: faces, V, p, u_c, K, the core split back.

        The core's constituents keep their entropies; the pressure inside the thin core is
        hydrostatic, dPi/dm = a^3 g = -1.5 H0^2 a F with F = M(x) - x ~ m (x << m there), so
        Pi_j = Pi_0 - 0.75 H0^2 a m_j^2 at their mass centres m_j; Pi_0 is the one that gives
        the core cell's volume, V_j = dq ((gamma-1) K_j / Pi_j)^(1/gamma).
        """
        gam, nc, dq = self.gamma, self.n_core, self.dq
        k_core = self._core_entropies()
        m_j = (np.arange(nc) + 0.5) * dq
        drop = 0.75 * H0**2 * self.a * m_j**2
        width = self.xf[1] - self.xf[0]

        def excess(pi0: float) -> float:
            return float(np.sum(dq * ((gam - 1.0) * k_core / (pi0 - drop)) ** (1.0 / gam))) - width

        if nc > 1:
            pi_mean = (gam - 1.0) * self.k_ent[0] * (width / self.m[0]) ** (-gam)
            lo, hi = drop[-1] * (1.0 + 1e-12) + 1e-300, pi_mean + drop[-1]
            while excess(hi) > 0.0:
                hi *= 2.0
            pi0 = brentq(excess, lo, hi, xtol=1e-14 * hi, rtol=1e-13)
            v_core = dq * ((gam - 1.0) * k_core / (pi0 - drop)) ** (1.0 / gam)
            v_core *= width / np.sum(v_core)  # round-off only
        else:
            v_core = np.array([width])
        xf = np.concatenate(([self.xf[0]], self.xf[0] + np.cumsum(v_core), self.xf[2:]))
        v_all = np.diff(xf) / dq
        k_all = np.concatenate((k_core, self.k_ent[1:]))
        # the core's momentum spread linearly from the wall (its mean is the cell's)
        p_core = self.p[0] * 2.0 * (np.arange(nc) + 0.5) / nc
        p_all = np.concatenate((p_core, self.p[1:]))
        return {"xf": xf, "vol": v_all, "p": p_all, "k": k_all,
                "u_c": k_all * v_all ** (1.0 - gam)}


def _shock_position(xc: np.ndarray, pres: np.ndarray, shocked: np.ndarray) -> Tuple[float, float]:
    """The outer shock of the half slab: (outermost shocked cell centre, half pressure jump).

    The first is the brief's definition (K above SHOCK_ENTROPY_FACTOR times its adiabatic
    value): as the jump is ~1e10 in K, the cell the shock has just begun to enter counts, and
    it sits about one pre-shock cell width (0.12 Mpc/h at N = 1024) ahead of the shock.  The
    second is where the pressure, interpolated linearly between cell centres, falls through
    half its post-shock value (the largest of the SHOCK_POST_CELLS cells inside): the middle
    of the captured jump, good to a fraction of a cell.  Both 0 before any shock.
    """
    if not np.any(shocked):
        return 0.0, 0.0
    out = int(np.flatnonzero(shocked).max())
    p_post = float(np.max(pres[max(out - SHOCK_POST_CELLS, 0):out + 1]))
    above = np.flatnonzero(pres[:out + 2] > 0.5 * p_post)
    j = int(above.max())
    if j + 1 >= xc.size:
        return float(xc[out]), float(xc[j])
    frac = (pres[j] - 0.5 * p_post) / (pres[j] - pres[j + 1])
    return float(xc[out]), float(xc[j] + frac * (xc[j + 1] - xc[j]))


def _result(slab: Slab) -> Dict[str, object]:
    """Final state over the full slab, sorted by x in [0, L) (function pancake_1d)."""
    box, gam, a = slab.box, slab.gamma, slab.a
    ex = slab.expanded()
    xc = 0.5 * (ex["xf"][1:] + ex["xf"][:-1])
    shocked = ex["k"] > SHOCK_ENTROPY_FACTOR * slab.k_init * slab.k_expansion
    shock_x_entropy, shock_x = _shock_position(xc, (gam - 1.0) * ex["u_c"] / ex["vol"], shocked)
    # the mirror image x -> L - x (q -> L - q, v -> -v) is the other half of the periodic slab
    x = np.concatenate((xc, box - xc[::-1]))
    order = np.argsort(x, kind="stable")
    u = ex["u_c"] / a**2
    u_full = np.concatenate((u, u[::-1]))[order]
    return {
        "q": np.concatenate((slab.q, box - slab.q[::-1]))[order],
        "x": x[order],
        "v_pec": np.concatenate((ex["p"], -ex["p"][::-1]))[order] / a,
        "rho_over_mean": np.concatenate((1.0 / ex["vol"], 1.0 / ex["vol"][::-1]))[order],
        "T": temperature(u_full, gam),
        "T_ionised": temperature(u_full, gam, MU_IONISED),
        "u": u_full,
        "shocked": np.concatenate((shocked, shocked[::-1]))[order],
        "z": 1.0 / a - 1.0,
        "shock_x": shock_x,
        "shock_x_entropy": shock_x_entropy,
        "steps": slab.steps,
        "core_cells": slab.n_core,
        "energy_error": slab.energy_error(),
        "energy_reset": slab.reset_energy / slab.energy_total(),
        "energy_merge": slab.merge_energy / slab.energy_total(),
        "energy_mode_cell_steps": slab.energy_mode_cells,
    }


def pancake_1d(
    n_cells: int = 4096, z_end: float = 0.0, box: float = 64.0, z_c: float = 1.0,
    z_i: float = 100.0, t_i: float = 100.0, gamma: float = 5.0 / 3.0,
) -> Dict[str, object]:
    """The gaseous Zel'dovich pancake at z_end on ``n_cells`` Lagrangian cells (uniform in q).

    Arrays over the periodic slab, sorted by x in [0, L): "q", "x" [Mpc/h, comoving cell mass
    centres], "v_pec" [km/s], "rho_over_mean", "T" [K, the ICs' neutral mu], "T_ionised" [K,
    ionised mu], "u" [(km/s)^2, physical], "shocked" (K > 10 K_initial).  Scalars: "z";
    "shock_x", the outer shock's comoving distance from the pancake centre [Mpc/h]: where the
    pressure falls through half its post-shock value, outermost such crossing (the middle of
    the captured jump, linearly interpolated between cells); "shock_x_entropy", the largest
    |x| (periodic distance from x = 0) of a cell whose entropic function exceeds
    SHOCK_ENTROPY_FACTOR = 10 times its adiabatic (initial) value: the cell the shock has just
    begun to enter, ~1 pre-shock cell ahead of shock_x (both 0 before any shock; see
    _shock_position); "steps"; "core_cells" (original cells in the merged core,
    Slab.merge_core); "energy_error" (Layzer-Irvine residual relative to the final kinetic +
    thermal energy, net of "energy_merge", the energy changed by the core merges);
    "energy_reset" (energy the entropy formulation discarded), same units;
    "energy_mode_cell_steps"; "run_time_s".
    """
    if n_cells < 8 or n_cells % 4:
        raise ValueError("need n_cells >= 8, a multiple of 4 (two mirror halves)")
    if not z_i > z_c > -1.0 or z_end >= z_i:
        raise ValueError("need z_i > z_c > -1 and z_end < z_i")
    start = time.perf_counter()
    slab = Slab(n_cells, box, z_c, z_i, t_i, gamma)
    slab.evolve_to(z_end)
    res = _result(slab)
    res.update({"n_cells": n_cells, "box": box, "z_c": z_c, "z_i": z_i, "t_i": t_i,
                "gamma": gamma, "run_time_s": time.perf_counter() - start})
    return res


def precaustic_check(
    n_cells: int = 4096, redshifts: Sequence[float] = (3.0, 2.0), box: float = 64.0,
    z_c: float = 1.0, z_i: float = 100.0, t_i: float = 100.0,
) -> List[Dict[str, float]]:
    """Errors against the Zel'dovich formulas before the caustic (gamma = 5/3).

    Faces sit at q = j dq, where x(q) is exact; the cell momenta are compared with the cell
    average of v (v is sin(kq) times a function of z); T with T_i rho^(2/3) ((1+z)/(1+z_i))^2,
    rho the cell's own density ("t_adiabatic") and the formula's density at the cell centre
    ("t_formula").  Positions and velocities in units of their amplitudes (1+z_c)/(1+z)/k and
    H0 (1+z_c)/sqrt(1+z)/k; density and T as relative errors.  Maxima over all cells.
    """
    slab = Slab(n_cells, box, z_c, z_i, t_i, 5.0 / 3.0)
    kw = 2.0 * math.pi / box
    sinc = math.sin(0.5 * kw * slab.dq) / (0.5 * kw * slab.dq)
    qf = np.arange(slab.n0 + 1) * slab.dq
    out = []
    for z in sorted(redshifts, reverse=True):
        slab.evolve_to(z)
        ex = slab.expanded()
        exact_f = zeldovich_formulas(qf, z, box, z_c, z_i, t_i)
        exact_c = zeldovich_formulas(slab.q, z, box, z_c, z_i, t_i)
        amp_x = (1.0 + z_c) / (1.0 + z) / kw
        amp_v = H0 * (1.0 + z_c) / math.sqrt(1.0 + z) / kw
        rho = 1.0 / ex["vol"]
        rho_cell = slab.dq / np.diff(exact_f["x"])  # the exact mass average over the cell
        t_num = temperature(ex["u_c"] / slab.a**2)
        t_ad = t_i * rho ** (2.0 / 3.0) * ((1.0 + z) / (1.0 + z_i)) ** 2
        out.append({
            "z": z,
            "x_err": float(np.max(np.abs(ex["xf"] - exact_f["x"]))) / amp_x,
            "v_err": float(np.max(np.abs(ex["p"] / slab.a - exact_c["v_pec"] * sinc))) / amp_v,
            "rho_err": float(np.max(np.abs(rho / rho_cell - 1.0))),
            "t_adiabatic_err": float(np.max(np.abs(t_num / t_ad - 1.0))),
            "t_formula_err": float(np.max(np.abs(t_num / exact_c["T"] - 1.0))),
            "steps": slab.steps,
            "energy_error": slab.energy_error(),
        })
    return out


def write_table(res: Dict[str, object], path: str) -> None:
    """Text table x, rho/rho_bar, T, v_pec (one line per cell, sorted by x) with a header."""
    header = (
        "Zel'dovich pancake, 1D Lagrangian Godunov reference (tests/regression/zeldovich_ref1d.py)"
        f"\nz = {res['z']:.6g}, cells = {len(res['x'])}, outer shock |x| = {res['shock_x']:.6g}"
        f" Mpc/h (comoving, from the pancake at x = 0)\n"
        f"L = {res['box']:g} Mpc/h, z_c = {res['z_c']:g}, z_i = {res['z_i']:g}, "
        f"T_i = {res['t_i']:g} K, gamma = {res['gamma']:.6g}; T with mu = {MU_NEUTRAL:.6f} "
        "(neutral, as the ICs)\n"
        "x [comoving Mpc/h]  rho/rho_bar  T [K]  v_pec [km/s]"
    )
    data = np.column_stack([res["x"], res["rho_over_mean"], res["T"], res["v_pec"]])
    np.savetxt(path, data, fmt="%.10e", header=header)


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--z", type=float, default=0.0, help="final redshift (default 0)")
    ap.add_argument("--n", type=int, default=4096, help="number of cells (default 4096)")
    ap.add_argument("--out", help="write the table (x, rho/rho_bar, T, v_pec) here")
    ap.add_argument("--check", action="store_true",
                    help="pre-caustic validation at z = 3 and 2 against the Zel'dovich formulas")
    args = ap.parse_args(argv)
    if args.check:
        start = time.perf_counter()
        rows = precaustic_check(args.n)
        for r in rows:
            print(f"z = {r['z']:.1f}: max |dx|/amp {r['x_err']:.2e}, |dv|/amp {r['v_err']:.2e}, "
                  f"|drho/rho| {r['rho_err']:.2e}, |dT/T| adiabatic {r['t_adiabatic_err']:.2e}"
                  f" formula {r['t_formula_err']:.2e}, energy {r['energy_error']:.1e}, "
                  f"{r['steps']} steps")
        print(f"run time {time.perf_counter() - start:.1f} s")
        ok = all(max(r["x_err"], r["v_err"], r["t_adiabatic_err"], r["t_formula_err"]) < 1e-3
                 for r in rows)
        print("PASS" if ok else "FAIL")
        return 0 if ok else 1
    res = pancake_1d(args.n, args.z)
    centre = int(np.argmin(np.minimum(res["x"], res["box"] - res["x"])))
    print(f"z = {res['z']:.4g}: outer shock at |x| = {res['shock_x']:.4f} Mpc/h (half pressure "
          f"jump; outermost K > 10 K_i: {res['shock_x_entropy']:.4f}); innermost cell "
          f"rho/rho_bar {res['rho_over_mean'][centre]:.4g}, T {res['T'][centre]:.4g} K "
          f"(core of {res['core_cells']} cells); {res['steps']} steps, "
          f"energy error {res['energy_error']:.1e}, run time {res['run_time_s']:.1f} s")
    if args.out:
        write_table(res, args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
