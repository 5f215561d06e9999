#!/usr/bin/env python3
"""Run an SPH hydro driver (tests/regression_hydro/sod.py, sedov.py, kh.py) or soundwave.py on
the MFM executables, then assert what is specific to MFM on every run it made.

    mfm_case.py --driver DRIVER.py --require EXE PRESET [...] [MFM options] -- [driver options]

The core options (--gadfly, --mpiexec, --mpiexec-flags, --source-dir, --workdir) are given to
both. Before the driver runs, every ``--require EXE PRESET`` is checked: a missing executable
makes the test exit 77 (ctest "skipped") with the command that builds PRESET, as
tests/regression_hydro does. The driver's own checks (physics figures, SPH-style conservation,
rank agreement) run unchanged; afterwards, for every run directory of the driver below
--workdir (a folder with gadfly.log and out/), mfm_common.run_figures reads the MFM figures,
and this script asserts:

* ``--max-exchange-error``: the largest relative energy error of the flux exchange ("MFM
  totals" line) of every run, excluding the steps where the dual-energy switch or the u floor
  fired (they change u by design, numerics.md 4.11); default 1e-10, the per-step target of the
  exact pairwise exchange (round-off; measured 1e-16 to 5e-14);
* ``--max-energy-output``: |E(t) - E(0)| / E(0) at the snapshot times, where nothing is
  prepaid (mfm_common.energy_at_outputs); default 1e-10 (numerics.md 8.2: "to round-off
  (<1e-10) in B-exact");
* ``--max-serious-steps``: number of steps with an ``MFM step`` line (default: not asserted);
* ``--min-bins``: at least this many time bins occupied at some step (default: not asserted).

``--exclude-run NAME`` leaves a run (e.g. sedov.py's ``nowake``, where the limiter is off on
purpose) out of the energy assertions; its figures are still recorded. The figures of every run,
the worst of each kind and the np1-vs-np2 particle differences (hydro_common.
snapshot_difference) go to ``--mfm-summary`` (JSON) for the known-failure checks
(check_summaries.py).
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = 77
RANK_LINE = re.compile(r"np\d+ vs np\d+: errors agree, worst relative difference (\S+) ")


def find_runs(work: str):
    """Run directories below work (gadfly.log + out/), by name relative to work."""
    runs = {}
    for log in sorted(glob.glob(os.path.join(work, "**", "gadfly.log"), recursive=True)):
        d = os.path.dirname(log)
        if os.path.isdir(os.path.join(d, "out")):
            runs[os.path.relpath(d, work)] = d
    return runs


def rank_pairs(names):
    """(np1 name, npK name) for every run name containing 'np1' with an 'npK' partner."""
    out = []
    for n in names:
        if "np1" not in n:
            continue
        for k in range(2, 9):
            m = n.replace("np1", f"np{k}")
            if m in names:
                out.append((n, m))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[1], allow_abbrev=False)
    ap.add_argument("--driver", required=True)
    ap.add_argument("--require", nargs=2, action="append", default=[], metavar=("EXE", "PRESET"))
    ap.add_argument("--max-exchange-error", type=float, default=1e-10)
    ap.add_argument("--max-energy-output", type=float, default=1e-10)
    ap.add_argument("--max-serious-steps", type=int, default=None)
    ap.add_argument("--min-bins", type=int, default=None)
    ap.add_argument("--exclude-run", action="append", default=[])
    ap.add_argument("--mfm-summary", default="")
    # the core options, passed on to the driver as well
    ap.add_argument("--gadfly", required=True)
    ap.add_argument("--mpiexec", required=True)
    ap.add_argument("--mpiexec-flags", default="")
    ap.add_argument("--source-dir", required=True)
    ap.add_argument("--workdir", required=True)
    args, rest = ap.parse_known_args()
    if rest and rest[0] == "--":
        rest = rest[1:]
    for exe, preset in args.require:
        if not os.access(exe, os.X_OK):
            print(f"SKIP: no executable at {exe!r}: build it with "
                  f"'cmake --preset {preset} && cmake --build --preset {preset}'")
            return SKIP
    sys.path[:0] = [os.path.join(args.source_dir, "scripts"), os.path.join(args.source_dir, "ics"),
                    os.path.join(args.source_dir, "tests", "regression"),
                    os.path.join(args.source_dir, "tests", "regression_hydro"), HERE]
    driver = args.driver if os.path.isabs(args.driver) else os.path.join(HERE, args.driver)
    cmd = [sys.executable, driver, "--gadfly", args.gadfly, "--mpiexec", args.mpiexec,
           f"--mpiexec-flags={args.mpiexec_flags}", "--source-dir", args.source_dir,
           "--workdir", args.workdir, *rest]
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(
        [os.path.join(args.source_dir, "tests", d) for d in ("regression", "regression_hydro")]
        + [HERE, os.path.join(args.source_dir, "scripts"), os.path.join(args.source_dir, "ics"),
           env.get("PYTHONPATH", "")])
    sys.stdout.flush()
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, bufsize=1)
    driver_lines = []
    for line in proc.stdout:  # echo the driver's output as it comes, and keep it
        sys.stdout.write(line)
        driver_lines.append(line)
    status = proc.wait()
    sys.stdout.flush()
    if status == SKIP:
        return SKIP
    from mfm_common import run_figures
    from hydro_common import snapshot_difference, final_snapshot

    runs = find_runs(os.path.abspath(args.workdir))
    failures = []

    def check(ok, what):
        print(f"  [{'ok' if ok else 'FAIL'}] {what}")
        if not ok:
            failures.append(what)

    summary = {"driver": os.path.basename(driver), "driver_status": status, "runs": {},
               "rank_pairs": {}}
    print("MFM checks (tests/regression_mfm/mfm_case.py):")
    if not runs:
        check(False, f"no run directories below {args.workdir}")
    for name, d in runs.items():
        f = run_figures(d)
        summary["runs"][name] = f
        c = f["counters"]
        print(f"  measured {name}: exchange error {f['exchange_error']:.2e} (without the "
              f"energy safeguards {f['exchange_error_clean']:.2e}), energy at outputs "
              f"{f.get('energy_output', float('nan')):.2e} (history {f.get('energy_history', float('nan')):.2e}), "
              f"steps {f['steps']}, max bins {f['max_bins']}, serious-safeguard steps "
              f"{f['serious_steps']} (dual-energy {c.get('dual_energy', 0)}, u floor "
              f"{c.get('u_floor', 0)}, HLLC(a) bad {c.get('hllc_a_bad', 0)}, HLLC(b) bad "
              f"{c.get('hllc_b_bad', 0)}, PVRS bad {c.get('pvrs_bad', 0)}, exact bad "
              f"{c.get('exact_bad', 0)}, first-order faces {c.get('first_order_faces', 0)}, "
              f"SPH-like faces {c.get('sph_like_faces', 0)})")
        check(f["mfm"], f"{name}: an MFM run (the 'MFM totals' line is there)")
        if name in args.exclude_run or os.path.basename(name) in args.exclude_run:
            continue
        check(f["exchange_error_clean"] <= args.max_exchange_error,
              f"{name}: flux-exchange energy error outside dual-energy/u-floor steps "
              f"{f['exchange_error_clean']:.2e} <= {args.max_exchange_error:g}")
        check(f.get("energy_output", float("inf")) <= args.max_energy_output,
              f"{name}: |dE|/E at the output times {f.get('energy_output', float('nan')):.2e} "
              f"<= {args.max_energy_output:g}")
        if args.max_serious_steps is not None:
            check(f["serious_steps"] <= args.max_serious_steps,
                  f"{name}: steps with a serious safeguard {f['serious_steps']} <= "
                  f"{args.max_serious_steps}")
        if args.min_bins is not None:
            check(f["max_bins"] >= args.min_bins,
                  f"{name}: time bins occupied {f['max_bins']} >= {args.min_bins}")
    for a, b in rank_pairs(list(runs)):
        try:
            dd = snapshot_difference(final_snapshot(runs[a] + "/out"),
                                     final_snapshot(runs[b] + "/out"))
        except SystemExit:
            continue
        summary["rank_pairs"][f"{a}|{b}"] = dd
        print(f"  measured {a} vs {b}: particles dx/L {dd['dx']:.1e}, dv/vmax {dd['dv']:.1e}, "
              f"drho/rho {dd['drho']:.1e}")

    def worst(key, only_checked=True):
        vals = [f.get(key, float("nan")) for n, f in summary["runs"].items()
                if not (only_checked and (n in args.exclude_run or
                                          os.path.basename(n) in args.exclude_run))]
        vals = [v for v in vals if v == v]
        return max(vals) if vals else float("nan")

    # The driver's rank-agreement lines (hydro_common.assert_rank_agreement): the worst
    # relative np1-vs-npK difference of its error figures, for the known-failure checks.
    rank_diffs = [float(m.group(1)) for m in
                  (RANK_LINE.search(l) for l in driver_lines) if m]
    summary["worst_rank_error_diff"] = max(rank_diffs, default=0.0)
    summary["worst"] = {
        "exchange_error": worst("exchange_error"),
        "exchange_error_clean": worst("exchange_error_clean"),
        "energy_output": worst("energy_output"),
        "energy_history": worst("energy_history"),
        "serious_steps": worst("serious_steps"),
        "energy_safeguard_steps": worst("energy_safeguard_steps"),
        "min_max_bins": min((f["max_bins"] for f in summary["runs"].values()), default=0),
        "particle_diff": max((max(v.values()) for v in summary["rank_pairs"].values()),
                             default=0.0),
        "rank_error_diff": summary["worst_rank_error_diff"],
    }
    if args.mfm_summary:
        with open(args.mfm_summary, "w") as fh:
            json.dump(summary, fh, indent=1, default=float)
    if status != 0:
        print(f"{os.path.basename(driver)} exited with {status}")
    if failures:
        print(f"MFM checks: {len(failures)} FAILED")
        for f in failures:
            print(f"  - {f}")
    else:
        print("MFM checks: all passed")
    return 1 if (status != 0 or failures) else 0


if __name__ == "__main__":
    sys.exit(main())
