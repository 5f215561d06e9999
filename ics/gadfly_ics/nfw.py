"""Hydrostatic gas sphere in a static NFW halo (numerics.md 8.9, Viola et al. 2008, MNRAS 383, 777).

Units: G = 1 (``G`` argument, the run's GravityConstantInternal), M_200 = ``m200`` (default 1) and
r_200 = 1.  With r_200 = 1 the critical density follows from M_200 = (4 pi / 3) 200 rho_crit
r_200^3, rho_crit = 3 M_200 / (800 pi).  The halo (Navarro, Frenk & White 1997) has
r_s = r_200 / c, x = r / r_s, m(x) = ln(1 + x) - x / (1 + x):

    rho_NFW(r) = M_200 / (4 pi r_s^3 m(c)) / (x (1 + x)^2),   M_NFW(<r) = M_200 m(x) / m(c),
    phi(r) = -G M_200 / m(c) ln(1 + x) / r   (gadfly's ExternalPotentialType 3).

Gas (type 0): rho_g = f_b rho_NFW(r) for r < r_max = ``r_max_over_r200`` r_200, zero beyond, so
M_g(<r) = f_b M_NFW(<min(r, r_max)).  Hydrostatic equilibrium, dP/dr = -rho_g G M(<r) / r^2, with
M(<r) = M_NFW(<r) (``self_gravity`` False: the gas sits in the NFW potential alone) or
M_NFW + M_g = (1 + f_b) M_NFW inside r_max (``self_gravity`` True, gas self-gravity included
consistently; the external halo keeps its full M_200):

    P(r) = P_out + int_r^r_max rho_g(r') G M(<r') / r'^2 dr'.

The integral is tabulated once per halo (:class:`NfwGasSphere`): on 4001 nodes uniform in
ln r from 1e-8 r_max to r_max, each interval integrated with scipy's ``quad`` in ln r and summed
from the outside, then a cubic spline in ln r (relative error ~1e-10).  Below the first node the
integrand in ln r tends to a constant (rho ~ 1/r, M ~ r^2), so P grows like -ln r there and is
continued linearly in ln r.  The central temperature goes to zero (u ~ r ln(1/r)): the NFW cusp.

Boundary: P_out is chosen so that T(r_max) = T_vir / 2, with the virial temperature defined by its
specific internal energy u_vir = G M_200 / (2 r_200) (gamma = 5/3, so k T_vir / (mu m_p) =
(gamma - 1) u_vir = G M_200 / (3 r_200)); hence u(r_max) = u_vir / 2 and P_out = (gamma - 1)
rho_g(r_max) u_vir / 2.  (Another common convention, k T_vir / (mu m_p) = G M_200 / (2 r_200),
would give a 1.5 times larger u_vir; only the edge pressure depends on it.)  Beyond r_max is
vacuum, so the edge is a free surface that expands from the start (a rarefaction runs inwards at
the edge sound speed): tests compare profiles inside the edge only.

Derived profiles: u = P / ((gamma - 1) rho_g), entropy K = P / rho_g^gamma, sound speed
c_s = sqrt(gamma P / rho_g).  The central sound-crossing time is defined as t_sc = r_s / c_s(r_s)
(the crossing of the scale radius, the "core" of the cusp, at its own sound speed).

Positions: a glass sphere (:func:`gadfly_ics.gravity.glass_sphere`, radius 1) whose radii r_u are
remapped so that the enclosed mass fraction is preserved, M_g(<r) / M_g(<r_max) = r_u^3, i.e.
m(r/r_s) = r_u^3 m(r_max/r_s), solved by interpolation on a table and three Newton steps.  That
remap stretches the glass radially six times more than tangentially where rho ~ r^-2.5, and a
kernel estimate over 32 neighbours then reads 5-15 % above rho_g (sheets of particles); so the
positions are relaxed (``relax_iterations``, default 40, :func:`gadfly_ics.relax.relax_to_density`)
into a glass whose local spacing follows rho_g, and the radii then set again by rank, the k-th
innermost of N at M_g(<r) = (k + 1/2) / N M_g(<r_max) (:func:`remap_by_rank`): the estimate then
lies within about 1 % of rho_g, with a particle scatter of 1.3 % (2e4 particles).  Equal masses
M_g(<r_max) / N; v = 0.
"""

from __future__ import annotations

import math
from typing import Callable, Dict, Optional, Tuple

import numpy as np
from scipy.integrate import quad
from scipy.interpolate import CubicSpline

from .gravity import DEFAULT_GLASS_ITERATIONS, DEFAULT_GLASS_MAX, glass_sphere
from .ictypes import ICs, gas_fields
from .relax import DEFAULT_RELAX_ITERATIONS, relax_to_density

GAMMA = 5.0 / 3.0
R200 = 1.0
_TABLE_NODES = 4001
_TABLE_RMIN = 1e-8  # in units of r_max


def nfw_m(x):
    """m(x) = ln(1 + x) - x / (1 + x), with a series for small x (no cancellation)."""
    x = np.asarray(x, dtype=np.float64)
    small = x < 1e-4
    xs = np.where(small, x, 0.0)
    series = xs ** 2 * (0.5 - 2.0 * xs / 3.0 + 0.75 * xs ** 2)
    xl = np.where(small, 1.0, x)
    return np.where(small, series, np.log1p(xl) - xl / (1.0 + xl))


class NfwGasSphere:
    """Analytic profiles of the hydrostatic gas sphere (module docstring); r may be arrays.

    ``halo_mass`` (optional): M(<r) of the collisionless halo the gas sits in, a vectorised
    callable, instead of the NFW M_NFW(<r) (the live halo of :mod:`.nfw_live` passes its
    truncated profile); it needs ``self_gravity`` (the live gas gravitates too).
    """

    def __init__(self, m200: float = 1.0, c: float = 5.0, f_b: float = 0.15,
                 r_max_over_r200: float = 1.0, G: float = 1.0, self_gravity: bool = False,
                 gamma: float = GAMMA, halo_mass: Optional[Callable] = None):
        if m200 <= 0 or c <= 0 or not 0 < f_b < 1 or r_max_over_r200 <= 0 or G <= 0:
            raise ValueError("need m200 > 0, c > 0, 0 < f_b < 1, r_max > 0, G > 0")
        if halo_mass is not None and not self_gravity:
            raise ValueError("a live halo (halo_mass) needs self_gravity")
        self.m200, self.c, self.f_b, self.G = float(m200), float(c), float(f_b), float(G)
        self.gamma = float(gamma)
        self.self_gravity = bool(self_gravity)
        self.halo_mass = halo_mass
        self.r200 = R200
        self.r_s = self.r200 / self.c
        self.r_max = float(r_max_over_r200) * self.r200
        self.mc = float(nfw_m(self.c))
        self.rho_crit = 3.0 * self.m200 / (800.0 * math.pi * self.r200 ** 3)
        self.u_vir = self.G * self.m200 / (2.0 * self.r200)
        self.u_out = 0.5 * self.u_vir
        self.p_out = (self.gamma - 1.0) * float(self.rho_gas(self.r_max)) * self.u_out
        self._build_table()

    # -- density and mass
    def rho_nfw(self, r):
        """Untruncated NFW density."""
        x = np.asarray(r, dtype=np.float64) / self.r_s
        return self.m200 / (4.0 * math.pi * self.r_s ** 3 * self.mc) / (x * (1.0 + x) ** 2)

    def mass_nfw(self, r):
        """Untruncated NFW M(<r)."""
        return self.m200 * nfw_m(np.asarray(r, dtype=np.float64) / self.r_s) / self.mc

    def rho_gas(self, r):
        """f_b rho_NFW inside r_max, 0 beyond."""
        r = np.asarray(r, dtype=np.float64)
        return np.where(r <= self.r_max, self.f_b * self.rho_nfw(r), 0.0)

    def mass_gas(self, r):
        """M_g(<r), constant beyond r_max."""
        return self.f_b * self.mass_nfw(np.minimum(np.asarray(r, dtype=np.float64), self.r_max))

    def mass_total(self, r):
        """M(<r) that the gas feels: NFW (or ``halo_mass``) alone, or + gas with ``self_gravity``."""
        m = self.mass_nfw(r) if self.halo_mass is None else self.halo_mass(r)
        return m + self.mass_gas(r) if self.self_gravity else m

    def gravity(self, r):
        """g(r) = G M(<r) / r^2 (inward)."""
        r = np.asarray(r, dtype=np.float64)
        return self.G * self.mass_total(r) / r ** 2

    # -- pressure table
    def _integrand_lnr(self, lnr: float) -> float:
        r = math.exp(lnr)
        return float(self.rho_gas(r) * self.gravity(r)) * r

    def _build_table(self) -> None:
        s = np.linspace(math.log(_TABLE_RMIN * self.r_max), math.log(self.r_max), _TABLE_NODES)
        seg = np.array([quad(self._integrand_lnr, a, b, epsabs=0.0, epsrel=1e-12)[0]
                        for a, b in zip(s[:-1], s[1:])])
        integral = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
        self._lnr = s
        self._spline = CubicSpline(s, integral)
        self._slope0 = self._integrand_lnr(s[0])  # -dI/dln r below the table

    def pressure(self, r):
        """P(r) = P_out + int_r^r_max rho_g G M / r'^2 dr' for r <= r_max (P_out beyond)."""
        r = np.asarray(r, dtype=np.float64)
        s = np.log(np.clip(r, 1e-300, self.r_max))
        inside = np.clip(s, self._lnr[0], self._lnr[-1])
        val = self._spline(inside) + self._slope0 * np.maximum(self._lnr[0] - s, 0.0)
        return self.p_out + val

    def u(self, r):
        """Specific internal energy P / ((gamma - 1) rho_g), r <= r_max."""
        return self.pressure(r) / ((self.gamma - 1.0) * self.rho_gas(r))

    def entropy(self, r):
        """K = P / rho_g^gamma, r <= r_max."""
        return self.pressure(r) / self.rho_gas(r) ** self.gamma

    def sound_speed(self, r):
        """c_s = sqrt(gamma P / rho_g), r <= r_max."""
        return np.sqrt(self.gamma * self.pressure(r) / self.rho_gas(r))

    def sound_crossing_time(self) -> float:
        """Central sound-crossing time t_sc = r_s / c_s(r_s)."""
        return self.r_s / float(self.sound_speed(self.r_s))

    def radius_of_mass_fraction(self, q):
        """r with M_g(<r) = q M_g(<r_max), 0 <= q <= 1 (table + Newton on m(x))."""
        q = np.asarray(q, dtype=np.float64)
        xmax = self.r_max / self.r_s
        target = q * float(nfw_m(xmax))
        xs = np.logspace(-8, math.log10(xmax), 20001)
        x = np.exp(np.interp(np.log(np.maximum(target, 1e-300)), np.log(nfw_m(xs)), np.log(xs)))
        for _ in range(3):
            x = x - (nfw_m(x) - target) / (x / (1.0 + x) ** 2)
            x = np.clip(x, 0.0, xmax)
        return x * self.r_s

    def info(self) -> Dict[str, object]:
        """Parameters and derived figures for the ICs' info group."""
        return {"NfwM200": self.m200, "NfwR200": self.r200, "NfwConcentration": self.c,
                "NfwScaleRadius": self.r_s, "BaryonFraction": self.f_b,
                "TruncationRadius": self.r_max, "G": self.G, "Gamma": self.gamma,
                "SelfGravity": int(self.self_gravity), "RhoCrit": self.rho_crit,
                "VirialInternalEnergy": self.u_vir, "EdgeInternalEnergy": self.u_out,
                "EdgePressure": self.p_out, "GasMass": float(self.mass_gas(self.r_max)),
                "SoundSpeedAtScaleRadius": float(self.sound_speed(self.r_s)),
                "SoundCrossingTime": self.sound_crossing_time(), "Centre": np.zeros(3)}


# Module-level profile functions (the halo given by keyword arguments, as nfw_gas_sphere_ics).
_CACHE: Dict[tuple, NfwGasSphere] = {}


def nfw_gas_sphere(m200: float = 1.0, c: float = 5.0, f_b: float = 0.15,
                   r_max_over_r200: float = 1.0, G: float = 1.0,
                   self_gravity: bool = False) -> NfwGasSphere:
    """The (cached) analytic model of these parameters."""
    key = (float(m200), float(c), float(f_b), float(r_max_over_r200), float(G), bool(self_gravity))
    if key not in _CACHE:
        _CACHE[key] = NfwGasSphere(*key)
    return _CACHE[key]


def rho_gas(r, **halo):
    return nfw_gas_sphere(**halo).rho_gas(r)


def mass_gas(r, **halo):
    return nfw_gas_sphere(**halo).mass_gas(r)


def pressure(r, **halo):
    return nfw_gas_sphere(**halo).pressure(r)


def internal_energy(r, **halo):
    return nfw_gas_sphere(**halo).u(r)


def entropy(r, **halo):
    return nfw_gas_sphere(**halo).entropy(r)


def sound_speed(r, **halo):
    return nfw_gas_sphere(**halo).sound_speed(r)


def remap_by_rank(model: NfwGasSphere, pos: np.ndarray) -> np.ndarray:
    """Positions moved radially so that the k-th innermost of N encloses (k + 1/2) / N of M_g."""
    r = np.sqrt((pos ** 2).sum(axis=1))
    order = np.argsort(r, kind="stable")
    r_new = np.empty_like(r)
    r_new[order] = model.radius_of_mass_fraction((np.arange(len(r)) + 0.5) / len(r))
    return pos * (r_new / np.maximum(r, 1e-300))[:, None]


def gas_sphere_fields(model: NfwGasSphere, npart: int, seed: int = 42,
                      iterations: int = DEFAULT_GLASS_ITERATIONS,
                      glass_max: int = DEFAULT_GLASS_MAX,
                      relax_iterations: int = DEFAULT_RELAX_ITERATIONS
                      ) -> Tuple[Dict[str, np.ndarray], Dict]:
    """Gas fields of about ``npart`` equal masses from a remapped, relaxed glass, and metadata."""
    pos, meta = glass_sphere(npart, 1.0, seed, iterations, glass_max)
    r_u = np.sqrt((pos ** 2).sum(axis=1))
    r = model.radius_of_mass_fraction(r_u ** 3)
    pos = pos * (r / np.maximum(r_u, 1e-300))[:, None]
    m = float(model.mass_gas(model.r_max)) / len(pos)
    if relax_iterations > 0:
        pos = relax_to_density(pos, m, model.rho_gas, relax_iterations, r_max=model.r_max)
        pos = remap_by_rank(model, pos)
    r = np.sqrt((pos ** 2).sum(axis=1))
    meta = {**meta, "RelaxIterations": int(relax_iterations)}
    return gas_fields(pos, m, model.u(r), density=model.rho_gas(r)), meta


def nfw_gas_sphere_ics(npart: int = 20000, m200: float = 1.0, c: float = 5.0, f_b: float = 0.15,
                       r_max_over_r200: float = 1.0, G: float = 1.0, self_gravity: bool = False,
                       seed: int = 42, iterations: int = DEFAULT_GLASS_ITERATIONS,
                       glass_max: int = DEFAULT_GLASS_MAX,
                       relax_iterations: int = DEFAULT_RELAX_ITERATIONS) -> ICs:
    """About ``npart`` equal-mass gas particles in hydrostatic equilibrium (module docstring).

    The info dict carries the halo parameters (NfwM200, NfwConcentration, NfwScaleRadius, ...),
    the edge state and the sound-crossing time.
    """
    model = nfw_gas_sphere(m200, c, f_b, r_max_over_r200, G, self_gravity)
    fields, meta = gas_sphere_fields(model, npart, seed, iterations, glass_max, relax_iterations)
    n = len(fields["Masses"])
    info = {"Generator": "nfw-gas-sphere", "NPart": n, "ParticleMass": float(fields["Masses"][0]),
            "Seed": seed, **model.info(), **meta}
    return ICs(dim=3, box=np.zeros(3), particles={0: fields}, info=info)
