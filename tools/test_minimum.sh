#!/usr/bin/env bash
# The Python tests against the minimum versions pyproject.toml declares: the oldest Python it
# admits when the machine has it (else python3), numpy, scipy and matplotlib at their floors,
# fgrasp built for that Python into .venv-min.
set -euo pipefail
cd "$(dirname "$0")/.."
python=python3
for candidate in python3.10 "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.10*/bin/python3.10; do
  if "$candidate" -c "import venv" >/dev/null 2>&1; then
    python=$candidate
    break
  fi
done
if [ ! -x .venv-min/bin/python ]; then
  "$python" -m venv .venv-min
fi
pip=(.venv-min/bin/python -m pip -q --disable-pip-version-check)
"${pip[@]}" install --upgrade pip  # -C (config settings) needs pip >= 22.1
"${pip[@]}" install "numpy==1.23.2" "scipy==1.9.2" "matplotlib==3.6.0" "tqdm==4.60.0" \
  "pytest>=7" "scikit-build-core>=0.10" "pybind11>=2.12" cmake ninja
"${pip[@]}" install --no-deps --no-build-isolation -Cbuild-dir=build/venv-min .
echo "fgrasp test: $(.venv-min/bin/python -c 'import sys, numpy, scipy, matplotlib; print(
  "Python", sys.version.split()[0], "numpy", numpy.__version__, "scipy", scipy.__version__,
  "matplotlib", matplotlib.__version__)')"
.venv-min/bin/python -m pytest tests/python -q -p no:cacheprovider -W ignore::DeprecationWarning
