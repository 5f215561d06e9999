#!/usr/bin/env bash
# Installs what is missing, builds the test configurations and runs the default ctest suite:
# everything but the tests labelled "slow" (run them with ctest --test-dir build/release -L slow).
# The known failures of the default suite (targets missed today, docs/validation.md) run too:
# they pass while missed, and fail when met ("NOW PASSES") or when their run crashed.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PY="$(bash scripts/setup.sh | tail -n 1)"
JOBS="${GADFLY_JOBS:-$(nproc)}"
# release: 3D SPH with the unit tests; sph-1d, sph-2d: the 1D and 2D executables of the
# regression problems; mfm, mfm-1d, mfm-2d: the MFM executables (no unit tests of their own:
# the MFM headers are unit-tested in release); mfm-1d-exact, mfm-1d-hll, mfm-1d-nolimiter: the
# other Riemann solvers, limiters and kernels, run end to end by tests/regression_configs;
# debug: AddressSanitizer + UBSan, whose unit tests and executable the sanitize.* tests run;
# fuzz: the libFuzzer targets (clang) of the fuzz.* tests.
for preset in ${GADFLY_TEST_PRESETS:-release sph-1d sph-2d mfm mfm-1d mfm-2d mfm-1d-exact mfm-1d-hll mfm-1d-nolimiter debug fuzz}; do
  cmake --preset "$preset" -DPython3_EXECUTABLE="$PY" >/dev/null
  cmake --build --preset "$preset" -j "$JOBS"
done
ctest --test-dir build/release -LE slow --output-on-failure -j "$JOBS" \
  --timeout 1200
