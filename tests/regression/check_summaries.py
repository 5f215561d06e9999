#!/usr/bin/env python3
"""Assert figures in one or more JSON summaries of finished runs, so a further target costs no
run of its own (a ctest fixture; gadfly_summary_check in CMakeLists.txt).

    check_summaries.py A.json [B.json ...] --assert "wake.energy_rel<=1e-3" [--assert ...]

Every assertion is checked in every file; keys are dotted paths into the JSON, and a missing
key or file fails. Used by the hydro, MFM and extreme suites for their known-failure targets.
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
    a = ap.parse_args()
    failed = 0
    for path in a.summaries:
        try:
            with open(path) as f:
                data = json.load(f)
        except FileNotFoundError:
            print(f"  [FAIL] {path}: missing (did the run test pass?)")
            failed += 1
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
            failed += not ok
            print(f"  [{'ok' if ok else 'FAIL'}] {path}: {m.group(1)} = {shown} {m.group(2)} "
                  f"{m.group(3)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
