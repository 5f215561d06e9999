#!/usr/bin/env python3
"""Regression 5: bad input stops gadfly cleanly, with one message, before writing anything.

Table-driven: every case below (a malformed parameter file, a broken IC file, a command-line
error) is run on --np ranks (2 in ctest) twice:

  fresh     OutputDir does not exist; it must still not exist afterwards;
  existing  OutputDir holds an earlier run (a snapshot, info.txt, parameters-usedvalues, a
            sub-directory); every file must be byte-for-byte unchanged and no file (hidden
            temporaries included) may appear.

For every run, asserted:

* the launcher's exit status (mpirun returns the ranks' status) is non-zero;
* stdout + stderr hold exactly one line starting with ``gadfly: error:`` (one message from
  rank 0, not one per rank), and it is on stderr;
* no MPI_ABORT banner (the error is collective: every rank exits 1, nobody aborts), no
  ``run stopped`` / ``unexpected error`` message;
* the message (the ``gadfly: error:`` line and the lines that continue it) names the file
  (parameter file or IC file; the command line for command-line errors) and contains the
  case's words saying what is wrong (case-insensitive).

Each case prints one line: the case, the two exit statuses and the first line of the message.
"""

from __future__ import annotations

import os
import shutil
import sys
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional

import h5py
import numpy as np

from gadfly_testlib import (Runner, base_params, common_parser, fresh_dir, list_tree,
                            setup_paths, write_params)

ERROR_PREFIX = "gadfly: error:"


@dataclass
class Case:
    name: str
    group: str
    # make(env, case_dir, out_dir) -> (gadfly arguments, name the message must contain)
    make: Callable[[str, str], tuple]
    words: List[str] = field(default_factory=list)


class Env:
    """The valid inputs every case starts from (made once per driver run)."""

    def __init__(self, work: str, runner: Runner, np_: int):
        from gadfly_ics import lattice_ics, write_ics
        self.work = work
        self.good_ic = os.path.join(work, "good_ics")
        write_ics(lattice_ics(dim=3, n=6), self.good_ic)
        self.good_ic_file = self.good_ic + ".hdf5"
        # An earlier run's OutputDir, copied into place for the "existing" runs.
        self.earlier = os.path.join(work, "earlier_run")
        param = write_params(os.path.join(work, "earlier.param"),
                             base_params(self.good_ic, self.earlier))
        r = runner.run(np_, [param], work, log=os.path.join(work, "earlier.log"))
        if r.returncode != 0 or not os.path.isfile(os.path.join(self.earlier, "snapshot_000.hdf5")):
            print("FAIL: the valid reference run failed; see earlier.log")
            raise SystemExit(1)
        os.makedirs(os.path.join(self.earlier, "old_subdir"))
        with open(os.path.join(self.earlier, "old_subdir", "notes.txt"), "w") as f:
            f.write("an earlier file that must survive\n")

    def params(self, case_dir: str, out: str, ic: Optional[str] = None, drop=(), extra_lines=(),
               **over) -> str:
        p = base_params(ic or self.good_ic, out, **over)
        for k in drop:
            p.pop(k, None)
        path = write_params(os.path.join(case_dir, "run.param"), p)
        with open(path, "a") as f:
            for line in extra_lines:
                f.write(line + "\n")
        return path

    def broken_ic(self, case_dir: str, edit: Callable[[h5py.File], None]) -> str:
        path = os.path.join(case_dir, "broken_ics.hdf5")
        shutil.copyfile(self.good_ic_file, path)
        with h5py.File(path, "r+") as f:
            edit(f)
        return path


def replace(f: h5py.File, name: str, data) -> None:
    del f[name]
    f[name] = data


def set_attr(f: h5py.File, group: str, key: str, fn) -> None:
    a = f[group].attrs
    a[key] = np.asarray(fn(a[key].copy())).astype(a[key].dtype)


def param_case(name: str, words: List[str], **kw) -> Case:
    """A bad parameter file; the message must name it (run.param)."""
    def make(env: Env, d: str, out: str):
        return [env.params(d, out, **kw)], "run.param"
    return Case(name, "params", make, words)


def ic_case(name: str, words: List[str], edit: Callable[[h5py.File], None]) -> Case:
    """A broken IC file; the message must name it (broken_ics)."""
    def make(env: Env, d: str, out: str):
        return [env.params(d, out, ic=env.broken_ic(d, edit))], "broken_ics"
    return Case(name, "ics", make, words)


def make_cases() -> List[Case]:
    cases: List[Case] = [
        # --- parameter file
        param_case("unknown key", ["unknown key", "FooBar"], extra_lines=["FooBar 3"]),
        param_case("duplicate key", ["duplicate", "TimeMax"], extra_lines=["TimeMax 0.0"]),
        param_case("missing required key", ["InitCondFile", "missing"], drop=["InitCondFile"]),
        param_case("unparsable value", ["DesNumNgb", "abc"], DesNumNgb="abc"),
        param_case("out-of-range value", ["DesNumNgb", "-5"], DesNumNgb=-5),
        param_case("key with no value", ["TimeMax", "value"], drop=["TimeMax"],
                   extra_lines=["TimeMax"]),
        param_case("integer with a fraction", ["NumFilesPerSnapshot", "1.5"],
                   NumFilesPerSnapshot="1.5"),
        param_case("inf refused", ["TimeMax", "inf"], TimeMax="inf"),
        param_case("flag not 0 or 1", ["OutputListOn", "2"], OutputListOn=2),
        param_case("TimeMax < TimeBegin", ["TimeMax", "TimeBegin"], TimeBegin=1.0, TimeMax=0.5,
                   TimeOfFirstSnapshot=1.0),
        param_case("BoxSize with 2 values", ["BoxSize", "2"], BoxSize=[1.0, 1.0]),
        param_case("ErrTolThetaMax refused", ["ErrTolThetaMax", "not implemented"],
                   ErrTolThetaMax=1.0),
        Case("output list file missing", "params",
             lambda env, d, out: ([env.params(d, out, OutputListOn=1,
                                              OutputListFilename="no_such_list.txt")],
                                  "no_such_list.txt"), ["OutputListFilename", "cannot be opened"]),
        Case("missing parameter file", "params",
             lambda env, d, out: ([os.path.join(d, "no_such.param")], "no_such.param"),
             ["no_such.param"]),
        Case("directory as parameter file", "params",
             lambda env, d, out: ([d], os.path.basename(d)), ["directory"]),
        # --- initial conditions
        Case("IC file missing", "ics",
             lambda env, d, out: ([env.params(d, out, ic=os.path.join(d, "no_such_ics"))],
                                  "no_such_ics"), ["not found"]),
        Case("IC not HDF5 (text file)", "ics", lambda env, d, out: (
            [env.params(d, out, ic=_text_file(os.path.join(d, "text_ics.hdf5")))], "text_ics"),
             ["HDF5"]),
        Case("IC truncated (valid file cut in half)", "ics", lambda env, d, out: (
            [env.params(d, out, ic=_truncated(env.good_ic_file, os.path.join(d, "cut_ics.hdf5")))],
            "cut_ics"), ["truncated"]),
        ic_case("missing Header", ["Header"], lambda f: f.__delitem__("Header")),
        ic_case("missing Coordinates", ["Coordinates"],
                lambda f: f.__delitem__("PartType0/Coordinates")),
        ic_case("Coordinates (N, 2)", ["Coordinates", "shape"],
                lambda f: replace(f, "PartType0/Coordinates", f["PartType0/Coordinates"][:, :2])),
        ic_case("NumPart_ThisFile disagrees with the datasets", ["NumPart"],
                lambda f: set_attr(f, "Header", "NumPart_ThisFile", lambda a: a + [1, 0, 0, 0, 0, 0])),
        ic_case("NumPart_Total disagrees with the datasets", ["NumPart_Total"],
                lambda f: set_attr(f, "Header", "NumPart_Total", lambda a: a + [5, 0, 0, 0, 0, 0])),
        ic_case("NaN coordinate", ["Coordinates", "NaN"],
                lambda f: _poke(f, "PartType0/Coordinates", (5, 1), np.nan)),
        ic_case("inf velocity", ["Velocities", "inf"],
                lambda f: _poke(f, "PartType0/Velocities", (7, 2), np.inf)),
        ic_case("NaN internal energy", ["InternalEnergy", "NaN"],
                lambda f: _poke(f, "PartType0/InternalEnergy", (3,), np.nan)),
        ic_case("duplicate IDs", ["duplicate", "ID"],
                lambda f: _poke(f, "PartType0/ParticleIDs", (9,), 4)),
        ic_case("negative ID", ["ID", "negative"],
                lambda f: replace(f, "PartType0/ParticleIDs",
                                  -np.arange(1, len(f["PartType0/ParticleIDs"]) + 1, dtype=np.int64))),
        ic_case("negative mass", ["Masses"],
                lambda f: _poke(f, "PartType0/Masses", (2,), -1.0)),
        ic_case("zero mass", ["Masses"],
                lambda f: _poke(f, "PartType0/Masses", (2,), 0.0)),
        ic_case("negative internal energy", ["InternalEnergy", "negative"],
                lambda f: _poke(f, "PartType0/InternalEnergy", (4,), -0.5)),
        ic_case("zero particles", ["no particles"], _zero_particles),
        Case("self-gravity in a periodic box that is not a cube", "ics",
             lambda env, d, out: ([env.params(d, out, ic=env.broken_ic(d, _flat_box),
                                              SelfGravityOn=1)], "broken_ics"),
             ["periodic", "not a cube", "SelfGravityOn", "0.5"]),
        param_case("comoving run with TimeOfFirstSnapshot 0", ["TimeOfFirstSnapshot", "scale"],
                   ComovingIntegrationOn=1, TimeBegin=0.5, TimeMax=1.0, TimeBetSnapshot=1.5,
                   Omega0=1.0, TimeOfFirstSnapshot=0.0),
        Case("TreePM in an open box", "ics",
             lambda env, d, out: ([env.params(d, out, ic=env.broken_ic(d, _open_box),
                                              SelfGravityOn=1, PMGRID=16)], "broken_ics"),
             ["open", "PMGRID", "16", "periodic"]),
        Case("TreePM's short range beyond half the box", "ics",
             lambda env, d, out: ([env.params(d, out, SelfGravityOn=1, PMGRID=8)], "run.param"),
             ["RCUT", "ASMTH", "PMGRID", "0.5"]),
        Case("BoxSize in parameter file disagrees with the IC header", "ics",
             lambda env, d, out: ([env.params(d, out, BoxSize=2.0)], "good_ics"),
             ["BoxSize", "2", "1"]),
        # --- command line
        Case("no argument", "cmdline", lambda env, d, out: ([], "command line"),
             ["missing parameter file"]),
        Case("unknown option", "cmdline",
             lambda env, d, out: (["--frobnicate", env.params(d, out)], "command line"),
             ["unknown option", "--frobnicate"]),
        Case("bad RestartFlag", "cmdline",
             lambda env, d, out: ([env.params(d, out), "7"], "command line"),
             ["RestartFlag", "7"]),
        Case("RestartFlag 2 without a snapshot number", "cmdline",
             lambda env, d, out: ([env.params(d, out), "2"], "command line"),
             ["RestartFlag 2", "snapshot number"]),
        Case("RestartFlag 2 of a snapshot that does not exist", "cmdline",
             lambda env, d, out: ([env.params(d, out), "2", "7"], "snapshot_007"),
             []),
        Case("RestartFlag 1 without restart files", "cmdline",
             lambda env, d, out: ([env.params(d, out), "1"], "restartfiles/latest"),
             ["does not exist", "RestartFlag 0"]),
        Case("extra argument", "cmdline",
             lambda env, d, out: ([env.params(d, out), "0", "surplus"], "command line"),
             ["surplus"]),
    ]
    return cases


def _text_file(path: str) -> str:
    with open(path, "w") as f:
        f.write("this is not an HDF5 file\n" * 20)
    return path


def _truncated(src: str, dst: str) -> str:
    with open(src, "rb") as f:
        data = f.read()
    with open(dst, "wb") as f:
        f.write(data[: len(data) // 2])
    return dst


def _poke(f: h5py.File, name: str, index, value) -> None:
    d = f[name][...]
    d[index] = value
    f[name][...] = d


def _open_box(f: h5py.File) -> None:
    f["Header"].attrs["BoxSize"] = 0.0  # isolated


def _flat_box(f: h5py.File) -> None:
    f["Header"].attrs["BoxSize"] = np.array([1.0, 1.0, 0.5])  # SWIFT's three sides


def _zero_particles(f: h5py.File) -> None:
    del f["PartType0"]
    for key in ("NumPart_ThisFile", "NumPart_Total", "NumPart_Total_HighWord"):
        set_attr(f, "Header", key, lambda a: a * 0)


def error_block(text: str) -> str:
    """The gadfly: error: line and its continuation lines (up to a blank or launcher line)."""
    lines = text.splitlines()
    for k, l in enumerate(lines):
        if l.startswith(ERROR_PREFIX):
            block = [l]
            for m in lines[k + 1:]:
                if not m.strip() or m.startswith("-----"):
                    break
                block.append(m)
            return "\n".join(block)
    return ""


def run_case(case: Case, env: Env, runner: Runner, np_: int, work: str) -> List[str]:
    problems: List[str] = []
    statuses = []
    first_line = ""
    for mode in ("fresh", "existing"):
        d = fresh_dir(os.path.join(work, _slug(case.name), mode))
        out = os.path.join(d, "output")
        if mode == "existing":
            shutil.copytree(env.earlier, out)
        before = list_tree(out) if mode == "existing" else None
        args, file_word = case.make(env, d, out)
        r = runner.run(np_, args, d, timeout=120, log=os.path.join(d, "gadfly.log"))
        statuses.append(r.returncode)
        both = r.stdout + "\n" + r.stderr
        tag = f"{case.name} [{mode}]"
        if r.returncode == 0:
            problems.append(f"{tag}: exit status 0, expected non-zero")
        n_err = sum(1 for l in both.splitlines() if l.startswith(ERROR_PREFIX))
        if n_err != 1:
            problems.append(f"{tag}: {n_err} lines start with '{ERROR_PREFIX}', expected 1")
        if not any(l.startswith(ERROR_PREFIX) for l in r.stderr.splitlines()):
            problems.append(f"{tag}: the error line is not on stderr")
        for bad in ("MPI_ABORT", "gadfly: run stopped", "unexpected error", "Segmentation",
                    "AddressSanitizer", "runtime error:"):
            if bad in both:
                problems.append(f"{tag}: output contains {bad!r}")
        msg = error_block(r.stderr)
        first_line = msg.splitlines()[0] if msg else first_line
        low = msg.lower()
        for w in [file_word] + case.words:
            if w.lower() not in low:
                problems.append(f"{tag}: message does not contain {w!r}: {msg!r}")
        if mode == "fresh":
            if os.path.exists(out):
                problems.append(f"{tag}: OutputDir {out} was created: {sorted(os.listdir(out))}")
        else:
            after = list_tree(out) if os.path.isdir(out) else {}
            new = sorted(set(after) - set(before))
            gone = sorted(set(before) - set(after))
            changed = sorted(k for k in set(before) & set(after) if before[k] != after[k])
            if new or gone or changed:
                problems.append(f"{tag}: OutputDir changed: new {new}, removed {gone}, "
                                f"modified {changed}")
        if problems:
            problems.append(f"{tag}: stdout tail:\n" + "\n".join(r.stdout.splitlines()[-5:]) +
                            f"\nstderr:\n{r.stderr}")
    verdict = "ok  " if not problems else "FAIL"
    print(f"  [{verdict}] {case.name:<52} exit {statuses}  {first_line[:110]}")
    return problems


def _slug(name: str) -> str:
    return "".join(ch if ch.isalnum() else "_" for ch in name).strip("_")


def main() -> None:
    ap = common_parser(__doc__.splitlines()[1])
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--group", choices=("params", "ics", "cmdline", "all"), default="all")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    work = fresh_dir(args.workdir)
    runner = Runner(args)
    env = Env(work, runner, args.np)
    cases = [c for c in make_cases() if args.group in ("all", c.group)]
    print(f"bad input ({args.group}): {len(cases)} cases x 2 OutputDir states on {args.np} ranks")
    failures: Dict[str, List[str]] = {}
    for case in cases:
        p = run_case(case, env, runner, args.np, work)
        if p:
            failures[case.name] = p
    if failures:
        print(f"\n{len(failures)} of {len(cases)} cases FAILED:")
        for name, probs in failures.items():
            print(f"--- {name}")
            for p in probs:
                print("  " + p.replace("\n", "\n    "))
        sys.exit(1)
    print(f"bad input ({args.group}): all {len(cases)} cases passed (x 2 OutputDir states)")


if __name__ == "__main__":
    main()
