#!/usr/bin/env python3
"""Run a regression driver on the executable of one build configuration and check that the
runs really used that configuration (tests/regression_configs/CMakeLists.txt).

    config_case.py --driver DRIVER.py --exe EXE --preset PRESET [--expect KEY=VALUE ...]
                   [--expect-param KEY=VALUE ...] [--cd-alpha SHOCK_MIN QUIET_FACTOR]
                   <core options> -- <driver options>

The core options (--gadfly, --mpiexec, --mpiexec-flags, --source-dir, --workdir;
tests/regression/gadfly_testlib.py) are given to the driver as well; everything after the
first ``--`` goes to the driver unchanged (for tests/regression_mfm/mfm_case.py that includes
its own ``--`` and the options of tests/regression_hydro/sod.py). The physics, conservation
and rank-agreement checks are the driver's; this script adds:

* before the run: ``EXE`` exists (else exit 77, ctest "skipped", with the command that builds
  PRESET) and ``EXE --config`` sets every ``--expect`` switch (scripts/tradeoff.py's
  parse_config and config_mismatch), so that a preset edited to another configuration fails
  instead of silently testing something else;
* after the run, for every run directory of the driver below --workdir (a folder with
  gadfly.log and out/, mfm_case.find_runs): the ``/Config`` group of its last snapshot sets
  every ``--expect`` switch (the run used that build) and its ``/Parameters`` every
  ``--expect-param`` value (the parameter file the driver wrote set the run-time switch);
* ``--cd-alpha SHOCK_MIN QUIET_FACTOR`` (SPH with ``ViscositySwitch 2``, Cullen & Dehnen
  2010): in the last snapshot the viscosity alpha (``ArtificialViscosityParameter``) never goes
  below ``ViscosityAlphaMin`` (the switch's floor); it is at most QUIET_FACTOR x
  ``ViscosityAlphaMin`` in the undisturbed dense plateau between the rarefaction heads of the
  two interfaces (window shrunk by 10 % of its width on each side; the flow there is at rest,
  so the switch must have left alpha at its floor); and at least SHOCK_MIN on some particle
  whose kernel support contains the exact position of the shock of the interface at x = 1
  (the switch fires there). A constant alpha (ViscositySwitch 0 or 1: alpha =
  ArtBulkViscConst = 1 everywhere) fails the plateau check, a switch that never rises the
  shock check.
"""

from __future__ import annotations

import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SKIP = 77
CORE = ("--gadfly", "--mpiexec", "--mpiexec-flags", "--source-dir", "--workdir")


def split_argv(argv):
    """(own arguments, driver arguments): split at the first '--'."""
    if "--" in argv:
        i = argv.index("--")
        return argv[:i], argv[i + 1:]
    return argv, []


def key_values(items, what):
    out = {}
    for kv in items:
        if "=" not in kv:
            raise SystemExit(f"{what} {kv!r}: expected KEY=VALUE")
        k, v = kv.split("=", 1)
        out[k.strip()] = v.strip()
    return out


def same_value(found, want: str) -> bool:
    """A /Config or /Parameters attribute (str, int, float) equals the text ``want``."""
    if isinstance(found, str):
        return found.strip() == want
    try:
        return float(found) == float(want)
    except (TypeError, ValueError):
        return False


def cd_alpha_figures(snap_path: str, source_dir: str):
    """The alpha figures of --cd-alpha for one snapshot (module docstring)."""
    import numpy as np
    from gadfly_py.snapshot import read_snapshot
    from hydro_common import load_checker
    sn = read_snapshot(snap_path)
    g = sn.gas
    alpha = np.asarray(g["ArtificialViscosityParameter"], float)
    x = np.asarray(g["Coordinates"])[:, 0]
    H = np.asarray(g["SmoothingLength"], float)
    st = load_checker(source_dir, "check_sod").setup_from_snapshot(sn)
    t, w = sn.time, st.solver.wave_speeds()
    # dense plateau: from the head of the rarefaction of the interface at x = 0 (it runs
    # right, into [0, 1)) to the head of the one of the interface at x = 1 (it runs left)
    lo, hi = st.interfaces[0] - w["min"] * t, st.xc + w["min"] * t
    pad = 0.1 * (hi - lo)
    quiet = (x > lo + pad) & (x < hi - pad)
    x_shock = st.positions(t)["right_shock"]
    at_shock = np.abs(x - x_shock) < H
    amin = float(sn.parameters["ViscosityAlphaMin"])
    return {"alpha_min_param": amin, "alpha_min": float(alpha.min()),
            "quiet_window": (lo + pad, hi - pad), "quiet_n": int(quiet.sum()),
            "quiet_alpha_max": float(alpha[quiet].max()) if quiet.any() else float("nan"),
            "x_shock": float(x_shock), "shock_n": int(at_shock.sum()),
            "shock_alpha_max": float(alpha[at_shock].max()) if at_shock.any() else float("nan")}


def main() -> int:
    own, rest = split_argv(sys.argv[1:])
    sys.path[:0] = [os.path.join(HERE, "..", d) for d in ("regression", "regression_hydro",
                                                          "regression_mfm")]
    from gadfly_testlib import Checker, common_parser
    ap = common_parser(__doc__.splitlines()[0])
    ap.add_argument("--driver", required=True, help="driver script (absolute path)")
    ap.add_argument("--exe", required=True, help="the configuration's gadfly executable")
    ap.add_argument("--preset", required=True, help="the CMake preset that builds --exe")
    ap.add_argument("--expect", action="append", default=[], metavar="GADFLY_X=VALUE",
                    help="a switch of 'gadfly --config' and of the snapshots' /Config")
    ap.add_argument("--expect-param", action="append", default=[], metavar="KEY=VALUE",
                    help="a value of the snapshots' /Parameters")
    ap.add_argument("--cd-alpha", type=float, nargs=2, metavar=("SHOCK_MIN", "QUIET_FACTOR"),
                    help="check the Cullen-Dehnen viscosity alpha (module docstring)")
    args = ap.parse_args(own)
    for sub in ("scripts", "ics"):
        sys.path.insert(0, os.path.join(args.source_dir, sub))
    if not os.access(args.exe, os.X_OK):
        print(f"SKIP: no executable at {args.exe!r}: build it with "
              f"'cmake --preset {args.preset} && cmake --build --preset {args.preset}'")
        return SKIP
    from tradeoff import config_mismatch, parse_config
    expect = key_values(args.expect, "--expect")
    expect_param = key_values(args.expect_param, "--expect-param")
    chk = Checker(f"config_case {args.preset}")
    r = subprocess.run([args.exe, "--config"], capture_output=True, text=True, timeout=60)
    found = parse_config(r.stdout)
    bad = config_mismatch(found, expect)
    print(f"  measured {args.exe} --config: " + " ".join(f"{k}={found.get(k)}" for k in expect))
    if not chk.check(r.returncode == 0 and not bad,
                     f"{args.exe} --config is the configuration of preset {args.preset}"
                     + (": " + "; ".join(bad) if bad else "")):
        chk.finish()

    core = [f"{opt}={getattr(args, opt[2:].replace('-', '_'))}" for opt in CORE]
    cmd = [sys.executable, args.driver, *core, *rest]
    sys.stdout.flush()
    status = subprocess.run(cmd).returncode
    sys.stdout.flush()
    if status == SKIP:
        return SKIP

    from hydro_common import final_snapshot
    from mfm_case import find_runs
    from gadfly_py.snapshot import read_snapshot
    print(f"Configuration checks (tests/regression_configs/config_case.py, {args.preset}):")
    runs = find_runs(os.path.abspath(args.workdir))
    chk.check(bool(runs), f"run directories below {args.workdir}: {len(runs)}")
    for name, d in runs.items():
        snap = final_snapshot(os.path.join(d, "out"))
        sn = read_snapshot(snap)
        wrong = [f"{k}: want {v}, got {sn.config.get(k, '(absent)')}" for k, v in expect.items()
                 if not same_value(sn.config.get(k), v)]
        chk.check(not wrong, f"{name}: /Config of {os.path.basename(snap)} is {args.preset}"
                  + (": " + "; ".join(wrong) if wrong else ""))
        if expect_param:
            wrong = [f"{k}: want {v}, got {sn.parameters.get(k, '(absent)')}"
                     for k, v in expect_param.items() if not same_value(sn.parameters.get(k), v)]
            chk.check(not wrong, f"{name}: /Parameters set "
                      + " ".join(f"{k}={v}" for k, v in expect_param.items())
                      + (": " + "; ".join(wrong) if wrong else ""))
        if args.cd_alpha:
            shock_min, quiet_factor = args.cd_alpha
            f = cd_alpha_figures(snap, args.source_dir)
            amin = f["alpha_min_param"]
            print(f"  measured {name}: alpha min {f['alpha_min']:.4g} (ViscosityAlphaMin "
                  f"{amin:g}); plateau {f['quiet_window'][0]:.3f} < x < "
                  f"{f['quiet_window'][1]:.3f} ({f['quiet_n']} particles) max alpha "
                  f"{f['quiet_alpha_max']:.4g}; shock x = {f['x_shock']:.4f} "
                  f"({f['shock_n']} particles) max alpha {f['shock_alpha_max']:.4g}")
            chk.check(f["alpha_min"] >= amin * (1 - 1e-12),
                      f"{name}: alpha >= ViscosityAlphaMin everywhere: min {f['alpha_min']:.4g}"
                      f" >= {amin:g}")
            chk.check(f["quiet_n"] > 0 and f["quiet_alpha_max"] <= quiet_factor * amin,
                      f"{name}: alpha on the undisturbed plateau {f['quiet_alpha_max']:.4g} <= "
                      f"{quiet_factor:g} x {amin:g}")
            chk.check(f["shock_n"] > 0 and f["shock_alpha_max"] >= shock_min,
                      f"{name}: alpha at the shock {f['shock_alpha_max']:.4g} >= {shock_min:g}")
    chk.check(status == 0, f"{os.path.basename(args.driver)} exited with {status} (0: all its "
                           f"checks passed)")
    chk.finish()
    return 0


if __name__ == "__main__":
    sys.exit(main())
