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


Signature = list[tuple[str, bool]]


def _signature(name: str, doc: str) -> Signature:
    """[(parameter, has default)] from pybind11's signature line (the first of ``__doc__``)."""
    line = doc.splitlines()[0]
    m = re.match(rf"{name}\((.*)\) ->", line)
    assert m, line
    return [(p.split(":")[0].strip(), "=" in p) for p in _split_top_level(m.group(1))]


def _class_members(cls: type) -> dict[str, object]:
    """A pybind11 class's methods, static methods and properties, as the stub lists them."""
    methods, static, properties = {}, {}, set()
    for name, attr in vars(cls).items():
        if name.startswith("_") and name != "__init__":
            continue
        if isinstance(attr, property):
            properties.add(name)
        elif isinstance(attr, staticmethod):
            static[name] = _signature(name, attr.__func__.__doc__)
        elif callable(attr):
            methods[name] = _signature(name, attr.__doc__)
    return {"methods": methods, "static": static, "properties": properties}


def _module_signatures() -> tuple[dict[str, Signature], dict[str, dict[str, object]]]:
    """The module's functions and classes, each function as [(parameter, has default)]."""
    functions, classes = {}, {}
    for name, obj in vars(_core).items():
        if name.startswith("_") or not callable(obj):
            continue
        if isinstance(obj, type):
            classes[name] = _class_members(obj)
        else:
            functions[name] = _signature(name, obj.__doc__)
    return functions, classes


def _stub_function(node: ast.FunctionDef) -> Signature:
    args = node.args.args
    defaults = [False] * (len(args) - len(node.args.defaults)) + [True] * len(node.args.defaults)
    return [(a.arg, d) for a, d in zip(args, defaults)]


def _stub_class(node: ast.ClassDef) -> dict[str, object]:
    methods, static, properties = {}, {}, set()
    for item in node.body:
        if not isinstance(item, ast.FunctionDef):
            continue
        decorators = {d.id for d in item.decorator_list if isinstance(d, ast.Name)}
        if "property" in decorators:
            properties.add(item.name)
        elif "staticmethod" in decorators:
            static[item.name] = _stub_function(item)
        else:
            methods[item.name] = _stub_function(item)
    return {"methods": methods, "static": static, "properties": properties}


def _stub_signatures() -> tuple[dict[str, Signature], dict[str, dict[str, object]], set[str]]:
    tree = ast.parse(Path(fgrasp.__file__).with_name("_core.pyi").read_text())
    functions, classes, constants = {}, {}, set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            functions[node.name] = _stub_function(node)
        elif isinstance(node, ast.ClassDef):
            classes[node.name] = _stub_class(node)
        elif isinstance(node, ast.AnnAssign):
            constants.add(node.target.id)
    return functions, classes, constants


def test_type_stub_matches_the_compiled_module():
    # Functions, constants and classes: each class's methods and static methods with their
    # parameter names and which have defaults, and its property names.
    functions, classes, constants = _stub_signatures()
    module_functions, module_classes = _module_signatures()
    assert functions == module_functions
    assert classes == module_classes
    module_constants = {
        k for k, v in vars(_core).items() if not k.startswith("_") and not callable(v)
    } | {"__version__"}
    assert _core.__version__ == fgrasp.__version__
    assert constants == module_constants
