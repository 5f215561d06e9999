"""Command line of ``ics/make_ics.py``: one subcommand per generator.

Example::

    python3 ics/make_ics.py sod -o sod_3d                 # 147456 particles, gamma 5/3
    python3 ics/make_ics.py sod --dim 1 --npart 900 --gamma 1.4 --mach 10 -o sod_1d
    python3 ics/make_ics.py plummer --npart 20000 --num-files 4 -o plummer
    python3 ics/make_ics.py evrard --npart 30000 --hsml -o evrard      # self-gravity, G = 1
    python3 ics/make_ics.py nfw-gas --npart 20000 -o nfw               # static NFW halo
    python3 ics/make_ics.py nfw-live --npart-gas 20000 --npart-dm 20000 -o nfw_live  # live halo
    python3 ics/make_ics.py rayleigh-taylor --nx 64 --ny 128 -o rt     # 2D, frozen walls
    python3 ics/make_ics.py cosmo --n 64 --box 100 --z-start 49 --gas -o box  # 2LPT, EH98
    python3 ics/make_ics.py zeldovich --n 32 -o pancake                # numerics.md 8.10
"""

from __future__ import annotations

import argparse
import shlex
import sys
from fractions import Fraction
from typing import List, Optional

import numpy as np

from . import cosmo, extreme, gravity
from .ictypes import ICs, TYPE_NAMES
from .kh import kh_ics
from .lattice import lattice_ics, perturbed_lattice_ics
from .plummer import plummer_ics
from .relax import DEFAULT_RELAX_ITERATIONS
from .sedov import sedov_ics
from .sod import sod_ics
from .soundwave import soundwave_ics
from .gadget_binary import write_gadget_binary
from .writer import write_ics


def _relax_option(p: argparse.ArgumentParser) -> None:
    """--relax-iterations of the NFW gas spheres (gadfly_ics.relax)."""
    p.add_argument("--relax-iterations", type=int, default=DEFAULT_RELAX_ITERATIONS,
                   help="iterations relaxing the remapped glass to the gas profile (default "
                        f"{DEFAULT_RELAX_ITERATIONS}; 0: the radial remap alone)")


def number(text: str) -> float:
    """argparse type: a float, also written as a fraction such as ``5/3``."""
    try:
        return float(Fraction(text)) if "/" in text else float(text)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


def _common(p: argparse.ArgumentParser, default_output: str) -> None:
    g = p.add_argument_group("output")
    g.add_argument("-o", "--output", default=default_output,
                   help="output name without .hdf5 (default: %(default)s); multi-file ICs are "
                        "<output>.<k>.hdf5")
    g.add_argument("--num-files", type=int, default=1, metavar="K",
                   help="split into K files (default: 1)")
    g.add_argument("--swift", action="store_true",
                   help="SWIFT flavour: BoxSize[3], 7-element header arrays, 1-element scalars")
    g.add_argument("--format", type=int, choices=(3, 1, 2), default=3,
                   help="3: HDF5 (default); 1, 2: GADGET binary format 1 or 2 (ICFormat 1/2; "
                        "double precision; one file <output>, or <output>.<k>)")
    g.add_argument("--hsml", action="store_true",
                   help="also write gas SmoothingLength (kernel support radius H) estimated "
                        "from the intended density")
    g.add_argument("--hsml-ngb", type=float, default=None, metavar="N",
                   help="neighbour number for --hsml (default 4/16/32 in 1D/2D/3D)")
    g.add_argument("-q", "--quiet", action="store_true", help="print nothing")


def _lattice_args(p: argparse.ArgumentParser, default_n: Optional[int] = 32) -> None:
    p.add_argument("--dim", type=int, choices=(1, 2, 3), default=3, help="dimension (default 3)")
    n = p.add_mutually_exclusive_group()
    n.add_argument("--n", type=int, default=None,
                   help=f"particles per side (default {default_n})")
    n.add_argument("--npart", type=int, default=None,
                   help="total number of particles (cubic: must be n^dim)")
    p.add_argument("--lattice", choices=("cubic", "hcp"), default="cubic",
                   help="cubic or hexagonal close packed (box adjusted to its periodicity)")
    p.add_argument("--box", type=number, default=1.0, help="box side (default 1)")
    p.add_argument("--rho", type=number, default=1.0, help="density (default 1)")
    p.add_argument("--u", type=number, default=1.0,
                   help="specific internal energy of gas (default 1)")
    p.add_argument("--ptype", type=int, choices=range(6), default=0,
                   help="particle type (default 0 = gas)")


def build_parser() -> argparse.ArgumentParser:
    """The argparse parser with all subcommands."""
    parser = argparse.ArgumentParser(
        prog="make_ics.py",
        description="Write gadfly initial conditions (GADGET-flavour HDF5, docs/formats.md 1.9).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")

    p = sub.add_parser("lattice", help="uniform cubic or hcp lattice in a periodic box")
    _lattice_args(p)
    _common(p, "lattice")

    p = sub.add_parser("perturbed-lattice", help="lattice with small random displacements")
    _lattice_args(p)
    p.add_argument("--amplitude", type=number, default=0.1,
                   help="maximum displacement per axis in units of the spacing (default 0.1)")
    p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
    _common(p, "perturbed_lattice")

    p = sub.add_parser("plummer", help="Plummer sphere of gas, isolated or in a box")
    p.add_argument("--npart", type=int, default=10000, help="particles (default 10000)")
    p.add_argument("--a", type=number, default=1.0, help="scale radius (default 1)")
    p.add_argument("--mass", type=number, default=1.0, help="Plummer mass M (default 1)")
    p.add_argument("--box", type=number, default=0.0,
                   help="periodic box side; 0 = isolated, centred on the origin (default)")
    p.add_argument("--rmax", type=number, default=None,
                   help="truncation radius (default: none if isolated, box/2 in a box)")
    p.add_argument("--u", type=number, default=0.05, help="internal energy (default 0.05)")
    p.add_argument("--sigma-v", type=number, default=0.0,
                   help="1D dispersion of random velocities (default 0: at rest)")
    p.add_argument("--ptype", type=int, choices=range(6), default=0,
                   help="particle type (default 0 = gas)")
    p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
    p.add_argument("--method", choices=["random", "lattice"], default="random",
                   help="random: Poisson sampling; lattice: radially stretched lattice, "
                        "free of the kernel self-contribution bias (default random)")
    _common(p, "plummer")

    p = sub.add_parser("sod", help="Sod shock tube, 1D or 3D, equal masses (numerics.md 8.1)")
    p.add_argument("--dim", type=int, choices=(1, 3), default=3, help="dimension (default 3)")
    p.add_argument("--n-dense", type=int, default=32,
                   help="3D: particles across the tube width on the dense side (default 32)")
    p.add_argument("--width", type=number, default=0.25, help="3D: tube width W (default 0.25)")
    p.add_argument("--npart", type=int, default=450,
                   help="1D: total particles, a multiple of 9 (default 450 = 400 + 50)")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    pr = p.add_mutually_exclusive_group()
    pr.add_argument("--pr", type=number, default=None, help="right pressure (default 0.1)")
    pr.add_argument("--mach", type=number, default=None,
                    help="choose P_R for this shock Mach number instead")
    p.add_argument("--rho-l", type=number, default=1.0, help="left density (default 1)")
    p.add_argument("--pl", type=number, default=1.0, help="left pressure (default 1)")
    _common(p, "sod")

    p = sub.add_parser("sedov", help="Sedov-Taylor blast wave, 2D or 3D (numerics.md 8.2)")
    p.add_argument("--dim", type=int, choices=(2, 3), default=3, help="dimension (default 3)")
    p.add_argument("--n", type=int, default=64, help="particles per side (default 64)")
    p.add_argument("--lattice", choices=("cubic", "hcp"), default="cubic",
                   help="lattice (default cubic)")
    p.add_argument("--ninj", type=int, default=None,
                   help="particles receiving the energy (default 32 in 3D, 16 in 2D)")
    p.add_argument("--energy", type=number, default=1.0, help="blast energy E (default 1)")
    p.add_argument("--rho0", type=number, default=1.0, help="density (default 1)")
    p.add_argument("--p0", type=number, default=1e-6, help="background pressure (1e-6)")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    p.add_argument("--box", type=number, default=1.0, help="box side (default 1)")
    _common(p, "sedov")
    extreme.add_subcommands(sub, _common, number)  # toro123, noh, coldflow, deepbins

    p = sub.add_parser("kh", help="2D Kelvin-Helmholtz, McNally et al. 2012 (numerics.md 8.3)")
    p.add_argument("--n", type=int, default=128,
                   help="particles per unit length in the low-density phase (default 128)")
    p.add_argument("--method", choices=("rows", "stretch", "masses"), default="rows",
                   help="rows (equal masses, default), stretch (equal masses, inverse-CDF "
                        "remap of a lattice) or masses (uniform lattice, unequal masses)")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    p.add_argument("--pressure", type=number, default=2.5, help="pressure (default 2.5)")
    p.add_argument("--rho1", type=number, default=1.0, help="low density (default 1)")
    p.add_argument("--rho2", type=number, default=2.0, help="high density (default 2)")
    p.add_argument("--vy-amp", type=number, default=0.01,
                   help="amplitude of v_y = A sin(4 pi x) (default 0.01)")
    _common(p, "kh")

    p = sub.add_parser("soundwave", help="sound wave, 1D or 3D, uniform or stratified medium "
                                         "(convergence across time bins, numerics.md 5.4)")
    p.add_argument("--dim", type=int, choices=(1, 3), default=1, help="dimension (default 1)")
    p.add_argument("--n", type=int, default=64, help="particles per wavelength along x (64)")
    p.add_argument("--amplitude", type=number, default=1e-4,
                   help="A: v = c A sin(2 pi x), rho = rho0 (1 + A sin(2 pi x)) (default 1e-4)")
    p.add_argument("--c-ratio", type=number, default=1.0,
                   help="max/min sound speed of a temperature stratification in pressure "
                        "equilibrium, c ~ ratio^(cos(2 pi x)/2) (default 1: uniform medium)")
    p.add_argument("--stretch", type=number, default=0.0,
                   help="lattice stretch s: spacing (1 + s cos(2 pi xi)) / n (default 0)")
    p.add_argument("--phase", type=number, default=0.0, help="phase of the stretch (default 0)")
    p.add_argument("--n-trans", type=int, default=8,
                   help="3D: lattice points across y and z (default 8)")
    p.add_argument("--profile", choices=("simple", "linear"), default=None,
                   help="exact simple wave (default in a uniform medium) or the linear form "
                        "(default, and the only one, in a stratified medium)")
    p.add_argument("--direction", type=int, choices=(1, -1), default=1,
                   help="+1 right-moving (default), -1 left-moving")
    p.add_argument("--gamma", type=number, default=5.0 / 3.0, help="adiabatic index (5/3)")
    _common(p, "soundwave")
    gravity.add_subcommands(sub, _common, number)  # glass, cold-sphere, evrard, plummer-nbody
    p = sub.add_parser("nfw-gas", help="gas sphere in hydrostatic equilibrium in an NFW halo "
                                       "(numerics.md 8.9; run with ExternalPotentialType 3)")
    p.add_argument("--npart", type=int, default=20000, help="approximate particles (20000)")
    p.add_argument("--c", type=number, default=5.0, help="NFW concentration (default 5)")
    p.add_argument("--fb", type=number, default=0.15, help="gas fraction f_b (default 0.15)")
    p.add_argument("--rmax", type=number, default=2.0,
                   help="truncation radius in r_200 (default 2: the edge stays clear of r_200)")
    p.add_argument("--self-gravity", action="store_true",
                   help="equilibrium in the halo plus the gas's own mass (SelfGravityOn 1)")
    p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
    _relax_option(p)
    _common(p, "nfw_gas")
    p = sub.add_parser("nfw-live", help="live NFW halo (Eddington f(E), exponential cut-off "
                                        "beyond r_200) + hydrostatic gas sphere (numerics.md "
                                        "8.9; run with SelfGravityOn 1, no external potential)")
    p.add_argument("--npart-gas", type=int, default=20000,
                   help="approximate gas particles (default 20000; 0: the DM halo alone)")
    p.add_argument("--npart-dm", type=int, default=20000, help="DM particles (default 20000)")
    p.add_argument("--c", type=number, default=5.0, help="NFW concentration (default 5)")
    p.add_argument("--fb", type=number, default=0.15, help="gas fraction f_b (default 0.15)")
    p.add_argument("--rmax", type=number, default=2.0,
                   help="gas truncation radius in r_200 (default 2)")
    p.add_argument("--r-decay", type=number, default=0.1,
                   help="decay length of the DM cut-off beyond r_200, in r_200 (default 0.1)")
    p.add_argument("--seed", type=int, default=42, help="random seed (default 42)")
    _relax_option(p)
    _common(p, "nfw_live")
    p = sub.add_parser("rayleigh-taylor", help="2D Rayleigh-Taylor set-up with frozen walls "
                                               "(numerics.md 8.7; ExternalAcceleration 0 -0.5 0)")
    p.add_argument("--nx", type=int, default=64, help="particles across the light fluid (64)")
    p.add_argument("--ny", type=int, default=128, help="rows of the light fluid's spacing (128)")
    _common(p, "rayleigh_taylor")
    cosmo.add_subcommands(sub, _common, number)  # cosmo, zeldovich
    return parser


def make(args: argparse.Namespace) -> ICs:
    """Run the generator selected by parsed ``args``."""
    c = args.command
    if c in ("lattice", "perturbed-lattice"):
        n = args.n if (args.n is not None or args.npart is not None) else 32
        kw = dict(dim=args.dim, n=n, npart=args.npart, kind=args.lattice, box=args.box,
                  rho=args.rho, u=args.u, ptype=args.ptype)
        if c == "lattice":
            return lattice_ics(**kw)
        return perturbed_lattice_ics(amplitude=args.amplitude, seed=args.seed, **kw)
    if c == "plummer":
        return plummer_ics(npart=args.npart, a=args.a, mass=args.mass, box=args.box,
                           rmax=args.rmax, u=args.u, sigma_v=args.sigma_v, ptype=args.ptype,
                           seed=args.seed, method=args.method)
    if c == "sod":
        return sod_ics(dim=args.dim, n_dense=args.n_dense, width=args.width, npart=args.npart,
                       gamma=args.gamma, p_r=args.pr, mach=args.mach, rho_l=args.rho_l,
                       p_l=args.pl)
    if c == "sedov":
        return sedov_ics(dim=args.dim, n=args.n, n_inj=args.ninj, energy=args.energy,
                         rho0=args.rho0, p0=args.p0, gamma=args.gamma, box=args.box,
                         kind=args.lattice)
    if c in extreme.COMMANDS:
        return extreme.make(args)
    if c in gravity.COMMANDS:
        return gravity.make(args)
    if c in cosmo.COMMANDS:
        return cosmo.make(args)
    if c == "nfw-gas":
        from .nfw import nfw_gas_sphere_ics
        return nfw_gas_sphere_ics(npart=args.npart, c=args.c, f_b=args.fb,
                                  r_max_over_r200=args.rmax, self_gravity=args.self_gravity,
                                  seed=args.seed, relax_iterations=args.relax_iterations)
    if c == "nfw-live":
        from .nfw_live import nfw_live_ics
        return nfw_live_ics(npart_gas=args.npart_gas, npart_dm=args.npart_dm, c=args.c,
                            f_b=args.fb, r_max_over_r200=args.rmax, r_decay=args.r_decay,
                            seed=args.seed, relax_iterations=args.relax_iterations)
    if c == "rayleigh-taylor":
        from .rayleigh_taylor import rayleigh_taylor_ics
        return rayleigh_taylor_ics(nx=args.nx, ny=args.ny)
    if c == "kh":
        return kh_ics(n=args.n, method=args.method, gamma=args.gamma, pressure=args.pressure,
                      rho1=args.rho1, rho2=args.rho2, vy_amp=args.vy_amp)
    if c == "soundwave":
        return soundwave_ics(dim=args.dim, n=args.n, amplitude=args.amplitude,
                             c_ratio=args.c_ratio, stretch=args.stretch, phase=args.phase,
                             n_trans=args.n_trans, profile=args.profile, gamma=args.gamma,
                             direction=args.direction)
    raise ValueError(f"unknown subcommand {c}")


def _fmt(v) -> str:
    if isinstance(v, np.ndarray):
        return "[" + ", ".join(f"{x:.6g}" for x in v.ravel()) + "]"
    if isinstance(v, float):
        return f"{v:.8g}"
    return str(v)


def summary(ics: ICs, paths: List[str]) -> str:
    """Human-readable report of what was written."""
    lines = [f"wrote {len(paths)} file(s): " + ", ".join(paths)]
    n = ics.npart()
    for t in range(len(n)):
        if n[t]:
            m = ics.particles[t]["Masses"]
            lines.append(f"  PartType{t} ({TYPE_NAMES[t]}): {n[t]} particles, mass "
                         f"{m.min():.8g}" + ("" if m.min() == m.max() else f"..{m.max():.8g}"))
    box = "isolated (BoxSize 0)" if not ics.periodic else _fmt(ics.box)
    lines.append(f"  dimension {ics.dim}, box {box}")
    for k, v in ics.info.items():
        if k not in ("Command",):
            lines.append(f"  {k} = {_fmt(v)}")
    return "\n".join(lines)


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point: parse ``argv``, generate, write, report; returns the exit status."""
    parser = build_parser()
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv)
    if args.num_files < 1:
        parser.error("--num-files must be >= 1")
    try:
        ics = make(args)
        ics.info["Command"] = "make_ics.py " + " ".join(shlex.quote(a) for a in argv)
        # Cosmological ICs also get the cosmological header, /Parameters and unit attributes.
        writer = cosmo.write_cosmo_ics if args.command in cosmo.COMMANDS else write_ics
        if args.format != 3:
            if args.swift:
                raise ValueError("--swift is an HDF5 flavour: not with --format 1 or 2")
            paths = write_gadget_binary(ics, args.output, fmt=args.format,
                                        num_files=args.num_files, hsml=args.hsml,
                                        hsml_ngb=args.hsml_ngb)
        else:
            paths = writer(ics, args.output, num_files=args.num_files,
                           flavour="swift" if args.swift else "gadget", hsml=args.hsml,
                           hsml_ngb=args.hsml_ngb)
    except ValueError as err:
        parser.error(str(err))
    if not args.quiet:
        print(summary(ics, paths))
        if args.swift and args.num_files > 1:
            print("  note: SWIFT itself reads only single-file ICs")
    return 0
