"""The Layzer-Irvine energy budget of a comoving run (``scripts/layzer_irvine.py`` is its CLI).

For peculiar kinetic energy K, thermal energy U (gamma-law gas) and peculiar potential energy W,
all physical, the cosmic energy equation (Layzer 1963; Irvine 1961) reads

    d(K + U + W)/dt + H [2 K + W + 3 (gamma - 1) U] = dS/dt,

S the energy that non-conservative terms add (the entropy switch, energy floors). With da = a H
dt it integrates exactly to

    a E(a) - a0 E(a0) = -int_{a0}^{a} [K + (3 gamma - 4) U] da' + int_{a0}^{a} a' dS,

E = K + U + W: the potential energy drops out of the integrand, so its lattice part (C / a for
particles at rest on a lattice) is carried exactly. :func:`budget` integrates K and U over a
with the trapezoid rule on the statistics entries (TimeBetStatistics) and gives the residual

    R(a) = a E - a0 E0 + int [K + (3 gamma - 4) U] da - int a dS

with two scales: a |W_s(a)|, W_s = W(a) - a0 W(a0) / a the potential energy that structure
added to the initial one (the lattice's own energy is no scale of the dynamics), and
int K da. :func:`read_sources` takes S from a log's ENTROPY SWITCH, FLOOR and SYNC FLOOR lines
(each step's change at the a of its progress line).
"""

from __future__ import annotations

import re
import sys

import numpy as np

STEP = re.compile(r"^Step\s+(\d+)\s+a=(\S+)")
SWITCH = re.compile(r"^ENTROPY SWITCH step (\d+): .* energy changed by (\S+) \(run")
SOURCE = re.compile(r"^(?:SYNC FLOOR|FLOOR): .*energy added (\S+?)(?:\s|$)")


def read_energy(path: str) -> dict:
    """Columns of energy.txt by name."""
    with open(path) as f:
        names = f.readline().lstrip("#").split()
    data = np.loadtxt(path, ndmin=2)
    if data.shape[1] != len(names):
        sys.exit(f"{path}: {data.shape[1]} columns, the header names {len(names)}")
    return {n: data[:, k] for k, n in enumerate(names)}


def read_sources(path: str) -> np.ndarray:
    """(a, energy added) of every non-conservative change the log reports."""
    out, pending = [], []
    switch_by_step, a_of_step = {}, {}
    with open(path, errors="replace") as f:
        for line in f:
            m = STEP.match(line)
            if m:
                a = float(m.group(2))
                a_of_step[int(m.group(1))] = a
                # Floors are logged in finish_step, before the step's progress line.
                out.extend((a, e) for e in pending)
                pending = []
                continue
            m = SWITCH.match(line)
            if m:
                switch_by_step[int(m.group(1))] = float(m.group(2))
                continue
            m = SOURCE.match(line)
            if m and "run total" not in line:
                pending.append(float(m.group(1)))
    for step, e in switch_by_step.items():
        if step in a_of_step:
            out.append((a_of_step[step], e))
    return np.array(sorted(out)) if out else np.zeros((0, 2))


def budget(e: dict, gamma: float, sources: np.ndarray) -> dict:
    """Residual of the integrated Layzer-Irvine equation at every statistics entry."""
    a = e["time"]
    K, U, W = e["E_kinetic"], e["E_thermal"], e["E_potential"]
    E = K + U + W
    integrand = K + (3 * gamma - 4) * U
    integral = np.concatenate(([0.0], np.cumsum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(a))))
    added = np.zeros_like(a)
    if len(sources):
        for k, ak in enumerate(a):
            sel = sources[:, 0] <= ak * (1 + 1e-12)
            added[k] = np.sum(sources[sel, 0] * sources[sel, 1])
    R = a * E - a[0] * E[0] + integral - added
    structure = W - a[0] * W[0] / a
    return {"a": a, "R": R, "aW": a * np.abs(structure), "intK": integral, "added": added,
            "K": K, "U": U, "W": W}
