"""Write :class:`~gadfly_ics.ictypes.ICs` as GADGET's legacy binary formats 1 and 2.

These are the ``ICFormat 1`` and ``ICFormat 2`` files of GADGET-2/GADGET-4 (GADGET-2 user
guide, sections 6.3 and 6.4; docs/snapshot-format.md "Initial conditions"), which gadfly reads
as an alternative to HDF5 (``ICFormat 3``):

* **Format 1**: unformatted Fortran records, each a 4-byte length, the data, and the length
  again. First the header, then the blocks ``POS`` (3 values per particle), ``VEL`` (3),
  ``ID`` (1 integer), ``MASS`` (1 value per particle of the types whose header mass is 0),
  ``U`` (gas), and with ``hsml=True`` also ``RHO`` and ``HSML`` (gas), as in a GADGET snapshot.
  Within a block the particles are ordered by type, 0 to 5; a block without particles is
  not written.
* **Format 2**: the same, each block (the header too) preceded by an 8-byte record holding its
  4-character label (``"HEAD"``, ``"POS "``, ...) and the size of the next record plus 8.

The header is GADGET-2's 256 bytes (``header="gadget2"``, the default: what MUSIC, N-GenIC and
GADGET-2 write) or GADGET-4's default 192 bytes (``header="gadget4"``: 64-bit counts and no
flags). Velocities are written as the ICs hold them (GADGET's ``v_pec / sqrt(a)`` in comoving
ICs), coordinates and IDs as :func:`gadfly_ics.write_ics` writes them (IDs 1..N in type
order), so an HDF5 and a binary file of the same ICs load into the same particles.

File names follow GADGET: one file is ``<base>`` exactly (no suffix), a set of ``K`` files is
``<base>.0`` ... ``<base>.<K-1>``, each with its own ``npart`` and the same totals. Each file
is written under a temporary name and renamed when complete.
"""

from __future__ import annotations

import os
import struct
from typing import Dict, List, Optional

import numpy as np

from .ictypes import ICs, NTYPES
from .writer import _split_counts, assign_ids, estimate_hsml

#: Byte-order prefixes accepted by ``byteorder``.
BYTEORDERS = {"little": "<", "big": ">", "native": "="}


def binary_paths(base: str, num_files: int = 1) -> List[str]:
    """GADGET's names for ``num_files`` binary files: ``<base>`` or ``<base>.<k>``."""
    if num_files < 1:
        raise ValueError("num_files must be >= 1")
    return [base] if num_files == 1 else [f"{base}.{k}" for k in range(num_files)]


def _uniform_masses(ics: ICs) -> np.ndarray:
    """GADGET's ``massarr``: the mass of each type whose particles all have one mass, else 0."""
    table = np.zeros(NTYPES)
    for t, f in ics.particles.items():
        m = f["Masses"]
        if len(m) and np.all(m == m[0]) and m[0] > 0:
            table[t] = float(m[0])
    return table


def _header(bo: str, kind: str, this: np.ndarray, total: np.ndarray, mass: np.ndarray,
            time: float, redshift: float, box: float, num_files: int,
            cosmo: Dict[str, float]) -> bytes:
    """The header record's data: GADGET-2's 256 bytes or GADGET-4's 192 bytes."""
    if kind == "gadget4":
        return struct.pack(bo + "6q6q6d3di4x2q", *[int(n) for n in this],
                           *[int(n) for n in total], *[float(m) for m in mass], time, redshift,
                           box, num_files, 0, 0)
    if np.any(this > np.iinfo(np.int32).max):
        raise ValueError("more than 2^31-1 particles of one type in one file: use num_files")
    low = [int(n) & 0xFFFFFFFF for n in total]
    high = [int(n) >> 32 for n in total]
    data = struct.pack(bo + "6i6d2d2i6I2i4d2i6Ii", *[int(n) for n in this],
                       *[float(m) for m in mass], time, redshift,
                       0, 0,  # flag_sfr, flag_feedback
                       *low,
                       0, num_files,  # flag_cooling, num_files
                       box, cosmo.get("Omega0", 0.0), cosmo.get("OmegaLambda", 0.0),
                       cosmo.get("HubbleParam", 0.0),
                       0, 0,  # flag_stellarage, flag_metals
                       *high,
                       0)  # flag_entropy_instead_u: gas carries u
    return data + bytes(256 - len(data))


def _record(bo: str, fmt: int, label: str, data: bytes) -> bytes:
    """One block: [label record (format 2)] + Fortran record of ``data``."""
    if len(data) > 0xFFFFFFFF:
        raise ValueError(f"block {label.strip()} of {len(data)} bytes does not fit a 4-byte "
                         "record marker: use more files")
    marker = struct.pack(bo + "I", len(data))
    out = b""
    if fmt == 2:
        out = struct.pack(bo + "I4sII", 8, label.encode("ascii"), len(data) + 8, 8)
    return out + marker + data + marker


def write_gadget_binary(ics: ICs, base: str, fmt: int = 1, num_files: int = 1,
                        float_bytes: int = 8, id_bytes: Optional[int] = None,
                        mass_table: bool = True, hsml: bool = False,
                        hsml_ngb: Optional[float] = None, header: str = "gadget2",
                        byteorder: str = "native") -> List[str]:
    """Write ``ics`` as GADGET binary format ``fmt`` (1 or 2); returns the paths written.

    Parameters
    ----------
    ics:
        The initial conditions (validated first).
    base:
        ``<base>`` for one file, ``<base>.<k>`` for ``num_files > 1`` (GADGET naming).
    fmt:
        1 (Fortran records) or 2 (records with 4-character block labels).
    num_files:
        Number of files; the particles of each type are split into contiguous chunks, as
        :func:`gadfly_ics.write_ics` does.
    float_bytes:
        4 (float) or 8 (double, default: the values of the ICs unchanged).
    id_bytes:
        4 or 8; default 4 (GADGET's default) when every ID fits in 32 bits, else 8.
    mass_table:
        True (default): a type whose particles all have one mass gets it in the header's
        ``massarr`` and no entry in ``MASS`` (GADGET's convention); False: all masses in MASS.
    hsml:
        Also write gas ``RHO`` (the intended density) and ``HSML`` (support radius H estimated
        by :func:`gadfly_ics.writer.estimate_hsml`).
    header:
        ``"gadget2"`` (256 bytes, default) or ``"gadget4"`` (192 bytes).
    byteorder:
        ``"native"`` (default), ``"little"`` or ``"big"``.
    """
    if fmt not in (1, 2):
        raise ValueError(f"GADGET binary format must be 1 or 2, got {fmt!r}")
    if float_bytes not in (4, 8):
        raise ValueError("float_bytes must be 4 or 8")
    if header not in ("gadget2", "gadget4"):
        raise ValueError(f"header must be 'gadget2' or 'gadget4', got {header!r}")
    if byteorder not in BYTEORDERS:
        raise ValueError(f"byteorder must be one of {sorted(BYTEORDERS)}")
    ics.validate()
    bo = BYTEORDERS[byteorder]
    total = ics.npart()
    ids = assign_ids(total)
    if id_bytes is None:
        id_bytes = 4 if int(total.sum()) < 2 ** 32 else 8
    if id_bytes not in (4, 8):
        raise ValueError("id_bytes must be 4 or 8")
    if id_bytes == 4 and int(total.sum()) >= 2 ** 32:
        raise ValueError("more than 2^32-1 particles: use id_bytes=8")
    ftype = np.dtype(f"{bo}f{float_bytes}")
    itype = np.dtype(f"{bo}u{id_bytes}")
    massarr = _uniform_masses(ics) if mass_table else np.zeros(NTYPES)
    gas = ics.particles.get(0, {})
    extra: Dict[str, np.ndarray] = {}
    if hsml and len(gas.get("Coordinates", [])):
        extra["HSML"] = estimate_hsml(ics, hsml_ngb)
        extra["RHO"] = gas["_density"]
    info = ics.info
    cosmo = {k: float(info[k]) for k in ("Omega0", "OmegaLambda", "HubbleParam") if k in info}
    redshift = float(info.get("Redshift", 0.0))
    chunks = {t: np.concatenate([[0], np.cumsum(_split_counts(int(total[t]), num_files))])
              for t in range(NTYPES)}
    paths = binary_paths(base, num_files)
    for k, path in enumerate(paths):
        this = np.array([chunks[t][k + 1] - chunks[t][k] for t in range(NTYPES)], dtype=np.int64)
        sl = {t: slice(int(chunks[t][k]), int(chunks[t][k + 1])) for t in range(NTYPES)}
        present = [t for t in range(NTYPES) if this[t] > 0]

        def cat(name: str, types, dtype) -> bytes:
            parts = [np.asarray(ics.particles[t][name][sl[t]]).astype(dtype) for t in types]
            return b"".join(p.tobytes() for p in parts)

        out = [_record(bo, fmt, "HEAD", _header(bo, header, this, total, massarr, float(ics.time),
                                                redshift, ics.boxsize_scalar, num_files, cosmo))]
        blocks = [("POS ", cat("Coordinates", present, ftype)),
                  ("VEL ", cat("Velocities", present, ftype)),
                  ("ID  ", b"".join(ids[t][sl[t]].astype(itype).tobytes() for t in present)),
                  ("MASS", cat("Masses", [t for t in present if massarr[t] == 0], ftype))]
        if this[0] > 0:
            blocks.append(("U   ", cat("InternalEnergy", [0], ftype)))
            for label in ("RHO ", "HSML"):
                if label.strip() in extra:
                    blocks.append((label, extra[label.strip()][sl[0]].astype(ftype).tobytes()))
        tmp = path + ".tmp"
        with open(tmp, "wb") as f:
            f.write(out[0])
            for label, data in blocks:
                if data:  # GADGET writes no block without particles
                    f.write(_record(bo, fmt, label, data))
        os.replace(tmp, path)
    return paths
