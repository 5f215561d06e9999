#!/usr/bin/env python3
"""Fails when a key of the parameter schema has no reader outside the params module (ctest
params.readers): a key that is accepted but read by nobody is accepted and then ignored.

The keys are the rows of build_schema() in src/params/schema.cpp; a reader is a use of the
key's name as a string literal ("Key") in a .cpp or .hpp file under src/ or include/ outside
src/params/ and include/gadfly/params/. Keys that the schema refuses as not implemented yet
must have no reader (they would be half-built). Uses the standard library only.
"""
from __future__ import annotations

import argparse
import re
import sys
from pathlib import Path

ROW = re.compile(r'^\s*(?:integer|flag|real|text|reals)\("([A-Za-z0-9_]+)", S::', re.M)
REFUSED = re.compile(r'^\s*\{"([A-Za-z0-9_]+)",', re.M)


def schema_keys(schema_cpp: Path) -> tuple[list[str], list[str]]:
    """(accepted keys, keys refused as not implemented yet) of the schema source."""
    text = schema_cpp.read_text()
    body = text[text.index("std::vector<KeySpec> build_schema()"):]
    accepted = ROW.findall(body[:body.index("\n}\n")])
    start = text.find("not_implemented_keys() {")
    refused = [] if start < 0 else REFUSED.findall(text[start:text.index("return keys;", start)])
    return accepted, refused


def readers(root: Path) -> dict[str, list[str]]:
    """For every string literal in the sources outside the params module: the files using it."""
    found: dict[str, list[str]] = {}
    for top in ("src", "include"):
        for f in sorted((root / top).rglob("*")):
            rel = f.relative_to(root).as_posix()
            if f.suffix not in (".cpp", ".hpp") or rel.startswith(
                    ("src/params/", "include/gadfly/params/")):
                continue
            for lit in set(re.findall(r'"([A-Za-z0-9_]+)"', f.read_text())):
                found.setdefault(lit, []).append(rel)
    return found


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[1])
    args = ap.parse_args()
    accepted, refused = schema_keys(args.root / "src" / "params" / "schema.cpp")
    used = readers(args.root)
    unread = [k for k in accepted if k not in used]
    half_built = [f"{k} (read in {', '.join(used[k])})" for k in refused if k in used]
    if len(accepted) < 40:  # the parse itself must have worked
        print(f"params.readers: parsed only {len(accepted)} schema keys and {len(refused)} "
              "refused keys from src/params/schema.cpp: the layout changed, fix this script")
        return 1
    for k in unread:
        print(f"src/params/schema.cpp: key '{k}' has no reader outside the params module: make "
              "it act, or move it to not_implemented_keys()")
    for k in half_built:
        print(f"src/params/schema.cpp: key {k} is refused as not implemented yet but is read")
    if unread or half_built:
        return 1
    print(f"params.readers: all {len(accepted)} schema keys are read outside src/params; "
          f"{len(refused)} keys are refused as not implemented yet and read nowhere")
    return 0


if __name__ == "__main__":
    sys.exit(main())
