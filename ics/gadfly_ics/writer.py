"""Write :class:`~gadfly_ics.ictypes.ICs` to GADGET-flavour or SWIFT-flavour HDF5 files.

GADGET flavour (default; docs/formats.md 1.9 "GADGET profile"):

* ``Header`` attributes: ``NumPart_ThisFile`` uint32[6], ``NumPart_Total`` uint32[6] (low
  32 bits), ``NumPart_Total_HighWord`` uint32[6], ``MassTable`` double[6] (zeros),
  ``Time``/``Redshift`` double scalars, scalar ``BoxSize`` (largest side, 0 if isolated),
  ``NumFilesPerSnapshot`` int32 scalar, ``Omega0``/``OmegaLambda``/``OmegaBaryon`` = 0,
  ``Flag_Sfr``, ``Flag_Cooling``, ``Flag_StellarAge``, ``Flag_Metals``, ``Flag_Feedback``,
  ``Flag_DoublePrecision`` (1), ``Flag_IC_Info`` (0) int32 scalars, ``Flag_Entropy_ICs``
  uint32[6] (zeros: gas carries u), and ``Dimension`` int32 scalar.
  ``HubbleParam`` is deliberately not written: pynbody would take its presence for a
  cosmological file (formats.md 1.6).
* For a non-cubic box, root group ``/Parameters`` with attribute ``BoxSize`` double[3]
  (docs/DESIGN.md 10).

SWIFT flavour (``flavour="swift"``, formats.md 1.3 SWIFT column / 1.7): header arrays of
length 7 (``NumPart_ThisFile`` int64[7], ``NumPart_Total``/``_HighWord`` uint32[7],
``MassTable`` double[7], ``Flag_Entropy_ICs`` uint32[7]), ``BoxSize`` double[3], ``Time``,
``Redshift`` double[1], ``NumFilesPerSnapshot`` and ``Dimension`` int32[1].  No
``Header/Code`` attribute and no ``/Parameters`` group: a half-SWIFT file must not claim
to be SWIFT (formats.md 1.9).

Both flavours: ``PartTypeN`` groups only for types present in the file, with
``Coordinates`` (N,3) float64, ``Velocities`` (N,3) float64, ``ParticleIDs`` uint64 (unique
over all types, 1..N in type order), ``Masses`` float64, gas ``InternalEnergy`` float64,
optional gas ``SmoothingLength`` (kernel support radius H, GADGET convention), and a
``/ICInfo`` group with the generator's parameters.

Multi-file ICs (``num_files > 1``) are named ``<base>.<k>.hdf5`` (formats.md 1.1); every file
carries the full header with its own ``NumPart_ThisFile``.  Each file is written under a
temporary name and renamed when complete (DESIGN.md 10).
"""

from __future__ import annotations

import math
import os
from typing import Dict, List, Optional

import h5py
import numpy as np

from .ictypes import ICs, NTYPES

#: Volume of the unit D-ball, numerics.md 0.2.
_V_D = {1: 2.0, 2: math.pi, 3: 4.0 * math.pi / 3.0}
#: Default neighbour numbers for the smoothing-length estimate (cubic spline; numerics.md 0.1).
DEFAULT_NGB = {1: 4.0, 2: 16.0, 3: 32.0}


def strip_hdf5(base: str) -> str:
    """Remove a trailing ``.hdf5`` from an output name (GADGET ``InitCondFile`` style)."""
    return base[:-5] if base.endswith(".hdf5") else base


def output_paths(base: str, num_files: int = 1) -> List[str]:
    """File names for ``num_files`` files: ``<base>.hdf5`` or ``<base>.<k>.hdf5``."""
    base = strip_hdf5(base)
    if num_files < 1:
        raise ValueError("num_files must be >= 1")
    if num_files == 1:
        return [base + ".hdf5"]
    return [f"{base}.{k}.hdf5" for k in range(num_files)]


def assign_ids(npart: np.ndarray) -> Dict[int, np.ndarray]:
    """Unique uint64 particle IDs 1..N, consecutive in type order."""
    ids, start = {}, 1
    for t in range(NTYPES):
        n = int(npart[t])
        if n:
            ids[t] = np.arange(start, start + n, dtype=np.uint64)
            start += n
    return ids


def hsml_factor(dim: int, ngb: Optional[float] = None) -> float:
    """H / dx for a given effective neighbour number: N_ngb = V_D (H/dx)^D (numerics.md 1.2)."""
    ngb = DEFAULT_NGB[dim] if ngb is None else float(ngb)
    return (ngb / _V_D[dim]) ** (1.0 / dim)


def estimate_hsml(ics: ICs, ngb: Optional[float] = None) -> np.ndarray:
    """Kernel support radius H = (H/dx) (m/rho)^(1/D) of the gas from its intended density.

    Uses the generator's private ``_density`` field (exact for lattices, the analytic
    profile otherwise); the code iterates H anyway, this is only a starting guess.
    """
    gas = ics.particles[0]
    if "_density" not in gas:
        raise ValueError("this generator does not provide an intended density for --hsml")
    dx = (gas["Masses"] / gas["_density"]) ** (1.0 / ics.dim)
    return hsml_factor(ics.dim, ngb) * dx


def _fixed_string(s: str) -> np.bytes_:
    """Fixed-length ASCII attribute value (formats.md 1.5 item 2 and 1.8: size >= 1)."""
    b = s.encode("ascii", "replace")
    return np.array(b if b else b" ", dtype=f"S{max(len(b), 1)}")


def _write_attr(obj: h5py.HLObject, key: str, value) -> None:
    """Write one metadata attribute with a GADGET-4-like type (double, int64, string)."""
    if isinstance(value, str):
        obj.attrs[key] = _fixed_string(value)
    elif isinstance(value, (bool, np.bool_)):
        obj.attrs.create(key, int(value), dtype=np.int32)
    elif isinstance(value, (int, np.integer)):
        obj.attrs.create(key, int(value), dtype=np.int64)
    elif isinstance(value, (float, np.floating)):
        obj.attrs.create(key, float(value), dtype=np.float64)
    elif value is None:
        obj.attrs[key] = _fixed_string("None")
    else:
        arr = np.asarray(value)
        if arr.dtype.kind in "US":
            obj.attrs[key] = _fixed_string(" ".join(map(str, arr.ravel())))
        else:
            obj.attrs[key] = arr.astype(np.float64 if arr.dtype.kind == "f" else arr.dtype)


def _split_counts(n: int, k: int) -> np.ndarray:
    """Sizes of ``k`` contiguous chunks of ``n`` items (numpy.array_split rule)."""
    q, r = divmod(n, k)
    return np.array([q + 1 if i < r else q for i in range(k)], dtype=np.int64)


def _header_gadget(h: h5py.Group, ics: ICs, this: np.ndarray, total: np.ndarray,
                   num_files: int) -> None:
    u32 = np.uint32
    if np.any(this > np.iinfo(u32).max):
        raise ValueError("more than 2^32-1 particles of one type in one file: use --num-files")
    h.attrs.create("NumPart_ThisFile", this.astype(u32), dtype=u32)
    h.attrs.create("NumPart_Total", (total & 0xFFFFFFFF).astype(u32), dtype=u32)
    h.attrs.create("NumPart_Total_HighWord", (total >> 32).astype(u32), dtype=u32)
    h.attrs.create("MassTable", np.zeros(NTYPES), dtype=np.float64)
    h.attrs.create("Time", float(ics.time), dtype=np.float64)
    h.attrs.create("Redshift", 0.0, dtype=np.float64)
    h.attrs.create("BoxSize", ics.boxsize_scalar, dtype=np.float64)
    h.attrs.create("NumFilesPerSnapshot", num_files, dtype=np.int32)
    for key in ("Omega0", "OmegaLambda", "OmegaBaryon"):
        h.attrs.create(key, 0.0, dtype=np.float64)
    for key in ("Flag_Sfr", "Flag_Cooling", "Flag_StellarAge", "Flag_Metals", "Flag_Feedback",
                "Flag_IC_Info"):
        h.attrs.create(key, 0, dtype=np.int32)
    h.attrs.create("Flag_DoublePrecision", 1, dtype=np.int32)
    h.attrs.create("Flag_Entropy_ICs", np.zeros(NTYPES, dtype=u32), dtype=u32)
    h.attrs.create("Dimension", ics.dim, dtype=np.int32)


def _header_swift(h: h5py.Group, ics: ICs, this: np.ndarray, total: np.ndarray,
                  num_files: int) -> None:
    u32 = np.uint32
    this7 = np.zeros(7, dtype=np.int64)
    this7[:NTYPES] = this
    tot7 = np.zeros(7, dtype=np.int64)
    tot7[:NTYPES] = total
    h.attrs.create("NumPart_ThisFile", this7, dtype=np.int64)
    h.attrs.create("NumPart_Total", (tot7 & 0xFFFFFFFF).astype(u32), dtype=u32)
    h.attrs.create("NumPart_Total_HighWord", (tot7 >> 32).astype(u32), dtype=u32)
    h.attrs.create("MassTable", np.zeros(7), dtype=np.float64)
    h.attrs.create("Time", [float(ics.time)], dtype=np.float64)
    h.attrs.create("Redshift", [0.0], dtype=np.float64)
    h.attrs.create("BoxSize", ics.box, dtype=np.float64)
    h.attrs.create("NumFilesPerSnapshot", [num_files], dtype=np.int32)
    h.attrs.create("Dimension", [ics.dim], dtype=np.int32)
    h.attrs.create("Flag_Entropy_ICs", np.zeros(7, dtype=u32), dtype=u32)


def write_ics(ics: ICs, base: str, num_files: int = 1, flavour: str = "gadget",
              hsml: bool = False, hsml_ngb: Optional[float] = None) -> List[str]:
    """Write ``ics`` to ``<base>.hdf5`` (or ``<base>.<k>.hdf5``, k < num_files).

    Parameters
    ----------
    ics:
        The initial conditions (validated first).
    base:
        Output name without ``.hdf5`` (a trailing ``.hdf5`` is removed).  It must not
        contain further dots in the file name (formats.md 1.1).
    num_files:
        Number of files; particles of each type are split into contiguous chunks.
    flavour:
        ``"gadget"`` (default profile) or ``"swift"``.
    hsml:
        Also write gas ``SmoothingLength`` estimated by :func:`estimate_hsml`.

    Returns
    -------
    The list of written paths, in file order.
    """
    if flavour not in ("gadget", "swift"):
        raise ValueError(f"unknown flavour {flavour!r}")
    ics.validate()
    base = strip_hdf5(base)
    if "." in os.path.basename(base):
        raise ValueError(f"output base {base!r} contains a dot; GADGET naming forbids that")
    total = ics.npart()
    ids = assign_ids(total)
    extra: Dict[int, Dict[str, np.ndarray]] = {}
    if hsml and 0 in ics.particles:
        extra[0] = {"SmoothingLength": estimate_hsml(ics, hsml_ngb)}
    chunks = {t: np.concatenate([[0], np.cumsum(_split_counts(int(total[t]), num_files))])
              for t in range(NTYPES)}
    paths = output_paths(base, num_files)
    for k, path in enumerate(paths):
        this = np.array([chunks[t][k + 1] - chunks[t][k] for t in range(NTYPES)], dtype=np.int64)
        tmp = path + ".tmp"
        with h5py.File(tmp, "w") as f:
            h = f.create_group("Header")
            if flavour == "gadget":
                _header_gadget(h, ics, this, total, num_files)
                if not ics.cubic:
                    p = f.create_group("Parameters")
                    p.attrs.create("BoxSize", ics.box, dtype=np.float64)
            else:
                _header_swift(h, ics, this, total, num_files)
            for t in range(NTYPES):
                if this[t] == 0:
                    continue
                lo, hi = chunks[t][k], chunks[t][k + 1]
                g = f.create_group(f"PartType{t}")
                fields = ics.particles[t]
                g.create_dataset("Coordinates", data=fields["Coordinates"][lo:hi], dtype=np.float64)
                g.create_dataset("Velocities", data=fields["Velocities"][lo:hi], dtype=np.float64)
                g.create_dataset("ParticleIDs", data=ids[t][lo:hi], dtype=np.uint64)
                g.create_dataset("Masses", data=fields["Masses"][lo:hi], dtype=np.float64)
                for name, arr in fields.items():
                    if name.startswith("_") or name in g:
                        continue
                    g.create_dataset(name, data=arr[lo:hi], dtype=np.float64)
                for name, arr in extra.get(t, {}).items():
                    g.create_dataset(name, data=arr[lo:hi], dtype=np.float64)
            info = f.create_group("ICInfo")
            for key, value in ics.info.items():
                _write_attr(info, key, value)
        os.replace(tmp, path)
    return paths
