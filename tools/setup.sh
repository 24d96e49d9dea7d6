#!/usr/bin/env bash
# Everything fgrasp needs on a fresh Debian machine: system libraries, a virtual environment in
# .venv with the Python dependencies, and fgrasp built and installed into it. Idempotent: a
# second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

debian_packages=(g++ libeigen3-dev libqhull-dev libcgal-dev libgmp-dev libmpfr-dev catch2)
if ! dpkg -s "${debian_packages[@]}" >/dev/null 2>&1; then
  echo "fgrasp setup: installing Debian packages: ${debian_packages[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${debian_packages[@]}" >/dev/null
fi

python=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
  echo "fgrasp setup: creating .venv"
  "$python" -m venv .venv
fi
echo "fgrasp setup: Python dependencies"
.venv/bin/python -m pip install -q --disable-pip-version-check \
  "scikit-build-core>=0.10" "pybind11>=2.12" cmake ninja \
  "numpy>=1.22" "scipy>=1.9" "matplotlib>=3.5" "tqdm>=4.60" "pytest>=7"
echo "fgrasp setup: building and installing fgrasp"
.venv/bin/python -m pip install -q --disable-pip-version-check --no-build-isolation \
  -Cbuild-dir=build/venv .
echo "fgrasp setup: done (.venv/bin/fgrasp)"
