"""What the MFM regressions read from a gadfly run beyond what the SPH drivers read.

* :func:`mfm_totals`: the line ``MFM totals: ...`` that the MFM executable prints at the end
  (the safeguard counters of the run and the "largest relative energy error of the flux
  exchange", the per-step energy balance of the pairwise exchange, round-off by design);
* :func:`serious_steps`: the lines ``MFM step N: ...``, printed only in the steps where a
  serious safeguard fired (Riemann fall-back chain, dual energy, u floor, singular matrix);
* :func:`bins_occupied`: the number of occupied time bins of every progress line
  (``bins=lo..hi (n)``);
* :func:`energy_at_outputs`: |E(t) - E(0)| / E(0) from energy.txt at the snapshot times only.
  With the project's exact pairwise exchange (numerics.md 5.4) the conserved variables hold,
  between two sync points, the pair impulses prepaid for the first half of the coming pair
  interval; energy.txt reports the synchronised state (vel_pred, thermal_pred: the conserved
  state minus the prepaid part), which conserves energy only to time-integration accuracy
  (measured 1e-6 to 5e-4, like SPH). A snapshot time ends a timeline segment, where every
  particle is synchronised and nothing is prepaid (src/core/step_phases.cpp): there the total
  energy must equal E(0) to round-off, which is what this function measures;
* :func:`run_figures`: all of the above for one run directory (``gadfly.log`` + ``out/``).
"""

from __future__ import annotations

import os
import re
from typing import Dict, List, Optional

import numpy as np

TOTALS = re.compile(r"^MFM totals: (.*); largest relative energy error of the flux exchange "
                    r"(\S+)\s*$")
STEP_LINE = re.compile(r"^MFM step (\d+): (.*); relative energy error of the flux exchange "
                       r"(\S+)\s*$")
BINS = re.compile(r"^Step\s+(\d+)\s+t=(\S+)\s+dt=\S+\s+active=(\d+)\s+bins=(\d+)\.\.(\d+)\s+"
                  r"\((\d+)\)")


def _key(name: str) -> str:
    name = name.strip().lower()
    name = name.replace("riemann: ", "").replace("(", "_").replace(")", "")
    return re.sub(r"[^a-z0-9_]+", "_", name).strip("_")


def parse_counters(text: str) -> Dict[str, int]:
    """``pairs 123, SPH-like faces 0, ...`` -> {"pairs": 123, "sph_like_faces": 0, ...}."""
    out = {}
    for part in re.split(r"[;,]", text):
        part = part.strip()
        if part.lower().startswith("riemann:"):
            part = part.split(":", 1)[1].strip()
        m = re.match(r"^(.*\S)\s+(\d+)$", part)
        if m:
            out[_key(m.group(1))] = int(m.group(2))
    return out


def mfm_totals(stdout: str) -> Optional[Dict[str, object]]:
    """Counters and the largest exchange energy error of the run, or None (not an MFM run)."""
    for line in stdout.splitlines()[::-1]:
        m = TOTALS.match(line.strip())
        if m:
            c = parse_counters(m.group(1))
            return {"counters": c, "exchange_error": float(m.group(2))}
    return None


def serious_steps(stdout: str) -> List[Dict[str, object]]:
    """One entry per ``MFM step N`` line: step, counters, exchange error of that step."""
    out = []
    for line in stdout.splitlines():
        m = STEP_LINE.match(line.strip())
        if m:
            out.append({"step": int(m.group(1)), "counters": parse_counters(m.group(2)),
                        "exchange_error": float(m.group(3))})
    return out


def bins_occupied(stdout: str) -> List[int]:
    """Number of occupied time bins at every step (progress lines)."""
    out = []
    for line in stdout.splitlines():
        m = BINS.match(line.strip())
        if m:
            out.append(int(m.group(6)))
    return out


def snapshot_times(out: str, base: str = "snap") -> List[float]:
    import h5py
    from gadfly_py.snapshot import find_snapshots
    times = []
    for s in find_snapshots(out, base):
        path = s if os.path.exists(s) else s + ".hdf5"
        if not os.path.exists(path):  # multi-file snapshot: the first file
            path = s + ".0.hdf5"
        with h5py.File(path, "r") as f:
            times.append(float(f["Header"].attrs["Time"]))
    return times


def energy_at_outputs(out: str, base: str = "snap") -> Dict[str, float]:
    """max |E(t_out) - E(0)| / E(0) over the energy.txt rows at snapshot times (module doc),
    and, for comparison, over all rows (the synchronised state between outputs)."""
    e = np.atleast_2d(np.loadtxt(os.path.join(out, "energy.txt"), comments="#"))
    E0 = e[0, 1]
    rel = np.abs(e[:, 1] - E0) / abs(E0)
    times = snapshot_times(out, base)
    sel = np.zeros(len(e), bool)
    for t in times:
        sel |= np.abs(e[:, 0] - t) <= 1e-12 * max(1.0, abs(t))
    return {"energy_output": float(np.max(rel[sel])) if np.any(sel) else float("nan"),
            "energy_output_rows": int(np.count_nonzero(sel)),
            "energy_output_times": [float(t) for t in e[sel, 0]],
            "energy_history": float(np.max(rel))}


def read_stdout(log: str) -> str:
    """The stdout part of a gadfly.log written by gadfly_testlib.Runner.run."""
    with open(log) as f:
        text = f.read()
    if "--- stdout\n" in text:
        text = text.split("--- stdout\n", 1)[1]
    return text.split("\n--- stderr", 1)[0]


def run_figures(run_dir: str) -> Dict[str, object]:
    """Everything of this module for one run directory (gadfly.log and out/)."""
    stdout = read_stdout(os.path.join(run_dir, "gadfly.log"))
    tot = mfm_totals(stdout)
    steps = serious_steps(stdout)
    bins = bins_occupied(stdout)
    fig: Dict[str, object] = {
        "mfm": tot is not None,
        "exchange_error": tot["exchange_error"] if tot else float("nan"),
        "counters": tot["counters"] if tot else {},
        "serious_steps": len(steps),
        "serious_step_max_exchange_error": max((s["exchange_error"] for s in steps),
                                               default=0.0),
        "steps": len(bins),
        "max_bins": max(bins) if bins else 0,
    }
    # The per-step error is printed only for flagged steps; if the run's maximum is larger
    # than theirs, it came from a step without a serious safeguard.
    fig["exchange_error_unflagged"] = (
        tot["exchange_error"] if tot and tot["exchange_error"] >
        fig["serious_step_max_exchange_error"] else 0.0)
    # Steps whose exchange may legitimately miss round-off: those where the dual-energy switch
    # or the u floor (numerics.md 4.11: "breaks exact energy conservation locally") fired.
    clean = [s["exchange_error"] for s in steps
             if not s["counters"].get("dual_energy") and not s["counters"].get("u_floor")]
    fig["exchange_error_clean"] = max(clean + [fig["exchange_error_unflagged"]])
    fig["energy_safeguard_steps"] = len(steps) - len(clean)
    fig["flagged_steps"] = [s["step"] for s in steps][:50]
    out = os.path.join(run_dir, "out")
    if os.path.exists(os.path.join(out, "energy.txt")):
        fig.update(energy_at_outputs(out))
    return fig
