#!/usr/bin/env bash
# Installs what gadfly needs on a Debian machine: C++ libraries with apt, Python packages with
# pip from scripts/requirements.txt. Where apt cannot be used (no root, a cluster with modules),
# it prints exactly which packages are missing and stops.
#
# Prints, as its last line, the Python interpreter to use (exported as GADFLY_PYTHON by the
# callers that source it).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

DEB_PACKAGES=(build-essential cmake ninja-build pkg-config git
  openmpi-bin libopenmpi-dev libhdf5-dev libgsl-dev libfftw3-dev libfftw3-mpi-dev
  libeigen3-dev libgtest-dev python3 python3-pip python3-venv
  clang libclang-rt-14-dev)  # clang and libFuzzer: the fuzz preset (tests/fuzz)

missing=()
for p in "${DEB_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -eq 0 ]] && command -v apt-get >/dev/null; then
    echo "setup: installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  elif command -v apt-get >/dev/null && command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
    echo "setup: installing Debian packages with sudo: ${missing[*]}"
    sudo DEBIAN_FRONTEND=noninteractive apt-get update -qq
    sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  else
    echo "setup: these packages are missing and cannot be installed here (no root/apt):" >&2
    echo "  Debian: ${missing[*]}" >&2
    echo "  On a cluster load modules providing: a C++17 compiler, CMake >= 3.21, Ninja, Open MPI," >&2
    echo "  HDF5 (C), GSL, FFTW3, Eigen3, GoogleTest, Python 3 with pip." >&2
    exit 1
  fi
fi

# Python: always the virtual environment build/venv, made from scripts/requirements.txt and
# nothing else (no system site-packages), so that a module missing from the list fails on every
# machine, not only on a fresh one. It is re-made when requirements.txt changes.
VENV="${GADFLY_VENV:-$ROOT/build/venv}"
REQ="$ROOT/scripts/requirements.txt"
STAMP="$VENV/.requirements.sha256"
want="$(sha256sum "$REQ" | cut -d' ' -f1)"
if [[ ! -x "$VENV/bin/python" || "$(cat "$STAMP" 2>/dev/null)" != "$want" ]]; then
  echo "setup: making the Python environment $VENV from scripts/requirements.txt"
  rm -rf "$VENV"
  python3 -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r "$REQ"
  echo "$want" >"$STAMP"
fi
# Every distribution named in requirements.txt must import (the names here equal the modules).
modules="$(sed -e 's/#.*//' -e 's/[<>=!~;[ ].*//' "$REQ" | grep -v '^$' | tr 'A-Z-' 'a-z_' | paste -sd,)"
"$VENV/bin/python" -c "import $modules" || {
  echo "setup: $VENV cannot import $modules (rm -rf $VENV and run again)" >&2
  exit 1
}
echo "$VENV/bin/python"
