#!/usr/bin/env python3
"""Regression: restart files continue a run bit for bit (issue 13).

Set-ups (--setup), each small enough for the default suite:

  sedov_mfm    3D Sedov blast, 16^3 (--sedov-n), MFM (build/mfm), with wake-ups;
  evrard_sph   Evrard collapse, ~1500 particles, SPH with self-gravity (kept and refreshed tree);
  lcdm_treepm  comoving 2 x 16^3 LCDM box, TreePM (PMGRID 32) + SPH, z = 49 to 19.

Cases (--case):

  continuation  A runs uninterrupted. B gets a file `stop` once it has done half of A's steps,
                ends with restart files, and is resumed (RestartFlag 1). C gets a file
                `restart` at the same point and runs on to the end; its OutputDir is then
                copied and the copy resumed from C's restart files, as after a crash later in
                the run (the later snapshots and log lines are rewritten). Every snapshot of B
                and of the copy equals A's bit for bit (every dataset, the Header), and so do
                info.txt, energy.txt, timebins.txt and domain.txt.
  timelimit     TimeLimitCPU L: the run stops with exit 0 before L s, with restart files and an
                END line naming TimeLimitCPU; its continuation ends bit for bit at A's state.
  ranks         A on --np ranks; the same run stopped half-way on --np ranks and resumed on
                --np-resume: its final snapshot and energy are within 10x of the difference
                between A and the uninterrupted run on --np-resume ranks (the spread).
  snapshot      RestartFlag 2 N from a snapshot in the middle of A's run (in a copy of its
                OutputDir without the later snapshots): the later snapshots are written again
                with their numbers and equal A's (to round-off without gravity; see the check).
  kill          kill -9 (mpirun and every rank) --kills times at random points, 0-6 % of the
                run after each start (every third as soon as a write begins), then to TimeMax, with
                restart files every step (CpuTimeBetRestartFile 1e-9) and a snapshot every
                tenth of the run, resuming after each kill: the final snapshot equals A's bit
                for bit, and every snapshot and restart generation that was complete before a
                kill is unchanged after it (content checksums). Counted: kills that left a
                temporary file behind (inside a write).
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional

import h5py
import numpy as np

from gadfly_testlib import Checker, Runner, common_parser, fresh_dir, setup_paths, write_params

STEP_LINE = re.compile(r"^Step\s+(\d+)\s")
LOGS = ("info.txt", "energy.txt", "timebins.txt", "domain.txt")


def make_setup(args, work: str) -> Dict[str, object]:
    """ICs in work and the parameters of the set-up (OutputDir added per run)."""
    from gadfly_ics import write_ics
    ic = os.path.join(work, "ics")
    if args.setup == "sedov_mfm":
        subprocess.run([sys.executable, os.path.join(args.source_dir, "ics", "make_ics.py"),
                        "sedov", "--n", str(args.sedov_n), "-o", ic, "-q"], check=True)
        return {"InitCondFile": ic, "TimeBegin": 0.0, "TimeMax": 0.03,
                "TimeOfFirstSnapshot": 0.01, "TimeBetSnapshot": 0.01, "TimeBetStatistics": 0.002}
    if args.setup == "evrard_sph":
        from gadfly_ics.gravity import evrard_ics
        write_ics(evrard_ics(npart=1500, seed=5, iterations=8), ic)
        return {"InitCondFile": ic, "TimeBegin": 0.0, "TimeMax": 0.5,
                "TimeOfFirstSnapshot": 0.1, "TimeBetSnapshot": 0.1, "TimeBetStatistics": 0.05,
                "SelfGravityOn": 1, "GravityConstantInternal": 1.0,
                "SofteningComovingClass0": 0.02, "ErrTolIntAccuracy": 0.025,
                "MaxSizeTimestep": 0.02}
    if args.setup == "lcdm_treepm":
        subprocess.run([sys.executable, os.path.join(args.source_dir, "ics", "make_ics.py"),
                        "cosmo", "--n", "16", "--box", "50", "--z-start", "49", "--gas", "-o",
                        ic, "-q"], check=True)
        return {"InitCondFile": ic, "ComovingIntegrationOn": 1, "TimeBegin": 0.02,
                "TimeMax": 0.05, "TimeOfFirstSnapshot": 0.03, "TimeBetSnapshot": 1.3,
                "TimeBetStatistics": 1.1, "Omega0": 0.3089, "OmegaLambda": 0.6911,
                "OmegaBaryon": 0.0486, "HubbleParam": 0.6774, "SelfGravityOn": 1, "PMGRID": 32,
                "SofteningComovingClass0": 52.0, "SofteningComovingClass1": 52.0,
                "MaxSizeTimestep": 0.025, "EnergyEntropySwitch": 1}
    raise SystemExit(f"unknown set-up {args.setup}")


def params_file(d: str, base: Dict[str, object], **extra) -> str:
    os.makedirs(d, exist_ok=True)
    return write_params(os.path.join(d, "run.param"),
                        dict(base, OutputDir=os.path.join(d, "out"), **extra))


def descendants(pid: int) -> List[int]:
    """pid and every process below it (Open MPI puts its ranks in process groups of their
    own, so killing mpirun's group alone would leave them running)."""
    children: Dict[int, List[int]] = {}
    for d in os.listdir("/proc"):
        if d.isdigit():
            try:
                with open(f"/proc/{d}/stat") as f:
                    ppid = int(f.read().rsplit(")", 1)[1].split()[1])
                children.setdefault(ppid, []).append(int(d))
            except (OSError, ValueError, IndexError):
                pass
    out, todo = [], [pid]
    while todo:
        q = todo.pop()
        out.append(q)
        todo += children.get(q, [])
    return out


def kill_all(pid: int) -> None:
    """kill -9 pid and its descendants, and wait until none of them runs any more."""
    procs = descendants(pid)
    for q in procs:
        try:
            os.kill(q, signal.SIGKILL)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:
        alive = []
        for q in procs:
            try:
                with open(f"/proc/{q}/stat") as f:
                    if f.read().rsplit(")", 1)[1].split()[0] != "Z":
                        alive.append(q)
            except OSError:
                pass
        if not alive:
            return
        time.sleep(0.01)


def run_watched(runner: Runner, np_: int, args: List[str], cwd: str, log: str,
                at_step: Optional[int] = None, touch: Optional[str] = None,
                kill_after: Optional[float] = None, kill_when=None, timeout: float = 900):
    """Run gadfly; touch a file once a progress line reaches at_step, or kill -9 the whole
    processes kill_after seconds after its first progress line or as soon as kill_when() is
    true (polled every 0.2 ms). Returns (exit status, stdout)."""
    env = dict(os.environ)
    env.setdefault("OMPI_MCA_odls_base_sigkill_timeout", "0")
    p = subprocess.Popen(runner.command(np_, args), cwd=cwd, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True, env=env, start_new_session=True)
    lines: List[str] = []
    t0 = time.monotonic()
    import threading
    stepping = threading.Event()
    if kill_after is not None:
        def killer():
            t1 = None
            while p.poll() is None:
                if kill_when is not None and kill_when():
                    break
                if t1 is None and stepping.is_set():
                    t1 = time.monotonic()
                if t1 is not None and time.monotonic() - t1 >= kill_after:
                    break
                time.sleep(0.0002)
            if p.poll() is None:
                kill_all(p.pid)
        threading.Thread(target=killer, daemon=True).start()
    touched = False
    assert p.stdout is not None
    for line in p.stdout:
        lines.append(line)
        m = STEP_LINE.match(line)
        if m:
            stepping.set()
        if touch and not touched and m and int(m.group(1)) >= at_step:
            open(touch, "w").close()
            touched = True
        if time.monotonic() - t0 > timeout:
            kill_all(p.pid)
    rc = p.wait()
    text = "".join(lines)
    with open(log, "a") as f:
        f.write(f"$ {' '.join(args)}\nexit status {rc}\n{text}\n")
    return rc, text


def snapshot_content(path: str) -> Dict[str, bytes]:
    """Every dataset's bytes and the Header's attributes of one snapshot."""
    out: Dict[str, bytes] = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = np.ascontiguousarray(obj[()]).tobytes()
        f.visititems(visit)
        for k, v in f["Header"].attrs.items():
            out["Header@" + k] = np.asarray(v).tobytes()
    return out


def snapshots(out: str) -> List[str]:
    return sorted(n for n in os.listdir(out) if re.match(r"snapshot_\d+\.hdf5$", n))


def compare_runs(c: Checker, ref: str, other: str, label: str) -> None:
    a, b = snapshots(ref), snapshots(other)
    c.check(a == b and len(a) > 0, f"{label}: the same snapshots ({len(b)} of {len(a)})")
    differ = [n for n in a if n in b and
              snapshot_content(os.path.join(ref, n)) != snapshot_content(os.path.join(other, n))]
    c.check(not differ, f"{label}: every snapshot equals the uninterrupted run's bit for bit"
            + (f" (differ: {differ})" if differ else ""))
    logs = [n for n in LOGS
            if open(os.path.join(ref, n), "rb").read() != open(os.path.join(other, n), "rb").read()]
    c.check(not logs, f"{label}: {', '.join(LOGS)} equal the uninterrupted run's"
            + (f" (differ: {logs})" if logs else ""))


def stop_step(text: str, n_steps: int) -> int:
    """The step after which to stop: from half the run on, the first whose next three steps each
    have fewer than 10 % of the particles active, so that the resumed run's first steps refresh
    the kept gravity tree and prepaid half-kicks are pending (else half the run)."""
    active = {int(m.group(1)): int(m.group(2)) for m in
              re.finditer(r"^Step\s+(\d+)\s.*?active=(\d+)", text, re.M)}
    total = max(active.values()) if active else 0
    for k in range(n_steps // 2, n_steps - 4):
        if all(active.get(k + j, total) < 0.1 * total for j in (1, 2, 3)):
            return k
    return n_steps // 2


def steps_of(text: str) -> int:
    m = re.search(r"^END: reached TimeMax = \S+ after (\d+) steps", text, re.M)
    return int(m.group(1)) if m else -1


def reference(args, runner, work, base, log):
    d = os.path.join(work, "A")
    rc, text = run_watched(runner, args.np, [params_file(d, base)], work, log)
    if rc != 0:
        print(text[-3000:])
        raise SystemExit("FAIL: the uninterrupted run failed")
    return os.path.join(d, "out"), steps_of(text), text


def case_continuation(args, c, runner, work, base, log) -> None:
    ref, n_steps, ref_text = reference(args, runner, work, base, log)
    half = stop_step(ref_text, n_steps)
    c.figure(f"uninterrupted: {n_steps} steps; stop / restart file at step {half}")
    # B: the stop file.
    d = os.path.join(work, "B")
    pf = params_file(d, base)
    out = os.path.join(d, "out")
    rc, text = run_watched(runner, args.np, [pf], work, log, at_step=half,
                           touch=os.path.join(out, "stop"))
    m = re.search(r"^END: stopped by the file \S+ at time (\S+) after (\d+) steps", text, re.M)
    c.check(rc == 0 and m is not None, f"stop file: exit status {rc}, END line naming the file")
    c.check(os.path.exists(os.path.join(out, "restartfiles", "latest")) and
            not os.path.exists(os.path.join(out, "stop")),
            "stop file: restart files written, the stop file removed")
    if m:
        c.figure(f"stop file: stopped after {m.group(2)} steps at t = {m.group(1)}")
    rc, text = run_watched(runner, args.np, [pf, "1"], work, log)
    c.check(rc == 0 and "RESTART: resumed from" in text and steps_of(text) == n_steps,
            f"resumed after the stop: exit status {rc}, {steps_of(text)} steps in all")
    compare_runs(c, ref, out, "stop file")
    # C: the restart file; the copy D resumes from what C wrote at that point.
    d = os.path.join(work, "C")
    pf = params_file(d, base)
    out = os.path.join(d, "out")
    rc, text = run_watched(runner, args.np, [pf], work, log, at_step=half,
                           touch=os.path.join(out, "restart"))
    m = re.search(r"^RESTART: wrote \S+ \(\d+ file\(s\)\) at step (\d+)", text, re.M)
    c.check(rc == 0 and m is not None and steps_of(text) == n_steps,
            f"restart file: exit status {rc}, restart files at step "
            f"{m.group(1) if m else '?'}, the run went on to the end")
    compare_runs(c, ref, out, "run that wrote restart files")
    d2 = os.path.join(work, "D")
    shutil.copytree(d, d2)
    pf2 = params_file(d2, base)
    rc, text = run_watched(runner, args.np, [pf2, "1"], work, log)
    c.check(rc == 0 and steps_of(text) == n_steps,
            f"resumed from the restart file: exit status {rc}, {steps_of(text)} steps")
    compare_runs(c, ref, os.path.join(d2, "out"), "restart file")


def case_timelimit(args, c, runner, work, base, log) -> None:
    ref, n_steps, _ = reference(args, runner, work, base, log)
    d = os.path.join(work, "T")
    pf = params_file(d, base, TimeLimitCPU=args.limit)
    t0 = time.monotonic()
    rc, text = run_watched(runner, args.np, [pf], work, log)
    wall = time.monotonic() - t0
    m = re.search(r"^END: stopped by TimeLimitCPU: (\S+) s of \S+ s used .* after (\d+) steps",
                  text, re.M)
    c.check(rc == 0 and m is not None, f"TimeLimitCPU {args.limit} s: exit status {rc}, END line")
    # gadfly's own clock starts after MPI start-up: the job's wall time, measured here, adds
    # that (about 0.3 s) to 85 % of the limit and the restart write.
    c.check(wall < args.limit + 1.0, f"the job ended after {wall:.2f} s < limit + 1 s")
    if m:
        c.figure(f"stopped after {m.group(2)} of {n_steps} steps, {m.group(1)} s on gadfly's "
                 f"clock, {wall:.2f} s job wall time")
        c.check(0 < int(m.group(2)) < n_steps, "stopped before the end")
    rc, text = run_watched(runner, args.np, [params_file(d, base), "1"], work, log)
    c.check(rc == 0 and steps_of(text) == n_steps,
            f"continuation (TimeLimitCPU back to its default): exit status {rc}")
    compare_runs(c, ref, os.path.join(d, "out"), "TimeLimitCPU")


def field_differences(a_path: str, b_path: str) -> Dict[str, float]:
    """Largest |b - a| / max |a| per field of the final snapshots, particles matched by ID."""
    out: Dict[str, float] = {}
    with h5py.File(a_path, "r") as fa, h5py.File(b_path, "r") as fb:
        for t in range(6):
            g = f"PartType{t}"
            if g not in fa:
                continue
            oa = np.argsort(fa[g]["ParticleIDs"][:])
            ob = np.argsort(fb[g]["ParticleIDs"][:])
            for k in ("Coordinates", "Velocities", "Density", "InternalEnergy"):
                if k not in fa[g]:
                    continue
                x, y = fa[g][k][:][oa].astype(float), fb[g][k][:][ob].astype(float)
                if k == "Coordinates" and "BoxSize" in fa["Header"].attrs:
                    box = float(np.ravel(fa["Header"].attrs["BoxSize"])[0])
                    if box > 0:
                        y = x + (y - x + 0.5 * box) % box - 0.5 * box
                out[f"{g}/{k}"] = float(np.max(np.abs(y - x)) / max(np.max(np.abs(x)), 1e-300))
    return out


def case_ranks(args, c, runner, work, base, log) -> None:
    ref, n_steps, ref_text = reference(args, runner, work, base, log)
    final = snapshots(ref)[-1]
    # The spread of the rank count: the same run uninterrupted on the other number of ranks.
    d = os.path.join(work, "C")
    rc, _ = run_watched(runner, args.np_resume, [params_file(d, base)], work, log)
    c.check(rc == 0, f"uninterrupted on {args.np_resume} rank(s): exit status {rc}")
    spread = field_differences(os.path.join(ref, final), os.path.join(d, "out", final))
    # Stopped on --np ranks, resumed on --np-resume.
    half = stop_step(ref_text, n_steps)
    d = os.path.join(work, "B")
    pf = params_file(d, base)
    out = os.path.join(d, "out")
    rc, _ = run_watched(runner, args.np, [pf], work, log, at_step=half,
                        touch=os.path.join(out, "stop"))
    c.check(rc == 0 and os.path.exists(os.path.join(out, "restartfiles", "latest")),
            f"stopped on {args.np} rank(s) with restart files")
    rc, text = run_watched(runner, args.np_resume, [pf, "1"], work, log)
    c.check(rc == 0 and f"written by {args.np} rank(s), this run has {args.np_resume}" in text
            and steps_of(text) > 0,
            f"resumed on {args.np_resume} rank(s): exit status {rc}, {steps_of(text)} steps "
            f"(uninterrupted {n_steps})")
    if rc != 0:
        return
    diff = field_differences(os.path.join(ref, final), os.path.join(out, final))
    for k in spread:
        c.figure(f"{k}: resumed {diff.get(k, float('nan')):.2e}, rank-count spread "
                 f"{spread[k]:.2e} (largest |x - x_ref| / max |x_ref| against {args.np} ranks)")
    # Round-off grows in these flows at a rate of their own; the run that changed its rank
    # count half-way has had half the time to grow it, so it stays within the spread. A factor
    # 10 (and 1e-12 where the spread is round-off) allows for the growth's own scatter; a lost or
    # doubled particle, or a state restored wrongly, is off by far more (a particle's whole
    # density or position, 1e-2 and up).
    bad = [k for k in spread if not diff.get(k, np.inf) <= 10 * spread[k] + 1e-12]
    c.check(not bad, "every field within 10 x the rank-count spread" +
            (f" (not: {bad})" if bad else ""))
    e_ref = np.loadtxt(os.path.join(ref, "energy.txt"))[-1, 1]
    e_c = np.loadtxt(os.path.join(work, "C", "out", "energy.txt"))[-1, 1]
    e_b = np.loadtxt(os.path.join(out, "energy.txt"))[-1, 1]
    c.figure(f"final E: {e_ref:.12g} ({args.np} ranks), {e_c:.12g} ({args.np_resume}), "
             f"{e_b:.12g} (resumed)")
    c.check(abs(e_b - e_ref) <= 10 * abs(e_c - e_ref) + 1e-12 * abs(e_ref),
            "final total energy within 10 x the rank-count spread")


def case_snapshot(args, c, runner, work, base, log) -> None:
    ref, n_steps, _ = reference(args, runner, work, base, log)
    snaps = snapshots(ref)
    start = len(snaps) // 2  # a snapshot in the middle of the run
    d = os.path.join(work, "S")
    shutil.copytree(os.path.join(work, "A"), d)
    for n in snaps[start + 1:]:
        os.remove(os.path.join(d, "out", n))
    pf = params_file(d, base)
    rc, text = run_watched(runner, args.np, [pf, "2", str(start)], work, log)
    c.check(rc == 0 and f"RESTART: starting from snapshot" in text,
            f"RestartFlag 2 {start}: exit status {rc}")
    out = os.path.join(d, "out")
    c.check(snapshots(out) == snaps, f"the same snapshots, numbered on from {start + 1}")
    worst = 0.0
    for n in snaps[start + 1:]:
        diff = field_differences(os.path.join(ref, n), os.path.join(out, n))
        worst = max([worst] + list(diff.values()))
        c.figure(f"{n}: largest |x - x_ref| / max |x_ref| {max(diff.values()):.2e} "
                 f"({max(diff, key=diff.get)})")
    # A snapshot holds the synchronised state, and an output time starts a new segment of the
    # timeline in the uninterrupted run too. Without gravity nothing else is derived anew, and
    # the continuation equals the uninterrupted run to round-off (measured 8e-16, Sedov MFM).
    # With gravity the first force computation is GADGET's (a geometric pass, then the relative
    # criterion with those forces) on a new tree, where the uninterrupted run used the last
    # step's |a| and its kept tree: forces differ by up to ErrTolForceAcc for one step
    # (measured 1.4e-7 in the LCDM box, 4.5e-4 in Evrard's densest particle). A start from the
    # wrong snapshot, time or state is off by far more than these bounds.
    tol = 1e-12 if not base.get("SelfGravityOn") else 1e-2
    c.check(worst < tol, f"later snapshots equal the uninterrupted run's to {worst:.2e} < {tol:g}")
    info = open(os.path.join(out, "info.txt")).read()
    c.check(info.count("# Sync-Point") == 1, "info.txt appended to, not started over")


def tree_checksums(out: str) -> Dict[str, str]:
    """Content checksums of every complete snapshot and restart generation in out."""
    sums: Dict[str, str] = {}
    for n in snapshots(out):
        h = hashlib.sha256()
        for k, v in sorted(snapshot_content(os.path.join(out, n)).items()):
            h.update(k.encode() + v)
        sums[n] = h.hexdigest()
    root = os.path.join(out, "restartfiles")
    if os.path.exists(os.path.join(root, "latest")):
        gen = open(os.path.join(root, "latest")).read().split()[0]
        g = os.path.join(root, f"gen_{int(gen):06d}")
        h = hashlib.sha256()
        for n in sorted(os.listdir(g)):
            with h5py.File(os.path.join(g, n), "r") as f:
                def visit(name, obj):
                    if isinstance(obj, h5py.Dataset):
                        h.update(name.encode() + np.ascontiguousarray(obj[()]).tobytes())
                f.visititems(visit)
        sums[f"restartfiles/gen_{int(gen):06d}"] = h.hexdigest()
    return sums


def temporaries(out: str) -> List[str]:
    """Names of the hidden files in out and its restart folders (temporaries of writes)."""
    names: List[str] = []
    for d in (out, os.path.join(out, "restartfiles")):
        try:
            names += [e.name for e in os.scandir(d) if e.name.startswith(".")]
            if d.endswith("restartfiles"):
                for g in os.scandir(d):
                    if g.is_dir():
                        names += [e.name for e in os.scandir(g.path) if e.name.startswith(".")]
        except FileNotFoundError:
            pass
    return names


def case_kill(args, c, runner, work, base, log) -> None:
    every = (float(base["TimeMax"]) - float(base["TimeBegin"])) / 10
    # Snapshots every tenth of the run (geometric spacing in comoving runs), in every run.
    if base.get("ComovingIntegrationOn"):
        base = dict(base, TimeBetSnapshot=(float(base["TimeMax"]) / float(base["TimeBegin"]))
                    ** 0.1, TimeOfFirstSnapshot=base["TimeBegin"])
    else:
        base = dict(base, TimeBetSnapshot=every, TimeOfFirstSnapshot=base["TimeBegin"])
    t0 = time.monotonic()
    ref, n_steps, _ = reference(args, runner, work, base, log)
    t_run = time.monotonic() - t0
    d = os.path.join(work, "K")
    pf = params_file(d, base, CpuTimeBetRestartFile=1e-9)
    out = os.path.join(d, "out")
    rng = np.random.default_rng(13)
    kills = inside_restart = inside_snapshot = resumed = 0
    changed: List[str] = []
    first = True
    while True:
        before = tree_checksums(out) if os.path.isdir(out) else {}
        # Kill points: 0-6 % of the uninterrupted run's time after the first progress line,
        # --kills times; after that the run may finish. Every third
        # try is killed instead as soon as a new temporary file appears: inside a write, of a
        # snapshot or of a restart file in turn.
        after = rng.uniform(0.0, 0.06) * t_run if kills < args.kills else None
        when = None
        old_temps = set(temporaries(out))
        if after is not None and kills % 3 == 2:  # or at the time, if no write is caught
            pattern = "snapshot" if (kills // 3) % 2 else "restart"
            when = lambda: any(pattern in n and n.endswith(".tmp") and n not in old_temps
                               for n in temporaries(out))
        rc, text = run_watched(runner, args.np, [pf] if first else [pf, "1"], work, log,
                               kill_after=after, kill_when=when)
        if "RESTART: resumed from" in text:
            resumed += 1
        done = rc == 0 and re.search(r"^END: reached TimeMax", text, re.M) is not None
        if not done:
            if rc == 0 or after is None:
                c.check(False, f"run {kills + 1}: exit status {rc} without reaching TimeMax")
                print(text[-2000:])
                return
            kills += 1
            temps = [n for n in temporaries(out) if n.endswith(".tmp") and n not in old_temps]
            inside_restart += any("restart" in n for n in temps)
            inside_snapshot += any("snapshot" in n for n in temps)
        now = tree_checksums(out) if os.path.isdir(out) else {}
        changed += [f"{k} (kill {kills})" for k in before if k in now and now[k] != before[k]]
        lost = [k for k in before if k.startswith("snapshot") and k not in now]
        changed += [f"{k} removed (kill {kills})" for k in lost]
        if os.path.exists(os.path.join(out, "restartfiles", "latest")):
            first = False
        if done:
            break

    c.figure(f"{kills} kill -9: {inside_restart} inside a restart write, {inside_snapshot} "
             f"inside a snapshot write (a temporary file left behind); {resumed} resumptions; "
             f"uninterrupted run {t_run:.1f} s, {n_steps} steps")
    c.check(kills >= args.kills, f"{kills} kills >= {args.kills}")
    # CpuTimeBetRestartFile 1e-9 writes restart files at every step, so nearly every killed run
    # had some to resume from (measured: 20 of 20).
    c.check(resumed >= args.kills // 2,
            f"CpuTimeBetRestartFile acts: {resumed} resumptions >= {args.kills // 2}")
    c.check(inside_restart > 0 and inside_snapshot > 0,
            "kills inside a restart write and inside a snapshot write")
    c.check(not changed, "no complete output changed after a kill"
            + (f": {changed[:5]}" if changed else ""))
    a, b = snapshots(ref), snapshots(out)
    c.check(a == b, f"the same {len(a)} snapshots")
    final = a[-1] if a else ""
    c.check(bool(final) and final in b and
            snapshot_content(os.path.join(ref, final)) == snapshot_content(os.path.join(out, final)),
            f"the final snapshot {final} equals the uninterrupted run's bit for bit")
    differ = [n for n in a if n in b and
              snapshot_content(os.path.join(ref, n)) != snapshot_content(os.path.join(out, n))]
    c.check(not differ, "every snapshot equals the uninterrupted run's"
            + (f" (differ: {differ})" if differ else ""))


def main() -> None:
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--setup", default="sedov_mfm",
                    choices=("sedov_mfm", "evrard_sph", "lcdm_treepm"))
    ap.add_argument("--case", default="continuation",
                    choices=("continuation", "timelimit", "kill", "ranks", "snapshot"))
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--np-resume", type=int, default=3, help="ranks of the resumed run (ranks)")
    ap.add_argument("--limit", type=float, default=3.0, help="TimeLimitCPU of case timelimit")
    ap.add_argument("--kills", type=int, default=20, help="least kill -9 points of case kill")
    ap.add_argument("--sedov-n", type=int, default=16, help="Sedov particles per side")
    args = ap.parse_args()
    setup_paths(args.source_dir)
    work = fresh_dir(args.workdir)
    base = make_setup(args, work)
    base = dict(base, CpuTimeBetRestartFile=0)
    runner = Runner(args)
    log = os.path.join(work, "gadfly.log")
    c = Checker(f"restart: {args.case}, {args.setup}, {args.np} rank(s)")
    {"continuation": case_continuation, "timelimit": case_timelimit,
     "kill": case_kill, "ranks": case_ranks, "snapshot": case_snapshot}[args.case](args, c, runner, work, base, log)
    c.finish()


if __name__ == "__main__":
    main()
