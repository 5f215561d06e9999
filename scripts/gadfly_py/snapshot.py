"""Read GADGET-format HDF5 snapshots and initial conditions (gadfly, GADGET-2/3/4, SWIFT-like).

Usage::

    from gadfly_py.snapshot import read_snapshot
    snap = read_snapshot("output/snap_010")       # or .../snap_010.hdf5, snapdir_010/, ...
    rho = snap.gas["Density"]                      # concatenated over all files
    pos = snap.part(1)["Coordinates"]
    snap.header["Time"], snap.parameters.get("BoxSize"), snap.config

File discovery (docs/formats.md 1.1): a single file ``<base>_NNN.hdf5``; multi-file
``snapdir_NNN/<base>_NNN.<k>.hdf5`` (GADGET-4) or ``<base>_NNN.<k>.hdf5`` (GADGET-2); ICs
``<name>.hdf5`` or ``<name>.<k>.hdf5``.  The number of files comes from
``Header/NumFilesPerSnapshot`` of the first file; fields are concatenated in file order.

Header arrays may have 6 or 7 entries (SWIFT); one-element arrays are reduced to scalars (as
yt does); strings are decoded.  ``NumPart_Total_HW`` is accepted for
``NumPart_Total_HighWord``.  A type without a ``Masses`` dataset gets its mass from
``MassTable`` (formats.md 1.3).  Fields are read lazily and cached.
"""

from __future__ import annotations

import glob
import os
import re
import warnings
from collections.abc import Mapping
from typing import Dict, Iterator, List, Optional

import h5py
import numpy as np

__all__ = ["Snapshot", "ParticleType", "read_snapshot", "read_ics", "find_snapshot_files",
           "find_snapshots", "attrs_to_dict"]

_PIECE = re.compile(r"^(?P<stem>.+)\.(?P<k>\d+)\.hdf5$")


def _decode(value):
    """Convert an HDF5 attribute value to plain Python/numpy (strings decoded)."""
    if isinstance(value, bytes):
        return value.decode("ascii", "replace").rstrip("\x00").strip()
    if isinstance(value, np.ndarray):
        if value.dtype.kind == "S":
            items = [v.decode("ascii", "replace").rstrip("\x00").strip() for v in value.ravel()]
            return items[0] if len(items) == 1 else items
        if value.dtype.kind == "O":
            items = [_decode(v) for v in value.ravel()]
            return items[0] if len(items) == 1 else items
        if value.size == 1 and value.ndim > 0:
            return value.reshape(()).item()
        return value
    if isinstance(value, np.generic):
        return value.item()
    return value


def attrs_to_dict(attrs) -> Dict[str, object]:
    """Attributes of an h5py object as a dict, decoded and one-element arrays reduced."""
    return {k: _decode(attrs[k]) for k in attrs.keys()}


def _num_files(header: Dict[str, object]) -> int:
    n = header.get("NumFilesPerSnapshot", 1)
    return max(1, int(np.asarray(n).ravel()[0]))


def _siblings(stem: str, n: int) -> List[str]:
    paths = [f"{stem}.{k}.hdf5" for k in range(n)]
    missing = [p for p in paths if not os.path.isfile(p)]
    if missing:
        raise FileNotFoundError(f"multi-file snapshot with {n} files: missing {missing}")
    return paths


def find_snapshot_files(path: str) -> List[str]:
    """All files of the snapshot (or ICs) that ``path`` designates, in file order.

    ``path`` may be a file (single file or any piece ``.k.hdf5``), a base name without
    ``.hdf5`` (``out/snap_005``, ``sod``), or a ``snapdir_NNN`` directory.
    """
    if os.path.isdir(path):
        first = sorted(glob.glob(os.path.join(path, "*.0.hdf5")))
        if len(first) != 1:
            raise FileNotFoundError(f"{path}: expected exactly one '*.0.hdf5' file, found {first}")
        candidate = first[0]
    elif path.endswith(".hdf5"):
        if not os.path.isfile(path):
            raise FileNotFoundError(path)
        candidate = path
    else:
        tried = [path + ".hdf5", path + ".0.hdf5"]
        m = re.search(r"_(\d+)$", os.path.basename(path))
        if m:
            tried.append(os.path.join(os.path.dirname(path), f"snapdir_{m.group(1)}",
                                      os.path.basename(path) + ".0.hdf5"))
        found = [p for p in tried if os.path.isfile(p)]
        if not found:
            raise FileNotFoundError(f"no snapshot for {path!r}; tried {tried}")
        candidate = found[0]
    with h5py.File(candidate, "r") as f:
        if "Header" not in f:
            raise ValueError(f"{candidate}: no Header group; not a GADGET-format file")
        n = _num_files(attrs_to_dict(f["Header"].attrs))
    piece = _PIECE.match(candidate)
    if n == 1:
        return [candidate]
    if not piece:
        raise ValueError(f"{candidate}: NumFilesPerSnapshot = {n} but the name has no '.k.hdf5'")
    return _siblings(piece.group("stem"), n)


class ParticleType(Mapping):
    """Lazy, cached access to the datasets of one particle type across all files.

    Behaves as a read-only mapping ``field name -> numpy array`` (concatenated in file
    order).  ``len(pt)`` is the number of fields; ``pt.n`` the number of particles.
    """

    def __init__(self, snap: "Snapshot", ptype: int):
        self._snap = snap
        self.ptype = ptype
        self.group = f"PartType{ptype}"
        self._cache: Dict[str, np.ndarray] = {}
        self._names: Optional[List[str]] = None

    @property
    def n(self) -> int:
        """Number of particles of this type (all files)."""
        return int(self._snap.npart[self.ptype]) if self.ptype < len(self._snap.npart) else 0

    def _field_names(self) -> List[str]:
        if self._names is None:
            names: List[str] = []
            for path in self._snap.files:
                with h5py.File(path, "r") as f:
                    if self.group in f:
                        for k, v in f[self.group].items():
                            if isinstance(v, h5py.Dataset) and k not in names:
                                names.append(k)
            if "Masses" not in names and self.n and self._mass_table() != 0:
                names.append("Masses")
            self._names = names
        return self._names

    def _mass_table(self) -> float:
        mt = np.atleast_1d(np.asarray(self._snap.header.get("MassTable", np.zeros(6))))
        return float(mt[self.ptype]) if self.ptype < len(mt) else 0.0

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self._cache:
            return self._cache[name]
        if name not in self._field_names():
            raise KeyError(f"{self.group} has no field {name!r}; available: {self._field_names()}")
        parts = []
        for path in self._snap.files:
            with h5py.File(path, "r") as f:
                if self.group in f and name in f[self.group]:
                    parts.append(f[self.group][name][...])
        if not parts:  # Masses from the MassTable
            arr = np.full(self.n, self._mass_table())
        else:
            arr = np.concatenate(parts) if len(parts) > 1 else parts[0]
        self._cache[name] = arr
        return arr

    def __iter__(self) -> Iterator[str]:
        return iter(self._field_names())

    def __len__(self) -> int:
        return len(self._field_names())

    def attrs(self, name: str) -> Dict[str, object]:
        """Attributes of dataset ``name`` (from the first file that has it)."""
        for path in self._snap.files:
            with h5py.File(path, "r") as f:
                if self.group in f and name in f[self.group]:
                    return attrs_to_dict(f[self.group][name].attrs)
        raise KeyError(name)

    def __repr__(self) -> str:
        return f"<{self.group}: {self.n} particles, fields {self._field_names()}>"


class Snapshot:
    """A GADGET-format snapshot or IC set (one or several files).

    Attributes
    ----------
    files: list of file paths, in file order.
    header: ``Header`` attributes of the first file (``NumPart_ThisFile`` is that file's).
    parameters: ``/Parameters`` attributes (empty dict if the group is absent).
    config: ``/Config`` attributes (empty dict if absent).
    icinfo: ``/ICInfo`` attributes written by gadfly's IC generators (empty if absent).
    """

    def __init__(self, files: List[str]):
        self.files = list(files)
        with h5py.File(self.files[0], "r") as f:
            self.header = attrs_to_dict(f["Header"].attrs)
            self.parameters = attrs_to_dict(f["Parameters"].attrs) if "Parameters" in f else {}
            self.config = attrs_to_dict(f["Config"].attrs) if "Config" in f else {}
            self.icinfo = attrs_to_dict(f["ICInfo"].attrs) if "ICInfo" in f else {}
        self.npart_per_file = []
        for path in self.files:
            with h5py.File(path, "r") as f:
                this = f["Header"].attrs.get("NumPart_ThisFile", np.zeros(6))
                self.npart_per_file.append(np.asarray(this, dtype=np.int64).ravel())
        self.npart = self._total_counts()
        self._types: Dict[int, ParticleType] = {}

    def _total_counts(self) -> np.ndarray:
        summed = np.sum(self.npart_per_file, axis=0)
        total = self.header.get("NumPart_Total")
        if total is None:
            return summed
        total = np.asarray(total, dtype=np.int64).ravel()
        high = self.header.get("NumPart_Total_HighWord", self.header.get("NumPart_Total_HW"))
        if high is not None:
            total = total + (np.asarray(high, dtype=np.int64).ravel() << 32)
        if total.shape != summed.shape or np.any(total != summed):
            warnings.warn(f"{self.files[0]}: NumPart_Total {total} differs from the sum of "
                          f"NumPart_ThisFile over the files {summed}; using the sum")
            return summed
        return total

    def part(self, ptype: int) -> ParticleType:
        """Field access for particle type ``ptype`` (0 gas, 1 DM, 4 stars, 5 BH/sinks)."""
        if ptype not in self._types:
            self._types[ptype] = ParticleType(self, ptype)
        return self._types[ptype]

    gas = property(lambda self: self.part(0), doc="PartType0 (gas)")
    dm = property(lambda self: self.part(1), doc="PartType1 (dark matter)")
    stars = property(lambda self: self.part(4), doc="PartType4 (stars)")
    bh = property(lambda self: self.part(5), doc="PartType5 (black holes / sinks)")

    @property
    def num_files(self) -> int:
        """Number of files of this snapshot."""
        return len(self.files)

    @property
    def time(self) -> float:
        """``Header/Time`` (scale factor in comoving runs)."""
        return float(self.header.get("Time", 0.0))

    @property
    def redshift(self) -> float:
        """``Header/Redshift`` (0 if absent)."""
        return float(self.header.get("Redshift", 0.0))

    @property
    def dimension(self) -> int:
        """``Header/Dimension`` if present, else 3."""
        return int(self.header.get("Dimension", 3))

    @property
    def boxsize(self) -> np.ndarray:
        """The three box sides: ``/Parameters/BoxSize`` if it has three entries, otherwise
        the header ``BoxSize`` (scalar repeated, or SWIFT's [3]).  Zeros: isolated."""
        p = np.atleast_1d(np.asarray(self.parameters.get("BoxSize", 0.0), dtype=np.float64))
        if p.size == 3:
            return p
        h = np.atleast_1d(np.asarray(self.header.get("BoxSize", 0.0), dtype=np.float64))
        return h if h.size == 3 else np.full(3, h[0])

    @property
    def periodic(self) -> bool:
        """True if BoxSize != 0."""
        return bool(np.any(self.boxsize > 0))

    def types_present(self) -> List[int]:
        """Particle types with at least one particle."""
        return [t for t, n in enumerate(self.npart) if n > 0]

    def __repr__(self) -> str:
        counts = ", ".join(f"PartType{t}: {self.npart[t]}" for t in self.types_present())
        return (f"<Snapshot {self.files[0]!r} ({self.num_files} file(s)), t = {self.time:g}, "
                f"{counts}>")


def read_snapshot(path: str) -> Snapshot:
    """Open the snapshot (or ICs) designated by ``path``; see :func:`find_snapshot_files`."""
    return Snapshot(find_snapshot_files(path))


#: ICs use the same format; alias for readability.
read_ics = read_snapshot


def find_snapshots(output_dir: str, base: str = "snap") -> List[str]:
    """Base paths (``<dir>/<base>_NNN``) of all snapshots in ``output_dir``, sorted by NNN.

    Finds single files ``<base>_NNN.hdf5``, pieces ``<base>_NNN.0.hdf5`` and
    ``snapdir_NNN/<base>_NNN.0.hdf5``; each result can be passed to :func:`read_snapshot`.
    """
    pat = re.compile(rf"^{re.escape(base)}_(\d+)(\.0)?\.hdf5$")
    found: Dict[int, str] = {}
    for p in glob.glob(os.path.join(output_dir, f"{base}_*.hdf5")) + glob.glob(
            os.path.join(output_dir, "snapdir_*", f"{base}_*.0.hdf5")):
        m = pat.match(os.path.basename(p))
        if m:
            num = int(m.group(1))
            found.setdefault(num, os.path.join(output_dir, f"{base}_{m.group(1)}"))
    return [found[k] for k in sorted(found)]
