"""Initial conditions of the self-gravity tests (numerics.md 6 and 8.8, 8.11), in units G = 1.

* :func:`make_glass` / :func:`glass_ics` -- a periodic glass: N random points in the unit
  cube relaxed until they are much more uniform than Poisson without any lattice order.
* :func:`cold_sphere_ics` -- uniform cold sphere cut from a glass (free-fall collapse,
  numerics.md 8.11): rho0 = 3 M / (4 pi R^3), t_ff = sqrt(3 pi / (32 G rho0)), W0 = -3/5 G M^2/R.
* :func:`evrard_ics` -- Evrard (1988, MNRAS 235, 911) sphere (numerics.md 8.8):
  rho = M / (2 pi R^2 r), u = 0.05 G M / R, v = 0; W0 = -2/3 G M^2 / R.
* :func:`plummer_nbody_ics` -- collisionless Plummer (1911) sphere in equilibrium, sampled
  as in Aarseth, Henon & Wielen (1974, A&A 37, 183, Appendix), with
  :func:`plummer_analytic` giving the reference figures (W, K, Lagrangian radii, times).

Isolated systems (BoxSize 0) are centred on the origin.

Glass (:func:`make_glass`).  Start from N uniform random points in [0, 1)^3 and iterate an
overdamped ("infinitely damped": displacement proportional to force, no velocities)
relaxation under two repulsive displacements, both periodic:

1. Long range: repulsive (negative) gravity on a particle-mesh grid of ng = 2^ceil(log2 N^(1/3))
   cells per side (cloud-in-cell assignment and interpolation, Hockney & Eastwood 1988,
   "Computer simulation using particles", ch. 5).  The displacement is
   Delta x = eta g / (4 pi G rho_bar), i.e. in Fourier space
   s_k = -i eta k delta_k / k^2 exp(-k^2 r_s^2) with r_s = 1/ng (the Gaussian removes the grid
   scale).  By continuity the density contrast then changes by Delta delta = -div s = -eta delta:
   every resolved mode decays by the factor (1 - eta) per iteration whatever its wavelength,
   which is why negative gravity (the GADGET glass of White 1996, Les Houches lectures
   "Formation and evolution of galaxies") relaxes large scales quickly.
2. Short range (below the mesh scale): each point is pushed away from its neighbours within
   h = (3 ngb / (4 pi N))^(1/3) with the cubic-spline weight w(q) (Monaghan & Lattanzio 1985,
   normalised to w(0) = 1, q = r/h):  Delta x_i = mu h sum_j w(r_ij/h) (x_i - x_j)/r_ij,
   found with scipy's periodic ``cKDTree`` (``boxsize``).  This is the kernel-weighted
   relaxation step of the weighted-Voronoi-tessellation method of Diehl et al. (2015, PASA
   32, e048), with a global h for the uniform target density.

Result for N = 30000, seed 42, the default 64 iterations (about 6-10 s on 2 cores), measured
with :func:`glass_quality` (Poisson values of the same N in brackets): minimum/mean
nearest-neighbour distance 0.88 (0.015); std/mean of that distance 0.037 (0.36); rms count
in cells of 8 points 0.48 of Poisson's (1.01); mean power S(k) of the 124 lowest wave vectors 5e-5
(0.94); mean local bond order q6 = 0.315 (0.283; fcc 0.575, hcp 0.485): no crystal.  Many
more iterations slowly raise q6 (0.39 after 1000 at N = 4096: local ordering) without making
the glass more uniform.

Spheres from a glass: the periodic glass cube is tiled t^3 times (t = 1, 2, ...; the glass
holds at most ``glass_max`` points), scaled onto [-R, R]^3 and cut at r < R.  The cube holds
6/pi times ``npart`` points, so the sphere holds about ``npart`` (the exact count is
reported).  Evrard: radii remapped r = R (r_u/R)^(3/2), so M(<r) = M (r/R)^2 (numerics.md 8.8).

Plummer sphere (Aarseth, Henon & Wielen 1974, Appendix; potential -G M / sqrt(r^2 + a^2),
Binney & Tremaine 2008, eq. 2.44a; distribution function f(E) ~ (-E)^(7/2)): mass
fraction X -> r = a / sqrt(X^(-2/3) - 1); speed v = q v_e with the escape speed
v_e = sqrt(2 G M) (r^2 + a^2)^(-1/4) and q drawn from g(q) = q^2 (1 - q^2)^(7/2) by rejection
(g <= 0.1 on [0, 1]: accept q = X4 if 0.1 X5 < g(X4)); isotropic directions for r and v.  A
truncation at rmax draws X from [0, X_max), X_max = M(<rmax)/M, and gives every particle the
mass M X_max / N, as :mod:`gadfly_ics.plummer` does: the density, hence the force, inside rmax
is exactly that of the Plummer model (outer shells exert no force).  Velocities come from the
untruncated distribution function.  Centre of mass and mean velocity are subtracted.
"""

from __future__ import annotations

import itertools
import math
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from scipy.spatial import cKDTree

from .ictypes import ICs, collisionless_fields, gas_fields, make_box
from .plummer import isotropic_directions, plummer_enclosed_mass, sample_plummer_radii

#: Gravitational constant of these ICs (the C++ run sets GravityConstantInternal 1).
G = 1.0
DEFAULT_GLASS_ITERATIONS = 64
DEFAULT_GLASS_NGB = 8.0
DEFAULT_GLASS_MAX = 32768
#: Henon (1971) / standard N-body units (Heggie & Mathieu 1986): G = M = 1, E = -1/4.
HENON_A = 3.0 * math.pi / 16.0
COMMANDS = ("glass", "cold-sphere", "evrard", "plummer-nbody")


# ----------------------------------------------------------------------------- glass

def _spline_weight(q: np.ndarray) -> np.ndarray:
    """Cubic-spline (M4) shape normalised to w(0) = 1, support q < 1."""
    w = np.where(q < 0.5, 1.0 - 6.0 * q ** 2 + 6.0 * q ** 3, 2.0 * (1.0 - q) ** 3)
    return np.where(q < 1.0, w, 0.0)


def _cic(x: np.ndarray, ng: int) -> Tuple[np.ndarray, np.ndarray]:
    """Cloud-in-cell flat cell indices (8, N) and weights (8, N) on a periodic ng^3 mesh."""
    g = x * ng
    i0 = np.floor(g).astype(np.int64)
    f = g - i0
    idx, w = [], []
    for corner in itertools.product((0, 1), repeat=3):
        ii = (i0 + np.array(corner)) % ng
        idx.append((ii[:, 0] * ng + ii[:, 1]) * ng + ii[:, 2])
        w.append(np.prod(np.where(np.array(corner, dtype=bool), f, 1.0 - f), axis=1))
    return np.array(idx), np.array(w)


def _pm_displacement(x: np.ndarray, ng: int, eta: float) -> np.ndarray:
    """Displacement eta g / (4 pi G rho_bar) of repulsive mesh gravity, (N, 3), unit box."""
    idx, w = _cic(x, ng)
    rho = np.bincount(idx.ravel(), w.ravel(), minlength=ng ** 3).reshape(ng, ng, ng)
    delta_k = np.fft.rfftn(rho / (len(x) / ng ** 3) - 1.0)
    k1 = 2.0 * math.pi * np.fft.fftfreq(ng, 1.0 / ng)
    kz = 2.0 * math.pi * np.fft.rfftfreq(ng, 1.0 / ng)
    kvec = np.meshgrid(k1, k1, kz, indexing="ij")
    k2 = kvec[0] ** 2 + kvec[1] ** 2 + kvec[2] ** 2
    k2[0, 0, 0] = 1.0
    base = -1j * eta * delta_k / k2 * np.exp(-k2 / ng ** 2)
    base[0, 0, 0] = 0.0
    out = np.empty_like(x)
    for d in range(3):
        s = np.fft.irfftn(kvec[d] * base, s=(ng, ng, ng), axes=(0, 1, 2)).ravel()
        out[:, d] = (w * s[idx]).sum(axis=0)
    return out


def _short_range_push(x: np.ndarray, h: float, kmax: int, workers: int) -> np.ndarray:
    """sum_j w(r_ij/h) (x_i - x_j)/r_ij over the neighbours within h (periodic unit box)."""
    n = len(x)
    tree = cKDTree(x, boxsize=1.0)
    d, idx = tree.query(x, k=min(kmax + 1, n), distance_upper_bound=h, workers=workers)
    d, idx = d[:, 1:], idx[:, 1:]  # column 0 is the point itself
    ok = np.isfinite(d) & (d > 0)
    dsafe = np.where(ok, d, 1.0)
    dx = x[:, None, :] - np.vstack([x, np.zeros((1, 3))])[idx]
    dx -= np.round(dx)
    wgt = np.where(ok, _spline_weight(np.where(ok, d, h) / h) / dsafe, 0.0)
    return np.einsum("ij,ijk->ik", wgt, dx)


def make_glass(n: int, seed: int = 42, iterations: int = DEFAULT_GLASS_ITERATIONS,
               ngb: float = DEFAULT_GLASS_NGB, step: float = 0.1, eta: float = 0.5,
               workers: int = -1) -> np.ndarray:
    """Glass of ``n`` points in the periodic unit cube, (n, 3) in [0, 1) (module docstring).

    Deterministic for a given ``seed`` (independent of ``workers``, the threads of the
    neighbour search).  ``step`` is mu and ``eta`` the mesh decay factor per iteration; the
    short-range support h encloses ``ngb`` points on average.  Nothing is cached.
    """
    if n < 2 or iterations < 0:
        raise ValueError(f"need n >= 2 and iterations >= 0, got n={n}, iterations={iterations}")
    rng = np.random.default_rng(seed)
    x = rng.random((n, 3))
    h = (3.0 * ngb / (4.0 * math.pi * n)) ** (1.0 / 3.0)
    kmax = int(math.ceil(2.0 * ngb))
    ng = max(2, 2 ** int(math.ceil(math.log2(n ** (1.0 / 3.0) - 1e-9))))
    for _ in range(iterations):
        disp = step * h * _short_range_push(x, h, kmax, workers)
        if eta > 0:
            disp += _pm_displacement(x, ng, eta)
        x = np.mod(x + disp, 1.0)
        x[x >= 1.0] = 0.0  # np.mod of a tiny negative number can round to 1
    return x


def bond_order_q6(pos: np.ndarray, box: float = 1.0, k: int = 12) -> np.ndarray:
    """Local Steinhardt q6 of every point from its k nearest neighbours (periodic cube).

    Steinhardt, Nelson & Ronchetti (1983, PRB 28, 784): q_l^2 = 4 pi/(2l+1) sum_m
    |<Y_lm>|^2, evaluated with the addition theorem as q_6^2 = k^-2 sum_{b,b'} P_6(cos
    gamma_bb') over pairs of bonds.  fcc 0.575, hcp 0.485, Poisson about 0.29.
    """
    pos = np.asarray(pos, dtype=np.float64)
    tree = cKDTree(np.mod(pos, box), boxsize=box)
    _, idx = tree.query(np.mod(pos, box), k=k + 1)
    b = pos[idx[:, 1:]] - pos[:, None, :]
    b -= np.round(b / box) * box
    b /= np.linalg.norm(b, axis=2, keepdims=True)
    c = np.einsum("ijk,ilk->ijl", b, b)
    p6 = (231.0 * c ** 6 - 315.0 * c ** 4 + 105.0 * c ** 2 - 5.0) / 16.0
    return np.sqrt(np.clip(p6.mean(axis=(1, 2)), 0.0, None))


def glass_quality(pos: np.ndarray, box: float = 1.0) -> Dict[str, float]:
    """Uniformity and order figures of points in a periodic cube, with Poisson references.

    * ``nn_min_over_mean``: minimum / mean nearest-neighbour distance (Poisson: the closest
      of N^2/2 pairs, on average 0.70 N^(-2/3) over the mean 0.554 N^(-1/3), i.e. 1.26
      N^(-1/3) with a broad scatter; a glass: > 0.8).
    * ``nn_cv``: std / mean of the nearest-neighbour distances (Poisson 0.36; lattice 0).
    * ``cell_sigma_over_poisson``: rms count in the m^3 cells holding about 8 points each,
      over sqrt(mean count) (Poisson 1).
    * ``lowk_power``: mean S(k) = |sum exp(i k x)|^2 / N over the modes k = 2 pi n / box,
      0 < max|n_i| <= 2 (Poisson 1).
    * ``q6_mean``: mean of :func:`bond_order_q6` (Poisson 0.29, crystals >= 0.48).
    """
    pos = np.mod(np.asarray(pos, dtype=np.float64), box)
    n = len(pos)
    d, _ = cKDTree(pos, boxsize=box).query(pos, k=2)
    nn = d[:, 1]
    m = max(1, int(round((n / 8.0) ** (1.0 / 3.0))))
    c = np.minimum((pos / box * m).astype(np.int64), m - 1)
    counts = np.bincount((c[:, 0] * m + c[:, 1]) * m + c[:, 2], minlength=m ** 3)
    g = np.arange(-2, 3)
    kv = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    kv = kv[np.abs(kv).sum(axis=1) > 0]
    phase = 2.0 * math.pi / box * pos @ kv.T.astype(np.float64)
    sk = (np.cos(phase).sum(axis=0) ** 2 + np.sin(phase).sum(axis=0) ** 2) / n
    return {"nn_min_over_mean": float(nn.min() / nn.mean()),
            "nn_cv": float(nn.std() / nn.mean()),
            "cell_sigma_over_poisson": float(counts.std() / math.sqrt(n / m ** 3)),
            "lowk_power": float(sk.mean()),
            "q6_mean": float(bond_order_q6(pos, box).mean())}


def glass_ics(npart: int = 32768, box: float = 1.0, rho: float = 1.0, u: float = 1.0,
              ptype: int = 1, seed: int = 42,
              iterations: int = DEFAULT_GLASS_ITERATIONS) -> ICs:
    """A periodic glass of ``npart`` equal masses (total rho box^3) in a cube of side ``box``."""
    if box <= 0 or rho <= 0:
        raise ValueError("need box > 0 and rho > 0")
    pos = make_glass(npart, seed, iterations) * box
    pos[pos >= box] = 0.0
    m = rho * box ** 3 / npart
    if ptype == 0:
        fields = gas_fields(pos, m, u, density=rho)
    else:
        fields = collisionless_fields(pos, m, density=rho)
    info = {"Generator": "glass", "NPart": npart, "Box": box, "Density": rho,
            "ParticleMass": m, "Seed": seed, "GlassIterations": iterations,
            "ParticleType": ptype}
    if ptype == 0:
        info["InternalEnergy"] = u
    return ICs(dim=3, box=make_box([box] * 3, 3), particles={ptype: fields}, info=info)


def glass_sphere(npart: int, radius: float = 1.0, seed: int = 42,
                 iterations: int = DEFAULT_GLASS_ITERATIONS,
                 glass_max: int = DEFAULT_GLASS_MAX) -> Tuple[np.ndarray, Dict[str, object]]:
    """About ``npart`` glass points inside r < ``radius`` about the origin, and metadata.

    The cube [-R, R]^3 needs 6/pi npart points: a glass of n_g <= ``glass_max`` points
    tiled t^3 times (t the smallest integer that allows it).
    """
    if npart < 1 or radius <= 0 or glass_max < 8:
        raise ValueError("need npart >= 1, radius > 0 and glass_max >= 8")
    n_cube = npart * 6.0 / math.pi
    tiles = max(1, int(math.ceil((n_cube / glass_max) ** (1.0 / 3.0) - 1e-12)))
    n_glass = max(8, int(round(n_cube / tiles ** 3)))
    g = make_glass(n_glass, seed, iterations)
    offsets = np.array(list(itertools.product(range(tiles), repeat=3)), dtype=np.float64)
    cube = ((g[None, :, :] + offsets[:, None, :]) / tiles).reshape(-1, 3)
    pos = (2.0 * cube - 1.0) * radius
    pos = pos[np.sqrt((pos ** 2).sum(axis=1)) < radius]
    meta = {"GlassN": n_glass, "GlassTiles": tiles, "GlassSeed": seed,
            "GlassIterations": iterations}
    return pos, meta


# ----------------------------------------------------------------------------- spheres

def uniform_sphere_analytic(mass: float = 1.0, radius: float = 1.0) -> Dict[str, float]:
    """rho0 = 3M/(4 pi R^3), t_ff = sqrt(3 pi/(32 G rho0)) (numerics.md 8.11), W0 = -3GM^2/(5R)."""
    rho0 = 3.0 * mass / (4.0 * math.pi * radius ** 3)
    return {"Density": rho0, "FreeFallTime": math.sqrt(3.0 * math.pi / (32.0 * G * rho0)),
            "PotentialEnergy": -0.6 * G * mass ** 2 / radius}


def cold_sphere_ics(npart: int = 30000, mass: float = 1.0, radius: float = 1.0, ptype: int = 1,
                    u: Optional[float] = None, seed: int = 42,
                    iterations: int = DEFAULT_GLASS_ITERATIONS,
                    glass_max: int = DEFAULT_GLASS_MAX) -> ICs:
    """Uniform sphere at rest cut from a glass, equal masses summing to ``mass``.

    ``ptype`` 1 (dark matter) or 0 (gas with u = ``u``, default 1e-6 G M / R).
    """
    pos, meta = glass_sphere(npart, radius, seed, iterations, glass_max)
    n = len(pos)
    ref = uniform_sphere_analytic(mass, radius)
    m = mass / n
    u = 1e-6 * G * mass / radius if u is None else float(u)
    if ptype == 0:
        fields = gas_fields(pos, m, u, density=ref["Density"])
    else:
        fields = collisionless_fields(pos, m, density=ref["Density"])
    info = {"Generator": "cold-sphere", "G": G, "Mass": mass, "Radius": radius, "NPart": n,
            "ParticleMass": m, "ParticleType": ptype, "Centre": np.zeros(3), **ref, **meta}
    if ptype == 0:
        info["InternalEnergy"] = u
    return ICs(dim=3, box=np.zeros(3), particles={ptype: fields}, info=info)


def evrard_ics(npart: int = 30000, mass: float = 1.0, radius: float = 1.0,
               u: Optional[float] = None, seed: int = 42,
               iterations: int = DEFAULT_GLASS_ITERATIONS,
               glass_max: int = DEFAULT_GLASS_MAX) -> ICs:
    """Evrard (1988) gas sphere: rho = M/(2 pi R^2 r), u = ``u`` (default 0.05 G M/R), v = 0.

    Glass sphere remapped r = R (r_u/R)^(3/2) (numerics.md 8.8); energies W0 = -2/3 G M^2/R,
    U0 = M u, K0 = 0.
    """
    pos, meta = glass_sphere(npart, radius, seed, iterations, glass_max)
    r_u = np.sqrt((pos ** 2).sum(axis=1))
    pos = pos * np.sqrt(r_u / radius)[:, None]  # |x| -> R (r_u/R)^(3/2)
    r = r_u * np.sqrt(r_u / radius)
    n = len(pos)
    m = mass / n
    u = 0.05 * G * mass / radius if u is None else float(u)
    rho = mass / (2.0 * math.pi * radius ** 2 * r)
    w0 = -2.0 / 3.0 * G * mass ** 2 / radius
    info = {"Generator": "evrard", "G": G, "Mass": mass, "Radius": radius, "NPart": n,
            "ParticleMass": m, "InternalEnergy": u, "PotentialEnergy": w0,
            "ThermalEnergy": mass * u, "TotalEnergy": w0 + mass * u, "Centre": np.zeros(3),
            **meta}
    return ICs(dim=3, box=np.zeros(3), particles={0: gas_fields(pos, m, u, density=rho)},
               info=info)


# ----------------------------------------------------------------------------- Plummer

def plummer_lagrangian_radii(fractions, a: float = 1.0, rmax: Optional[float] = None):
    """Radii enclosing the mass fractions f of the (truncated) sample: r(f X_max).

    r(X) = a / sqrt(X^(-2/3) - 1) (Plummer 1911); X_max = M(<rmax)/M, 1 without truncation.
    """
    f = np.asarray(fractions, dtype=np.float64)
    xmax = 1.0 if rmax is None else float(plummer_enclosed_mass(rmax, 1.0, a))
    return a / np.sqrt((f * xmax) ** (-2.0 / 3.0) - 1.0)


def plummer_analytic(a: float = 1.0, mass: float = 1.0, rmax: Optional[float] = None,
                     fractions: Sequence[float] = (0.1, 0.25, 0.5, 0.75, 0.9)) -> Dict:
    """Reference figures of a Plummer sphere (G = 1), untruncated and truncated at rmax.

    * ``W``: potential energy of the untruncated sphere, -3 pi G M^2 / (32 a) (W = -int G M(<r)
      dM / r, the integral below for theta = pi/2); ``K`` = -W/2, ``E`` = W/2 (virial theorem).
    * ``W_trunc``, ``K_trunc``: the same for the particles inside rmax with the ICs' masses
      (density = Plummer's, velocities from the untruncated distribution function).  With
      s = tan(theta) = r/a: W_trunc = -(3 G M^2/a) int_0^theta sin^4 cos^2 = -(3 G M^2/a)
      [theta/16 - sin(4 theta)/64 - sin^3(2 theta)/48]; K_trunc = int (3/2) sigma^2 dM with
      sigma^2 = G M / (6 sqrt(r^2 + a^2)), = (3 G M^2/(4a)) [theta/8 - sin(4 theta)/32].
      ``virial_ratio`` = 2 K_trunc / |W_trunc| (1 without truncation, 1.0002 at rmax = 20a).
    * ``lagrangian_radii`` for ``fractions`` of the sample mass (:func:`plummer_lagrangian_radii`);
      ``r_half`` = a / sqrt(2^(2/3) - 1) of the untruncated sphere.
    * ``t_dyn`` = sqrt(a^3 / (G M)), the time unit of the model; ``t_cross`` = G M^(5/2) /
      (2|E|)^(3/2), the Henon crossing time (2 sqrt(2) in Henon units, a = 3 pi/16);
      ``t_half`` = sqrt(r_half^3 / (G M)).
    """
    w = -3.0 * math.pi * G * mass ** 2 / (32.0 * a)
    th = math.pi / 2.0 if rmax is None else math.atan(rmax / a)
    w_t = -3.0 * G * mass ** 2 / a * (th / 16.0 - math.sin(4 * th) / 64.0
                                      - math.sin(2 * th) ** 3 / 48.0)
    k_t = 0.75 * G * mass ** 2 / a * (th / 8.0 - math.sin(4 * th) / 32.0)
    xmax = 1.0 if rmax is None else float(plummer_enclosed_mass(rmax, 1.0, a))
    r_half = a / math.sqrt(2.0 ** (2.0 / 3.0) - 1.0)
    return {"W": w, "K": -0.5 * w, "E": 0.5 * w, "W_trunc": w_t, "K_trunc": k_t,
            "virial_ratio": 2.0 * k_t / -w_t, "mass_fraction": xmax,
            "fractions": np.asarray(fractions, dtype=np.float64),
            "lagrangian_radii": plummer_lagrangian_radii(fractions, a, rmax),
            "r_half": r_half, "t_dyn": math.sqrt(a ** 3 / (G * mass)),
            "t_cross": G * mass ** 2.5 / (-w) ** 1.5, "t_half": math.sqrt(r_half ** 3 / (G * mass))}


def sample_plummer_speeds(r: np.ndarray, a: float, mass: float,
                          rng: np.random.Generator) -> np.ndarray:
    """Speeds from the isotropic Plummer distribution function (AHW 1974, Appendix).

    q = v / v_e from g(q) = q^2 (1 - q^2)^(7/2) by rejection under the bound 0.1 (max g =
    0.0922 at q^2 = 2/9; acceptance 43%), v_e = sqrt(2 G M) (r^2 + a^2)^(-1/4).
    """
    n = len(r)
    q = np.empty(n)
    todo = np.arange(n)
    while len(todo):
        x4 = rng.random(len(todo))
        x5 = rng.random(len(todo))
        ok = 0.1 * x5 < x4 ** 2 * (1.0 - x4 ** 2) ** 3.5
        q[todo[ok]] = x4[ok]
        todo = todo[~ok]
    return q * np.sqrt(2.0 * G * mass) * (r ** 2 + a ** 2) ** -0.25


def plummer_nbody_ics(npart: int = 10000, a: Optional[float] = None, mass: float = 1.0,
                      rmax: Optional[float] = -1.0, seed: int = 42, henon: bool = False,
                      ptype: int = 1) -> ICs:
    """Collisionless Plummer sphere in equilibrium (module docstring), ``npart`` equal masses.

    ``a`` defaults to 1, or to 3 pi/16 with ``henon`` (Henon units, then ``mass`` must be 1).
    ``rmax``: truncation radius; -1 (default) means 20 a, None or 0 no truncation.
    """
    if henon:
        if a is not None or mass != 1.0:
            raise ValueError("--henon fixes M = 1 and a = 3 pi/16: do not give --a or --mass")
        a = HENON_A
    a = 1.0 if a is None else float(a)
    if npart < 2 or a <= 0 or mass <= 0:
        raise ValueError("need npart >= 2, a > 0, mass > 0")
    if rmax is not None and rmax < 0:
        rmax = 20.0 * a
    rmax = None if not rmax else float(rmax)
    rng = np.random.default_rng(seed)
    r = sample_plummer_radii(npart, a, rmax, rng)
    pos = r[:, None] * isotropic_directions(npart, rng)
    vel = sample_plummer_speeds(r, a, mass, rng)[:, None] * isotropic_directions(npart, rng)
    pos -= pos.mean(axis=0)  # equal masses: centre of mass
    vel -= vel.mean(axis=0)
    ref = plummer_analytic(a, mass, rmax)
    m = mass * ref["mass_fraction"] / npart
    rho = 3.0 * mass / (4.0 * math.pi * a ** 3) * (1.0 + (r / a) ** 2) ** -2.5
    info = {"Generator": "plummer-nbody", "G": G, "PlummerMass": mass, "PlummerScaleRadius": a,
            "TruncationRadius": -1.0 if rmax is None else rmax, "NPart": npart,
            "ParticleMass": m, "TotalParticleMass": m * npart, "Seed": seed,
            "HenonUnits": bool(henon), "ParticleType": ptype, "Centre": np.zeros(3),
            "PotentialEnergy": ref["W"], "PotentialEnergyTruncated": ref["W_trunc"],
            "KineticEnergyTruncated": ref["K_trunc"], "VirialRatio": ref["virial_ratio"],
            "LagrangianFractions": ref["fractions"], "LagrangianRadii": ref["lagrangian_radii"],
            "HalfMassRadius": ref["r_half"], "DynamicalTime": ref["t_dyn"],
            "CrossingTime": ref["t_cross"], "HalfMassDynamicalTime": ref["t_half"]}
    return ICs(dim=3, box=np.zeros(3),
               particles={ptype: collisionless_fields(pos, m, vel=vel, density=rho)}, info=info)


# ----------------------------------------------------------------------------- command line

def add_subcommands(sub, common, number) -> None:
    """Add glass, cold-sphere, evrard and plummer-nbody to the ``make_ics.py`` subparsers
    ``sub``; ``common`` and ``number`` come from gadfly_ics.cli (as in :mod:`.extreme`)."""
    def glass_args(p, iters_only: bool = False) -> None:
        p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
        p.add_argument("--iterations", type=int, default=DEFAULT_GLASS_ITERATIONS,
                       help="glass relaxation iterations (default %(default)s)")
        if not iters_only:
            p.add_argument("--glass-max", type=int, default=DEFAULT_GLASS_MAX,
                           help="most points in the glass cube that is tiled to cover the "
                                "sphere (default %(default)s)")

    def sphere_args(p, u_help: str) -> None:
        p.add_argument("--npart", type=int, default=30000,
                       help="approximate particles in the sphere (default 30000)")
        p.add_argument("--u", type=number, default=None, help=u_help)
        p.add_argument("--mass", type=number, default=1.0, help="sphere mass M (default 1)")
        p.add_argument("--radius", type=number, default=1.0, help="sphere radius R (default 1)")
        glass_args(p)

    p = sub.add_parser("glass", help="periodic glass: random points relaxed by repulsion")
    p.add_argument("--npart", type=int, default=32768, help="particles (default 32768)")
    p.add_argument("--box", type=number, default=1.0, help="box side (default 1)")
    p.add_argument("--rho", type=number, default=1.0, help="density (default 1)")
    p.add_argument("--u", type=number, default=1.0, help="gas internal energy (default 1)")
    p.add_argument("--ptype", type=int, choices=range(6), default=1,
                   help="particle type (default 1 = dark matter)")
    glass_args(p, iters_only=True)
    common(p, "glass")

    p = sub.add_parser("cold-sphere", help="uniform cold sphere from a glass, G = M = R = 1 "
                                           "(free-fall collapse, numerics.md 8.11)")
    p.add_argument("--type", dest="ptype", type=int, choices=(0, 1), default=1,
                   help="1 dark matter (default) or 0 gas")
    sphere_args(p, "gas internal energy (default 1e-6 G M/R)")
    common(p, "cold_sphere")

    p = sub.add_parser("evrard", help="Evrard (1988) collapse: gas sphere rho ~ 1/r, "
                                      "u = 0.05 (numerics.md 8.8)")
    sphere_args(p, "internal energy (default 0.05 G M/R)")
    common(p, "evrard")

    p = sub.add_parser("plummer-nbody", help="collisionless Plummer sphere in equilibrium "
                                             "(Aarseth, Henon & Wielen 1974)")
    p.add_argument("--npart", type=int, default=10000, help="particles (default 10000)")
    p.add_argument("--a", type=number, default=None, help="scale radius (default 1)")
    p.add_argument("--mass", type=number, default=1.0, help="Plummer mass M (default 1)")
    p.add_argument("--rmax", type=number, default=-1.0,
                   help="truncation radius (default 20 a; 0: none)")
    p.add_argument("--henon", action="store_true",
                   help="Henon units: G = M = 1, E = -1/4, a = 3 pi/16")
    p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
    common(p, "plummer_nbody")


def make(args) -> ICs:
    """Run the generator of a parsed self-gravity subcommand."""
    c = args.command
    if c == "glass":
        return glass_ics(npart=args.npart, box=args.box, rho=args.rho, u=args.u,
                         ptype=args.ptype, seed=args.seed, iterations=args.iterations)
    if c == "cold-sphere":
        return cold_sphere_ics(npart=args.npart, mass=args.mass, radius=args.radius,
                               ptype=args.ptype, u=args.u, seed=args.seed,
                               iterations=args.iterations, glass_max=args.glass_max)
    if c == "evrard":
        return evrard_ics(npart=args.npart, mass=args.mass, radius=args.radius, u=args.u,
                          seed=args.seed, iterations=args.iterations, glass_max=args.glass_max)
    if c == "plummer-nbody":
        return plummer_nbody_ics(npart=args.npart, a=args.a, mass=args.mass, rmax=args.rmax,
                                 seed=args.seed, henon=args.henon)
    raise ValueError(f"unknown subcommand {c}")
