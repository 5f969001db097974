"""The package's types: the stubs of the C++ module (packwave/_core.pyi) say
what the module has, and a typical use of the package passes `mypy --strict`."""

import ast
import importlib.util
import inspect
import os
import subprocess
import sys

import pytest

import packwave
from packwave import _core

STUBS = os.path.join(os.path.dirname(packwave.__file__), "_core.pyi")


def stub_tree():
    with open(STUBS) as f:
        return ast.parse(f.read())


def stub_functions(body):
    return {n.name: n for n in body if isinstance(n, ast.FunctionDef)}


def runtime_parameters(fn):
    """The parameter names of a pybind11 function, from its signature line."""
    first = fn.__doc__.splitlines()[0]
    inside = first[first.index("(") + 1 : first.rindex(") ->")]
    names, depth, current = [], 0, ""
    for ch in inside + ",":
        if ch in "[(":
            depth += 1
        elif ch in "])":
            depth -= 1
        if ch == "," and depth == 0:
            if current.strip():
                names.append(current.split(":")[0].strip())
            current = ""
        else:
            current += ch
    return [n for n in names if n != "self"]


def test_the_stubs_declare_every_function_of_the_module_with_its_parameters():
    tree = stub_tree()
    functions = stub_functions(tree.body)
    runtime = {n for n, v in vars(_core).items() if callable(v) and not inspect.isclass(v) and not n.startswith("_")}
    assert runtime == set(functions), f"only in one of them: {sorted(runtime ^ set(functions))}"
    for name in runtime:
        declared = [a.arg for a in functions[name].args.args]
        assert declared == runtime_parameters(getattr(_core, name)), name


def test_the_stubs_declare_every_class_and_member():
    classes = {n.name: n for n in stub_tree().body if isinstance(n, ast.ClassDef)}
    for name in ("Config", "State", "PulseParams", "InputError"):
        assert name in classes, name
    for name in ("Config", "State", "PulseParams"):
        declared = {n.name for n in classes[name].body if isinstance(n, ast.FunctionDef)}
        declared |= {n.target.id for n in classes[name].body if isinstance(n, ast.AnnAssign)}
        members = {m for m in dir(getattr(_core, name)) if not m.startswith("_")}
        assert members == declared - {"__init__"}, f"{name}: {sorted(members ^ (declared - {'__init__'}))}"


USE = '''
from typing import Any, Dict, List
import numpy as np
import numpy.typing as npt
import packwave

def study_of(grains: int) -> List[float]:
    state, summary = packwave.prepare(protocol="A", grains=grains, seed=1)
    phi: float = summary["phi"]
    table: packwave.Table = packwave.compress(state.copy(), pressures=[1e5, 1e6])
    m: Dict[str, Any] = packwave.moduli(state, directions=[(1.0, 1.0, 0.0)])
    positions: npt.NDArray[np.float64] = state.positions
    p: Dict[str, Any] = packwave.pulse(state, axis="z", wave="S", copies=8)
    r: Dict[str, Any] = packwave.run(state, steps=10, pressure=1e4)
    return [phi, float(table["pressure"][0]), float(m["B"]), float(positions[0, 0]), float(p["velocity_xcorr"]),
            float(r["pressure"])]
'''


@pytest.mark.skipif(importlib.util.find_spec("mypy") is None, reason="mypy not installed (Debian's python3-mypy)")
def test_a_use_of_the_package_passes_mypy_strict(tmp_path):
    use = tmp_path / "use.py"
    use.write_text(USE)
    package_dir = os.path.dirname(os.path.dirname(packwave.__file__))
    env = dict(os.environ, MYPYPATH=package_dir)
    r = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--cache-dir", str(tmp_path / "cache"),
                        "--python-version", "3.9", str(use)], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
