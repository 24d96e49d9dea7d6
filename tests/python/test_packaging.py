"""The package as shipped: optional dependencies stay optional, the type stub matches the module."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import fgrasp
from fgrasp import _core

OPTIONAL = ("matplotlib", "tqdm", "h5py", "dask", "distributed", "mujoco", "pyarrow", "pandas")


def test_core_works_without_optional_dependencies():
    # Each optional module is made unimportable; the core API, the surfaces, synthesis and the
    # statistics must still import and run, progress bars included.
    code = f"""
import sys
for m in {OPTIONAL!r}:
    sys.modules[m] = None
import fgrasp, fgrasp.surfaces, fgrasp.synthesis, fgrasp.stats, fgrasp.reproduce, fgrasp.cli
c, n = fgrasp.sample_generic(50, seed=1)
assert fgrasp.quality(c, n, 0.6).shape == (50,)
assert fgrasp.sensitivity(c, n).shape == (50,)
s = fgrasp.surfaces.SURFACES["box"]
uv = s.sample(4, seed=0)[0][None, :3]
r = fgrasp.synthesis.ascend(s, uv, 0.6, steps=2, delta=0.05, progress=True)
assert r.coords.shape == (1, 3, 2)
try:
    from fgrasp.plotting.generic import plot_stable_fractions
    plot_stable_fractions([0.0, 1.0], {{}}, "x.png")
except ImportError as e:
    assert "fgrasp[plot]" in str(e), e
else:
    raise AssertionError("a figure was drawn without matplotlib")
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert done.stderr == ""


def _split_top_level(text: str) -> list[str]:
    parts, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch in "([{":
            depth += 1
        elif ch in ")]}":
            depth -= 1
        elif ch == "," and depth == 0:
            parts.append(text[start:i])
            start = i + 1
    if text[start:].strip():
        parts.append(text[start:])
    return [p.strip() for p in parts]


def _module_signatures() -> dict[str, list[tuple[str, bool]]]:
    """name -> [(parameter, has default)] from pybind11's signature line of each function."""
    out = {}
    for name, obj in vars(_core).items():
        if name.startswith("_") or not callable(obj):
            continue
        line = obj.__doc__.splitlines()[0]
        m = re.match(rf"{name}\((.*)\) ->", line)
        assert m, line
        out[name] = [(p.split(":")[0].strip(), "=" in p) for p in _split_top_level(m.group(1))]
    return out


def _stub_signatures() -> tuple[dict[str, list[tuple[str, bool]]], set[str]]:
    tree = ast.parse(Path(fgrasp.__file__).with_name("_core.pyi").read_text())
    functions, constants = {}, set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            args = node.args.args
            defaults = [False] * (len(args) - len(node.args.defaults)) + [True] * len(
                node.args.defaults
            )
            functions[node.name] = [(a.arg, d) for a, d in zip(args, defaults)]
        elif isinstance(node, ast.AnnAssign):
            constants.add(node.target.id)
    return functions, constants


def test_type_stub_matches_the_compiled_module():
    functions, constants = _stub_signatures()
    assert functions == _module_signatures()
    module_constants = {
        k for k, v in vars(_core).items() if not k.startswith("_") and not callable(v)
    } | {"__version__"}
    assert _core.__version__ == fgrasp.__version__
    assert constants == module_constants
