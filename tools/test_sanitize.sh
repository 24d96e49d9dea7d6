#!/usr/bin/env bash
# The C++ tests (ctest) and the Python tests under AddressSanitizer and UndefinedBehaviorSanitizer:
# the core, the module and the C++ tests built with FGRASP_SANITIZE=ON in build/sanitize, then
# the Python tests against that module (a copy of python/fgrasp with it inside, the
# sanitizer runtimes preloaded into .venv's Python). Any report fails the run. Run
# tools/setup.sh first. FGRASP_SANITIZE_PYTEST adds pytest arguments (a -k selection, say).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$PWD/.venv/bin:$PATH"
jobs=$(nproc)
build=build/sanitize
python="$PWD/.venv/bin/python"

echo "== sanitize: build ($build)"
# -O1 -g1 keeps the CGAL-heavy sources quick to compile and the stack traces exact to the line.
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DFGRASP_SANITIZE=ON \
  -DBUILD_TESTS=ON -DBUILD_BENCHMARKS=OFF -DBUILD_PYTHON_BINDINGS=ON \
  -Dpybind11_DIR="$("$python" -m pybind11 --cmakedir)" -DPython_EXECUTABLE="$python" >/dev/null
cmake --build "$build" -j"$jobs"

export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
echo "== sanitize: ctest (${SECONDS} s so far)"
ASAN_OPTIONS=detect_leaks=1 ctest --test-dir "$build" --output-on-failure -j"$jobs"

echo "== sanitize: pytest (${SECONDS} s so far)"
# The module is instrumented but python is not: the runtimes must come first. CPython keeps
# its interned objects to the end, so leak reports would be noise.
compiler=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
runtimes="$("$compiler" -print-file-name=libasan.so) $("$compiler" -print-file-name=libubsan.so)"
package=$(mktemp -d)
trap 'rm -rf "$package"' EXIT
cp -r python/fgrasp "$package/"
rm -f "$package"/fgrasp/_core*.so  # an in-place build's module must not shadow this one
cp "$build"/_core*.so "$package/fgrasp/"
# The whole suite: under the sanitizers it takes about twice its usual time (2 minutes here).
read -r -a selection <<<"${FGRASP_SANITIZE_PYTEST:-}"
LD_PRELOAD="$runtimes" ASAN_OPTIONS=detect_leaks=0 PYTHONPATH="$package" "$python" -c \
  "import fgrasp._core as c, sys; sys.exit(None if c.__file__.startswith('$package') else c.__file__)"
LD_PRELOAD="$runtimes" ASAN_OPTIONS=detect_leaks=0 PYTHONPATH="$package" \
  "$python" -m pytest tests/python -q -p no:cacheprovider ${selection[@]+"${selection[@]}"}
echo "== sanitize: done in ${SECONDS} s"
