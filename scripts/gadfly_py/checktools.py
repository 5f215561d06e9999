"""Shared plumbing for the validation checkers (scripts/check_sod.py, check_sedov.py, check_kh.py).

* :func:`find_icinfo` – the IC generator parameters (``/ICInfo``, ics/gadfly_ics) of a
  snapshot: from the snapshot itself, an explicit IC path, or ``/Parameters/InitCondFile``.
* :func:`gas_state` – positions, velocities, masses, density, u and pressure of the gas.
* :func:`parse_assert` / :class:`CheckResult` – tolerance checks ``KEY<=VALUE`` etc.
"""

from __future__ import annotations

import math
import operator
import os
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .snapshot import Snapshot, find_snapshot_files, read_snapshot

__all__ = ["find_icinfo", "resolve_gamma", "gas_state", "parse_assert", "CheckResult",
           "format_table"]

_OPS = {"<=": operator.le, ">=": operator.ge, "<": operator.lt, ">": operator.gt,
        "==": operator.eq}
_ASSERT = re.compile(r"^\s*(?P<key>[A-Za-z_][\w.]*)\s*(?P<op><=|>=|==|<|>)\s*(?P<val>\S+)\s*$")


def find_icinfo(snap: Snapshot, ics: Optional[str] = None) -> Dict[str, object]:
    """The ``/ICInfo`` attributes for ``snap``.

    Order: ``ics`` (a path to the IC file) if given; the snapshot's own ``/ICInfo`` (ICs,
    synthetic snapshots); else ``/Parameters/InitCondFile`` resolved relative to the current
    directory and to the snapshot's directory.  Returns {} if none is found.
    """
    if ics:
        return dict(read_snapshot(ics).icinfo)
    if snap.icinfo:
        return dict(snap.icinfo)
    name = snap.parameters.get("InitCondFile")
    if isinstance(name, str) and name:
        here = os.path.dirname(os.path.abspath(snap.files[0]))
        for cand in (name, os.path.join(here, name), os.path.join(here, "..", name)):
            try:
                return dict(read_snapshot(cand).icinfo)
            except (FileNotFoundError, OSError, ValueError):
                continue
    return {}


def resolve_gamma(snap: Snapshot, info: Dict[str, object], gamma: Optional[float]) -> float:
    """gamma: explicit value, else ICInfo ``Gamma``, else /Parameters/GammaAdiabatic, else 5/3."""
    if gamma is not None:
        return float(gamma)
    if "Gamma" in info:
        return float(info["Gamma"])
    if "GammaAdiabatic" in snap.parameters:
        return float(snap.parameters["GammaAdiabatic"])
    return 5.0 / 3.0


def gas_state(snap: Snapshot, gamma: float) -> Dict[str, np.ndarray]:
    """Gas arrays: ``pos``, ``vel`` (N, 3), ``mass``, ``rho``, ``u``, ``P`` and ``h`` (or None).

    ``P`` is the ``Pressure`` dataset if present, else (gamma - 1) rho u.  The density must
    be in the file (``Density``: snapshots; ICs have none).
    """
    g = snap.gas
    if g.n == 0:
        raise ValueError(f"{snap.files[0]}: no gas particles")
    if "Density" not in g:
        raise ValueError(f"{snap.files[0]}: no PartType0/Density (an IC file?)")
    rho = np.asarray(g["Density"], dtype=np.float64)
    u = np.asarray(g["InternalEnergy"], dtype=np.float64)
    P = np.asarray(g["Pressure"], dtype=np.float64) if "Pressure" in g else (gamma - 1.0) * rho * u
    return {"pos": np.asarray(g["Coordinates"], dtype=np.float64),
            "vel": np.asarray(g["Velocities"], dtype=np.float64),
            "mass": np.asarray(g["Masses"], dtype=np.float64), "rho": rho, "u": u, "P": P,
            "h": np.asarray(g["SmoothingLength"], dtype=np.float64)
            if "SmoothingLength" in g else None}


def parse_assert(text: str) -> Tuple[str, str, float]:
    """Parse ``KEY<=VALUE`` (also >=, <, >, ==) into (key, op, value)."""
    m = _ASSERT.match(text)
    if not m:
        raise ValueError(f"bad assertion {text!r}; expected KEY<=VALUE (or >=, <, >, ==)")
    return m.group("key"), m.group("op"), float(m.group("val"))


@dataclass
class CheckResult:
    """Outcome of a checker: ``measured`` values, ``checks`` run and ``failures``; optional
    ``series`` (column name -> array, e.g. t and M of a time series) printed by report."""

    measured: Dict[str, object] = field(default_factory=dict)
    checks: List[str] = field(default_factory=list)
    failures: List[str] = field(default_factory=list)
    series: Dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        """True when no check failed."""
        return not self.failures

    def require(self, key: str, op: str, limit: float, label: Optional[str] = None) -> bool:
        """Check ``measured[key] op limit``; NaN or a missing key fails.  Returns the outcome."""
        text = f"{label or key} {op} {limit:g}"
        self.checks.append(text)
        value = self.measured.get(key)
        try:
            v = float(value)
        except (TypeError, ValueError):
            self.failures.append(f"{text}: {key} not measured")
            return False
        if math.isnan(v) or not _OPS[op](v, limit):
            self.failures.append(f"{text}: measured {key} = {v:.6g}")
            return False
        return True

    def apply_asserts(self, asserts: Sequence[str]) -> None:
        """Apply generic ``--assert KEY<=VALUE`` options."""
        for a in asserts or ():
            key, op, val = parse_assert(a)
            if key not in self.measured:
                self.checks.append(a)
                known = ", ".join(k for k, v in self.measured.items() if _scalar(v))
                self.failures.append(f"{a}: unknown key {key!r}; known: {known}")
                continue
            self.require(key, op, val, label=key)

    def report(self, title: str) -> str:
        """Table of the measured scalars followed by the check results."""
        lines = [title]
        if self.series:
            names = list(self.series)
            lines.append("  " + "".join(f"{n:>12}" for n in names))
            for row in zip(*(self.series[n] for n in names)):
                lines.append("  " + "".join(f"{v:12.5g}" for v in row))
        lines.append(format_table(self.measured))
        for c in self.checks:
            bad = [f for f in self.failures if f.startswith(c)]
            lines.append(f"  {'FAIL' if bad else 'ok  '}  {bad[0] if bad else c}")
        for f in self.failures:  # failures without a matching check line
            if not any(f.startswith(c) for c in self.checks):
                lines.append(f"  FAIL  {f}")
        lines.append("PASSED" if self.passed else f"FAILED ({len(self.failures)} check(s))")
        return "\n".join(lines)


def _scalar(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def format_table(values: Dict[str, object]) -> str:
    """Two-column ``key  value`` table of the scalar entries of ``values``."""
    keys = [k for k, v in values.items() if _scalar(v) or isinstance(v, str)]
    if not keys:
        return ""
    w = max(len(k) for k in keys)
    out = []
    for k in keys:
        v = values[k]
        out.append(f"  {k:<{w}}  {v:.6g}" if _scalar(v) else f"  {k:<{w}}  {v}")
    return "\n".join(out)


def snapshot_list(path: str, base: str = "snap") -> List[str]:
    """Snapshots designated by ``path``: a directory of outputs (all ``<base>_NNN``) or one."""
    from .snapshot import find_snapshots
    if os.path.isdir(path):
        found = find_snapshots(path, base)
        if found:
            return found
        try:  # a snapdir_NNN directory
            find_snapshot_files(path)
            return [path]
        except (FileNotFoundError, ValueError):
            raise FileNotFoundError(f"{path}: no {base}_NNN snapshots") from None
    return [path]
