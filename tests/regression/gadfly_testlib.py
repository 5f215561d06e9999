"""Shared helpers of the regression and format drivers (tests/regression, tests/formats).

Every driver is started by ctest with the same core arguments::

    --gadfly PATH            the gadfly executable ($<TARGET_FILE:gadfly>)
    --mpiexec "CMD FLAG"     the launcher and its process-count flag (GADFLY_MPIEXEC), one word list
    --mpiexec-flags "..."    extra launcher flags (GADFLY_MPIEXEC_FLAGS), one word list
    --source-dir PATH        the repository root (for ics/ and scripts/)
    --workdir PATH           where the run writes (under the ctest binary dir, never the sources)

Drivers collect their assertions in a :class:`Checker`, print one line per measured figure (so
``ctest -V`` shows the numbers) and exit non-zero if any check failed.
"""

from __future__ import annotations

import argparse
import os
import shlex
import shutil
import subprocess
import sys
from typing import Dict, Iterable, List, Optional, Sequence, Union

import numpy as np


def common_parser(description: str) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--gadfly", required=True, help="path of the gadfly executable")
    p.add_argument("--mpiexec", required=True,
                   help="MPI launcher and its process-count flag, e.g. 'mpiexec -n'")
    p.add_argument("--mpiexec-flags", default="",
                   help="extra launcher flags, e.g. '--oversubscribe --allow-run-as-root'")
    p.add_argument("--source-dir", required=True, help="repository root")
    p.add_argument("--workdir", required=True, help="directory the test writes into")
    return p


def add_param_option(p: argparse.ArgumentParser) -> None:
    """--param KEY=VALUE (repeatable): extra parameter-file lines, read by :func:`extra_params`."""
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                   help="an extra parameter-file line (repeatable), e.g. MfmEntropicSwitch=2")


def extra_params(p: argparse.ArgumentParser, args: argparse.Namespace) -> Dict[str, str]:
    """The --param lines as a dict (later ones win); a malformed one is a usage error."""
    out: Dict[str, str] = {}
    for item in args.param:
        key, sep, value = item.partition("=")
        if not sep or not key:
            p.error(f"--param {item!r}: expected KEY=VALUE")
        out[key] = value
    return out


def setup_paths(source_dir: str) -> None:
    """Make gadfly_ics (ics/) and gadfly_py (scripts/) importable."""
    for sub in ("ics", "scripts"):
        path = os.path.join(source_dir, sub)
        if path not in sys.path:
            sys.path.insert(0, path)


def fresh_dir(path: str) -> str:
    """Create ``path`` empty (removing an earlier run's files) and return its absolute path."""
    path = os.path.abspath(path)
    if os.path.exists(path):
        shutil.rmtree(path)
    os.makedirs(path)
    return path


class Runner:
    """Runs gadfly under the MPI launcher given on the command line."""

    def __init__(self, args: argparse.Namespace):
        self.gadfly = os.path.abspath(args.gadfly)
        self.mpiexec = shlex.split(args.mpiexec)
        self.flags = shlex.split(args.mpiexec_flags)

    def command(self, np_: int, gadfly_args: Sequence[str]) -> List[str]:
        return [*self.mpiexec, str(np_), *self.flags, self.gadfly, *gadfly_args]

    def run(self, np_: int, gadfly_args: Sequence[str], cwd: str, timeout: float = 300,
            log: Optional[str] = None) -> subprocess.CompletedProcess:
        """Run and return the CompletedProcess (stdout, stderr as text); optionally save a log."""
        cmd = self.command(np_, gadfly_args)
        env = dict(os.environ)
        # Open MPI: when a rank exits non-zero, mpirun waits odls_base_sigkill_timeout (1 s by
        # default) before it cleans up, which made each bad-input run take 1.4-2.5 s instead of
        # 0.35 s. gadfly's ranks all exit on their own after MPI_Finalize, so nothing is lost.
        env.setdefault("OMPI_MCA_odls_base_sigkill_timeout", "0")
        r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout,
                           env=env)
        if log:
            with open(log, "w") as f:
                f.write("$ " + " ".join(shlex.quote(c) for c in cmd) + "\n")
                f.write(f"exit status {r.returncode}\n--- stdout\n{r.stdout}\n--- stderr\n{r.stderr}")
        return r

    def run_ok(self, np_: int, gadfly_args: Sequence[str], cwd: str, timeout: float = 300,
               log: Optional[str] = None) -> subprocess.CompletedProcess:
        """Run and raise SystemExit with the output if gadfly did not exit 0."""
        r = self.run(np_, gadfly_args, cwd, timeout, log)
        if r.returncode != 0:
            print(f"FAIL: gadfly on {np_} rank(s) exited with {r.returncode}")
            print("--- stdout (tail)\n" + "\n".join(r.stdout.splitlines()[-30:]))
            print("--- stderr\n" + r.stderr)
            raise SystemExit(1)
        return r


ParamValue = Union[str, int, float, Sequence[float]]


def write_params(path: str, values: Dict[str, ParamValue]) -> str:
    """Write a GADGET-style parameter file, one ``Key value`` per line; return the path."""
    with open(path, "w") as f:
        for key, value in values.items():
            if isinstance(value, (list, tuple, np.ndarray)):
                value = " ".join(repr(float(v)) for v in value)
            elif isinstance(value, float):
                value = repr(value)
            f.write(f"{key:<24} {value}\n")
    return path


def base_params(ic: str, output_dir: str, **extra: ParamValue) -> Dict[str, ParamValue]:
    """Parameters of a density-only run at t = 0 (TimeMax = TimeBegin), plus ``extra``."""
    p: Dict[str, ParamValue] = {
        "InitCondFile": ic,
        "OutputDir": output_dir,
        "SnapshotFileBase": "snapshot",
        "TimeBegin": 0.0,
        "TimeMax": 0.0,
        "TimeOfFirstSnapshot": 0.0,
        "TimeBetSnapshot": 1.0,
        "DesNumNgb": 32,
        "MaxNumNgbDeviation": 0.05,
    }
    p.update(extra)
    return p


def sorted_by_id(ids: np.ndarray, *arrays: np.ndarray):
    """Sort ``ids`` and every array by ID; return (ids, arrays...)."""
    order = np.argsort(ids, kind="stable")
    return (ids[order],) + tuple(a[order] for a in arrays)


def max_rel_diff(a: np.ndarray, b: np.ndarray) -> float:
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    if a.size == 0:
        return 0.0
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


class Checker:
    """Collects named checks; prints each (with its figures) and a final verdict."""

    def __init__(self, name: str):
        self.name = name
        self.failures: List[str] = []
        self.count = 0

    def check(self, ok: bool, what: str) -> bool:
        self.count += 1
        ok = bool(ok)
        print(f"  [{'ok' if ok else 'FAIL'}] {what}")
        if not ok:
            self.failures.append(what)
        return ok

    def figure(self, what: str) -> None:
        print(f"  measured: {what}")

    def finish(self) -> None:
        if self.failures:
            print(f"{self.name}: {len(self.failures)} of {self.count} checks FAILED:")
            for f in self.failures:
                print(f"  - {f}")
            raise SystemExit(1)
        print(f"{self.name}: all {self.count} checks passed")
        raise SystemExit(0)


def data_lines(path: str) -> List[str]:
    """Lines of a log file that are not comments or blank."""
    with open(path) as f:
        return [l for l in f.read().splitlines() if l.strip() and not l.startswith("#")]


def list_tree(path: str) -> Dict[str, bytes]:
    """Every file below ``path`` (hidden ones included) mapped to its content."""
    out: Dict[str, bytes] = {}
    for root, dirs, files in os.walk(path):
        for name in dirs + files:
            full = os.path.join(root, name)
            rel = os.path.relpath(full, path)
            if os.path.isfile(full):
                with open(full, "rb") as f:
                    out[rel] = f.read()
            else:
                out[rel + "/"] = b""
    return out


def iter_snapshot_times(paths: Iterable[str]) -> List[float]:
    import h5py
    times = []
    for p in paths:
        with h5py.File(p, "r") as f:
            times.append(float(f["Header"].attrs["Time"]))
    return times
