#!/usr/bin/env bash
# The default example: installs what is missing, builds gadfly, makes the ICs of a Plummer
# clump, estimates its density on 2 MPI ranks and plots density against radius with the
# analytic profile (run/plummer/density.png).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="$(bash scripts/setup.sh | tail -n 1)"
cmake --preset release -DPython3_EXECUTABLE="$PY" >/dev/null
cmake --build --preset release -j "$(nproc)"
mkdir -p run/plummer
"$PY" ics/make_ics.py plummer --npart 20000 --mass 1.0 --a 1.0 --method lattice -q -o run/plummer/ics
mpirun --oversubscribe --allow-run-as-root -np 2 build/release/gadfly params/plummer.param
"$PY" scripts/plot_density.py run/plummer/output/snapshot_000.hdf5 --plummer-mass 1.0 \
  --plummer-a 1.0 -o run/plummer/density.png
echo "demo: plot written to run/plummer/density.png"
