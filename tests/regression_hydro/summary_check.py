#!/usr/bin/env python3
"""Assert figures of a finished regression from its --summary JSON (written by sod.py,
sedov.py or kh.py), so a further target costs no run of its own (ctest fixture).

    summary_check.py SUMMARY.json --assert "wake.energy_rel<=1e-3" [--assert ...]

Keys are dotted paths into the JSON. Used for the targets the current SPH misses (labelled
known-failure in CMakeLists.txt and described in docs/validation.md).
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
    ap.add_argument("summary")
    ap.add_argument("--assert", dest="asserts", action="append", required=True)
    a = ap.parse_args()
    try:
        with open(a.summary) as f:
            data = json.load(f)
    except FileNotFoundError:
        print(f"  [FAIL] {a.summary}: missing (did the run test pass?)")
        return 1
    failed = 0
    for text in a.asserts:
        m = re.match(r"^\s*([\w.@-]+)\s*(<=|>=|<|>)\s*(\S+)\s*$", text)
        if not m:
            print(f"bad assertion {text!r}")
            return 2
        v = data
        for part in m.group(1).split("."):
            v = v[part]
        ok = OPS[m.group(2)](float(v), float(m.group(3)))
        failed += not ok
        print(f"  [{'ok' if ok else 'FAIL'}] {m.group(1)} = {float(v):.4g} {m.group(2)} {m.group(3)}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
