#!/usr/bin/env python3
"""Assert figures in one or more JSON summaries of finished runs, so a further target costs no
run of its own (a ctest fixture; gadfly_summary_check in CMakeLists.txt).

    check_summaries.py A.json [B.json ...] --assert "wake.energy_rel<=1e-3" [--assert ...]

Every assertion is checked in every file; keys are dotted paths into the JSON, and a missing
key or file fails. Used by the hydro, MFM and extreme suites for their known-failure targets.

With --known-failure the assertions state a target the code misses today, and the outcome is
inverted as with ctest's WILL_FAIL, except for what a missed target cannot explain:

* a missing summary file or key (the run crashed, or its driver lost a figure): FAIL, exit 1;
* every assertion holds: "NOW PASSES", exit 1, so that the target is moved out of the known
  failures instead of staying silently green;
* at least one assertion misses: "known failure, still missed", exit 0.
"""

from __future__ import annotations

import argparse
import json
import re
import sys

OPS = {"<=": lambda a, b: a <= b, ">=": lambda a, b: a >= b, "<": lambda a, b: a < b,
       ">": lambda a, b: a > b}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("summaries", nargs="+")
    ap.add_argument("--assert", dest="asserts", action="append", required=True)
    ap.add_argument("--known-failure", action="store_true",
                    help="a target missed today: pass while it is missed (module doc)")
    a = ap.parse_args()
    failed = missing = 0
    for path in a.summaries:
        try:
            with open(path) as f:
                data = json.load(f)
        except FileNotFoundError:
            print(f"  [FAIL] {path}: missing (did the run test pass?)")
            missing += 1
            continue
        for text in a.asserts:
            m = re.match(r"^\s*([\w.@|-]+)\s*(<=|>=|<|>)\s*(\S+)\s*$", text)
            if not m:
                print(f"bad assertion {text!r}")
                return 2
            v = data
            try:
                for part in m.group(1).split("."):
                    v = v[part]
                ok = OPS[m.group(2)](float(v), float(m.group(3)))
                shown = f"{float(v):.4g}"
            except (KeyError, TypeError, ValueError):
                ok, shown = False, "missing"
                missing += 1
            failed += not ok
            print(f"  [{'ok' if ok else 'FAIL'}] {path}: {m.group(1)} = {shown} {m.group(2)} "
                  f"{m.group(3)}")
    if not a.known_failure:
        return 1 if failed or missing else 0
    if missing:
        print("FAIL: a summary or a figure is missing: a crash or a lost key is a real failure, "
              "also for a known-failure target")
        return 1
    if not failed:
        print("NOW PASSES: every assertion of this known-failure target holds; make it a "
              "regular check (remove the known-failure label) and update docs/validation.md")
        return 1
    print(f"known failure, still missed: {failed} assertion(s) above")
    return 0


if __name__ == "__main__":
    sys.exit(main())
