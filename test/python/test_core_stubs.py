"""The `_core` type stubs (python/orchard_plugins/_core/*.pyi) name everything the module has.

They are generated, not hand-written: after a bindings change run
    pip install pybind11-stubgen && pybind11-stubgen orchard_plugins._core -o python
and this test fails until that is done.
"""
import ast
import pathlib
import types

import pytest

from orchard_plugins import _core

STUBS = pathlib.Path(__file__).resolve().parents[2] / "python" / "orchard_plugins" / "_core"


def stub_names(path):
    tree = ast.parse(path.read_text())
    names = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign):
            if isinstance(node.target, ast.Name):
                names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
    return names


def public(module):
    return {n for n in dir(module) if not n.startswith("_")}


@pytest.mark.parametrize("sub", [None, "rplidar", "base"])
def test_stub_lists_every_public_name(sub):
    module = _core if sub is None else getattr(_core, sub)
    assert isinstance(module, types.ModuleType)
    path = STUBS / ("__init__.pyi" if sub is None else sub + ".pyi")
    missing = public(module) - stub_names(path)
    assert not missing, "regenerate the stubs (see this file's docstring); missing: %s" % sorted(missing)
