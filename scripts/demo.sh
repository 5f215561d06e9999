#!/usr/bin/env bash
# The default example: installs what is missing, builds gadfly (MFM and SPH), makes the ICs of
# the 3D Sod shock tube (two stacked lattices, density ratio 8), runs it to t = 0.15 on 2 MPI
# ranks with MFM (HLLC, cubic spline, 32 neighbours) and with SPH (cubic spline, 48
# neighbours), and plots both against the exact solution (run/sod3d/sod.png), with zooms on the
# rarefaction head and the contact. GADFLY_DEMO_N sets the particles across the dense side.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="$(bash scripts/setup.sh | tail -n 1)"
for preset in mfm release; do
  cmake --preset "$preset" -DPython3_EXECUTABLE="$PY" >/dev/null
  cmake --build --preset "$preset" -j "$(nproc)"
done
MPIRUN=(mpirun --oversubscribe --allow-run-as-root -np 2)
mkdir -p run/sod3d
"$PY" ics/make_ics.py sod --dim 3 --n-dense "${GADFLY_DEMO_N:-16}" -q -o run/sod3d/ics
"${MPIRUN[@]}" build/mfm/gadfly --overwrite params/sod3d_mfm.param
"${MPIRUN[@]}" build/release/gadfly --overwrite params/sod3d.param
PYTHONPATH=scripts:ics "$PY" scripts/compare_sod.py --ics run/sod3d/ics.hdf5 \
  --plot run/sod3d/sod.png \
  "MFM HLLC M4/32=run/sod3d/output_mfm/snapshot_003.hdf5" \
  "SPH M4/48=run/sod3d/output/snapshot_003.hdf5"
echo "demo: plot written to run/sod3d/sod.png"
