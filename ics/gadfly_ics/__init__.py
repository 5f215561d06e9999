"""gadfly initial-condition generators.

Each generator returns an :class:`~gadfly_ics.ictypes.ICs` object; :func:`write_ics` writes
it as GADGET-flavour (default) or SWIFT-flavour HDF5 (docs/formats.md 1.9).  The command
line front end is ``ics/make_ics.py`` (:mod:`gadfly_ics.cli`).
"""

from .ictypes import ICs, NTYPES, make_box
from .kh import kh_density, kh_ics, kh_velocity_x
from .lattice import cubic_lattice, hcp_lattice, lattice_ics, perturbed_lattice_ics
from .plummer import plummer_density, plummer_enclosed_mass, plummer_ics
from .sedov import injected_energy, sedov_ics
from .sod import pressure_for_mach, sod_ics
from .writer import output_paths, write_ics

__all__ = [
    "ICs", "NTYPES", "make_box", "kh_density", "kh_ics", "kh_velocity_x", "cubic_lattice",
    "hcp_lattice", "lattice_ics", "perturbed_lattice_ics", "plummer_density",
    "plummer_enclosed_mass", "plummer_ics", "injected_energy", "sedov_ics",
    "pressure_for_mach", "sod_ics", "output_paths", "write_ics",
]
