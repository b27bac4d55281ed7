#!/usr/bin/env bash
# Runs every test: sets up on a fresh machine, builds with the GoogleTest suite, runs ctest, then
# pytest (which includes the comparisons with the PyPI opensim package and the notebooks).
# Extra arguments go to pytest.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export NEUROMECH_BUILD_TESTS=ON
source "$ROOT/scripts/setup-env.sh"
export NEUROMECH_SHARED_DATA="${NEUROMECH_SHARED_DATA:-$ROOT/../shared/data}"
echo "[test] C++ tests (ctest)"
ctest --test-dir "$ROOT/build/py" --output-on-failure -j 2
echo "[test] Python tests (pytest)"
cd "$ROOT"
python -m pytest "$@"
