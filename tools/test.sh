#!/usr/bin/env bash
# Every test: lint, the C++ unit tests (ctest), the Python tests (pytest), the Python tests
# again against the oldest Python and the minimum versions of numpy, scipy and matplotlib that
# pyproject.toml declares, and both suites under ASan and UBSan. Run tools/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
jobs=$(nproc)

echo "== lint: ruff, clang-format"
ruff check --quiet .
ruff format --check --quiet .
git ls-files -z 'cpp/*.hpp' 'cpp/*.cpp' 'tests/cpp/*.hpp' 'tests/cpp/*.cpp' 'bench/*.cpp' \
  | xargs -0 clang-format --dry-run --Werror

echo "== ctest"
cmake -S . -B build/tests -G Ninja -DBUILD_TESTS=ON -DBUILD_BENCHMARKS=ON \
  -DBUILD_PYTHON_BINDINGS=OFF >/dev/null
cmake --build build/tests -j"$jobs"
ctest --test-dir build/tests --output-on-failure -j"$jobs"

echo "== pytest"
# The fgrasp that pytest imports is the one tools/setup.sh installed into .venv.
.venv/bin/python -m pytest tests/python -q -p no:cacheprovider

echo "== pytest, minimum versions"
bash tools/test_minimum.sh

echo "== ctest and pytest under ASan and UBSan"
bash tools/test_sanitize.sh
