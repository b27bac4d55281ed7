#!/usr/bin/env bash
# Installs what neuromech needs, idempotently: Debian packages (when run as root) and a Python
# virtual environment in .venv with the package built from this checkout.
# Sourced by scripts/demo.sh and scripts/test.sh. Set NEUROMECH_BUILD_TESTS=ON for the C++ tests.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEBS="libsimbody-dev coinor-libipopt-dev libeigen3-dev libgtest-dev libpugixml-dev pkg-config g++"
missing=""
for p in $DEBS; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
  if [ "$(id -u)" = "0" ]; then
    echo "[setup] apt-get install$missing"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq $missing >/dev/null
  else
    echo "[setup] missing Debian packages:$missing (run: sudo apt-get install$missing)" >&2
    exit 1
  fi
fi
PY="${PYTHON:-python3}"
VENV="$ROOT/.venv"
if [ ! -x "$VENV/bin/python" ]; then
  echo "[setup] creating $VENV"
  "$PY" -m venv "$VENV"
fi
# shellcheck disable=SC1091
source "$VENV/bin/activate"
stamp="$VENV/.deps-$(sha1sum "$ROOT/pyproject.toml" | cut -c1-12)"
if [ ! -f "$stamp" ]; then
  echo "[setup] installing Python packages into $VENV"
  python -m pip install -q --upgrade pip
  python -m pip install -q "scikit-build-core>=0.9" "pybind11>=2.12" cmake ninja numpy pandas \
    pytest scipy matplotlib nbclient nbformat ipykernel ruff "clang-format==18.1.8" "opensim==4.6" \
    "dask[distributed]"
  touch "$stamp"
fi
echo "[setup] building neuromech (incremental; build dir build/py)"
python -m pip install -q --no-build-isolation --no-deps \
  -Cbuild-dir="$ROOT/build/py" \
  -Ccmake.define.NEUROMECH_BUILD_TESTS="${NEUROMECH_BUILD_TESTS:-OFF}" \
  "$ROOT"
