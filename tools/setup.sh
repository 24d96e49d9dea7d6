#!/usr/bin/env bash
# Everything fgrasp needs on a fresh Debian machine: system libraries, a virtual environment in
# .venv with the Python dependencies (optional ones included), and fgrasp built as a wheel
# (build/dist) and installed into it. Idempotent: a second run only rebuilds what changed.
set -euo pipefail
cd "$(dirname "$0")/.."

# libcgal-demo ships CGAL's data meshes (data.tar.gz), read by the mesh tests and experiments.
debian_packages=(g++ libeigen3-dev libqhull-dev libcgal-dev libgmp-dev libmpfr-dev catch2
  libcgal-demo)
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
pip=(.venv/bin/python -m pip -q --disable-pip-version-check)
echo "fgrasp setup: Python dependencies"
# Build tools, the runtime and optional dependencies, and the tools of tools/test.sh.
"${pip[@]}" install -r tools/requirements-dev.txt
echo "fgrasp setup: building and installing fgrasp"
rm -rf build/dist
"${pip[@]}" wheel --no-deps --no-build-isolation -Cbuild-dir=build/venv -w build/dist .
"${pip[@]}" install --force-reinstall --no-deps build/dist/fgrasp-*.whl
echo "fgrasp setup: done (.venv/bin/fgrasp)"
