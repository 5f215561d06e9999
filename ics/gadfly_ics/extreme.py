"""Initial conditions of the stability-at-the-extremes suite (tests/regression_extreme,
docs/extremes.md).

* :func:`toro123_ics` -- Toro (2009) test 2, the "123" problem: a 1D near-vacuum double
  rarefaction (rho = 1, P = 0.4, v = -2 | v = +2, gamma 1.4) in the project's periodic
  tube [0, 2] (interfaces at x = 0 and x = 1, like ics/gadfly_ics/sod.py): the double
  rarefaction opens at x = 1, the periodic wrap makes the opposite problem (v = +2 | -2,
  two shocks) at x = 0.
* :func:`noh_ics` -- Noh (1987) implosion (numerics.md 8.5): uniform cold gas (P tiny)
  moving with unit speed towards the centre of a periodic box, 2D or 3D.
* :func:`coldflow_ics` -- a uniform periodic box in bulk motion whose kinetic energy is a
  given multiple (default 1e6) of its thermal energy: the Galilean-invariance /
  dual-energy test.
* :func:`deepbins_ics` -- a 1D hot, dense core (equal particle masses, spacing ``contrast``
  times smaller than the ambient one) in a very cold, sparse medium, with a geometric
  transition zone: time steps spanning more than 2^20 at once (the time-bin machinery and
  the wake-up at their limits).

Every generator returns :class:`~gadfly_ics.ictypes.ICs` with ``/ICInfo`` metadata (the
parameters and the figures a checker needs).  The Sedov blast with an extreme energy
contrast needs no generator of its own: ``make_ics.py sedov --p0 P`` sets the ambient
pressure, hence u_inj/u_0 (see :func:`sedov_p0_for_contrast`).
"""

from __future__ import annotations

import math
from typing import Optional, Sequence

import numpy as np

from .ictypes import ICs, gas_fields, make_box, wrap_periodic
from .lattice import lattice_positions

#: Toro (2009) Table 4.1, test 2 ("123 problem").
TORO123_RHO = 1.0
TORO123_P = 0.4
TORO123_V = 2.0
TORO123_GAMMA = 1.4


def toro123_ics(npart: int = 800, rho: float = TORO123_RHO, p: float = TORO123_P,
                vel: float = TORO123_V, gamma: float = TORO123_GAMMA,
                length: float = 2.0) -> ICs:
    """1D double rarefaction in a periodic tube [0, ``length``), equal masses, uniform spacing.

    Particles at the cell centres (i + 1/2) dx (none on an interface); v_x = -``vel`` for
    x < length/2 and +``vel`` beyond: the "123" double rarefaction opens at x = length/2,
    the two flows collide at x = 0 (= length).  u = p / ((gamma - 1) rho).
    """
    if npart < 4 or npart % 2:
        raise ValueError(f"npart must be even and >= 4, got {npart}")
    if rho <= 0 or p <= 0 or gamma <= 1 or length <= 0:
        raise ValueError("rho, p, length must be > 0 and gamma > 1")
    dx = length / npart
    x = (np.arange(npart) + 0.5) * dx
    mid = 0.5 * length
    v = np.zeros((npart, 3))
    v[:, 0] = np.where(x < mid, -vel, vel)
    u = p / ((gamma - 1.0) * rho)
    gas = gas_fields(x[:, None], rho * dx, u, vel=v, density=rho)
    box = make_box([length], 1)
    left, right = (rho, -vel, p), (rho, vel, p)
    info = {"Generator": "toro123", "Dimension": 1, "Gamma": gamma, "NPart": npart,
            "Spacing": dx, "ParticleMass": rho * dx, "RhoLeft": rho, "PressureLeft": p,
            "VelocityLeft": -vel, "RhoRight": rho, "PressureRight": p, "VelocityRight": vel,
            "LeftState": np.array(left), "RightState": np.array(right),
            "Interfaces": np.array([0.0, mid]), "BoxSides": box}
    return ICs(dim=1, box=box, particles={0: gas}, info=info)


def noh_ics(dim: int = 2, n: int = 100, half_width: float = 1.0, rho: float = 1.0,
            p0: float = 1e-6, speed: float = 1.0, gamma: float = 5.0 / 3.0) -> ICs:
    """Noh implosion in a periodic box [0, 2 ``half_width``)^dim centred on the box centre.

    Cubic lattice of ``n`` per side (even ``n``: no particle at the centre), density rho,
    pressure p0, velocity -``speed`` r_hat.  Exact (numerics.md 8.5, gamma 5/3, speed 1):
    shock at r_s = t/3, post-shock density ((gamma+1)/(gamma-1))^dim rho, pre-shock
    rho (1 + t/r)^(dim-1).  The periodic box makes the flow diverge at its faces, so the
    solution is valid for r + t < half_width (material that started inside the box).
    """
    if dim not in (2, 3):
        raise ValueError("Noh ICs are 2D or 3D (dim = 2 or 3)")
    if n < 2 or n % 2:
        raise ValueError(f"n must be even and >= 2 (no particle at the centre), got {n}")
    if rho <= 0 or p0 <= 0 or speed <= 0 or half_width <= 0 or gamma <= 1:
        raise ValueError("rho, p0, speed, half_width must be > 0 and gamma > 1")
    side = 2.0 * half_width
    pos, sides, dx = lattice_positions(dim, n, "cubic", side)
    N = len(pos)
    centre = np.full(dim, half_width)
    d = pos - centre
    r = np.sqrt(np.sum(d * d, axis=1))
    vel = -speed * d / r[:, None]
    mass = rho * side ** dim / N
    u = p0 / ((gamma - 1.0) * rho)
    gas = gas_fields(pos, mass, u, vel=vel, density=rho)
    box = make_box(sides, dim)
    g = (gamma + 1.0) / (gamma - 1.0)
    info = {"Generator": "noh", "Dimension": dim, "NPerSide": n, "Gamma": gamma, "Rho0": rho,
            "P0": p0, "U0": u, "Speed": speed, "HalfWidth": half_width, "Spacing": dx,
            "ParticleMass": mass, "Centre": centre, "PostShockDensity": rho * g ** dim,
            "ShockSpeed": speed * (gamma - 1.0) / 2.0, "BoxSides": box}
    return ICs(dim=dim, box=box, particles={0: gas}, info=info)


def noh_exact_density(r, t: float, dim: int, gamma: float = 5.0 / 3.0, rho0: float = 1.0,
                      speed: float = 1.0):
    """Analytic Noh density: ((g+1)/(g-1))^D rho0 inside r_s = (g-1)/2 speed t, else
    rho0 (1 + speed t / r)^(D-1)."""
    r = np.asarray(r, dtype=np.float64)
    rs = 0.5 * (gamma - 1.0) * speed * t
    g = (gamma + 1.0) / (gamma - 1.0)
    with np.errstate(divide="ignore"):
        out = rho0 * (1.0 + speed * t / r) ** (dim - 1)
    return np.where(r < rs, rho0 * g ** dim, out)


def _direction(dim: int, direction: Optional[Sequence[float]]) -> np.ndarray:
    if direction is None:
        direction = (1.0, 0.5, 0.25)[:dim]  # not along a lattice axis or diagonal
    d = np.zeros(3)
    d[:dim] = np.asarray(direction, dtype=np.float64)[:dim]
    norm = float(np.linalg.norm(d))
    if norm == 0 or len(direction) < dim:
        raise ValueError(f"need a non-zero direction with {dim} components")
    return d / norm


def coldflow_ics(dim: int = 2, n: int = 32, rho: float = 1.0, speed: float = 1.0,
                 ratio: float = 1e6, direction: Optional[Sequence[float]] = None,
                 gamma: float = 5.0 / 3.0, amplitude: float = 0.0, seed: int = 42) -> ICs:
    """Uniform periodic unit box in bulk motion with E_kin / E_th = ``ratio``.

    Cubic lattice of ``n`` per side (optionally displaced randomly by ``amplitude`` x the
    spacing per axis), density rho, velocity ``speed`` along ``direction`` (default
    (1, 0.5, 0.25) normalised: oblique to the lattice), u0 = speed^2 / (2 ratio), so that
    the Mach number is speed / sqrt(gamma (gamma-1) u0) (1342 for the defaults).
    """
    if dim not in (1, 2, 3):
        raise ValueError("dim must be 1, 2 or 3")
    if ratio <= 0 or speed <= 0 or rho <= 0 or gamma <= 1:
        raise ValueError("ratio, speed, rho must be > 0 and gamma > 1")
    pos, sides, dx = lattice_positions(dim, n, "cubic", 1.0)
    N = len(pos)
    box = make_box(sides, dim)
    pos3 = np.zeros((N, 3))
    pos3[:, :dim] = pos
    if amplitude > 0:
        rng = np.random.default_rng(seed)
        pos3[:, :dim] += rng.uniform(-amplitude, amplitude, size=(N, dim)) * dx
        wrap_periodic(pos3, box, dim)
    dvec = _direction(dim, direction)
    vel = np.tile(speed * dvec, (N, 1))
    u0 = 0.5 * speed * speed / ratio
    c0 = math.sqrt(gamma * (gamma - 1.0) * u0)
    gas = gas_fields(pos3, rho / N, u0, vel=vel, density=rho)
    info = {"Generator": "coldflow", "Dimension": dim, "NPerSide": n, "Gamma": gamma,
            "Rho0": rho, "U0": u0, "SoundSpeed": c0, "Speed": speed, "Mach": speed / c0,
            "KineticToThermal": ratio, "Direction": dvec, "Velocity": speed * dvec,
            "Amplitude": amplitude, "Seed": seed, "Spacing": dx, "ParticleMass": rho / N,
            "BoxSides": box}
    return ICs(dim=dim, box=box, particles={0: gas}, info=info)


def deepbins_ics(n_core: int = 64, contrast: float = 1e4, ambient_spacing: float = 1.0 / 256,
                 growth: float = 1.25, u_core: float = 1.0, u_ambient: float = 1e-8,
                 rho_ambient: float = 1.0, gamma: float = 5.0 / 3.0) -> ICs:
    """1D hot dense core in a cold sparse medium, periodic unit box, equal masses.

    ``n_core`` particles spaced d_c = ``ambient_spacing`` / ``contrast`` around x = 1/2
    (density ``contrast`` x rho_ambient) with u = ``u_core``; on each side a transition zone
    whose spacings grow geometrically by ``growth`` per particle from d_c to the ambient
    spacing; then the ambient (rho_ambient, u = ``u_ambient``), whose spacing is adjusted
    (by less than one spacing over the whole box) to close the period exactly.  The CFL
    steps C dx / c of core and ambient differ by contrast sqrt(u_core / u_ambient) (1e8 for
    the defaults): with MaxSizeTimestep = TimeMax >= 2^20 core steps the time bins span 20
    and more at once.  ``ICInfo``: spacings, the zone sizes and the core-step estimate.
    """
    if n_core < 2 or contrast < 1 or growth <= 1 or ambient_spacing <= 0 or ambient_spacing >= 0.5:
        raise ValueError("need n_core >= 2, contrast >= 1, growth > 1, 0 < ambient_spacing < 0.5")
    if u_core <= 0 or u_ambient <= 0 or rho_ambient <= 0 or gamma <= 1:
        raise ValueError("u_core, u_ambient, rho_ambient must be > 0 and gamma > 1")
    d_a = float(ambient_spacing)
    d_c = d_a / contrast
    ramp = []
    s = d_c * growth
    while s < d_a:
        ramp.append(s)
        s *= growth
    ramp = np.array(ramp)
    half_core = 0.5 * n_core * d_c            # the core occupies |x - 1/2| < half_core
    edge = 0.5 * (n_core - 1) * d_c            # outermost core particle at 1/2 + edge
    # Free length from the outermost ramp particle to x = 1, filled with n_amb ambient gaps
    # of d_amb plus half a gap (the gap across the periodic boundary is d_amb too).
    free = 0.5 - edge - float(np.sum(ramp))
    n_amb = int(math.floor(free / d_a + 0.5))
    if n_amb < 4:
        raise ValueError("the box is too small for the core and the transition zone")
    d_amb = free / (n_amb + 0.5)
    gaps = np.concatenate([ramp, np.full(n_amb, d_amb)])
    right = 0.5 + edge + np.cumsum(gaps)       # particles right of the core, outwards
    # u: u_core in the core, falling geometrically through the transition zone (k-th ramp
    # particle u_core (u_ambient / u_core)^(k / (n_ramp + 1))), u_ambient beyond: the CFL
    # step then grows smoothly outwards and every time bin in between is occupied.
    k = np.arange(1, len(right) + 1, dtype=np.float64)
    u_right = np.where(k <= len(ramp),
                       u_core * (u_ambient / u_core) ** (np.minimum(k, len(ramp) + 1)
                                                         / (len(ramp) + 1)), u_ambient)
    core = 0.5 + (np.arange(n_core) - 0.5 * (n_core - 1)) * d_c
    x = np.concatenate([core, right, 1.0 - right])
    u = np.concatenate([np.full(n_core, u_core), u_right, u_right])
    order = np.argsort(x, kind="stable")
    x, u = x[order], u[order]
    N = len(x)
    mass = rho_ambient * d_a
    pos = np.zeros((N, 3))
    pos[:, 0] = x
    gas = gas_fields(pos, mass, u, density=mass / np.gradient(x))
    box = make_box([1.0], 1)
    c_core = math.sqrt(gamma * (gamma - 1.0) * u_core)
    c_amb = math.sqrt(gamma * (gamma - 1.0) * u_ambient)
    info = {"Generator": "deepbins", "Dimension": 1, "Gamma": gamma, "NCore": n_core,
            "NRamp": len(ramp), "NAmbient": N - n_core - 2 * len(ramp),
            "Contrast": contrast, "Growth": growth, "SpacingCore": d_c,
            "SpacingAmbient": d_amb, "UCore": u_core, "UAmbient": u_ambient,
            "RhoAmbient": mass / d_amb, "RhoCore": mass / d_c, "ParticleMass": mass,
            "CoreEnergy": float(n_core * mass * u_core),
            "ThermalEnergy": float(mass * np.sum(u)), "Centre": 0.5,
            "CoreHalfWidth": half_core, "SoundSpeedCore": c_core, "SoundSpeedAmbient": c_amb,
            "StepRatio": (d_amb / c_amb) / (d_c / c_core), "BoxSides": box}
    return ICs(dim=1, box=box, particles={0: gas}, info=info)


def sedov_p0_for_contrast(contrast: float, dim: int = 2, n: int = 64, n_inj: Optional[int] = None,
                          energy: float = 1.0, rho0: float = 1.0, gamma: float = 5.0 / 3.0,
                          box: float = 1.0) -> float:
    """Ambient pressure P0 of ``make_ics.py sedov`` for which u_inj / u0 = ``contrast``.

    The injected particles carry u_inj = u0 + E / (n_inj m) with m = rho0 box^dim / n^dim
    (ics/gadfly_ics/sedov.py); solving u_inj = contrast u0 gives
    u0 = E / (n_inj m (contrast - 1)) and P0 = (gamma - 1) rho0 u0.
    """
    n_inj = {2: 16, 3: 32}[dim] if n_inj is None else int(n_inj)
    if contrast <= 1:
        raise ValueError("the contrast must be > 1")
    m = rho0 * box ** dim / n ** dim
    u0 = energy / (n_inj * m * (contrast - 1.0))
    return (gamma - 1.0) * rho0 * u0


# ---------------------------------------------------------------------------------------
# Command line (registered by gadfly_ics.cli: make_ics.py toro123 | noh | coldflow | deepbins)

COMMANDS = ("toro123", "noh", "coldflow", "deepbins")


def add_subcommands(sub, common, number) -> None:
    """Add the extreme-suite subcommands to the ``make_ics.py`` subparsers ``sub``;
    ``common(parser, default_output)`` adds the output options, ``number`` parses floats
    and fractions (both from gadfly_ics.cli)."""
    p = sub.add_parser("toro123", help="Toro test 2 ('123'): 1D near-vacuum double rarefaction")
    p.add_argument("--npart", type=int, default=800, help="particles in [0, 2] (default 800)")
    p.add_argument("--rho", type=number, default=TORO123_RHO, help="density (default 1)")
    p.add_argument("--p", type=number, default=TORO123_P, help="pressure (default 0.4)")
    p.add_argument("--vel", type=number, default=TORO123_V,
                   help="|v| of the two halves, -v | +v (default 2)")
    p.add_argument("--gamma", type=number, default=TORO123_GAMMA, help="adiabatic index (1.4)")
    common(p, "toro123")

    p = sub.add_parser("noh", help="Noh implosion, 2D or 3D (numerics.md 8.5)")
    p.add_argument("--dim", type=int, choices=(2, 3), default=2, help="dimension (default 2)")
    p.add_argument("--n", type=int, default=100, help="particles per side, even (default 100)")
    p.add_argument("--half-width", type=number, default=1.0,
                   help="box [0, 2 W)^dim centred on W (default W = 1)")
    p.add_argument("--p0", type=number, default=1e-6, help="pressure (default 1e-6)")
    p.add_argument("--rho", type=number, default=1.0, help="density (default 1)")
    p.add_argument("--speed", type=number, default=1.0, help="inflow speed (default 1)")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    common(p, "noh")

    p = sub.add_parser("coldflow", help="uniform box in bulk motion, E_kin/E_th = ratio")
    p.add_argument("--dim", type=int, choices=(1, 2, 3), default=2, help="dimension (default 2)")
    p.add_argument("--n", type=int, default=32, help="particles per side (default 32)")
    p.add_argument("--ratio", type=number, default=1e6,
                   help="kinetic / thermal energy (default 1e6: Mach 1342)")
    p.add_argument("--speed", type=number, default=1.0, help="bulk speed (default 1)")
    p.add_argument("--direction", type=number, nargs="+", default=None,
                   help="flow direction (default 1 0.5 0.25, first dim components)")
    p.add_argument("--rho", type=number, default=1.0, help="density (default 1)")
    p.add_argument("--amplitude", type=number, default=0.0,
                   help="random lattice displacement in spacings (default 0: exact lattice)")
    p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    common(p, "coldflow")

    p = sub.add_parser("deepbins", help="1D hot dense core in a cold sparse medium (>= 20 "
                                        "time bins at once)")
    p.add_argument("--n-core", type=int, default=64, help="core particles (default 64)")
    p.add_argument("--contrast", type=number, default=1e4,
                   help="core / ambient density = spacing ratio (default 1e4)")
    p.add_argument("--ambient-spacing", type=number, default=1.0 / 256,
                   help="ambient spacing (default 1/256)")
    p.add_argument("--growth", type=number, default=1.25,
                   help="spacing ratio of neighbours in the transition zone (default 1.25)")
    p.add_argument("--u-core", type=number, default=1.0, help="core u (default 1)")
    p.add_argument("--u-ambient", type=number, default=1e-8, help="ambient u (default 1e-8)")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    common(p, "deepbins")


def make(args) -> ICs:
    """Run the generator of a parsed extreme-suite subcommand."""
    c = args.command
    if c == "toro123":
        return toro123_ics(npart=args.npart, rho=args.rho, p=args.p, vel=args.vel,
                           gamma=args.gamma)
    if c == "noh":
        return noh_ics(dim=args.dim, n=args.n, half_width=args.half_width, rho=args.rho,
                       p0=args.p0, speed=args.speed, gamma=args.gamma)
    if c == "coldflow":
        return coldflow_ics(dim=args.dim, n=args.n, rho=args.rho, speed=args.speed,
                            ratio=args.ratio, direction=args.direction, gamma=args.gamma,
                            amplitude=args.amplitude, seed=args.seed)
    if c == "deepbins":
        return deepbins_ics(n_core=args.n_core, contrast=args.contrast,
                            ambient_spacing=args.ambient_spacing, growth=args.growth,
                            u_core=args.u_core, u_ambient=args.u_ambient, gamma=args.gamma)
    raise ValueError(f"not an extreme-suite subcommand: {c}")
