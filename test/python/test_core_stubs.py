"""The type stubs of the two modules (python/orchard_plugins/_core.pyi, the planners, and
python/orchard_plugins/_devices/*.pyi, the device codecs and their submodules) name everything
the module has and nothing it lacks.

They are generated, not hand-written: after a bindings change run
    pip install pybind11-stubgen && pybind11-stubgen orchard_plugins._core -o python
    pybind11-stubgen orchard_plugins._devices -o python
and this test fails until that is done.
"""
import ast
import pathlib
import types

import pytest

from orchard_plugins import _core, _devices

PACKAGE = pathlib.Path(__file__).resolve().parents[2] / "python" / "orchard_plugins"
MODULES = {"_core": _core, "_devices": _devices}
#: module, submodule (None: the module itself) and stub file, relative to PACKAGE, of every stub.
STUBBED = [("_core", None, "_core.pyi"), ("_devices", None, "_devices/__init__.pyi"),
           ("_devices", "rplidar", "_devices/rplidar.pyi"), ("_devices", "base", "_devices/base.pyi")]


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


def stub_all(path):
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.AnnAssign) and getattr(node.target, "id", None) == "__all__":
            return set(ast.literal_eval(node.value))
    raise AssertionError("no __all__ in %s" % path)


def public(module):
    return {n for n in dir(module) if not n.startswith("_")}


def module_and_stub(name, sub, stub):
    module = MODULES[name] if sub is None else getattr(MODULES[name], sub)
    assert isinstance(module, types.ModuleType)
    return module, PACKAGE / stub


@pytest.mark.parametrize("name,sub,stub", STUBBED)
def test_stub_lists_every_public_name(name, sub, stub):
    module, path = module_and_stub(name, sub, stub)
    missing = public(module) - stub_names(path)
    assert not missing, "regenerate the stubs (see this file's docstring); missing: %s" % sorted(missing)


@pytest.mark.parametrize("name,sub,stub", STUBBED)
def test_stub_names_nothing_the_module_lacks(name, sub, stub):
    module, path = module_and_stub(name, sub, stub)
    stale = stub_all(path) - public(module)
    assert not stale, "regenerate the stubs (see this file's docstring); gone: %s" % sorted(stale)


def test_every_stub_file_is_checked():
    files = {str(p.relative_to(PACKAGE)) for p in PACKAGE.glob("**/*.pyi")}
    assert files == {stub for _, _, stub in STUBBED}
