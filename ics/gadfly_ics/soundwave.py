"""Sound wave in a periodic box (numerics.md 5.4 and 8.12), 1D or 3D, for convergence tests.

One wavelength along x fills the box [0, 1) (x [0, 1) x [0, W) x [0, W) in 3D, W = n_trans/n).
gamma = 5/3; the background is at rest with the uniform pressure P0 = rho_mid c_mid^2 / gamma
(rho_mid = c_mid = 1: P0 = 3/5).

Background medium (``c_ratio``): uniform (c_ratio = 1, rho0 = 1, c0 = 1), or an entropy
(temperature) stratification in pressure equilibrium,

    c0(x) = c_mid * c_ratio^(cos(2 pi x) / 2),   rho0(x) = gamma P0 / c0(x)^2,   P0 uniform,

whose sound speed varies smoothly between c_mid / sqrt(c_ratio) and c_mid sqrt(c_ratio) (at
x = 1/2 and x = 0). Its purpose: on a uniform lattice the MFM time step dx / c then varies
by the factor c_ratio across the box, so the particles occupy log2(c_ratio) + 1 time bins
(3 for c_ratio = 4) and the wave crosses bin boundaries, while the background itself is an
exact discrete equilibrium of the scheme (all faces are equal on a uniform lattice, every face
sees equal pressures and no velocity: P* = P0, S* = 0).

Wave, right-moving (``direction`` -1: left-moving), amplitude A:

* ``profile="simple"`` (uniform medium only; the default there): the exact simple wave with
  v = c0 A sin(2 pi x) and the left Riemann invariant J- = v - 2c/(gamma-1) uniform, i.e.
  c = c0 + (gamma-1)/2 v, rho = rho0 (c/c0)^(2/(gamma-1)), P = P0 (rho/rho0)^gamma:
  rho = rho0 (1 + A sin(2 pi x)) + O(A^2). Exact solution (:func:`exact_state`):
  v(x, t) = v0(xi) with x = xi + (c0 + (gamma+1)/2 v0(xi)) t, valid up to the shock time
  1 / (pi (gamma+1) c0 A) (1.2e3 for A = 1e-4); against it the error of a run is the scheme's
  alone (the linear translated wave differs from it by O(A^2 t): 8e-4 A at t = 1, A = 1e-4).
* ``profile="linear"``: the locally right-moving linear wave
  delta rho / rho0 = A sin(2 pi x), v = c0(x) A sin(2 pi x), delta P = rho0 c0^2 A sin(2 pi x)
  (= gamma P0 A sin: the adiabatic perturbation, delta P = Z v with the impedance Z = rho0 c0).
  In the stratified medium the wave is partly reflected; :class:`LinearReference` solves the
  linearised Euler equations about the background exactly in time (eigen-decomposition of the
  Fourier pseudo-spectral operator) and to ~1e-9 in space (128 modes; the coefficients are
  entire functions of x); its O(A) nonlinear error is negligible for A = 1e-6.

Particles: a cell-centred lattice along x, optionally stretched (``stretch`` s) by the periodic
map x(xi) = xi + s/(2 pi) sin(2 pi (xi - phase)) (spacing (1 + s cos(2 pi (xi - phase)))/n).
Masses carry the density: on the uniform lattice (s = 0) m_i = rho(x_i) / n (times the
transverse cell area in 3D), because the MFM density m_i omega_i (numerics.md 4.2) has the
same omega for every particle of a uniform lattice; on a stretched one m_i is the integral of
rho over the particle's cell (5-point Gauss in xi).  (A stretched lattice in a uniform medium
also spreads the time bins, but it is not an equilibrium of MFM: the face areas do not close,
sum_j A_ij != 0, numerics.md 8.12, and the background density relaxes by ~0.5 % at s = 0.6
at every resolution, which swamps a wave of A = 1e-4: docs/validation.md, MFM section.)
3D: the x lattice times a uniform square lattice of ``n_trans`` x ``n_trans`` points of
spacing 1/n in y and z.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Tuple

import numpy as np

from .ictypes import ICs, gas_fields, make_box

GAMMA = 5.0 / 3.0
RHO_MID = 1.0
C_MID = 1.0

# 5-point Gauss-Legendre nodes and weights on [-1, 1].
_GL_X, _GL_W = np.polynomial.legendre.leggauss(5)


class Medium:
    """The background: c0(x), rho0(x), uniform P0 (module docstring)."""

    def __init__(self, c_ratio: float = 1.0, gamma: float = GAMMA, rho_mid: float = RHO_MID,
                 c_mid: float = C_MID):
        if not c_ratio >= 1.0:
            raise ValueError(f"c_ratio must be >= 1, got {c_ratio}")
        self.c_ratio, self.gamma = float(c_ratio), float(gamma)
        self.rho_mid, self.c_mid = float(rho_mid), float(c_mid)
        self.P0 = rho_mid * c_mid * c_mid / gamma

    @property
    def uniform(self) -> bool:
        return self.c_ratio == 1.0

    def c0(self, x):
        x = np.asarray(x, dtype=np.float64)
        return self.c_mid * np.exp(0.5 * math.log(self.c_ratio) * np.cos(2.0 * math.pi * x))

    def rho0(self, x):
        return self.gamma * self.P0 / self.c0(x) ** 2


def wave_state(x, amplitude: float, medium: Optional[Medium] = None, profile: str = "simple",
               direction: int = 1) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rho, v, P) of the initial state at x (module docstring)."""
    med = medium or Medium()
    x = np.asarray(x, dtype=np.float64)
    s = np.sin(2.0 * math.pi * x)
    rho0, c0, P0 = med.rho0(x), med.c0(x), med.P0
    if profile == "linear":
        return (rho0 * (1.0 + amplitude * s), direction * c0 * amplitude * s,
                P0 + rho0 * c0 * c0 * amplitude * s)
    if profile != "simple":
        raise ValueError(f"unknown profile {profile!r} (simple or linear)")
    if not med.uniform:
        raise ValueError("the simple-wave profile needs the uniform medium (c_ratio = 1)")
    g = med.gamma
    v = direction * c0 * amplitude * s
    c = c0 + 0.5 * (g - 1.0) * direction * v
    rho = rho0 * (c / c0) ** (2.0 / (g - 1.0))
    return rho, v, P0 * (rho / rho0) ** g


def exact_state(x, t: float, amplitude: float, medium: Optional[Medium] = None,
                direction: int = 1, tol: float = 1e-15):
    """(rho, v, P) of the exact simple wave (profile "simple", uniform medium) at x, t.

    The state is carried along the characteristic x = xi + direction (c0 + (gamma+1)/2 |A|
    c0 sin(2 pi xi)) t; solved for xi by Newton iteration (unique before the shock time).
    """
    med = medium or Medium()
    if not med.uniform:
        raise ValueError("exact_state is the simple wave of the uniform medium")
    x = np.asarray(x, dtype=np.float64)
    k = 2.0 * math.pi
    c0 = med.c_mid
    a = 0.5 * (med.gamma + 1.0) * c0 * amplitude
    xi = x - direction * c0 * t
    for _ in range(60):
        f = xi + direction * (c0 + a * np.sin(k * xi)) * t - x
        df = 1.0 + direction * a * k * np.cos(k * xi) * t
        step = f / df
        xi = xi - step
        if np.max(np.abs(step), initial=0.0) < tol:
            break
    return wave_state(xi, amplitude, med, "simple", direction)


class LinearReference:
    """Exact-in-time solution of the linearised Euler equations about the background,

        d(dv)/dt = -(1/rho0) d(dP)/dx,   d(dP)/dt = -gamma P0 d(dv)/dx,   (P0 uniform)

    for the "linear" initial wave, periodic on [0, 1). With q1 = sqrt(rho0) dv,
    q2 = dP / sqrt(gamma P0) and the Fourier pseudo-spectral derivative D (antisymmetric) the
    operator L = -sqrt(gamma P0) [[0, S D], [D S, 0]], S = diag(rho0^-1/2), is antisymmetric, so
    i L is Hermitian: q(t) = V exp(-i lambda t) V^H q(0) (numpy.linalg.eigh). Values at
    arbitrary x by spectral (trigonometric) interpolation.
    """

    def __init__(self, amplitude: float, medium: Optional[Medium] = None, modes: int = 128,
                 direction: int = 1):
        self.med = medium or Medium()
        self.A, self.M, self.direction = float(amplitude), int(modes), int(direction)
        M = self.M
        xg = np.arange(M) / M
        self.k = 2.0 * math.pi * np.fft.fftfreq(M, 1.0 / M)
        if M % 2 == 0:
            self.k[M // 2] = 0.0  # the Nyquist mode has no derivative on a real grid
        D = np.real(np.fft.ifft(1j * self.k[:, None] * np.fft.fft(np.eye(M), axis=0), axis=0))
        self.rho0 = self.med.rho0(xg)
        a = math.sqrt(self.med.gamma * self.med.P0)
        S = np.diag(self.rho0 ** -0.5)
        L = np.zeros((2 * M, 2 * M))
        L[:M, M:] = -a * S @ D
        L[M:, :M] = -a * D @ S
        self.lam, self.V = np.linalg.eigh(1j * L)
        _, dv, p = wave_state(xg, self.A, self.med, "linear", direction)
        dP = p - self.med.P0
        q0 = np.concatenate([np.sqrt(self.rho0) * dv, dP / a])
        self.c0_coef = self.V.conj().T @ q0
        self.a = a

    def grid_state(self, t: float):
        """(dv, dP) on the M-point grid at time t."""
        q = np.real(self.V @ (np.exp(-1j * self.lam * t) * self.c0_coef))
        M = self.M
        return q[:M] / np.sqrt(self.rho0), q[M:] * self.a

    def _interp(self, f: np.ndarray, x: np.ndarray) -> np.ndarray:
        fh = np.fft.fft(f) / self.M
        if self.M % 2 == 0:
            fh[self.M // 2] = 0.0  # drop the Nyquist mode (its k is set to 0 above)
        return np.real(np.exp(1j * np.outer(np.asarray(x, float), self.k)) @ fh)

    def state(self, x, t: float):
        """(v, P) of the linear solution at x, t."""
        dv, dP = self.grid_state(t)
        return self._interp(dv, x), self.med.P0 + self._interp(dP, x)


class StretchMap:
    """The periodic map x(xi) = xi + s/(2 pi) sin(2 pi (xi - phi)) and dx/dxi."""

    def __init__(self, stretch: float, phase: float = 0.0):
        if not 0.0 <= stretch < 1.0:
            raise ValueError(f"stretch must be in [0, 1) (the map must stay monotone), "
                             f"got {stretch}")
        self.s, self.phi = float(stretch), float(phase)

    def __call__(self, xi):
        return xi + self.s / (2.0 * math.pi) * np.sin(2.0 * math.pi * (xi - self.phi))

    def jacobian(self, xi):
        return 1.0 + self.s * np.cos(2.0 * math.pi * (xi - self.phi))


def cell_masses(n: int, xmap: StretchMap, density) -> np.ndarray:
    """Integral of density(x) over each cell [x(k/n), x((k+1)/n)] (5-point Gauss in xi)."""
    half = 0.5 / n
    mid = np.arange(n) / n + half
    total = np.zeros(n)
    for xg, wg in zip(_GL_X, _GL_W):
        xi = mid + half * xg
        total += wg * density(xmap(xi)) * xmap.jacobian(xi) * half
    return total


def soundwave_ics(dim: int = 1, n: int = 64, amplitude: float = 1e-4, c_ratio: float = 1.0,
                  stretch: float = 0.0, phase: float = 0.0, n_trans: int = 8,
                  profile: Optional[str] = None, gamma: float = GAMMA,
                  direction: int = 1) -> ICs:
    """Sound-wave ICs (see module docstring).

    Parameters
    ----------
    dim:
        1 or 3 (3D: a 1 x W x W box, W = n_trans / n, the wave along x).
    n:
        Particles along x (per wavelength).
    amplitude:
        A: v = c0 A sin(2 pi x), rho = rho0 (1 + A sin(2 pi x)) (+ O(A^2) for "simple").
    c_ratio:
        max/min sound speed of the stratified background (1 = uniform medium).
    stretch, phase:
        Lattice stretch s in [0, 1) and its phase; s = 0 is the uniform lattice.
    n_trans:
        3D: lattice points across y and z.
    profile:
        "simple" or "linear"; default "simple" in the uniform medium, else "linear".
    direction:
        +1 right-moving (default), -1 left-moving.
    """
    if dim not in (1, 3):
        raise ValueError("sound-wave ICs exist in 1D and 3D (dim = 1 or 3)")
    if n < 4:
        raise ValueError("n must be >= 4")
    if direction not in (1, -1):
        raise ValueError("direction must be +1 or -1")
    if not amplitude >= 0:
        raise ValueError("amplitude must be >= 0")
    med = Medium(c_ratio, gamma)
    if profile is None:
        profile = "simple" if med.uniform else "linear"
    wave_state(0.25, amplitude, med, profile, direction)  # validates the profile
    xmap = StretchMap(stretch, phase)
    x = np.mod(xmap((np.arange(n) + 0.5) / n), 1.0)
    rho, v, P = wave_state(x, amplitude, med, profile, direction)
    if stretch == 0.0:
        m_line = rho / n
    else:
        m_line = cell_masses(n, xmap, lambda xx: wave_state(xx, amplitude, med, profile,
                                                            direction)[0])
    if dim == 1:
        pos, mass, vel, rho_i, P_i = x[:, None], m_line, v[:, None], rho, P
        box = make_box([1.0], 1)
    else:
        if n_trans < 2:
            raise ValueError("n_trans must be >= 2")
        d = 1.0 / n
        width = n_trans * d
        t = (np.arange(n_trans) + 0.5) * d
        ix, iy, iz = (a.ravel() for a in np.meshgrid(np.arange(n), np.arange(n_trans),
                                                     np.arange(n_trans), indexing="ij"))
        pos = np.stack([x[ix], t[iy], t[iz]], axis=1)
        mass = m_line[ix] * d * d
        vel = np.zeros((len(pos), 3))
        vel[:, 0] = v[ix]
        rho_i, P_i = rho[ix], P[ix]
        box = make_box([1.0, width, width], 3)
    u = P_i / ((gamma - 1.0) * rho_i)
    gas = gas_fields(pos, mass, u, vel=vel, density=rho_i)
    spacing = (1.0 + stretch * np.array([-1.0, 1.0])) / n
    cmin, cmax = C_MID / math.sqrt(c_ratio), C_MID * math.sqrt(c_ratio)
    info: Dict[str, object] = {
        "Generator": "soundwave", "Dimension": dim, "Gamma": gamma, "RhoMid": RHO_MID,
        "SoundSpeedMid": C_MID, "P0": med.P0, "SoundSpeedRatio": c_ratio,
        "SoundSpeedMinMax": np.array([cmin, cmax]), "Amplitude": amplitude, "Wavelength": 1.0,
        "Direction": direction, "Profile": profile, "NPerWavelength": n, "Stretch": stretch,
        "StretchPhase": phase, "SpacingMinMax": spacing,
        "SpacingRatio": float(spacing[1] / spacing[0]), "BoxSides": box}
    if dim == 3:
        info.update({"NTransverse": n_trans, "TubeWidth": box[1]})
    return ICs(dim=dim, box=box, particles={0: gas}, info=info)
