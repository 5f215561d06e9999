"""Live NFW halo in equilibrium with a hydrostatic gas sphere (numerics.md 8.9).

The set-up of Viola et al. (2008, MNRAS 383, 777): a live dark-matter halo with gas in
hydrostatic equilibrium inside it, here without cooling.  Units as :mod:`.nfw`: G = 1,
M_200 = 1, r_200 = 1, concentration c (default 5, r_s = 0.2), gas fraction f_b (0.15).

Dark matter (type 1, equal masses).  The NFW profile (Navarro, Frenk & White 1997) with M_200 of
dark matter inside r_200, smoothly truncated beyond r_200 as in Kazantzidis, Magorrian & Moore
(2004, ApJ 601, 37, eq. 2; also Springel & White 1999):

    rho(r) = rho_NFW(r)                                             r <= r_200,
    rho(r) = rho_NFW(r_200) (r / r_200)^e exp(-(r - r_200) / r_d)   r >  r_200,
    e = -(1 + 3 c) / (1 + c) + r_200 / r_d,

so rho and d ln rho / d ln r are continuous at r_200 (r_d = 0.1 r_200 by default).  A hard
truncation at a few r_200 is not used: a density step at r_t leaves rho(Psi = 0) > 0, which no
isotropic f(E) >= 0 of bound particles reproduces (Eddington's d rho / d Psi gets a delta
function at the edge), and the exponential cut-off keeps f(E) smooth and positive.  Beyond r_200
M(<r) = M_200 + 4 pi rho_NFW(r_200) r_200^-e e^(r_200/r_d) r_d^(e+3) Gamma(e+3)
[P(e+3, r/r_d) - P(e+3, r_200/r_d)] (P the regularised incomplete gamma function;
e + 3 = 2 / (1 + c) + r_200 / r_d > 0), 1.286 M_200 in all for c = 5, r_d = 0.1 (0.1 r_200
is the choice of Kazantzidis et al.; r_d < r_200 is required).

Gas (type 0): the sphere of :mod:`.nfw` (rho_g = f_b rho_NFW inside r_max, T(r_max) = T_vir / 2,
glass positions remapped radially and relaxed, v = 0) in hydrostatic equilibrium in the total mass
M(<r) = M_DM(<r) + M_g(<r): :class:`.nfw.NfwGasSphere` with ``halo_mass`` the truncated profile.
Inside r_200 this is the ``self_gravity`` case of :mod:`.nfw` except for the pressure integral
beyond r_200.  ``npart_gas = 0`` gives the dark-matter halo alone (in its own potential).

Potential: the relative potential Psi = -Phi of DM + gas, Psi(r) = G M(<r) / r +
G int_r^inf 4 pi r' rho_tot dr', in closed form (int 4 pi r rho_NFW dr = -4 pi rho_0 r_s^3 /
(r_s + r), the cut-off part an upper incomplete gamma function of order e + 2 > 0).

Distribution function (Eddington 1916, MNRAS 76, 572; Binney & Tremaine 2008, eq. 4.46b):

    f(E) = 1 / (sqrt(8) pi^2) [ int_0^E d^2 rho / d Psi^2 dPsi / sqrt(E - Psi)
                                + (d rho / d Psi)_(Psi=0) / sqrt(E) ],

E = Psi - v^2 / 2 the binding energy and rho the DM density as a function of Psi (the DM moves in
the potential of DM + gas).  The boundary term vanishes (rho decays exponentially while Psi ~ 1/r).
d^2 rho / d Psi^2 = (rho'' Psi' - rho' Psi'') / Psi'^3 from the analytic rho', rho'' and
Psi' = -G M / r^2, Psi'' = 2 G M / r^3 - 4 pi G rho_tot (jumps at r_200 and the gas edge r_max
get a node on either side), on 3000 nodes uniform in ln r from 1e-7 r_200 to r_200 + 50 r_d.
The integral is done by product integration: d^2 rho / d Psi^2 linear in Psi between nodes, the
weights of 1 and Psi against (E - Psi)^(-1/2) exact, E at every node; f is interpolated
linearly in ln f versus E.  Checks: rho rebuilt as 4 pi int_0^Psi f sqrt(2 (Psi - E)) dE matches
the DM density to 4e-4 for 1e-3 < r < 2 r_200 (``info['EddingtonDensityError']``), and the
sampled <v^2> / 3 matches the Jeans-equation sigma_r^2 within the sampling noise (1 %).

Sampling: radii by inverting M_DM(<r) / M_DM (table, log-log interpolation), isotropic
directions; speeds v = w v_e, v_e = sqrt(2 Psi(r)), w from p(w) ~ w^2 f(Psi (1 - w^2)) on [0, 1]
by rejection under 1.1 times the maximum of p on 65 points (``info['SpeedBoundExceeded']``
counts candidates above the bound: 0 expected); isotropic directions.  The DM centre of mass and
mean velocity are subtracted.  Positions of the DM are random: it is collisionless.
"""

from __future__ import annotations

import math
import warnings
from typing import Dict

import numpy as np
from scipy.integrate import IntegrationWarning, quad
from scipy.special import gammainc, gammaincc, gammaln

from .gravity import DEFAULT_GLASS_ITERATIONS, DEFAULT_GLASS_MAX
from .ictypes import ICs, collisionless_fields
from .nfw import R200, NfwGasSphere, gas_sphere_fields, nfw_m
from .plummer import isotropic_directions
from .relax import DEFAULT_RELAX_ITERATIONS

_NODES = 3000
_R_MIN = 1e-7  # innermost node, in r_200
_DECAY_SPAN = 50.0  # the DM table ends at r_200 + 50 r_d (density e^-50 of its r_200 value)
_NW = 65  # speed-grid points for the rejection bound


class TruncatedNfw:
    """NFW density with the exponential cut-off beyond r_200 (Kazantzidis et al. 2004)."""

    def __init__(self, m200: float = 1.0, c: float = 5.0, r_decay: float = 0.1):
        if m200 <= 0 or c <= 0 or not 0 < r_decay < 1:
            raise ValueError("need m200 > 0, c > 0, 0 < r_decay < 1 (in r_200)")
        self.m200, self.c, self.r200 = float(m200), float(c), R200
        self.r_s = self.r200 / self.c
        self.r_d = float(r_decay) * self.r200
        self.mc = float(nfw_m(self.c))
        self.amp = self.m200 / (4.0 * math.pi * self.r_s ** 3 * self.mc)
        self.rho200 = self.amp / (self.c * (1.0 + self.c) ** 2)
        self.e = -(1.0 + 3.0 * self.c) / (1.0 + self.c) + self.r200 / self.r_d
        a = self.e + 3.0
        self._a = a
        self._lncoef = (math.log(4.0 * math.pi * self.rho200) - self.e * math.log(self.r200) +
                        self.r200 / self.r_d + a * math.log(self.r_d) + gammaln(a))
        self._p200 = float(gammainc(a, self.r200 / self.r_d))
        self._lncoef2 = (math.log(4.0 * math.pi * self.rho200) - self.e * math.log(self.r200) +
                         self.r200 / self.r_d + (a - 1.0) * math.log(self.r_d) + gammaln(a - 1.0))
        self.j200 = math.exp(self._lncoef2) * float(gammaincc(a - 1.0, self.r200 / self.r_d))
        self.r_far = self.r200 + _DECAY_SPAN * self.r_d
        self.total_mass = self.m200 + math.exp(self._lncoef) * (1.0 - self._p200)

    def rho(self, r):
        """Dark-matter density."""
        r = np.asarray(r, dtype=np.float64)
        x = r / self.r_s
        inner = self.amp / (np.maximum(x, 1e-300) * (1.0 + x) ** 2)
        ro = np.maximum(r, self.r200)
        outer = self.rho200 * (ro / self.r200) ** self.e * np.exp(-(ro - self.r200) / self.r_d)
        return np.where(r <= self.r200, inner, outer)

    def log_derivatives(self, r):
        """(d ln rho / dr, d^2 ln rho / dr^2)."""
        r = np.asarray(r, dtype=np.float64)
        x = r / self.r_s
        l1_in = (-1.0 / x - 2.0 / (1.0 + x)) / self.r_s
        l2_in = (1.0 / x ** 2 + 2.0 / (1.0 + x) ** 2) / self.r_s ** 2
        l1_out = self.e / r - 1.0 / self.r_d
        l2_out = -self.e / r ** 2
        inside = r <= self.r200
        return np.where(inside, l1_in, l1_out), np.where(inside, l2_in, l2_out)

    def mass(self, r):
        """M_DM(<r) (closed form: NFW inside r_200, incomplete gamma function beyond)."""
        r = np.asarray(r, dtype=np.float64)
        inner = self.m200 * nfw_m(r / self.r_s) / self.mc
        p = gammainc(self._a, np.maximum(r, self.r200) / self.r_d)
        outer = self.m200 + math.exp(self._lncoef) * (p - self._p200)
        return np.where(r <= self.r200, inner, outer)

    def info(self) -> Dict[str, object]:
        """Parameters for the ICs' info group."""
        return {"DmTruncation": "exponential (Kazantzidis et al. 2004)",
                "DmDecayRadius": self.r_d, "DmCutoffExponent": self.e,
                "DmMass": self.total_mass, "DmMassInR200": self.m200}


class LiveNfwModel:
    """Truncated NFW DM halo + optional hydrostatic gas, its potential and Eddington f(E)."""

    def __init__(self, m200: float = 1.0, c: float = 5.0, f_b: float = 0.15,
                 r_max_over_r200: float = 2.0, r_decay: float = 0.1, G: float = 1.0,
                 gas: bool = True):
        self.G = float(G)
        self.dm = TruncatedNfw(m200, c, r_decay)
        self.gas = (NfwGasSphere(m200, c, f_b, r_max_over_r200, G, self_gravity=True,
                                 halo_mass=self.dm.mass) if gas else None)
        self.psi0 = float(self.G * self._outer_integral(0.0))  # Psi(0): M / r -> 0
        self._eddington()

    # -- total density, mass and potential
    def rho_total(self, r):
        """DM + gas density."""
        rho = self.dm.rho(r)
        return rho + self.gas.rho_gas(r) if self.gas is not None else rho

    def mass_total(self, r):
        """DM + gas M(<r)."""
        m = self.dm.mass(r)
        return m + self.gas.mass_gas(r) if self.gas is not None else m

    def _outer_integral(self, r):
        """J(r) = int_r^inf 4 pi r' rho_tot(r') dr' in closed form (incomplete gamma beyond r_200)."""
        dm, r = self.dm, np.asarray(r, dtype=np.float64)
        k = 4.0 * math.pi * dm.amp * dm.r_s ** 2  # int 4 pi r rho_NFW dr = -k / (1 + x)
        x = r / dm.r_s
        j_out = math.exp(dm._lncoef2) * gammaincc(dm.e + 2.0, np.maximum(r, dm.r200) / dm.r_d)
        j = np.where(r <= dm.r200, k * (1.0 / (1.0 + x) - 1.0 / (1.0 + dm.c)) + dm.j200, j_out)
        if self.gas is not None:
            xm = self.gas.r_max / dm.r_s
            j = j + np.where(r < self.gas.r_max,
                             self.gas.f_b * k * (1.0 / (1.0 + np.minimum(x, xm)) - 1.0 / (1.0 + xm)),
                             0.0)
        return j

    def psi(self, r):
        """Relative potential Psi = -Phi = G (M(<r) / r + int_r^inf 4 pi r' rho dr') of DM + gas."""
        r = np.maximum(np.asarray(r, dtype=np.float64), 1e-300)
        return self.G * (self.mass_total(r) / r + self._outer_integral(r))

    # -- Eddington inversion
    def d2rho_dpsi2(self, r):
        """d^2 rho_DM / d Psi^2 along r (module docstring)."""
        r = np.asarray(r, dtype=np.float64)
        rho = self.dm.rho(r)
        l1, l2 = self.dm.log_derivatives(r)
        d1, d2 = rho * l1, rho * (l1 ** 2 + l2)
        m = self.mass_total(r)
        p1 = -self.G * m / r ** 2
        p2 = 2.0 * self.G * m / r ** 3 - 4.0 * math.pi * self.G * self.rho_total(r)
        return (d2 * p1 - d1 * p2) / p1 ** 3

    def _eddington(self) -> None:
        """f at the nodes' Psi: product integration, d^2 rho / d Psi^2 linear in Psi per segment."""
        dm = self.dm
        kinks = [dm.r200]
        if self.gas is not None and self.gas.r_max < dm.r_far:
            kinks.append(self.gas.r_max)
        kinks = [k * (1.0 + t) for k in kinks for t in (-1e-9, 1e-9)]  # both sides of a jump
        r = np.unique(np.concatenate([np.geomspace(_R_MIN * dm.r200, dm.r_far, _NODES), kinks]))
        psi = self.psi(r)[::-1]  # ascending
        g = self.d2rho_dpsi2(r)[::-1]
        dpsi = np.maximum(np.diff(psi), 1e-300)
        slope = np.diff(g) / dpsi
        fe = np.zeros(len(psi))
        for lo in range(0, len(psi), 256):  # rows E_k = psi_k, segments j < k
            e = psi[lo:lo + 256, None]
            ua = np.maximum(e - psi[None, :-1], 0.0)
            ub = np.maximum(e - psi[None, 1:], 0.0)
            a, b = np.sqrt(ua), np.sqrt(ub)
            amb = np.where(a > 0, dpsi / np.maximum(a + b, 1e-300), 0.0) * (ub < ua)
            w0 = 2.0 * amb  # int dPsi / sqrt(E - Psi)
            w1 = 2.0 / 3.0 * amb ** 2 * (2.0 * a + b)  # int (Psi - Psi_j) dPsi / sqrt(E - Psi)
            fe[lo:lo + 256] = (g[None, :-1] * w0 + slope[None, :] * w1).sum(axis=1)
        fe /= math.sqrt(8.0) * math.pi ** 2  # Binney & Tremaine eq. 4.46b, boundary term 0
        self.n_negative_f = int(np.sum(fe[1:] < 0))
        ok = fe > 0
        self._e_tab, self._lnf_tab = psi[ok], np.log(fe[ok])

    def f(self, energy):
        """Isotropic DF f(E) of the DM (0 for E <= 0 or below the table)."""
        e = np.asarray(energy, dtype=np.float64)
        val = np.exp(np.interp(e, self._e_tab, self._lnf_tab))
        return np.where(e < self._e_tab[0], 0.0, val)

    def density_from_f(self, r):
        """rho = 4 pi int_0^Psi f(E) sqrt(2 (Psi - E)) dE (the check of the inversion)."""
        fn = lambda e: float(self.f(e))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", IntegrationWarning)  # kinks of the ln f table
            return np.array([4.0 * math.pi * math.sqrt(2.0) *
                             quad(fn, 0.0, p, weight="alg", wvar=(0.0, 0.5), limit=500)[0]
                             for p in np.atleast_1d(self.psi(r))])

    def density_check(self) -> float:
        """Max |rho from f / rho_DM - 1| for 1e-3 < r < 2 r_200."""
        r = np.geomspace(1e-3, 2.0, 25) * self.dm.r200
        return float(np.max(np.abs(self.density_from_f(r) / self.dm.rho(r) - 1.0)))

    # -- sampling
    def sample_radii(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """DM radii from the inverse of M_DM(<r) / M_DM (log-log table)."""
        r = np.geomspace(_R_MIN * self.dm.r200, self.dm.r_far, 4 * _NODES)
        q = self.dm.mass(r) / self.dm.total_mass
        u = rng.random(n)
        return np.exp(np.interp(np.log(np.maximum(u, 1e-300)), np.log(q), np.log(r)))

    def sample_speeds(self, r: np.ndarray, rng: np.random.Generator):
        """Speeds from f(Psi - v^2/2) v^2 by rejection; returns (v, candidates above bound)."""
        psi = self.psi(r)
        w = np.linspace(0.0, 1.0, _NW)
        bound = 1.1 * (w ** 2 * self.f(psi[:, None] * (1.0 - w ** 2))).max(axis=1)
        out = np.empty(len(r))
        todo = np.arange(len(r))
        exceeded = 0
        while len(todo):
            x = rng.random(len(todo))
            p = x ** 2 * self.f(psi[todo] * (1.0 - x ** 2))
            y = rng.random(len(todo)) * bound[todo]
            exceeded += int(np.sum(p > bound[todo]))
            ok = y < p
            out[todo[ok]] = x[ok]
            todo = todo[~ok]
        return out * np.sqrt(2.0 * psi), exceeded

    def info(self) -> Dict[str, object]:
        """Halo, gas and DF figures for the ICs' info group."""
        d = {**(self.gas.info() if self.gas is not None else {}), **self.dm.info(),
             "NfwM200": self.dm.m200, "NfwConcentration": self.dm.c,
             "NfwScaleRadius": self.dm.r_s, "G": self.G, "CentralPotential": self.psi0,
             "DfNegativeNodes": self.n_negative_f, "Centre": np.zeros(3)}
        return d


_CACHE: Dict[tuple, LiveNfwModel] = {}


def live_nfw_model(m200: float = 1.0, c: float = 5.0, f_b: float = 0.15,
                   r_max_over_r200: float = 2.0, r_decay: float = 0.1, G: float = 1.0,
                   gas: bool = True) -> LiveNfwModel:
    """The (cached) model of these parameters."""
    key = (float(m200), float(c), float(f_b), float(r_max_over_r200), float(r_decay), float(G),
           bool(gas))
    if key not in _CACHE:
        _CACHE[key] = LiveNfwModel(*key)
    return _CACHE[key]


def nfw_live_ics(npart_gas: int = 20000, npart_dm: int = 20000, m200: float = 1.0,
                 c: float = 5.0, f_b: float = 0.15, r_max_over_r200: float = 2.0,
                 r_decay: float = 0.1, G: float = 1.0, seed: int = 42,
                 iterations: int = DEFAULT_GLASS_ITERATIONS, glass_max: int = DEFAULT_GLASS_MAX,
                 check: bool = True, relax_iterations: int = DEFAULT_RELAX_ITERATIONS) -> ICs:
    """Live NFW halo (type 1, ``npart_dm``) + hydrostatic gas (type 0, about ``npart_gas``; 0:
    none) in equilibrium (module docstring); ``check`` adds the DF's density check to info."""
    if npart_dm < 2 or npart_gas < 0:
        raise ValueError("need npart_dm >= 2 and npart_gas >= 0")
    model = live_nfw_model(m200, c, f_b, r_max_over_r200, r_decay, G, gas=npart_gas > 0)
    if model.n_negative_f:
        raise ValueError(f"f(E) <= 0 at {model.n_negative_f} nodes: no isotropic equilibrium")
    rng = np.random.default_rng([seed, 1])
    r = model.sample_radii(npart_dm, rng)
    pos = r[:, None] * isotropic_directions(npart_dm, rng)
    v, exceeded = model.sample_speeds(r, rng)
    vel = v[:, None] * isotropic_directions(npart_dm, rng)
    pos -= pos.mean(axis=0)  # equal masses: centre of mass
    vel -= vel.mean(axis=0)
    m_dm = model.dm.total_mass / npart_dm
    particles = {1: collisionless_fields(pos, m_dm, vel=vel, density=model.dm.rho(r))}
    info = {"Generator": "nfw-live", **model.info(), "NPartDm": npart_dm, "DmParticleMass": m_dm,
            "Seed": seed, "SpeedBoundExceeded": exceeded,
            "DmKineticEnergy": 0.5 * m_dm * float(np.sum(v ** 2))}
    if npart_gas > 0:
        fields, meta = gas_sphere_fields(model.gas, npart_gas, seed, iterations, glass_max,
                                         relax_iterations)
        particles[0] = fields
        info.update({"NPart": len(fields["Masses"]), "ParticleMass": float(fields["Masses"][0]),
                     **meta})
    if check:
        info["EddingtonDensityError"] = model.density_check()
    return ICs(dim=3, box=np.zeros(3), particles=particles, info=info)
