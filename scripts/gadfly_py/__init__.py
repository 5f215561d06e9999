"""gadfly Python tools: snapshot reading (:mod:`.snapshot`), analytic solutions
(:mod:`.analytic`) and plotting helpers (:mod:`.plot`)."""

from .analytic import plummer_density, plummer_enclosed_mass, plummer_half_mass_radius
from .kh import mode_amplitude
from .riemann import RiemannSolver, periodic_tube_solution, sod_solution
from .sedov import SedovSolution, sedov_solution
from .snapshot import Snapshot, find_snapshot_files, find_snapshots, read_ics, read_snapshot

__all__ = ["Snapshot", "find_snapshot_files", "find_snapshots", "read_ics", "read_snapshot",
           "plummer_density", "plummer_enclosed_mass", "plummer_half_mass_radius",
           "RiemannSolver", "sod_solution", "periodic_tube_solution", "SedovSolution",
           "sedov_solution", "mode_amplitude"]
