#!/usr/bin/env bash
# The default example: installs what is missing, builds gadfly, makes the ICs of the 3D Sod
# shock tube (two stacked lattices, density ratio 8), runs it with SPH on 2 MPI ranks to
# t = 0.15 and plots density, velocity, pressure and internal energy against the exact
# solution (run/sod3d/sod.png).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="$(bash scripts/setup.sh | tail -n 1)"
cmake --preset release -DPython3_EXECUTABLE="$PY" >/dev/null
cmake --build --preset release -j "$(nproc)"
mkdir -p run/sod3d
"$PY" ics/make_ics.py sod --dim 3 --n-dense "${GADFLY_DEMO_N:-16}" -q -o run/sod3d/ics
mpirun --oversubscribe --allow-run-as-root -np 2 build/release/gadfly --overwrite params/sod3d.param
PYTHONPATH=scripts:ics "$PY" scripts/check_sod.py run/sod3d/output/snapshot_003.hdf5 \
  --ics run/sod3d/ics.hdf5 --bin-width 0.03125 --plot run/sod3d/sod.png
echo "demo: plot written to run/sod3d/sod.png"
