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
  libeigen3-dev libgtest-dev python3 python3-pip python3-venv)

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

# Python: use the first interpreter that has (or can be given) numpy, h5py, matplotlib, pytest.
PY=python3
have_py_modules() { "$1" -c "import numpy, h5py, matplotlib, pytest, yt, pynbody" >/dev/null 2>&1; }
if ! have_py_modules "$PY"; then
  echo "setup: installing Python packages from scripts/requirements.txt"
  if ! "$PY" -m pip install -q -r "$ROOT/scripts/requirements.txt" 2>/dev/null; then
    # Debian's system Python refuses pip (PEP 668): use a virtual environment in build/.
    VENV="$ROOT/build/venv"
    [[ -x "$VENV/bin/python" ]] || "$PY" -m venv "$VENV"
    "$VENV/bin/python" -m pip install -q -r "$ROOT/scripts/requirements.txt"
    PY="$VENV/bin/python"
  fi
fi
have_py_modules "$PY" || { echo "setup: Python packages still missing for $PY" >&2; exit 1; }
echo "$(command -v "$PY" || echo "$PY")"
