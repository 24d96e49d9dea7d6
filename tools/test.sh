#!/usr/bin/env bash
# Every test: the C++ unit tests (ctest) and the Python tests (pytest). Run tools/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
cmake -S . -B build/tests -G Ninja -DBUILD_TESTS=ON -DBUILD_BENCHMARKS=ON \
  -DBUILD_PYTHON_BINDINGS=OFF >/dev/null
cmake --build build/tests -j"$(nproc)"
ctest --test-dir build/tests --output-on-failure -j"$(nproc)"
# The fgrasp that pytest imports is the one tools/setup.sh installed into .venv.
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider
