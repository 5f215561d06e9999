#!/usr/bin/env python3
"""Fails when a .py file under scripts/, ics/ or tests/ imports a third-party module that
scripts/requirements.txt does not name (ctest python.imports).

Every import statement (also inside functions, and importlib.import_module("name") with a
literal name) is parsed with ast. A top-level module name is fine if it is in the standard
library (sys.stdlib_module_names), is one of the project's own modules (a .py file or a package
folder anywhere under the scanned folders), or is provided by a distribution listed in
requirements.txt. Anything else is reported with file and line. Uses the standard library only,
so that it runs before anything is installed.
"""
from __future__ import annotations

import argparse
import ast
import re
import sys
from pathlib import Path

SCANNED = ("scripts", "ics", "tests")
SKIPPED_PARTS = {"build", "venv", ".venv", "__pycache__", ".git"}
# Distributions whose import name differs from the distribution name (lower case, '-' -> '_').
IMPORT_NAMES = {
    "matplotlib": {"matplotlib", "mpl_toolkits", "pylab"},
    "pyyaml": {"yaml"},
    "pillow": {"PIL"},
    "scikit_learn": {"sklearn"},
    "scikit_image": {"skimage"},
}


def requirement_modules(path: Path) -> set[str]:
    """Import names provided by the distributions listed in a requirements file."""
    mods: set[str] = set()
    for line in path.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or line.startswith("-"):
            continue
        dist = re.split(r"[<>=!~;\[ ]", line, maxsplit=1)[0].strip().lower().replace("-", "_")
        mods |= IMPORT_NAMES.get(dist, {dist})
    return mods


def python_files(root: Path) -> list[Path]:
    """Every .py file under the scanned folders, outside build trees and caches."""
    files = []
    for top in SCANNED:
        for f in sorted((root / top).rglob("*.py")):
            if not SKIPPED_PARTS.intersection(f.relative_to(root).parts):
                files.append(f)
    return files


def own_modules(files: list[Path]) -> set[str]:
    """Names the project's own files and packages can be imported under."""
    names = {f.stem for f in files}
    names |= {f.parent.name for f in files if f.name == "__init__.py"}
    return names


def imports_of(path: Path) -> list[tuple[int, str]]:
    """(line, top-level module name) of every absolute import in a file."""
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name.split(".")[0]) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.lineno, node.module.split(".")[0]))
        elif (isinstance(node, ast.Call) and isinstance(node.func, (ast.Attribute, ast.Name))
              and getattr(node.func, "attr", getattr(node.func, "id", "")) == "import_module"
              and node.args and isinstance(node.args[0], ast.Constant)
              and isinstance(node.args[0].value, str)):
            found.append((node.lineno, node.args[0].value.split(".")[0]))
    return found


def undeclared_imports(root: Path, requirements: Path) -> list[str]:
    """One line "file:line: module" per import that nothing provides."""
    files = python_files(root)
    allowed = set(sys.stdlib_module_names) | own_modules(files) | requirement_modules(requirements)
    problems = []
    for f in files:
        for line, mod in imports_of(f):
            if mod not in allowed:
                problems.append(f"{f.relative_to(root)}:{line}: imports '{mod}'")
    return problems


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, default=Path(__file__).resolve().parents[1])
    ap.add_argument("--requirements", type=Path, default=None)
    args = ap.parse_args()
    req = args.requirements or args.root / "scripts" / "requirements.txt"
    problems = undeclared_imports(args.root, req)
    n_files = len(python_files(args.root))
    if problems:
        print(f"{req}: {len(problems)} import(s) of third-party modules it does not name "
              "(add the distribution, with a lower bound):")
        print("\n".join("  " + p for p in problems))
        return 1
    print(f"python.imports: {n_files} files; every third-party import is in {req.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
